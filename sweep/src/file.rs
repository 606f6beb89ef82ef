//! The sweep file (`*.sweep.toml`) as written: read with errors located at its file, line,
//! column and element, like a model file's.

use crate::axes::{self, Axis, AxisKind};
use crate::error::SweepError;
use mbs_models::{ElemPath, Location, ModelError, Source};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The most jobs a sweep may have.
pub const MAX_JOBS: usize = 1_000_000;

/// A sweep file, read and checked: everything but what needs the model (the keys' and the
/// stages' existence, which [`crate::plan`] checks).
#[derive(Clone, Debug)]
pub struct SweepFile {
    /// The file as given.
    pub path: PathBuf,
    /// The sweep's name (the file's stem without `.sweep` unless `sweep.name` says).
    pub name: String,
    /// The model file, relative to the sweep file as written, joined to its folder.
    pub model: PathBuf,
    /// Where `sweep.model` is written.
    pub model_at: Location,
    /// The last stage to run and where it is named (`None`: the whole chain).
    pub through: Option<(String, Location)>,
    /// Model time between a stage's checkpoints (s).
    pub checkpoint_every: f64,
    /// The axes, in the order written.
    pub axes: Vec<Axis>,
    /// The listed points (empty: the full grid of the axes' values); each gives a value to
    /// every axis that is not a seed axis, in axis order.
    pub points: Vec<Point>,
    /// The outputs gathered from each job.
    pub outputs: Vec<Output>,
    /// How GNU parallel runs the jobs.
    pub parallel: ParallelSettings,
    /// How Slurm runs the jobs.
    pub slurm: SlurmSettings,
    /// The file's document, to locate further errors.
    pub source: Source,
}

/// One listed point: a value of each axis that is not a seed axis.
#[derive(Clone, Debug)]
pub struct Point {
    /// The values in the order of those axes, each with where it is written.
    pub values: Vec<(toml::Value, Location)>,
}

/// A figure taken from each job's results: a key of one stage's `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Output {
    /// Its name, a column of `results.csv` (its unit as a suffix, e.g. `stiffness_N_m`).
    pub name: String,
    /// The stage whose summary holds it.
    pub stage: String,
    /// Its path in the summary, keys joined by `.` and array elements by their index, e.g.
    /// `results.shrinkage`.
    pub key: String,
}

/// GNU parallel's settings.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParallelSettings {
    /// Jobs at once (`-j`); default: the planning machine's cores, at most the job count.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jobs: Option<usize>,
    /// Threads of each job (`ballast -j`; results do not depend on it).
    #[serde(default = "one")]
    pub threads: usize,
}

/// Slurm's settings.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlurmSettings {
    /// Tasks of the array running at once (`--array=...%N`).
    #[serde(default = "default_throttle")]
    pub throttle: usize,
    /// CPUs of each task (`--cpus-per-task`, and the job's threads).
    #[serde(default = "one")]
    pub cpus_per_task: usize,
    /// The partition (`--partition`), if not the cluster's default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partition: Option<String>,
    /// The account (`--account`), if the cluster asks for one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub account: Option<String>,
    /// The time limit of a task (`--time`, e.g. `02:00:00`) instead of the probe's estimate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<String>,
    /// The memory of a task (`--mem`, e.g. `4G`) instead of the probe's estimate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub memory: Option<String>,
    /// The time limit is the probe's estimate of a job times this.
    #[serde(default = "two")]
    pub time_factor: f64,
    /// The memory is the probe's peak times this.
    #[serde(default = "one_and_a_half")]
    pub memory_factor: f64,
    /// Model time the probe runs of the first job's first stage (s).
    #[serde(default = "default_probe_time")]
    pub probe_time: f64,
}

fn one() -> usize {
    1
}
fn two() -> f64 {
    2.0
}
fn one_and_a_half() -> f64 {
    1.5
}
fn default_throttle() -> usize {
    10
}
fn default_probe_time() -> f64 {
    0.5
}
fn default_checkpoint_every() -> f64 {
    0.05
}

// the file as serde reads it
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileDef {
    #[allow(dead_code)]
    version: i64,
    sweep: SweepDef,
    #[serde(default)]
    axes: Vec<axes::AxisDef>,
    #[serde(default)]
    points: Vec<toml::Table>,
    #[serde(default)]
    outputs: Vec<OutputDef>,
    #[serde(default = "default_parallel")]
    parallel: ParallelSettings,
    #[serde(default = "default_slurm")]
    slurm: SlurmSettings,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepDef {
    #[serde(default)]
    name: Option<String>,
    model: String,
    #[serde(default)]
    through: Option<String>,
    #[serde(default = "default_checkpoint_every")]
    checkpoint_every: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputDef {
    name: String,
    stage: String,
    key: String,
}

fn default_parallel() -> ParallelSettings {
    ParallelSettings {
        jobs: None,
        threads: 1,
    }
}

fn default_slurm() -> SlurmSettings {
    SlurmSettings {
        throttle: default_throttle(),
        cpus_per_task: 1,
        partition: None,
        account: None,
        time: None,
        memory: None,
        time_factor: two(),
        memory_factor: one_and_a_half(),
        probe_time: default_probe_time(),
    }
}

// what a missing key of a sweep file is, for its message
fn hint(key: &str) -> &'static str {
    match key {
        "sweep" => "a [sweep] table with at least `model`",
        "model" => "the model file, relative to this sweep file",
        "name" => "a name: letters, digits and `_`",
        "stage" => "the stage whose summary holds the output",
        "key" => "a key of the stage's summary.json, e.g. `results.shrinkage`",
        _ => "",
    }
}

/// Reads the sweep file `path`.
pub fn read(path: &Path) -> Result<SweepFile, SweepError> {
    let text = mbs_models::read_text(path).map_err(SweepError::File)?;
    parse(&text, path)
}

/// Reads the text of a sweep file; `path` names it in messages and anchors the model's path.
pub fn parse(text: &str, path: &Path) -> Result<SweepFile, SweepError> {
    let src = Source::parse(text, path).map_err(SweepError::File)?;
    src.check_version().map_err(SweepError::File)?;
    let doc = toml::de::DeTable::parse(text).map_err(|e| {
        SweepError::File(ModelError::Syntax {
            at: src.locate(&ElemPath::root()),
            message: e.message().to_string(),
        })
    })?;
    let span = doc.span();
    let de = toml::de::Deserializer::from(toml::Spanned::new(span, doc.into_inner()));
    let def: FileDef = serde_path_to_error::deserialize(de).map_err(|e| {
        SweepError::File(
            match src.serde_error(e.path(), e.inner(), &ElemPath::root()) {
                ModelError::MissingKey { at, key, .. } => ModelError::MissingKey {
                    hint: hint(&key).to_string(),
                    at,
                    key,
                },
                other => other,
            },
        )
    })?;
    let at = |p: ElemPath| src.locate(&p);
    let sweep = ElemPath::root().key("sweep");
    let name = match def.sweep.name {
        Some(n) => n,
        None => default_name(path),
    };
    if name.trim().is_empty() {
        return Err(invalid(at(sweep.key("name")), "the sweep's name is empty"));
    }
    let model_at = at(sweep.clone().key("model"));
    if def.sweep.model.trim().is_empty() {
        return Err(invalid(model_at, "the model file's path is empty"));
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    let model = dir.join(&def.sweep.model);
    let through = def
        .sweep
        .through
        .map(|t| (t, at(sweep.clone().key("through"))));
    let every = def.sweep.checkpoint_every;
    if !(every.is_finite() && every > 0.0 && every <= mbs_models::limits::MAX_TIME) {
        return Err(invalid(
            at(sweep.key("checkpoint_every")),
            format!("{every} s is not a positive model time between checkpoints"),
        ));
    }
    let axes = axes::check(&src, def.axes)?;
    let points = check_points(&src, &axes, &def.points)?;
    let outputs = check_outputs(&src, &axes, def.outputs)?;
    check_engines(&src, &def.parallel, &def.slurm)?;
    let file = SweepFile {
        path: path.to_path_buf(),
        name,
        model,
        model_at,
        through,
        checkpoint_every: every,
        axes,
        points,
        outputs,
        parallel: def.parallel,
        slurm: def.slurm,
        source: src,
    };
    let jobs = file.job_count();
    if jobs > MAX_JOBS {
        return Err(invalid(
            file.source.locate(&ElemPath::root().key("axes")),
            format!("the sweep has {jobs} jobs, more than the {MAX_JOBS} a sweep may have"),
        ));
    }
    Ok(file)
}

impl SweepFile {
    /// The number of points: the listed ones, or the product of the axes' value counts.
    pub fn point_count(&self) -> usize {
        match self.points.is_empty() {
            false => self.points.len(),
            true => self
                .axes
                .iter()
                .filter_map(|a| match &a.kind {
                    AxisKind::Values(v) => Some(v.len()),
                    _ => None,
                })
                .fold(1usize, |n, k| n.saturating_mul(k)),
        }
    }

    /// The number of jobs: every point with every seed.
    pub fn job_count(&self) -> usize {
        let seeds = self
            .axes
            .iter()
            .find_map(|a| match &a.kind {
                AxisKind::Seeds { count, .. } => Some(*count as usize),
                _ => None,
            })
            .unwrap_or(1);
        self.point_count().saturating_mul(seeds)
    }
}

/// An error at `at` of the sweep file.
pub(crate) fn invalid(at: Location, message: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        at,
        message: message.into(),
    }
}

// `box-test1.sweep.toml` is the sweep `box-test1`
fn default_name(path: &Path) -> String {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    stem.strip_suffix(".sweep").unwrap_or(&stem).to_string()
}

/// Whether a name is a column of the results and part of a job's folder: letters, digits
/// and `_`, not empty.
pub(crate) fn is_column_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

// every listed point gives exactly the axes that are not seed axes, and those axes no values
fn check_points(
    src: &Source,
    axes: &[Axis],
    points: &[toml::Table],
) -> Result<Vec<Point>, SweepError> {
    let listed: Vec<&Axis> = axes
        .iter()
        .filter(|a| !matches!(a.kind, AxisKind::Seeds { .. }))
        .collect();
    if points.is_empty() {
        if let Some(a) = listed.iter().find(|a| matches!(a.kind, AxisKind::Listed)) {
            return Err(invalid(
                a.at.clone(),
                format!(
                    "axis `{}` has no `values` or `range`, and there are no [[points]] to give it values",
                    a.name
                ),
            ));
        }
        return Ok(Vec::new());
    }
    if let Some(a) = listed.iter().find(|a| !matches!(a.kind, AxisKind::Listed)) {
        return Err(invalid(
            a.at.clone(),
            format!(
                "axis `{}` has values of its own, but the sweep lists [[points]]: give its values in the points, or drop the points for the full grid",
                a.name
            ),
        ));
    }
    let mut out = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let here = ElemPath::root().key("points").index(i);
        for k in p.keys() {
            if !listed.iter().any(|a| a.name == *k) {
                let names: Vec<String> = listed.iter().map(|a| format!("`{}`", a.name)).collect();
                return Err(invalid(
                    src.locate(&here.clone().key(k)),
                    format!(
                        "`{k}` is not an axis of the points; they are {}",
                        names.join(", ")
                    ),
                ));
            }
        }
        let mut values = Vec::with_capacity(listed.len());
        for a in &listed {
            let v = p.get(&a.name).ok_or_else(|| {
                invalid(
                    src.locate(&here),
                    format!("the point gives no value of axis `{}`", a.name),
                )
            })?;
            values.push((v.clone(), src.locate(&here.clone().key(&a.name))));
        }
        out.push(Point { values });
    }
    Ok(out)
}

// outputs: at least one, named as columns, each name once and none an axis's
fn check_outputs(
    src: &Source,
    axes: &[Axis],
    defs: Vec<OutputDef>,
) -> Result<Vec<Output>, SweepError> {
    if defs.is_empty() {
        return Err(invalid(
            src.locate(&ElemPath::root()),
            "the sweep gathers no output: add an [[outputs]] entry (name, stage, key)",
        ));
    }
    let mut out: Vec<Output> = Vec::with_capacity(defs.len());
    for (i, d) in defs.into_iter().enumerate() {
        let here = ElemPath::root().key("outputs").index(i);
        if !is_column_name(&d.name) {
            return Err(invalid(
                src.locate(&here.key("name")),
                format!(
                    "`{}` is not an output name: letters, digits and `_` (a unit as a suffix, e.g. `stiffness_N_m`)",
                    d.name
                ),
            ));
        }
        if out.iter().any(|o| o.name == d.name) || axes.iter().any(|a| a.name == d.name) {
            return Err(invalid(
                src.locate(&here.key("name")),
                format!("`{}` names an axis or another output already", d.name),
            ));
        }
        for (k, v) in [("stage", &d.stage), ("key", &d.key)] {
            if v.trim().is_empty() {
                return Err(invalid(
                    src.locate(&here.clone().key(k)),
                    format!("the output's `{k}` is empty"),
                ));
            }
        }
        out.push(Output {
            name: d.name,
            stage: d.stage,
            key: d.key,
        });
    }
    Ok(out)
}

// the engines' numbers in their ranges
fn check_engines(
    src: &Source,
    parallel: &ParallelSettings,
    slurm: &SlurmSettings,
) -> Result<(), SweepError> {
    let at = |table: &str, key: &str| src.locate(&ElemPath::root().key(table).key(key));
    let threads = 1..=1024;
    if parallel.jobs == Some(0) {
        return Err(invalid(
            at("parallel", "jobs"),
            "give at least 1 job at once",
        ));
    }
    if !threads.contains(&parallel.threads) {
        return Err(invalid(
            at("parallel", "threads"),
            format!("{} threads is not in 1..=1024", parallel.threads),
        ));
    }
    if slurm.throttle == 0 {
        return Err(invalid(
            at("slurm", "throttle"),
            "give at least 1 task at once",
        ));
    }
    if !threads.contains(&slurm.cpus_per_task) {
        return Err(invalid(
            at("slurm", "cpus_per_task"),
            format!("{} CPUs is not in 1..=1024", slurm.cpus_per_task),
        ));
    }
    for (key, f) in [
        ("time_factor", slurm.time_factor),
        ("memory_factor", slurm.memory_factor),
    ] {
        if !(f.is_finite() && (1.0..=1000.0).contains(&f)) {
            return Err(invalid(
                at("slurm", key),
                format!("{f} is not a factor from 1 to 1000"),
            ));
        }
    }
    let p = slurm.probe_time;
    if !(p.is_finite() && p > 0.0 && p <= mbs_models::limits::MAX_TIME) {
        return Err(invalid(
            at("slurm", "probe_time"),
            format!("{p} s is not a positive model time"),
        ));
    }
    if let Some(t) = &slurm.time
        && crate::estimate::parse_slurm_time(t).is_none()
    {
        return Err(invalid(
            at("slurm", "time"),
            format!("`{t}` is not a Slurm time: minutes, MM:SS, HH:MM:SS or D-HH:MM:SS"),
        ));
    }
    if let Some(m) = &slurm.memory
        && !crate::estimate::is_slurm_memory(m)
    {
        return Err(invalid(
            at("slurm", "memory"),
            format!("`{m}` is not a Slurm memory size: a whole number with K, M, G or T"),
        ));
    }
    for (key, v) in [("partition", &slurm.partition), ("account", &slurm.account)] {
        if let Some(v) = v
            && (v.is_empty() || v.chars().any(|c| c.is_whitespace() || c == '\''))
        {
            return Err(invalid(
                at("slurm", key),
                format!("`{v}` is not a Slurm {key} name"),
            ));
        }
    }
    Ok(())
}
