//! `ballast sweep`: parameter sweeps, thin over `mbs-sweep`: `plan` checks every job and writes
//! the job list and the engines' scripts, `run-one` runs a job, `gather` collects the results.

use super::{Failure, Pictures, input, run_chain_with_pictures, sections};
use crate::cli::SweepCommand;
use anyhow::anyhow;
use mbs_models::LoadOptions;
use mbs_stages::chain::ChainProgress;
use mbs_sweep::{
    Estimate, Gathered, JobOutcome, ProbeFigures, Scripts, SweepContext, SweepError, SweepPlan,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The model loader's sections and the stage kinds this command ships, for sweeps.
pub fn sweep_context() -> SweepContext {
    SweepContext {
        load: LoadOptions {
            plugin_dirs: Vec::new(),
            sections: sections(),
        },
        kinds: mbs_ballast::stages::kinds(),
    }
}

/// Runs a `ballast sweep` command; returns what it prints.
pub fn sweep(command: &SweepCommand, quiet: bool) -> Result<String, Failure> {
    match command {
        SweepCommand::Plan { sweep, out } => {
            let exe = input(std::env::current_exe())?;
            sweep_plan(sweep, out, &exe).map(|s| s.to_string())
        }
        SweepCommand::RunOne { dir, index } => {
            sweep_run_one(dir, *index, quiet).map(|s| s.to_string())
        }
        SweepCommand::Gather { dir } => sweep_gather(dir).map(|g| g.to_string()),
        SweepCommand::Probe { dir } => {
            let figures = sweep_probe(dir)?;
            Ok(input(serde_json::to_string(&figures))? + "\n")
        }
    }
}

/// What `ballast sweep plan` did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PlanSummary {
    /// The plan.
    pub plan: SweepPlan,
    /// The sweep's folder (absolute).
    pub out: PathBuf,
    /// The limits of a Slurm task, from the probe.
    pub estimate: Estimate,
    /// The scripts and the lines that start them.
    pub scripts: Scripts,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Plans the sweep of the file `sweep` into the folder `out`: every job checked, the plan and
/// the job list written, the probe run by the program `exe` (the `ballast` binary) in a
/// process of its own, and the scripts written, naming `exe` as the program that runs the jobs.
pub fn sweep_plan(sweep: &Path, out: &Path, exe: &Path) -> Result<PlanSummary, Failure> {
    let plan = mbs_sweep::plan(sweep, &sweep_context()).map_err(failure)?;
    let out = input(std::path::absolute(out))?;
    let mut files = input(mbs_sweep::write_plan(&plan, &out))?;
    let probe = probe_in_child(exe, &out, plan.slurm.cpus_per_task)?;
    let estimate = mbs_sweep::estimate(&plan, &probe);
    let scripts = input(mbs_sweep::write_scripts(&plan, &estimate, &out, exe))?;
    files.extend([scripts.parallel.clone(), scripts.slurm.clone()]);
    let text = out.join("plan.txt");
    files.push(text.clone());
    let summary = PlanSummary {
        plan,
        out,
        estimate,
        scripts,
        files,
    };
    input(
        mbs_io::write_atomic(&text, summary.to_string().as_bytes())
            .map_err(|e| mbs_io::IoError::file("writing", &text, e)),
    )?;
    Ok(summary)
}

// runs `exe sweep probe DIR` and reads its figures
fn probe_in_child(exe: &Path, dir: &Path, threads: usize) -> Result<ProbeFigures, Failure> {
    let o = input(
        std::process::Command::new(exe)
            .args(["-q", "-j", &threads.to_string(), "sweep", "probe"])
            .arg(dir)
            .output(),
    )?;
    let stderr = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() {
        let e = anyhow!(
            "the probe run of the first job ({} sweep probe {}) failed: {}",
            exe.display(),
            dir.display(),
            stderr.trim()
        );
        return Err(match o.status.code() {
            Some(3) => Failure::Simulation(e),
            _ => Failure::Input(e),
        });
    }
    input(serde_json::from_slice(&o.stdout).map_err(|e| {
        anyhow!(
            "the probe printed no figures ({e}): {}",
            String::from_utf8_lossy(&o.stdout)
        )
    }))
}

/// The probe run of the sweep planned in `dir`: its setup (up to its first step), its steps
/// and its end (the stage's picture, plots and summary) timed apart, and this process's peak
/// memory.
pub fn sweep_probe(dir: &Path) -> Result<ProbeFigures, Failure> {
    let pictures = Pictures::default();
    // (wall, model time) at the runner's start, at the first and the last step, at its end
    let mut marks: Vec<(Instant, f64)> = Vec::new();
    let mut runner = |l: &_, p: &_, c: &_| {
        let start = Instant::now();
        let mut steps: Vec<(Instant, f64)> = Vec::new();
        let mut observe = |p: &ChainProgress<'_>| match steps.len() {
            0 | 1 => steps.push((Instant::now(), p.t)),
            _ => steps[1] = (Instant::now(), p.t),
        };
        let report = run_chain_with_pictures(l, p, c, &pictures, true, Some(&mut observe));
        marks.push((start, 0.0));
        marks.extend(steps.first().copied());
        marks.extend(steps.last().copied());
        marks.push((Instant::now(), 0.0));
        report
    };
    let run = mbs_sweep::probe(dir, &sweep_context(), &mut runner).map_err(failure)?;
    let [start, first, last, end] = marks[..] else {
        return Err(Failure::Input(anyhow!(
            "the probe run of {} took no step",
            dir.display()
        )));
    };
    let secs = |a: Instant, b: Instant| b.duration_since(a).as_secs_f64();
    Ok(ProbeFigures {
        model_seconds: last.1 - first.1,
        setup_seconds: run.setup_seconds + secs(start.0, first.0),
        stepping_seconds: secs(first.0, last.0),
        finish_seconds: secs(last.0, end.0),
        peak_memory_bytes: crate::bench::peak_memory(),
    })
}

/// What `ballast sweep run-one` did.
#[derive(Clone, Debug)]
pub struct RunOneSummary {
    /// How the job ended.
    pub outcome: JobOutcome,
    /// Its folder.
    pub folder: PathBuf,
}

/// Runs job `index` of the sweep planned in `dir`; a failure is also recorded in the job's
/// folder (`failure.json`, with the exit code and the message) for `gather`.
pub fn sweep_run_one(dir: &Path, index: usize, quiet: bool) -> Result<RunOneSummary, Failure> {
    let pictures = Pictures::default();
    let mut runner = |l: &_, p: &_, c: &_| run_chain_with_pictures(l, p, c, &pictures, quiet, None);
    match mbs_sweep::run_one(dir, index, &sweep_context(), &mut runner) {
        Ok(outcome) => {
            let name = match &outcome {
                JobOutcome::Ran(s) | JobOutcome::Skipped(s) => s.name.clone(),
            };
            Ok(RunOneSummary {
                outcome,
                folder: dir.join(mbs_sweep::jobs::JOBS_DIR).join(name),
            })
        }
        Err(e) => {
            let f = failure(e);
            let message = format!("{f:#}");
            if let Err(e) = mbs_sweep::record_failure(dir, index, f.exit_code().into(), &message) {
                eprintln!("warning: the failure could not be recorded: {e}");
            }
            Err(f)
        }
    }
}

/// Gathers the sweep in `dir`.
pub fn sweep_gather(dir: &Path) -> Result<Gathered, Failure> {
    mbs_sweep::gather(dir).map_err(failure)
}

// a sweep's error: the simulation's (exit code 3) or bad input (1)
fn failure(e: SweepError) -> Failure {
    match e.is_simulation_failure() {
        true => Failure::Simulation(e.into()),
        false => Failure::Input(e.into()),
    }
}

impl std::fmt::Display for PlanSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.plan;
        let seeds = p.axes.iter().any(|a| a.seed);
        writeln!(
            f,
            "sweep       {}: {} jobs ({} points{}), each the stages {} of {}",
            p.name,
            p.jobs.len(),
            p.points,
            match seeds {
                true => format!(" x {} seeds", p.jobs.len() / p.points.max(1)),
                false => String::new(),
            },
            p.stages.join(", "),
            p.model.display()
        )?;
        for (a, axis) in p.axes.iter().enumerate() {
            let mut values: Vec<String> = Vec::new();
            for j in &p.jobs {
                let v = mbs_sweep::axes::value_text(&j.values[a].1);
                if !values.contains(&v) {
                    values.push(v);
                }
            }
            writeln!(
                f,
                "axis        {}{}: {} = {}",
                axis.name,
                if axis.seed { " (seeds)" } else { "" },
                axis.keys.join(", "),
                values.join(", ")
            )?;
        }
        let e = &self.estimate;
        writeln!(
            f,
            "probe       {:.3} s of model time stepped in {:.2} s, after a setup of {:.2} s and before an end of {:.2} s; peak memory {:.1} MiB",
            e.probe.model_seconds,
            e.probe.stepping_seconds,
            e.probe.setup_seconds,
            e.probe.finish_seconds,
            e.probe.peak_memory_bytes as f64 / 1048576.0
        )?;
        writeln!(
            f,
            "estimate    {:.1} s a job on this machine (at most {:.3} s of model time), {:.1} min for the sweep with {} at once",
            e.job_seconds,
            p.chain_model_seconds,
            e.sweep_seconds / 60.0,
            p.parallel.jobs.unwrap_or(1)
        )?;
        writeln!(
            f,
            "slurm       --time={} --mem={} --array=0-{}%{}",
            e.time,
            e.memory,
            p.jobs.len().saturating_sub(1),
            p.slurm.throttle
        )?;
        writeln!(f, "run         {}", self.scripts.parallel_line)?;
        writeln!(f, "or submit   {}", self.scripts.sbatch_line)?;
        writeln!(f, "then        ballast sweep gather {}", self.out.display())?;
        for file in &self.files {
            writeln!(f, "wrote       {}", file.display())?;
        }
        Ok(())
    }
}

impl std::fmt::Display for RunOneSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (s, how) = match &self.outcome {
            JobOutcome::Ran(s) => (
                s,
                format!(
                    "ran to t = {:.6} s in {:.2} s",
                    s.ended_at_s, s.wall_seconds
                ),
            ),
            JobOutcome::Skipped(s) => (
                s,
                "skipped: its folder holds its complete summary".to_string(),
            ),
        };
        writeln!(f, "job         {} {}: {how}", s.index, s.name)?;
        for (name, value) in &s.outputs {
            writeln!(f, "{name:<27} {value:.6e}")?;
        }
        writeln!(f, "folder      {}", self.folder.display())
    }
}
