//! A sweep's jobs run by the real engines: GNU parallel on this machine, and a Slurm cluster
//! of one node (slurmctld, slurmd and munged started and stopped by the test with a
//! generated slurm.conf, `scripts/slurm-single-node.sh`), both installed from Debian's
//! packages by `scripts/install-parallel.sh` and `scripts/install-slurm.sh`. The sweep is the
//! test sweep of `tests/data/sweep/` (8 jobs of a 50-grain fill, shaken); the table it must
//! gather is made without the sweep's machinery, by `ballast stages` on copies of the model
//! edited by hand, run one after the other from the last job to the first. Where Slurm
//! cannot be installed or cannot start, its test says so and why, and passes: the scheduler
//! is never imitated.

mod common;
use common::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const FREQUENCIES: [f64; 4] = [15.0, 20.0, 25.0, 30.0];
const SEEDS: [u64; 2] = [1, 2];

fn data(name: &str) -> PathBuf {
    root().join("tests/data/sweep").join(name)
}

/// The tables the sweep must gather: `results.csv` and `stats.csv`.
struct Tables {
    results: String,
    stats: String,
}

// job `index` of the grid: frequency slowest, seed innermost
fn job(index: usize) -> (f64, u64) {
    (FREQUENCIES[index / SEEDS.len()], SEEDS[index % SEEDS.len()])
}

// the tables made from the model file edited by hand for each job and run by `ballast
// stages`, the jobs from the last to the first; once per test process
fn expected() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let dir = scratch("sweep-engines-expected");
        let text = std::fs::read_to_string(data("fill50.toml")).unwrap();
        let bst = arg(&library("test1.bst"));
        let n = FREQUENCIES.len() * SEEDS.len();
        let mut rows = vec![(0.0, 0.0); n];
        for index in (0..n).rev() {
            let (f, seed) = job(index);
            let edited = [
                ("frequency = 25.0", format!("frequency = {f:?}")),
                ("seed = 1\n", format!("seed = {seed}\n")),
                (
                    "geometry_file = \"../../../models/library/test1.bst\"",
                    format!("geometry_file = {bst:?}"),
                ),
            ]
            .iter()
            .fold(text.clone(), |t, (from, to)| {
                assert_eq!(t.matches(from).count(), 1, "{from}");
                t.replace(from, to)
            });
            let model = dir.join(format!("job-{index}.toml"));
            std::fs::write(&model, edited).unwrap();
            let out = dir.join(format!("job-{index}"));
            ok(&["-q", "-j", "1", "stages", &arg(&model), "--out", &arg(&out)]);
            let result = |stage: &str, key: &str| -> f64 {
                let s: serde_json::Value = serde_json::from_str(
                    &std::fs::read_to_string(out.join(stage).join("summary.json")).unwrap(),
                )
                .unwrap();
                s["results"][key].as_f64().unwrap()
            };
            rows[index] = (
                result("01-fill", "porosity"),
                result("02-shake", "shrinkage"),
            );
        }
        let mut results = "index,job,frequency_Hz,seed,porosity_filled,shrinkage\n".to_string();
        for (index, (p, s)) in rows.iter().enumerate() {
            let (f, seed) = job(index);
            results.push_str(&format!(
                "{index},frequency_Hz-{f}_seed-{seed},{f},{seed},{p},{s}\n"
            ));
        }
        let mut stats = "frequency_Hz,count,porosity_filled_mean,porosity_filled_std,shrinkage_mean,shrinkage_std\n".to_string();
        for (k, f) in FREQUENCIES.iter().enumerate() {
            let at = &rows[k * SEEDS.len()..(k + 1) * SEEDS.len()];
            let mean_std = |x: &dyn Fn(&(f64, f64)) -> f64| {
                let m = at.iter().map(x).sum::<f64>() / at.len() as f64;
                let v = at.iter().map(|r| (x(r) - m) * (x(r) - m)).sum::<f64>()
                    / (at.len() - 1) as f64;
                format!("{m},{}", v.sqrt())
            };
            stats.push_str(&format!(
                "{f},{},{},{}\n",
                SEEDS.len(),
                mean_std(&|r| r.0),
                mean_std(&|r| r.1)
            ));
        }
        Tables { results, stats }
    })
}

// plans the test sweep into a fresh folder `name`
fn planned(name: &str) -> PathBuf {
    let dir = scratch(name);
    ok(&[
        "sweep",
        "plan",
        &arg(&data("fill50.sweep.toml")),
        "--out",
        &arg(&dir),
    ]);
    dir
}

// gathers the sweep in `dir` and checks its tables against the expected ones
fn gathers_the_expected_tables(dir: &Path) {
    let out = ok(&["sweep", "gather", &arg(dir)]);
    assert!(
        out.contains("sweep       fill50: 8 of 8 jobs done"),
        "{out}"
    );
    let tables = expected();
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    assert_eq!(read("results.csv"), tables.results);
    assert_eq!(read("stats.csv"), tables.stats);
    for output in ["porosity_filled", "shrinkage"] {
        assert!(
            dir.join(format!("plots/{output}-vs-frequency_Hz.png"))
                .is_file()
        );
    }
}

// prints a line that the test harness does not capture: the reason a test could not run its
// engine must be seen in every run
fn say(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}

fn run(cmd: &mut Command) -> Output {
    cmd.output()
        .unwrap_or_else(|e| panic!("{cmd:?} does not run: {e}"))
}

#[test]
fn gnu_parallel_runs_the_sweep_end_to_end_and_gather_gives_the_expected_table() {
    script("install-parallel.sh", &[]);
    let dir = planned("sweep-parallel");
    let o = run(Command::new("bash")
        .arg(dir.join("parallel.sh"))
        .env("BALLAST", env!("CARGO_BIN_EXE_ballast")));
    assert!(o.status.success(), "{}\n{}", stdout(&o), stderr(&o));
    // GNU parallel logged every job with exit value 0
    let log = std::fs::read_to_string(dir.join("parallel.joblog")).unwrap();
    let exits: Vec<&str> = log
        .lines()
        .skip(1)
        .map(|l| l.split('\t').nth(6).unwrap())
        .collect();
    assert_eq!(exits, ["0"; 8], "{log}");
    gathers_the_expected_tables(&dir);
    // run again, every job is done: GNU parallel resumes nothing and the tables stay
    let again = run(Command::new("bash").arg(dir.join("parallel.sh")));
    assert!(again.status.success(), "{}", stderr(&again));
    gathers_the_expected_tables(&dir);
}

/// A Slurm cluster of this machine, stopped when dropped.
struct SingleNode {
    dir: PathBuf,
    conf: PathBuf,
}

impl SingleNode {
    // installs and starts it; the reason when it cannot
    fn start() -> Result<SingleNode, String> {
        let install = run(Command::new("bash").arg(root().join("scripts/install-slurm.sh")));
        if !install.status.success() {
            return Err(format!(
                "scripts/install-slurm.sh failed: {}",
                stderr(&install).trim()
            ));
        }
        let dir = scratch("sweep-slurm-cluster");
        let ports = free_ports();
        let o = run(Command::new("bash")
            .arg(root().join("scripts/slurm-single-node.sh"))
            .args([
                "start",
                &arg(&dir),
                &ports.0.to_string(),
                &ports.1.to_string(),
            ]));
        let node = SingleNode {
            conf: dir.join("slurm.conf"),
            dir,
        };
        match o.status.success() {
            true => Ok(node),
            false => Err(format!(
                "scripts/slurm-single-node.sh start failed:\n{}",
                stderr(&o).trim()
            )),
        }
    }

    // a Slurm client command talking to this cluster
    fn command(&self, name: &str) -> Command {
        let mut c = Command::new(name);
        c.env("SLURM_CONF", &self.conf)
            .env("BALLAST", env!("CARGO_BIN_EXE_ballast"));
        c
    }

    // runs a client command and returns its output, which must be a success
    fn ok(&self, name: &str, args: &[&str]) -> String {
        let o = run(self.command(name).args(args));
        assert!(o.status.success(), "{name} {args:?}: {}", stderr(&o));
        stdout(&o)
    }

    // the array's tasks still in the queue, with their states (`R` running, `PD` pending)
    fn queued(&self, array: &str) -> Vec<(usize, String)> {
        self.ok("squeue", &["-h", "-r", "-j", array, "-o", "%K %t"])
            .lines()
            .filter_map(|l| {
                let (k, s) = l.split_once(' ')?;
                Some((k.parse().ok()?, s.to_string()))
            })
            .collect()
    }

    // waits until the array has left the queue
    fn wait(&self, array: &str) {
        let start = Instant::now();
        while !self.queued(array).is_empty() {
            assert!(
                start.elapsed() < Duration::from_secs(300),
                "the array {array} did not end within 300 s"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for SingleNode {
    fn drop(&mut self) {
        let _ = Command::new("bash")
            .arg(root().join("scripts/slurm-single-node.sh"))
            .args(["stop", &arg(&self.dir)])
            .output();
    }
}

// two TCP ports that nothing listens on now
fn free_ports() -> (u16, u16) {
    let a = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let b = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    (
        a.local_addr().unwrap().port(),
        b.local_addr().unwrap().port(),
    )
}

// job `index`'s folder in the sweep's folder `dir`
fn job_dir(dir: &Path, index: usize) -> PathBuf {
    let (f, seed) = job(index);
    dir.join(format!("jobs/frequency_Hz-{f}_seed-{seed}"))
}

#[test]
fn a_single_node_slurm_runs_the_sweep_as_a_job_array_and_a_task_cancelled_and_resubmitted_gives_the_same_table()
 {
    let cluster = match SingleNode::start() {
        Ok(c) => c,
        Err(why) => {
            say(&format!(
                "NOTE: the single-node Slurm cannot start on this machine, so its test runs no job array (the GNU parallel test still runs the sweep): {why}"
            ));
            return;
        }
    };
    let dir = planned("sweep-slurm");
    let script = arg(&dir.join("slurm.sbatch"));
    let array = cluster
        .ok("sbatch", &["--parsable", &script])
        .trim()
        .to_string();
    // cancel a task while it runs its second stage (its fill done, its shake not)
    let start = Instant::now();
    let cancelled = loop {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no task of {array} was seen running its second stage"
        );
        let running = cluster
            .queued(&array)
            .into_iter()
            .filter(|(_, s)| s == "R")
            .map(|(k, _)| k)
            .find(|&k| {
                job_dir(&dir, k).join("01-fill/summary.json").exists()
                    && !job_dir(&dir, k).join("02-shake/summary.json").exists()
            });
        if let Some(k) = running {
            cluster.ok("scancel", &[&format!("{array}_{k}")]);
            break k;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    cluster.wait(&array);
    let killed = job_dir(&dir, cancelled);
    assert!(
        !killed.join("summary.json").exists(),
        "job {cancelled} finished before scancel reached it"
    );
    assert!(
        killed.join("02-shake/checkpoint.mbs").exists()
            || killed.join("01-fill/checkpoint.mbs").exists()
    );
    // gather names it, with Slurm's word on it
    let out = ok(&["sweep", "gather", &arg(&dir)]);
    assert!(
        out.contains("sweep       fill50: 7 of 8 jobs done"),
        "{out}"
    );
    let g: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("gather.json")).unwrap()).unwrap();
    let not_done = &g["not_done"][0];
    assert_eq!(not_done["index"], cancelled);
    assert_eq!(not_done["state"], "incomplete");
    assert!(
        not_done["message"]
            .as_str()
            .unwrap_or_default()
            .contains("CANCELLED"),
        "{not_done}"
    );
    // resubmitted, the task continues its job from its last checkpoint
    let again = cluster
        .ok(
            "sbatch",
            &["--parsable", &format!("--array={cancelled}"), &script],
        )
        .trim()
        .to_string();
    cluster.wait(&again);
    gathers_the_expected_tables(&dir);
    // each task logged its exit code 0 in its own log
    let log =
        std::fs::read_to_string(dir.join(format!("logs/slurm-{cancelled}-{again}.err"))).unwrap();
    assert!(log.contains("sweep: run-one exited with code 0"), "{log}");
}
