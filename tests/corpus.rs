//! The corpus of bad inputs (`tests/corpus/`, see its README): every case is a model file,
//! `.bst`, `.blt`, URDF, checkpoint or command line with one defect, run through the `ballast`
//! binary; each must end with its exit code and a message that names its file, line and
//! element and says what is wrong. One test runs them all.

mod common;
#[path = "corpus/harness.rs"]
mod harness;
use harness::{Ready, Seed, command_line, damaged, lay_out, read_corpus};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// The fewest cases of a class, and of the whole corpus.
const MIN_PER_CLASS: usize = 10;
const MIN_CASES: usize = 400;

/// The longest a case may take before it counts as a hang (s).
const CASE_TIMEOUT: Duration = Duration::from_secs(30);

/// The longest a case may take to be refused (s): bad input fails at load or before the first
/// steps, in milliseconds; a case that takes longer was refused only after running.
const LATE_SECONDS: f64 = 10.0;

/// What a run of the binary gave.
struct Outcome {
    code: Option<i32>,
    stderr: String,
    seconds: f64,
}

// runs `ballast ARGS` in `dir`, killed after CASE_TIMEOUT
fn ballast_in(dir: &Path, args: &[String]) -> Outcome {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_ballast"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the ballast binary runs");
    let mut pipe = child.stderr.take().expect("stderr is piped");
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut pipe, &mut s);
        s
    });
    let code = loop {
        match child.try_wait().expect("waiting for ballast") {
            Some(status) => break status.code(),
            None if start.elapsed() > CASE_TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            None => std::thread::sleep(Duration::from_millis(5)),
        }
    };
    Outcome {
        code,
        stderr: reader.join().unwrap_or_default(),
        seconds: start.elapsed().as_secs_f64(),
    }
}

// makes every seed checkpoint in `dir/NAME/`; the path of each
fn make_seeds(seeds: &BTreeMap<String, Seed>, dir: &Path) -> BTreeMap<String, PathBuf> {
    seeds
        .iter()
        .map(|(name, s)| {
            let d = dir.join(name);
            let model = lay_out(&s.files, &d).unwrap_or_else(|e| panic!("seed {name}: {e}"));
            let o = ballast_in(&d, &command_line(&s.run, model.as_deref()));
            assert_eq!(o.code, Some(0), "seed {name} failed: {}", o.stderr);
            let cp = d.join(&s.checkpoint);
            assert!(cp.is_file(), "seed {name} wrote no {}", cp.display());
            (name.clone(), cp)
        })
        .collect()
}

// ---- judging ----

// what is wrong with a case's outcome, if anything
fn judge(r: &Ready, o: &Outcome) -> Option<String> {
    let c = &r.case;
    let mut wrong = Vec::new();
    match o.code {
        None => wrong.push(format!(
            "killed after {} s, or ended by a signal",
            CASE_TIMEOUT.as_secs()
        )),
        Some(101) => wrong.push("panicked (exit 101)".into()),
        code if code != c.exit => wrong.push(format!("exit {code:?}, expected {:?}", c.exit)),
        _ => {}
    }
    if o.seconds > LATE_SECONDS {
        wrong.push(format!("refused only after {:.1} s", o.seconds));
    }
    let e = &o.stderr;
    if e.contains("panicked") {
        wrong.push("the message is a panic".into());
    }
    if let Some(f) = &c.file
        && !e.contains(f.as_str())
    {
        wrong.push(format!("does not name the file {f:?}"));
    }
    if let (Some(f), Some(l)) = (&c.file, c.line)
        && !e.contains(&format!("{f}:{l}:"))
        && !e.contains(&format!("{f}: line {l},"))
    {
        wrong.push(format!("does not name line {l} of {f}"));
    }
    if let Some(el) = &c.element
        && !names_element(e, el)
    {
        wrong.push(format!("does not name the element {el:?}"));
    }
    if let Some(s) = &c.says
        && !e.contains(s.as_str())
    {
        wrong.push(format!("does not say {s:?}"));
    }
    (!wrong.is_empty()).then(|| {
        format!(
            "{} ({}): {}\n    {}",
            r.id,
            r.class,
            wrong.join("; "),
            e.trim().replace('\n', "\n    ")
        )
    })
}

// whether `message` names `element` whole: not as the start of a longer path
// (`ballast.box` is not named by `ballast.box.width`)
fn names_element(message: &str, element: &str) -> bool {
    message.match_indices(element).any(|(i, _)| {
        message[i + element.len()..]
            .chars()
            .next()
            .is_none_or(|c| !(c.is_alphanumeric() || "._[-".contains(c)))
    })
}

// what a case lacks in its manifest
fn incomplete(r: &Ready) -> Option<String> {
    let c = &r.case;
    let mut lacks = Vec::new();
    if c.run.is_none() {
        lacks.push("run");
    }
    if c.exit.is_none_or(|x| x == 0) {
        lacks.push("a non-zero exit");
    }
    if c.element.is_none() {
        lacks.push("element");
    }
    if c.says.is_none() {
        lacks.push("says");
    }
    if r.located && (c.file.is_none() || c.line.is_none()) {
        lacks.push("file and line");
    }
    (!lacks.is_empty()).then(|| format!("{}: no {}", r.id, lacks.join(", ")))
}

#[test]
fn every_bad_input_of_the_corpus_is_refused_naming_its_file_line_and_element() {
    let start = Instant::now();
    let (cases, seeds) = read_corpus();
    // the manifest itself: complete cases, unique ids, enough of each class
    let mut problems: Vec<String> = cases.iter().filter_map(incomplete).collect();
    let mut ids = BTreeSet::new();
    let mut per_class: BTreeMap<&str, usize> = BTreeMap::new();
    for r in &cases {
        if !ids.insert(r.id.as_str()) {
            problems.push(format!("{}: the id is used twice", r.id));
        }
        *per_class.entry(&r.class).or_default() += 1;
        if let Some(s) = &r.case.seed
            && !seeds.contains_key(s)
        {
            problems.push(format!("{}: no seed {s}", r.id));
        }
    }
    // a part of the corpus (CORPUS_ONLY) runs without the counts
    let only = std::env::var("CORPUS_ONLY").ok();
    for (class, n) in per_class.iter().filter(|_| only.is_none()) {
        if *n < MIN_PER_CLASS {
            problems.push(format!(
                "class {class}: {n} cases, fewer than {MIN_PER_CLASS}"
            ));
        }
    }
    if only.is_none() && cases.len() < MIN_CASES {
        problems.push(format!("{} cases, fewer than {MIN_CASES}", cases.len()));
    }
    assert!(
        problems.is_empty(),
        "the corpus manifest:\n{}",
        problems.join("\n")
    );

    let scratch = std::env::temp_dir().join(format!("ballast-corpus-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    let seed_paths = make_seeds(&seeds, &scratch.join("seeds"));
    // only the cases whose id or class contains CORPUS_ONLY, when it is set
    let chosen: Vec<&Ready> = cases
        .iter()
        .filter(|r| {
            only.as_ref()
                .is_none_or(|o| r.id.contains(o.as_str()) || r.class == *o)
        })
        .collect();
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let slowest = Mutex::new((0.0f64, String::new()));
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(r) = chosen.get(i) else { break };
                    let dir = scratch.join("cases").join(format!("{i:04}"));
                    let verdict = (|| {
                        let model = lay_out(&r.case.files, &dir)?;
                        if let Some(seed) = &r.case.seed {
                            let to =
                                dir.join(r.case.checkpoint.as_deref().unwrap_or("checkpoint.mbs"));
                            if let Some(parent) = to.parent() {
                                std::fs::create_dir_all(parent).map_err(|e| e.to_string())?;
                            }
                            std::fs::copy(&seed_paths[seed], &to).map_err(|e| e.to_string())?;
                            damaged(&to, r.case.damage.as_deref().unwrap_or_default())?;
                        }
                        let args = command_line(
                            r.case.run.as_deref().unwrap_or_default(),
                            model.as_deref(),
                        );
                        let o = ballast_in(&dir, &args);
                        if std::env::var_os("CORPUS_SHOW").is_some() {
                            eprintln!(
                                "== {} [{:?}, {:.2} s] ballast {}\n{}",
                                r.id,
                                o.code,
                                o.seconds,
                                args.join(" "),
                                o.stderr.trim_end()
                            );
                        }
                        let mut slow = slowest.lock().unwrap();
                        if o.seconds > slow.0 {
                            *slow = (o.seconds, r.id.clone());
                        }
                        Ok::<_, String>(judge(r, &o))
                    })();
                    match verdict {
                        Ok(None) => {}
                        Ok(Some(w)) => failures.lock().unwrap().push(w),
                        Err(e) => failures
                            .lock()
                            .unwrap()
                            .push(format!("{}: cannot be laid out: {e}", r.id)),
                    }
                }
            });
        }
    });
    let failures = failures.into_inner().unwrap();
    let (worst, worst_id) = slowest.into_inner().unwrap();
    eprintln!(
        "corpus: {} cases ({}) in {:.1} s, the slowest {worst_id} {worst:.2} s",
        chosen.len(),
        per_class
            .iter()
            .map(|(c, n)| format!("{c} {n}"))
            .collect::<Vec<_>>()
            .join(", "),
        start.elapsed().as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        chosen.len(),
        failures.join("\n")
    );
    let _ = std::fs::remove_dir_all(&scratch);
}
