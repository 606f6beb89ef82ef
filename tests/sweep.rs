//! End-to-end tests of `ballast sweep` without the engines (their tests are in
//! `tests/sweep_engines.rs`): the plan and its scripts, bad sweeps refused before anything
//! runs at the sweep file's line, `run-one` idempotent and clean after a kill, `gather`'s
//! account of the jobs that are not done, and the command's functions writing what the binary
//! writes.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

// the sweep of the tests: 4 frequencies x 2 seeds of a 50-grain fill, shaken
fn sweep_file() -> PathBuf {
    root().join("tests/data/sweep/fill50.sweep.toml")
}

// plans the test sweep into a fresh folder `name`
fn planned(name: &str) -> PathBuf {
    let dir = scratch(name);
    ok(&["sweep", "plan", &arg(&sweep_file()), "--out", &arg(&dir)]);
    dir
}

// `ballast -q sweep run-one DIR INDEX`, with the environment `env`
fn run_one(dir: &Path, index: usize, env: &[(&str, &str)]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_ballast"))
        .args(["-q", "sweep", "run-one", &arg(dir), &index.to_string()])
        .envs(env.iter().copied())
        .output()
        .expect("the ballast binary runs")
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(
        &std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap()
}

// the folder of job `index` of the sweep in `dir`, from its job list
fn job_dir(dir: &Path, index: usize) -> PathBuf {
    let tsv = std::fs::read_to_string(dir.join("jobs.tsv")).unwrap();
    let line = tsv.lines().nth(index + 1).unwrap();
    dir.join(line.split('\t').nth(1).unwrap())
}

#[test]
fn sweep_plan_writes_the_job_list_and_the_scripts_of_gnu_parallel_and_slurm() {
    let dir = scratch("sweep-plan");
    let out = ok(&["sweep", "plan", &arg(&sweep_file()), "--out", &arg(&dir)]);
    // one line per job: its folder, named by its values, and its overrides
    let tsv = std::fs::read_to_string(dir.join("jobs.tsv")).unwrap();
    let lines: Vec<&str> = tsv.lines().collect();
    assert_eq!(lines.len(), 1 + 8, "{tsv}");
    assert_eq!(lines[0], "index\tfolder\toverrides");
    assert_eq!(
        lines[1],
        "0\tjobs/frequency_Hz-15_seed-1\tstages.shake.frequency=15.0 ballast.seed=1"
    );
    assert_eq!(
        lines[8],
        "7\tjobs/frequency_Hz-30_seed-2\tstages.shake.frequency=30.0 ballast.seed=2"
    );
    // GNU parallel: a job log, failed and unfinished jobs run again, at most 2 at once
    let parallel = std::fs::read_to_string(dir.join("parallel.sh")).unwrap();
    for words in [
        "parallel --joblog \"$DIR/parallel.joblog\" --resume-failed --jobs 2",
        "seq 0 7 |",
        "sweep run-one",
    ] {
        assert!(parallel.contains(words), "{words:?} in\n{parallel}");
    }
    // Slurm: an array of the 8 jobs, 2 at once, limits from the probe, a log per task
    let slurm = std::fs::read_to_string(dir.join("slurm.sbatch")).unwrap();
    let logs = arg(&dir.join("logs"));
    for words in [
        "#SBATCH --array=0-7%2\n".to_string(),
        "#SBATCH --time=".to_string(),
        "#SBATCH --mem=".to_string(),
        "#SBATCH --cpus-per-task=1\n".to_string(),
        format!("#SBATCH --output={logs}/slurm-%a-%A.out\n"),
        format!("#SBATCH --error={logs}/slurm-%a-%A.err\n"),
        "sweep run-one".to_string(),
        "\"$SLURM_ARRAY_TASK_ID\"".to_string(),
    ] {
        assert!(slurm.contains(&words), "{words:?} in\n{slurm}");
    }
    let plan = json(&dir.join("plan.json"));
    assert!(
        plan["slurm"]["time"].is_null(),
        "the sweep file gives no time"
    );
    assert!(
        out.contains(&format!(
            "or submit   sbatch {}",
            arg(&dir.join("slurm.sbatch"))
        )),
        "{out}"
    );
    // the probe ran the first job's first stage for its default 0.5 s of model time
    assert_eq!(plan["slurm"]["probe_time"], 0.5);
    let probe = json(&dir.join("probe/01-fill/summary.json"));
    assert_eq!(probe["ended_at_s"], 0.5, "{probe}");
    // nothing ran yet
    assert!(!dir.join("jobs").exists());
}

#[test]
fn a_bad_sweep_is_refused_before_any_job_runs_naming_the_sweep_file_line_and_the_model_key() {
    let text = std::fs::read_to_string(sweep_file()).unwrap();
    let model = arg(&root().join("tests/data/sweep/fill50.toml"));
    let line_of = |t: &str, needle: &str| t.lines().position(|l| l.contains(needle)).unwrap() + 1;
    for (from, to, needle, words) in [
        // a value the model refuses: at the value, with the model's key and message
        (
            "values = [15.0, 20.0, 25.0, 30.0]",
            "values = [15.0, -5.0]",
            "values = [15.0, -5.0]",
            "axes[0].values[1]: stages.shake.frequency = -5.0 is refused by",
        ),
        // a key the model does not have: at the key
        (
            "key = \"stages.shake.frequency\"",
            "key = \"stages.shake.frequncy\"",
            "frequncy",
            "axes[0].key: stages.shake.frequncy = 15.0 is refused by",
        ),
        (
            "key = \"stages.shake.frequency\"",
            "key = \"stages.shaking.frequency\"",
            "shaking",
            "no element of `stages` has the name \"shaking\" (they are \"fill\", \"shake\")",
        ),
        // the sweep file's own defects
        (
            "seeds = 2",
            "seeds = 0",
            "seeds = 0",
            "axes[1].seeds: 0 seeds is not 1 to",
        ),
        (
            "stage = \"shake\"",
            "stage = \"settle\"",
            "settle",
            "the jobs run no stage \"settle\"; they run \"fill\", \"shake\"",
        ),
        (
            "name = \"seed\"",
            "name = \"seed\"\nkeys = [\"ballast.seed\"]\nvalues = [1]",
            "seeds = 2",
            "axes[1].seeds: give an axis one of `values`, `range` and `seeds`, not several",
        ),
        (
            "jobs = 2",
            "jobz = 2",
            "jobz",
            "unknown key `jobz`; expected one of `jobs`, `threads`",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = text
            .replace(from, to)
            .replace("model = \"fill50.toml\"", &format!("model = {model:?}"));
        let dir = scratch("sweep-bad");
        let file = dir.join("bad.sweep.toml");
        std::fs::write(&file, &bad).unwrap();
        let out = dir.join("out");
        let o = ballast(&["sweep", "plan", &arg(&file), "--out", &arg(&out)]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        let at = format!("error: {}:{}:", arg(&file), line_of(&bad, needle));
        assert!(
            e.starts_with(&at) && e.contains(words),
            "{at} ... {words} in\n{e}"
        );
        assert!(!out.exists(), "{e}");
    }
}

#[test]
fn run_one_skips_a_finished_job_and_reruns_a_killed_one_to_the_same_results() {
    let dir = planned("sweep-rerun");
    // job 2 killed after its third checkpoint (in its fill), then run again
    let killed = run_one(&dir, 2, &[("BALLAST_KILL_AT", "after-checkpoint#3")]);
    assert!(!killed.status.success());
    let job = job_dir(&dir, 2);
    assert!(job.join("01-fill/checkpoint.mbs").is_file());
    assert!(!job.join("summary.json").exists());
    let again = run_one(&dir, 2, &[]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(stdout(&again).contains("ran to t = "), "{}", stdout(&again));
    // the same job of another plan, never interrupted, ends in the same bits
    let whole = planned("sweep-rerun-whole");
    assert!(run_one(&whole, 2, &[]).status.success());
    for f in ["01-fill/summary.json", "02-shake/summary.json"] {
        assert_eq!(
            json(&job.join(f))["motion_hash"],
            json(&job_dir(&whole, 2).join(f))["motion_hash"],
            "{f}"
        );
    }
    assert_eq!(
        json(&job.join("summary.json"))["outputs"],
        json(&job_dir(&whole, 2).join("summary.json"))["outputs"]
    );
    // a finished job is skipped and its files stay as they are
    let before = std::fs::read(job.join("summary.json")).unwrap();
    let skipped = run_one(&dir, 2, &[]);
    assert!(skipped.status.success());
    assert!(
        stdout(&skipped).contains("skipped: its folder holds its complete summary"),
        "{}",
        stdout(&skipped)
    );
    assert_eq!(std::fs::read(job.join("summary.json")).unwrap(), before);
}

#[test]
fn gather_lists_the_jobs_not_done_with_their_exit_codes_and_last_messages() {
    let dir = planned("sweep-gather-partial");
    assert!(run_one(&dir, 0, &[]).status.success());
    // job 1's folder holds job 0's summary: run-one refuses it, and says so
    std::fs::create_dir_all(job_dir(&dir, 1)).unwrap();
    std::fs::copy(
        job_dir(&dir, 0).join("summary.json"),
        job_dir(&dir, 1).join("summary.json"),
    )
    .unwrap();
    let refused = run_one(&dir, 1, &[]);
    assert_eq!(refused.status.code(), Some(1));
    // job 2 killed in its fill
    let killed = run_one(&dir, 2, &[("BALLAST_KILL_AT", "after-checkpoint#2")]);
    assert!(!killed.status.success());
    assert!(
        ballast(&["sweep", "run-one", &arg(&dir), "8"])
            .status
            .code()
            == Some(1)
    );
    let out = ok(&["sweep", "gather", &arg(&dir)]);
    assert!(
        out.contains("sweep       fill50: 1 of 8 jobs done"),
        "{out}"
    );
    let g = json(&dir.join("gather.json"));
    let not_done = g["not_done"].as_array().unwrap();
    let state = |i: usize| &not_done[i - 1]["state"];
    assert_eq!(not_done.len(), 7);
    assert_eq!(state(1), "failed");
    assert_eq!(not_done[0]["exit_code"], 1);
    assert!(
        not_done[0]["message"]
            .as_str()
            .unwrap()
            .contains("holds the results of job \"frequency_Hz-15_seed-1\""),
        "{}",
        not_done[0]
    );
    assert_eq!(state(2), "incomplete");
    for i in 3..8 {
        assert_eq!(state(i), "missing", "{}", not_done[i - 1]);
    }
    assert!(
        out.contains(&format!(
            "run them again: bash {}, or sbatch --array=1,2,3,4,5,6,7 {}",
            arg(&dir.join("parallel.sh")),
            arg(&dir.join("slurm.sbatch"))
        )),
        "{out}"
    );
    // the table holds the finished job, the statistics count it
    let results = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(results.lines().count(), 2, "{results}");
    let stats = std::fs::read_to_string(dir.join("stats.csv")).unwrap();
    assert!(
        stats.lines().nth(1).unwrap().starts_with("15,1,"),
        "{stats}"
    );
    assert!(
        stats.lines().nth(2).unwrap().starts_with("20,0,,"),
        "{stats}"
    );
}

#[test]
fn the_sweep_functions_write_what_the_binary_writes() {
    let by_binary = planned("sweep-binary");
    let by_call = scratch("sweep-call");
    let exe = Path::new(env!("CARGO_BIN_EXE_ballast"));
    let plan = ballast_cli::commands::sweep_plan(&sweep_file(), &by_call, exe).unwrap();
    assert_eq!(plan.plan.jobs.len(), 8);
    for f in ["jobs.tsv", "plan.json"] {
        assert_eq!(
            std::fs::read(by_binary.join(f)).unwrap(),
            std::fs::read(by_call.join(f)).unwrap(),
            "{f}"
        );
    }
    assert!(run_one(&by_binary, 5, &[]).status.success());
    let ran = ballast_cli::commands::sweep_run_one(&by_call, 5, true).unwrap();
    assert!(matches!(ran.outcome, mbs_sweep::JobOutcome::Ran(_)));
    ok(&["sweep", "gather", &arg(&by_binary)]);
    let gathered = ballast_cli::commands::sweep_gather(&by_call).unwrap();
    assert_eq!(gathered.done, 1);
    for f in [
        "results.csv",
        "stats.csv",
        "jobs/frequency_Hz-25_seed-2/02-shake/checkpoint.mbs",
    ] {
        assert_eq!(
            std::fs::read(by_binary.join(f)).unwrap(),
            std::fs::read(by_call.join(f)).unwrap(),
            "{f}"
        );
    }
}

#[test]
fn a_job_whose_step_is_unstable_is_refused_before_it_runs_at_the_sweep_files_line() {
    let text = std::fs::read_to_string(sweep_file()).unwrap();
    let model = arg(&root().join("tests/data/sweep/fill50.toml"));
    let dir = scratch("sweep-unstable");
    let file = dir.join("unstable.sweep.toml");
    let bad = text.replace("model = \"fill50.toml\"", &format!("model = {model:?}"))
        + "\n[[axes]]\nname = \"step_s\"\nkey = \"integrator.step\"\nvalues = [1.0e-4, 1.0e-2]\n";
    std::fs::write(&file, &bad).unwrap();
    let out = dir.join("out");
    // the plan compiles every job and checks the step of the first (its probe's); the stable
    // step needs the job's medium, which a job makes when it starts
    ok(&["sweep", "plan", &arg(&file), "--out", &arg(&out)]);
    // job 2: 15 Hz, a step of 0.01 s, seed 1
    let o = run_one(&out, 2, &[]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    let (line, column) = bad
        .lines()
        .enumerate()
        .find_map(|(i, l)| l.find("1.0e-2]").map(|c| (i + 1, c + 1)))
        .unwrap();
    let at = format!(
        "error: {}:{line}:{column}: axes[2].values[1]: integrator.step = 0.01 is refused by",
        arg(&file)
    );
    assert!(e.starts_with(&at) && e.contains("stable"), "{at} in\n{e}");
    // it left its failure, and ran nothing
    let job = job_dir(&out, 2);
    assert!(arg(&job).ends_with("frequency_Hz-15_seed-1_step_s-0.01"));
    assert_eq!(json(&job.join("failure.json"))["exit_code"], 1);
    assert!(!job.join("01-fill").exists());
}
