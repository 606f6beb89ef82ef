//! Crash-consistent output folders: a fill killed at any moment, between any two of its file
//! operations or at a random time, and resumed, ends with the files of the uninterrupted fill,
//! bit for bit, and no temporary file left; a resumed fill that had already ended changes
//! nothing and prints its summary. A chain of stages killed at the end of a stage or between
//! two file operations resumes to the files of the uninterrupted chain.

mod common;

use common::*;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

const UNTIL: &str = "0.3";
const EVERY: &str = "0.02";

// the fill of box-test1 to UNTIL with a checkpoint every EVERY, into `out`
fn fill_command(out: &Path, resume: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ballast"));
    c.args([
        "-q",
        "fill",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(out),
    ]);
    c.args(["--until", UNTIL, "--checkpoint-every", EVERY]);
    if resume {
        c.arg("--resume");
    }
    c
}

// the files whose bits a resume must reproduce
fn outputs(out: &Path) -> Vec<(String, Vec<u8>)> {
    ["fill.csv", "checkpoint.mbs", "final.png"]
        .iter()
        .map(|f| {
            (
                f.to_string(),
                std::fs::read(out.join(f)).unwrap_or_default(),
            )
        })
        .collect()
}

// the temporary files left in `out`
fn temporaries(out: &Path) -> Vec<String> {
    std::fs::read_dir(out)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains(".tmp-"))
                .collect()
        })
        .unwrap_or_default()
}

fn reference() -> Vec<(String, Vec<u8>)> {
    let out = scratch("crash-reference");
    let o = fill_command(&out, false).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    outputs(&out)
}

// resumes the killed fill in `out` (from scratch when it died before its first checkpoint)
// and checks its files against the reference
fn resume_and_compare(out: &Path, what: &str, reference: &[(String, Vec<u8>)]) {
    let resume = out.join("checkpoint.mbs").is_file();
    let o = fill_command(out, resume).output().unwrap();
    assert!(o.status.success(), "{what}: {}", stderr(&o));
    for ((name, want), (_, got)) in reference.iter().zip(outputs(out)) {
        assert!(
            *want == got,
            "{what}: {name} differs from the uninterrupted fill's"
        );
    }
    assert_eq!(
        temporaries(out),
        Vec::<String>::new(),
        "{what}: temporaries left"
    );
}

#[test]
fn a_fill_killed_between_any_two_file_operations_resumes_to_the_uninterrupted_files() {
    let reference = reference();
    // 14 checkpoints of two atomic writes each (series, then checkpoint), then the final
    // series, the picture, the two summaries and the final checkpoint: 33 writes, each killed
    // after its temporary file is written and before it is renamed
    let mut cases: Vec<(&str, u32)> = (1..=33).map(|n| ("atomic-before-rename", n)).collect();
    cases.extend([1, 7, 14].map(|n| ("between-series-and-checkpoint", n)));
    cases.extend([1, 14].map(|n| ("after-checkpoint", n)));
    cases.push(("before-final-checkpoint", 1));
    for (point, n) in cases {
        let what = format!("killed at {point}#{n}");
        let out = scratch(&format!("crash-{point}-{n}"));
        let o = fill_command(&out, false)
            .env("BALLAST_KILL_AT", format!("{point}#{n}"))
            .output()
            .unwrap();
        assert!(!o.status.success(), "{what}: the fill was not killed");
        resume_and_compare(&out, &what, &reference);
        std::fs::remove_dir_all(&out).ok();
    }
}

#[test]
fn a_fill_killed_at_random_moments_resumes_to_the_uninterrupted_files() {
    let reference = reference();
    // a seeded generator of kill delays over the fill's wall time (about half a second)
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    for k in 0..15 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let delay = Duration::from_micros(20_000 + x % 500_000);
        let out = scratch(&format!("crash-random-{k}"));
        let mut child = fill_command(&out, false).spawn().unwrap();
        std::thread::sleep(delay);
        // SIGKILL: nothing of the process runs after it
        let _ = child.kill();
        let _ = child.wait();
        resume_and_compare(&out, &format!("killed after {delay:?}"), &reference);
        std::fs::remove_dir_all(&out).ok();
    }
}

#[test]
fn resuming_a_fill_that_had_ended_changes_no_file_and_prints_its_summary() {
    let out = scratch("crash-ended");
    // box-test1 comes to rest at about 1.5 s
    let first = ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&out),
    ]);
    let before: Vec<_> = ["fill.csv", "checkpoint.mbs", "final.png", "summary.json"]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
    let again = ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&out),
        "--resume",
    ]);
    let after: Vec<_> = ["fill.csv", "checkpoint.mbs", "final.png", "summary.json"]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
    assert!(before == after, "a file changed");
    assert!(again.contains("the fill had already ended"), "{again}");
    let summary = std::fs::read_to_string(out.join("summary.txt")).unwrap();
    assert!(
        again.contains(&summary) && first.contains("at rest"),
        "{again}"
    );
}

#[test]
fn temporaries_of_a_dead_process_are_removed_when_a_fill_starts() {
    let out = scratch("crash-stale");
    // pid_max is at most 2^22: no process has this id
    let stale = out.join(".fill.csv.tmp-4194305");
    std::fs::write(&stale, b"half a series").unwrap();
    let o = fill_command(&out, false).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stale.exists());
    assert_eq!(temporaries(&out), Vec::<String>::new());
}

#[test]
fn a_fill_paused_with_until_and_resumed_further_has_the_bits_of_one_run_to_the_end() {
    // --until pauses after the whole step that reaches it: the resumed fill continues the
    // trajectory of the uninterrupted one
    let reference = reference();
    let out = scratch("crash-until");
    let model = arg(&library("box-test1.toml"));
    let (o, p) = (arg(&out), "--checkpoint-every");
    ok(&[
        "-q", "fill", &model, "--out", &o, "--until", "0.13", p, EVERY,
    ]);
    ok(&[
        "-q", "fill", &model, "--out", &o, "--until", UNTIL, p, EVERY, "--resume",
    ]);
    for ((name, want), (_, got)) in reference.iter().zip(outputs(&out)) {
        assert!(*want == got, "{name} differs from the uninterrupted fill's");
    }
}

// ---- a chain of stages ----

// the three-stage chain (fill, vibrocompaction, run) of the stage tests into `out`
fn chain_command(out: &Path, resume: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ballast"));
    let model = root().join("tests/data/stages/short-chain.toml");
    c.args(["-q", "stages", &arg(&model), "--out", &arg(out)]);
    if resume {
        c.arg("--resume");
    }
    c
}

// what a resumed chain must reproduce: each stage's series, checkpoint and picture bit for
// bit, and its summary but for what describes the invocation (wall time, steps taken in it,
// whether it resumed, the files it wrote)
fn chain_outputs(out: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::new();
    for stage in ["01-fill", "02-shake", "03-rest"] {
        for f in ["series.csv", "checkpoint.mbs", "final.png"] {
            let name = format!("{stage}/{f}");
            files.push((
                name,
                std::fs::read(out.join(stage).join(f)).unwrap_or_default(),
            ));
        }
        let summary = std::fs::read_to_string(out.join(stage).join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .map(|mut v| {
                for k in ["wall_seconds", "steps", "rejected", "resumed", "files"] {
                    v.as_object_mut().map(|o| o.remove(k));
                }
                v.to_string().into_bytes()
            });
        files.push((format!("{stage}/summary.json"), summary.unwrap_or_default()));
    }
    files
}

#[test]
fn a_chain_killed_at_the_end_of_any_stage_or_between_file_operations_resumes_to_the_uninterrupted_files()
 {
    let whole = scratch("crash-chain-reference");
    let o = chain_command(&whole, false).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = chain_outputs(&whole);
    // each stage's end: after its picture and summaries and before its final checkpoint,
    // and after that checkpoint (the chain's picture of a stage killed there used to be drawn
    // from a restored state without its contacts); a periodic checkpoint; and atomic writes
    // spread over the chain's 105
    let mut cases: Vec<(&str, u32)> = Vec::new();
    cases.extend([1, 2, 3].map(|n| ("before-final-checkpoint", n)));
    cases.extend([1, 2, 3].map(|n| ("after-final-checkpoint", n)));
    cases.push(("between-series-and-checkpoint", 1));
    cases.push(("after-checkpoint", 2));
    cases.extend([1, 15, 30, 45, 60, 75, 90, 103].map(|n| ("atomic-before-rename", n)));
    for (point, n) in cases {
        let what = format!("chain killed at {point}#{n}");
        let out = scratch(&format!("crash-chain-{point}-{n}"));
        let o = chain_command(&out, false)
            .env("BALLAST_KILL_AT", format!("{point}#{n}"))
            .output()
            .unwrap();
        assert!(!o.status.success(), "{what}: the chain was not killed");
        let o = chain_command(&out, true).output().unwrap();
        assert!(o.status.success(), "{what}: {}", stderr(&o));
        for ((name, want), (_, got)) in reference.iter().zip(chain_outputs(&out)) {
            assert!(
                *want == got,
                "{what}: {name} differs from the uninterrupted chain's"
            );
        }
        for stage in ["01-fill", "02-shake", "03-rest"] {
            let left = temporaries(&out.join(stage));
            assert!(
                left.is_empty(),
                "{what}: temporaries left in {stage}: {left:?}"
            );
        }
        std::fs::remove_dir_all(&out).ok();
    }
}
