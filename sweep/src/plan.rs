//! Planning a sweep: its file read, its model and chain compiled, every job's overrides
//! checked by compiling the job's model and chain, and the plan written (`plan.json`, which
//! every later command reads, and `jobs.tsv`, the job list).

use crate::axes::AxisKind;
use crate::error::{SweepError, folder};
use crate::file::{Output, ParallelSettings, SlurmSettings, SweepFile, invalid};
use crate::jobs::{Job, Origin, expand};
use mbs_models::{ElemPath, LoadOptions, LoadedModel, OverrideError};
use mbs_stages::{ChainPlan, StageKinds, compile_chain};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file of a sweep's folder that holds its plan.
pub const PLAN_FILE: &str = "plan.json";
/// The file of a sweep's folder that lists its jobs, one a line.
pub const JOBS_FILE: &str = "jobs.tsv";
/// The folder of a sweep's folder for the engines' logs.
pub const LOGS_DIR: &str = "logs";
/// The version of `plan.json`.
const PLAN_VERSION: u32 = 1;

/// What the model files need: the subsystems' sections and the stage kinds the command
/// ships.
pub struct SweepContext {
    /// The loader's options (the sections registered).
    pub load: LoadOptions,
    /// The stage kinds.
    pub kinds: StageKinds,
}

/// An axis as the plan keeps it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlannedAxis {
    /// Its name.
    pub name: String,
    /// Whether it is the seed axis (the statistics go over it).
    pub seed: bool,
    /// The model keys it sets.
    pub keys: Vec<String>,
}

/// An output as the plan keeps it: the sweep file's with where it is written.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlannedOutput {
    /// The output.
    #[serde(flatten)]
    pub output: Output,
    /// The folder of its stage in a job's folder (`NN-name`).
    pub stage_dir: String,
    /// Where the sweep file defines it.
    pub at: Origin,
}

/// A sweep's plan: `plan.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct SweepPlan {
    /// The version of this file.
    pub format: u32,
    /// The sweep's name.
    pub name: String,
    /// The sweep file (absolute).
    pub sweep_file: PathBuf,
    /// The model file (absolute).
    pub model: PathBuf,
    /// The stages each job runs, in order (the chain up to `through`).
    pub stages: Vec<String>,
    /// Their folders in a job's folder (`NN-name`).
    pub stage_dirs: Vec<String>,
    /// The longest model time the stages may take, the sum of their durations (s).
    pub chain_model_seconds: f64,
    /// Model time between checkpoints (s).
    pub checkpoint_every: f64,
    /// The axes.
    pub axes: Vec<PlannedAxis>,
    /// The number of points (jobs without their seeds).
    pub points: usize,
    /// The outputs.
    pub outputs: Vec<PlannedOutput>,
    /// The jobs.
    pub jobs: Vec<Job>,
    /// GNU parallel's settings, `jobs` resolved.
    pub parallel: ParallelSettings,
    /// Slurm's settings.
    pub slurm: SlurmSettings,
}

/// A job's model and chain, compiled: the model with the job's overrides, and its chain up
/// to the sweep's last stage.
pub struct JobModel {
    /// The loaded model.
    pub loaded: LoadedModel,
    /// Its chain, cut after the sweep's last stage.
    pub chain: ChainPlan,
    /// The model file's text with the overrides, to read errors of it back.
    pub edited: mbs_models::Overridden,
}

/// Plans the sweep of the file `path`: reads it, compiles its model and chain, compiles every
/// job's model and chain (each override checked by every check the model file has, its
/// errors located in the sweep file), before anything runs.
pub fn plan(path: &Path, cx: &SweepContext) -> Result<SweepPlan, SweepError> {
    let file = crate::file::read(path)?;
    if !file.model.is_file() {
        return Err(invalid(
            file.model_at.clone(),
            format!("the model file {} does not exist", file.model.display()),
        ));
    }
    let model = std::path::absolute(&file.model)
        .map_err(|e| mbs_io::IoError::file("resolving", &file.model, e))?;
    let bare = mbs_models::load_with(&model, &cx.load)
        .map_err(|e| SweepError::Override(OverrideError::Model(Box::new(e))))?;
    let chain = compile_chain(&bare, &cx.kinds)
        .map_err(|e| SweepError::Override(OverrideError::Model(Box::new(e))))?;
    if chain.stages.is_empty() {
        return Err(invalid(
            file.model_at.clone(),
            format!(
                "the model {} has no [[stages]]: a sweep runs a model's chain of stages",
                model.display()
            ),
        ));
    }
    let last = match &file.through {
        None => chain.stages.len() - 1,
        Some((name, at)) => chain.position(name).ok_or_else(|| {
            invalid(
                at.clone(),
                format!(
                    "the model has no stage \"{name}\"; its stages are {}",
                    stage_names(&chain, chain.stages.len() - 1)
                ),
            )
        })?,
    };
    let run = &chain.stages[..=last];
    let mut outputs = Vec::with_capacity(file.outputs.len());
    for (i, o) in file.outputs.iter().enumerate() {
        let at = file
            .source
            .locate(&ElemPath::root().key("outputs").index(i).key("stage"));
        let stage = run.iter().find(|s| s.name == o.stage).ok_or_else(|| {
            invalid(
                at.clone(),
                format!(
                    "the jobs run no stage \"{}\"; they run {}",
                    o.stage,
                    stage_names(&chain, last)
                ),
            )
        })?;
        outputs.push(PlannedOutput {
            output: o.clone(),
            stage_dir: stage.dir_name(),
            at: (&at).into(),
        });
    }
    let seed_keys = seed_keys(&file, &model)?;
    let jobs = expand(&file, &seed_keys)?;
    for job in &jobs {
        job_model(&model, job, last, cx)?;
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let parallel = ParallelSettings {
        jobs: Some(
            file.parallel
                .jobs
                .unwrap_or((cores / file.parallel.threads).max(1))
                .min(jobs.len())
                .max(1),
        ),
        threads: file.parallel.threads,
    };
    Ok(SweepPlan {
        format: PLAN_VERSION,
        name: file.name.clone(),
        sweep_file: std::path::absolute(path)
            .map_err(|e| mbs_io::IoError::file("resolving", path, e))?,
        model,
        stages: run.iter().map(|s| s.name.clone()).collect(),
        stage_dirs: run.iter().map(|s| s.dir_name()).collect(),
        chain_model_seconds: run.iter().map(|s| s.duration).sum(),
        checkpoint_every: file.checkpoint_every,
        axes: file
            .axes
            .iter()
            .map(|a| PlannedAxis {
                name: a.name.clone(),
                seed: a.is_seed(),
                keys: match (a.keys.is_empty(), &a.kind) {
                    (true, AxisKind::Seeds { .. }) => {
                        seed_keys.iter().map(|(k, _)| k.clone()).collect()
                    }
                    _ => a.keys.iter().map(|(k, _)| k.clone()).collect(),
                },
            })
            .collect(),
        points: file.point_count(),
        outputs,
        jobs,
        parallel,
        slurm: file.slurm.clone(),
    })
}

// the model keys of a seed axis that names none: every `seed` the model file writes
fn seed_keys(
    file: &SweepFile,
    model: &Path,
) -> Result<Vec<(String, mbs_models::Location)>, SweepError> {
    let Some(axis) = file.axes.iter().find(|a| a.is_seed() && a.keys.is_empty()) else {
        return Ok(Vec::new());
    };
    let text =
        std::fs::read_to_string(model).map_err(|e| mbs_io::IoError::file("reading", model, e))?;
    let keys = mbs_models::written_keys(&text, model, "seed")
        .map_err(|e| SweepError::Override(OverrideError::Model(Box::new(e))))?;
    if keys.is_empty() {
        return Err(invalid(
            axis.at.clone(),
            format!(
                "the model file {} writes no `seed` key for the seeds to set: name the keys with `keys`",
                model.display()
            ),
        ));
    }
    Ok(keys.into_iter().map(|k| (k, axis.at.clone())).collect())
}

/// Compiles the model of `job` (the model file `model` with the job's overrides) and its
/// chain cut after stage `last`; an error of an override is located in the sweep file.
pub fn job_model(
    model: &Path,
    job: &Job,
    last: usize,
    cx: &SweepContext,
) -> Result<JobModel, SweepError> {
    let (loaded, edited) = mbs_models::load_overridden(model, &cx.load, &job.model_overrides())?;
    let mut chain =
        compile_chain(&loaded, &cx.kinds).map_err(|e| SweepError::Override(edited.explain(e)))?;
    chain.stages.truncate(last + 1);
    Ok(JobModel {
        loaded,
        chain,
        edited,
    })
}

// the names of the stages up to `last`, quoted
fn stage_names(chain: &ChainPlan, last: usize) -> String {
    chain.stages[..=last]
        .iter()
        .map(|s| format!("\"{}\"", s.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Writes the plan into the sweep's folder `out`: `plan.json`, `jobs.tsv` and the folder of the
/// logs; returns the files written.
pub fn write_plan(plan: &SweepPlan, out: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let logs = out.join(LOGS_DIR);
    std::fs::create_dir_all(&logs).map_err(|e| mbs_io::IoError::file("creating", &logs, e))?;
    let plan_file = out.join(PLAN_FILE);
    mbs_io::write_json(&plan_file, plan)?;
    let mut tsv = String::from("index\tfolder\toverrides\n");
    for j in &plan.jobs {
        tsv.push_str(&j.tsv_line());
        tsv.push('\n');
    }
    let jobs_file = out.join(JOBS_FILE);
    mbs_io::write_atomic(&jobs_file, tsv.as_bytes())
        .map_err(|e| mbs_io::IoError::file("writing", &jobs_file, e))?;
    Ok(vec![plan_file, jobs_file])
}

/// Reads the plan of the sweep's folder `dir`.
pub fn read_plan(dir: &Path) -> Result<SweepPlan, SweepError> {
    let path = dir.join(PLAN_FILE);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        folder(
            &path,
            format!(
                "{e}: is this a sweep's folder? `ballast sweep plan SWEEP --out DIR` makes one"
            ),
        )
    })?;
    let plan: SweepPlan = serde_json::from_str(&text)
        .map_err(|e| folder(&path, format!("not a sweep's plan: {e}")))?;
    if plan.format != PLAN_VERSION {
        return Err(folder(
            &path,
            format!(
                "a plan of version {}, this program reads version {PLAN_VERSION}: plan the sweep again",
                plan.format
            ),
        ));
    }
    Ok(plan)
}

impl SweepPlan {
    /// The index of the last stage the jobs run in the model's chain.
    pub fn last_stage(&self) -> usize {
        self.stages.len() - 1
    }
}
