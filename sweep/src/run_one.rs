//! One job of a sweep, as an engine runs it: its model with the job's overrides, its chain in
//! the job's folder, and its summary written last.
//!
//! A job whose folder holds a complete summary of the same model is skipped. Otherwise its
//! chain runs with `resume`: the stages that finished are skipped and the one that was
//! interrupted continues from its last checkpoint, to the bits of an uninterrupted run; every
//! file is written atomically, so a job killed by its scheduler at any moment is run again
//! cleanly. A job that fails leaves `failure.json` (its exit code and message) for `gather`.

use crate::error::{SweepError, folder};
use crate::outputs::{SUMMARY_FILE, extract, read_json};
use crate::plan::{JobModel, SweepContext, SweepPlan, job_model, read_plan};
use mbs_models::{LoadedModel, ModelError};
use mbs_stages::chain::{ChainConfig, ChainReport};
use mbs_stages::{ChainPlan, StageError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The file a failed job leaves in its folder.
pub const FAILURE_FILE: &str = "failure.json";
/// The folder of a sweep's folder the probe runs in.
pub const PROBE_DIR: &str = "probe";

/// Runs a chain (the command supplies it: the pictures and plots of its stages).
pub type ChainRunner<'a> =
    &'a mut dyn FnMut(&LoadedModel, &ChainPlan, &ChainConfig) -> Result<ChainReport, StageError>;

/// A finished job: `summary.json` in its folder, written last (its presence marks the job
/// done).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct JobSummary {
    /// The sweep's name.
    pub sweep: String,
    /// The job's index.
    pub index: usize,
    /// The job's name.
    pub name: String,
    /// The value of each axis.
    pub values: BTreeMap<String, toml::Value>,
    /// The model's values it changed.
    pub overrides: BTreeMap<String, toml::Value>,
    /// The model file.
    pub model: PathBuf,
    /// The fingerprint of the job's model (the model file with its overrides).
    pub fingerprint: String,
    /// The stages it ran.
    pub stages: Vec<String>,
    /// Model time at the end of its last stage (s).
    pub ended_at_s: f64,
    /// Its outputs, by name.
    pub outputs: BTreeMap<String, f64>,
    /// Wall time of the invocation that finished it (s).
    pub wall_seconds: f64,
    /// Always true: the mark of a complete summary.
    pub complete: bool,
}

/// What a failed job leaves: `failure.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct JobFailure {
    /// The job's index.
    pub index: usize,
    /// The job's name.
    pub name: String,
    /// The exit code of `ballast sweep run-one`.
    pub exit_code: i32,
    /// Its error message.
    pub message: String,
}

/// How `run_one` ended.
#[derive(Clone, Debug)]
pub enum JobOutcome {
    /// The job ran (or continued) to its end in this invocation.
    Ran(JobSummary),
    /// The job's folder held its complete summary: nothing ran.
    Skipped(JobSummary),
}

/// Runs job `index` of the sweep in the folder `dir`.
pub fn run_one(
    dir: &Path,
    index: usize,
    cx: &SweepContext,
    runner: ChainRunner<'_>,
) -> Result<JobOutcome, SweepError> {
    let wall = Instant::now();
    let plan = read_plan(dir)?;
    let job = job_of(&plan, dir, index)?.clone();
    let jm = job_model(&plan.model, &job, plan.last_stage(), cx)?;
    let job_dir = dir.join(&job.folder);
    let fingerprint = format!("{:016x}", jm.loaded.fingerprint());
    let summary_file = job_dir.join(SUMMARY_FILE);
    if summary_file.exists() {
        let done: JobSummary = serde_json::from_value(read_json(&summary_file)?)
            .map_err(|e| folder(&summary_file, format!("not a job's summary: {e}")))?;
        if done.fingerprint != fingerprint || done.name != job.name {
            return Err(folder(
                &summary_file,
                format!(
                    "holds the results of job \"{}\" of a model with fingerprint {}, not of job \"{}\" of the model now planned ({fingerprint}): remove {} to run it again",
                    done.name,
                    done.fingerprint,
                    job.name,
                    job_dir.display()
                ),
            ));
        }
        return Ok(JobOutcome::Skipped(done));
    }
    remove_if_present(&job_dir.join(FAILURE_FILE))?;
    check_step(&jm)?;
    let cfg = ChainConfig {
        out: job_dir.clone(),
        from: None,
        only: None,
        resume: true,
        checkpoint_every: plan.checkpoint_every,
        force_model_change: false,
    };
    runner(&jm.loaded, &jm.chain, &cfg).map_err(|source| SweepError::Chain {
        index,
        name: job.name.clone(),
        source: Box::new(source),
    })?;
    let outputs = extract(&plan, &job_dir)?;
    let last = plan.stage_dirs.last().map_or(PathBuf::new(), PathBuf::from);
    let last_summary = read_json(&job_dir.join(last).join(SUMMARY_FILE))?;
    let summary = JobSummary {
        sweep: plan.name.clone(),
        index,
        name: job.name.clone(),
        values: job.values.iter().cloned().collect(),
        overrides: job
            .overrides
            .iter()
            .map(|o| (o.key.clone(), o.value.clone()))
            .collect(),
        model: plan.model.clone(),
        fingerprint,
        stages: plan.stages.clone(),
        ended_at_s: last_summary["ended_at_s"].as_f64().unwrap_or(f64::NAN),
        outputs: plan
            .outputs
            .iter()
            .map(|o| o.output.name.clone())
            .zip(outputs)
            .collect(),
        wall_seconds: wall.elapsed().as_secs_f64(),
        complete: true,
    };
    mbs_io::write_json(&summary_file, &summary)?;
    Ok(JobOutcome::Ran(summary))
}

/// Records in job `index`'s folder that it failed with `exit_code` and `message`
/// (`failure.json`, for `gather`). Nothing is recorded when the sweep's folder has no such
/// job (the failure was that).
pub fn record_failure(
    dir: &Path,
    index: usize,
    exit_code: i32,
    message: &str,
) -> Result<(), SweepError> {
    let Ok(plan) = read_plan(dir) else {
        return Ok(());
    };
    let Some(job) = plan.jobs.get(index) else {
        return Ok(());
    };
    let failure = JobFailure {
        index,
        name: job.name.clone(),
        exit_code,
        message: message.to_string(),
    };
    mbs_io::write_json(&dir.join(&job.folder).join(FAILURE_FILE), &failure)?;
    Ok(())
}

/// What the probe ran: wall times of its setup and run, and the model time it covered.
#[derive(Clone, Copy, Debug)]
pub struct ProbeRun {
    /// Loading and compiling the job's model (s).
    pub setup_seconds: f64,
    /// The run, from the chain's start (the medium generated) to the probe's end (s).
    pub run_seconds: f64,
    /// Model time run (s).
    pub model_seconds: f64,
}

/// Runs the first `slurm.probe_time` seconds of model time of the first job's first stage of
/// the sweep in `dir`, in `dir/probe/`, and says how long it took; the job's step is checked
/// first, as `run_one` checks it.
pub fn probe(
    dir: &Path,
    cx: &SweepContext,
    runner: ChainRunner<'_>,
) -> Result<ProbeRun, SweepError> {
    let setup = Instant::now();
    let plan = read_plan(dir)?;
    let job = job_of(&plan, dir, 0)?;
    let mut jm = job_model(&plan.model, job, plan.last_stage(), cx)?;
    check_step(&jm)?;
    jm.chain.stages.truncate(1);
    let first = &mut jm.chain.stages[0];
    first.duration = first.duration.min(plan.slurm.probe_time);
    let out = dir.join(PROBE_DIR);
    if out.exists() {
        std::fs::remove_dir_all(&out).map_err(|e| mbs_io::IoError::file("removing", &out, e))?;
    }
    let cfg = ChainConfig {
        out,
        from: None,
        only: None,
        resume: false,
        checkpoint_every: plan.checkpoint_every,
        force_model_change: false,
    };
    let setup_seconds = setup.elapsed().as_secs_f64();
    let run = Instant::now();
    let report = runner(&jm.loaded, &jm.chain, &cfg).map_err(|source| SweepError::Chain {
        index: 0,
        name: job.name.clone(),
        source: Box::new(source),
    })?;
    let run_seconds = run.elapsed().as_secs_f64();
    let model_seconds = report
        .stages
        .first()
        .map_or(0.0, |s| s.ended_at_s - s.started_at_s);
    Ok(ProbeRun {
        setup_seconds,
        run_seconds,
        model_seconds,
    })
}

// the job's step, checked at its simulation's start as `ballast stages` checks a chain's: a
// step that cannot advance the time, or a fixed explicit step above the stable one, is
// refused before the job runs, located at the element that sets the step (the sweep file's
// line when a job's value sets it)
fn check_step(jm: &JobModel) -> Result<(), SweepError> {
    let end: f64 = jm.chain.stages.iter().map(|s| s.duration).sum();
    let sim = jm
        .loaded
        .simulation()
        .map_err(|e| SweepError::Override(jm.edited.explain(e)))?;
    sim.check_step(end, false).map_err(|e| {
        let element = match (&e, sim.options().auto_step) {
            (mbs_core::CoreError::TooManySteps { cause: Some(c), .. }, Some(_)) => c.clone(),
            (_, Some(_)) => "integrator.auto_step".to_string(),
            (_, None) => "integrator.step".to_string(),
        };
        SweepError::Override(jm.edited.explain(ModelError::InvalidValue {
            at: jm.loaded.locate(&element),
            message: e.to_string(),
        }))
    })
}

// job `index` of the plan of `dir`
fn job_of<'a>(
    plan: &'a SweepPlan,
    dir: &Path,
    index: usize,
) -> Result<&'a crate::jobs::Job, SweepError> {
    plan.jobs.get(index).ok_or_else(|| {
        folder(
            dir.join(crate::plan::PLAN_FILE),
            format!(
                "the sweep \"{}\" has no job {index}: its jobs are 0 to {}",
                plan.name,
                plan.jobs.len().saturating_sub(1)
            ),
        )
    })
}

fn remove_if_present(path: &Path) -> Result<(), SweepError> {
    match std::fs::remove_file(path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(mbs_io::IoError::file("removing", path, e).into()),
    }
}
