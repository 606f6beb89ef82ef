//! Running a chain: each stage from the end state of the one before, in its own directory
//! `DIR/NN-name/` (checkpoint, series, summary, picture, the stage's own files), with a
//! chain that was interrupted continuing to the bits of one that was not.
//!
//! Entering a stage (not when it resumes from its own checkpoint, which holds all of this):
//! the model grows to the stage's model (inserted bodies, the stage's parts), the schedule is
//! switched (the stage's drives run from its start, staged drives it does not name are held,
//! staged force elements act only in the stages that name them, elements the stage added act
//! from its start), then the stage's own edits are made. Then [`run_stage_with`] runs it to its
//! end time or its criterion, and writes its files and summary before its final checkpoint.

use crate::chain::{ChainPlan, PlannedStage};
use crate::error::StageError;
use crate::provenance::{what_differs, write_model_record};
use crate::runner::{StageConfig, StageRun, run_stage_with};
use crate::stage::Stage;
use mbs_core::{DriveClock, Ending, ForceSwitch, Simulation};
use mbs_io::checkpoint::ModelStamp;
use mbs_io::{IoError, StageRecord, checkpoint};
use mbs_models::LoadedModel;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// Where a chain writes and which of its stages run.
#[derive(Clone, Debug)]
pub struct ChainConfig {
    /// The chain's directory; stage `k` writes into `out/NN-name`.
    pub out: PathBuf,
    /// Start at this stage, from the checkpoint of the stage before it.
    pub from: Option<String>,
    /// Run this stage alone, from the checkpoint of the stage before it.
    pub only: Option<String>,
    /// Skip the stages that are done (a summary of the state their checkpoint holds) and
    /// continue an interrupted one from its checkpoint.
    pub resume: bool,
    /// Model time between checkpoints of a stage that does not give its own (s).
    pub checkpoint_every: f64,
    /// Continue from a checkpoint stamped with another model (or with this file edited in a
    /// stage already run), which is refused otherwise.
    pub force_model_change: bool,
}

/// Where a chain is, for a progress display.
#[derive(Clone, Copy, Debug)]
pub struct ChainProgress<'a> {
    /// The stage running.
    pub stage: &'a str,
    /// Its position (0 first) and the number of stages.
    pub index: usize,
    /// The number of stages in the chain.
    pub count: usize,
    /// Model time at the stage's start and end (s).
    pub start: f64,
    /// Model time at which the stage ends at the latest (s).
    pub end: f64,
    /// Model time now (s).
    pub t: f64,
}

/// Draws the state at a stage's end as PNG bytes (`None`: the model has nothing to draw),
/// given the stage's name and the areas it marks (its porosity windows).
pub type PictureHook<'a> =
    &'a dyn Fn(&Simulation, &str, &[mbs_io::record::AreaRecord]) -> Result<Option<Vec<u8>>, String>;

/// Writes PNG plots of a stage's series (its path) into the folder given (the stage's
/// `plots/`), and returns the files.
pub type PlotsHook<'a> = &'a dyn Fn(&Path, &Path) -> Result<Vec<PathBuf>, String>;

/// What a chain asks of its caller.
pub struct ChainHooks<'a> {
    /// What a recorded stage's frames hold (the subsystem with particles provides it); a
    /// stage with `record` and no source is refused.
    pub frames: Option<std::sync::Arc<dyn crate::recording::FrameSource>>,
    /// A picture of the state at each stage's end.
    pub picture: PictureHook<'a>,
    /// Called after every step.
    pub progress: &'a mut dyn FnMut(&ChainProgress<'_>),
    /// The plots of each stage's series.
    pub plots: PlotsHook<'a>,
}

/// What one stage did: its `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct StageSummary {
    /// Position in the chain (1 first).
    pub number: usize,
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: String,
    /// Model time at its start and end (s).
    pub started_at_s: f64,
    /// Model time at its end (s).
    pub ended_at_s: f64,
    /// Why it ended.
    pub stopped: String,
    /// Steps taken in this invocation.
    pub steps: u64,
    /// Steps rejected in this invocation.
    pub rejected: u64,
    /// Wall time of this invocation of the stage (s).
    pub wall_seconds: f64,
    /// True when it continued from its own checkpoint.
    pub resumed: bool,
    /// Hash of the end state's time, coordinates and velocities, bit for bit.
    pub motion_hash: String,
    /// What the stage found (its kind's measures).
    pub results: serde_json::Value,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl std::fmt::Display for StageSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "stage       {} {} ({})",
            self.number, self.name, self.kind
        )?;
        writeln!(
            f,
            "time        {:.6} s to {:.6} s, {}",
            self.started_at_s, self.ended_at_s, self.stopped
        )?;
        writeln!(
            f,
            "integrator  {} steps, {} rejected, {:.3} s wall{}",
            self.steps,
            self.rejected,
            self.wall_seconds,
            if self.resumed { " (resumed)" } else { "" }
        )?;
        if let serde_json::Value::Object(m) = &self.results {
            for (k, v) in m {
                writeln!(f, "{k:<27} {}", compact(v))?;
            }
        }
        writeln!(f, "motion hash {}", self.motion_hash)?;
        let plots = self.files.iter().filter(|p| is_plot(p)).count();
        for p in self.files.iter().filter(|p| !is_plot(p)) {
            writeln!(f, "wrote       {}", p.display())?;
        }
        if plots > 0 {
            writeln!(f, "wrote       {plots} plots of the series (plots/*.png)")?;
        }
        Ok(())
    }
}

fn is_plot(p: &Path) -> bool {
    p.parent()
        .and_then(|d| d.file_name())
        .is_some_and(|n| n == PLOTS_DIR)
}

/// The folder of a stage's directory that its plots go to.
pub const PLOTS_DIR: &str = "plots";

// a JSON value on one line
fn compact(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() => format!("{x:.6e}"),
            _ => n.to_string(),
        },
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// What a chain run did.
#[derive(Clone, Debug, Serialize)]
pub struct ChainReport {
    /// Model name.
    pub model: String,
    /// The stages run in this invocation.
    pub stages: Vec<StageSummary>,
    /// The stages skipped because they were done (`resume`).
    pub skipped: Vec<String>,
    /// The checkpoints continued under another model (`force_model_change`), each with
    /// what differs.
    pub forced: Vec<String>,
}

/// File name of a stage's summary (it marks the stage done when it holds the motion hash of
/// the state in the stage's checkpoint).
pub const SUMMARY_FILE: &str = "summary.json";
/// File name of a stage's checkpoint.
pub const CHECKPOINT_FILE: &str = "checkpoint.mbs";
/// File name of a stage's time series.
pub const SERIES_FILE: &str = "series.csv";

/// Runs the stages of `plan` (compiled from `loaded`) as `cfg` says.
pub fn run_chain(
    loaded: &LoadedModel,
    plan: &ChainPlan,
    cfg: &ChainConfig,
    hooks: &mut ChainHooks<'_>,
) -> Result<ChainReport, StageError> {
    let n = plan.stages.len();
    if n == 0 {
        return Err(StageError::Config(format!(
            "{} has no [[stages]]",
            loaded.source_path.display()
        )));
    }
    let find = |option: &str, name: &str| {
        plan.position(name).ok_or_else(|| {
            let names: Vec<&str> = plan.stages.iter().map(|s| s.name.as_str()).collect();
            StageError::Config(format!(
                "{option} {name}: no stage is called \"{name}\"; the stages are {}",
                names.join(", ")
            ))
        })
    };
    let (mut first, last) = match (&cfg.from, &cfg.only) {
        (Some(_), Some(_)) => {
            return Err(StageError::Config("give --from or --only, not both".into()));
        }
        (Some(f), None) => (find("--from", f)?, n - 1),
        (None, Some(o)) => (find("--only", o)?, find("--only", o)?),
        (None, None) => (0, n - 1),
    };
    let mut skipped = Vec::new();
    if cfg.resume {
        while first <= last && is_done(cfg, &plan.stages[first])? {
            skipped.push(plan.stages[first].name.clone());
            first += 1;
        }
    }
    let mut report = ChainReport {
        model: loaded.model.name.clone(),
        stages: Vec::new(),
        skipped,
        forced: Vec::new(),
    };
    if first > last {
        return Ok(report);
    }
    let (mut sim, mut record) = starting_state(loaded, plan, cfg, first, &mut report.forced)?;
    for k in first..=last {
        if record.is_none() {
            forget_later(plan, cfg, k)?;
            enter(&mut sim, plan, k)?;
        }
        let summary = run_one(loaded, plan, cfg, hooks, &mut sim, k, record.take())?;
        report.stages.push(summary);
    }
    Ok(report)
}

// a stage run afresh makes the results of the stages after it stale: their summaries (the
// marks of being done) go, so that `--resume` runs them again
fn forget_later(plan: &ChainPlan, cfg: &ChainConfig, k: usize) -> Result<(), StageError> {
    for st in &plan.stages[k + 1..] {
        let p = stage_dir(cfg, st).join(SUMMARY_FILE);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| IoError::file("removing", &p, e))?;
        }
    }
    Ok(())
}

fn stage_dir(cfg: &ChainConfig, st: &PlannedStage) -> PathBuf {
    cfg.out.join(st.dir_name())
}

// the simulation stage `first` starts from, and the record when it resumes inside itself
fn starting_state(
    loaded: &LoadedModel,
    plan: &ChainPlan,
    cfg: &ChainConfig,
    first: usize,
    forced: &mut Vec<String>,
) -> Result<(Simulation, Option<StageRecord>), StageError> {
    let st = &plan.stages[first];
    let own = stage_dir(cfg, st).join(CHECKPOINT_FILE);
    if cfg.resume
        && let Some(c) = checkpoint::read_if_present(&own)?
        && let Some(r) = c.stage.clone().filter(|r| r.name == st.name)
    {
        forced.extend(check_stamp(loaded, cfg, &c, first, &own)?);
        let sim = restore(loaded, &st.model, c.state, &own)?;
        return Ok((sim, Some(r)));
    }
    if first == 0 {
        let mut sim = loaded
            .simulation()
            .map_err(|e| StageError::Config(e.to_string()))?;
        initial_schedule(&mut sim, plan)?;
        return Ok((sim, None));
    }
    let prev = &plan.stages[first - 1];
    let path = stage_dir(cfg, prev).join(CHECKPOINT_FILE);
    let c = checkpoint::read_if_present(&path)?.ok_or_else(|| {
        StageError::Config(format!(
            "stage \"{}\" starts from the end of stage \"{}\", whose checkpoint {} does not exist: run that stage first",
            st.name,
            prev.name,
            path.display()
        ))
    })?;
    if let Some(r) = &c.stage
        && r.name != prev.name
    {
        return Err(StageError::Config(format!(
            "{} is the checkpoint of stage \"{}\", not of \"{}\"",
            path.display(),
            r.name,
            prev.name
        )));
    }
    forced.extend(check_stamp(loaded, cfg, &c, first - 1, &path)?);
    Ok((restore(loaded, &prev.model, c.state, &path)?, None))
}

// the stamp of stage `k`'s checkpoints: the model through that stage, so that an edit of a
// later stage leaves it valid
fn stage_stamp(loaded: &LoadedModel, k: usize) -> ModelStamp {
    ModelStamp {
        name: loaded.model.name.clone(),
        fingerprint: loaded.fingerprint_through_stage(k),
    }
}

// refuses a checkpoint of stage `k` stamped with another model (unless forced); a checkpoint
// without a stamp (written before stamps) is taken as it is
fn check_stamp(
    loaded: &LoadedModel,
    cfg: &ChainConfig,
    c: &checkpoint::Checkpoint,
    k: usize,
    path: &Path,
) -> Result<Option<String>, StageError> {
    let want = stage_stamp(loaded, k);
    let Some(theirs) = c.model.as_ref().filter(|theirs| **theirs != want) else {
        return Ok(None);
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let differs = what_differs(loaded, Some(k), theirs, dir);
    let stage = loaded.stages.get(k).map_or("?", |s| s.name.as_str());
    if cfg.force_model_change {
        return Ok(Some(format!(
            "{} continues under {} through its stage \"{stage}\", which differs from the model it was written under:\n{differs}",
            path.display(),
            loaded.source_path.display(),
        )));
    }
    Err(StageError::Config(format!(
        "{} is a state of the model \"{}\" (fingerprint {:016x}), not of {} through its stage \"{stage}\" (\"{}\", fingerprint {:016x}): another model, or this file edited in a stage already run; pass --force-model-change to continue it under this one. What differs:\n{differs}",
        path.display(),
        theirs.name,
        theirs.fingerprint,
        loaded.source_path.display(),
        want.name,
        want.fingerprint
    )))
}

fn restore(
    loaded: &LoadedModel,
    model: &Arc<mbs_core::Model>,
    state: mbs_core::State,
    from: &Path,
) -> Result<Simulation, StageError> {
    let subs = loaded
        .subsystems()
        .map_err(|e| StageError::Config(e.to_string()))?;
    Simulation::restore(model.clone(), loaded.options, subs, state).map_err(|e| {
        StageError::Config(format!(
            "the checkpoint {} does not fit {}: {e}",
            from.display(),
            loaded.source_path.display()
        ))
    })
}

/// The schedule of a chain at t = 0: its staged drives held at their own time 0, its staged
/// force elements off. A run of a model with stages outside its chain (`ballast fill` on it)
/// starts so too, so that no stage's motion runs from t = 0.
pub fn initial_schedule(sim: &mut Simulation, plan: &ChainPlan) -> Result<(), StageError> {
    let model = sim.model().clone();
    let mut s = sim.schedule().clone();
    for (i, d) in model.drives.iter().enumerate() {
        if plan.staged_drives.contains(&d.name) {
            s.drives[i] = DriveClock::Held { at: 0.0 };
        }
    }
    for (i, f) in model.forces.iter().enumerate() {
        if plan.staged_forces.contains(&f.name) {
            s.forces[i] = ForceSwitch::Off;
        }
    }
    sim.set_schedule(s).map_err(core_config)
}

fn core_config(e: mbs_core::CoreError) -> StageError {
    StageError::Config(e.to_string())
}

// the model, the schedule and the stage's own edits at the start of stage `k`
fn enter(sim: &mut Simulation, plan: &ChainPlan, k: usize) -> Result<(), StageError> {
    let st = &plan.stages[k];
    let prev = k.checked_sub(1).map(|p| &plan.stages[p]);
    let old = sim.model().clone();
    if !Arc::ptr_eq(&old, &st.model) {
        sim.extend_model(st.model.clone()).map_err(core_config)?;
    }
    let model = sim.model().clone();
    let t = sim.time();
    let mut s = sim.schedule().clone();
    let named_before = |list: fn(&PlannedStage) -> &Vec<String>, name: &str| {
        prev.is_some_and(|p| list(p).iter().any(|x| x == name))
    };
    for (i, d) in model.drives.iter().enumerate() {
        if !plan.staged_drives.contains(&d.name) {
            continue;
        }
        let running = matches!(s.drives[i], DriveClock::Running { .. });
        let named = st.drives.contains(&d.name);
        s.drives[i] = match (named, running) {
            (true, true) if named_before(|p| &p.drives, &d.name) => s.drives[i],
            (true, _) => DriveClock::Running { origin: t },
            (false, true) => DriveClock::Held {
                at: s.drives[i].local_time(t),
            },
            (false, false) => s.drives[i],
        };
    }
    for (i, f) in model.forces.iter().enumerate() {
        let on = matches!(s.forces[i], ForceSwitch::On { .. });
        if plan.staged_forces.contains(&f.name) {
            let named = st.forces.contains(&f.name);
            s.forces[i] = match (named, on) {
                (true, true) if named_before(|p| &p.forces, &f.name) => s.forces[i],
                (true, _) => ForceSwitch::On { origin: t },
                (false, _) => ForceSwitch::Off,
            };
        } else if old.force_index(&f.name).is_none() {
            // added by this stage: acts from its start
            s.forces[i] = ForceSwitch::On { origin: t };
        }
    }
    sim.set_schedule(s).map_err(core_config)?;
    st.plan.begin(sim)
}

// runs stage `k` (entered, or restored inside itself with `record`) and writes its files
fn run_one(
    loaded: &LoadedModel,
    plan: &ChainPlan,
    cfg: &ChainConfig,
    hooks: &mut ChainHooks<'_>,
    sim: &mut Simulation,
    k: usize,
    record: Option<StageRecord>,
) -> Result<StageSummary, StageError> {
    let st = &plan.stages[k];
    let dir = stage_dir(cfg, st);
    let start = record.as_ref().map_or(sim.time(), |r| r.started_at);
    let scfg = StageConfig {
        name: st.name.clone(),
        out_dir: dir.clone(),
        series_file: SERIES_FILE.into(),
        checkpoint_file: CHECKPOINT_FILE.into(),
        end_time: start + st.duration,
        series_every: st.common.every.unwrap_or(loaded.output.every),
        checkpoint_every: Some(st.common.checkpoint_every.unwrap_or(cfg.checkpoint_every)),
        model: Some(stage_stamp(loaded, k)),
        record: crate::recording::recording_in(&dir, st.common.record, hooks.frames.as_ref()),
    };
    if st.common.record.is_some() && scfg.record.is_none() {
        return Err(StageError::Config(format!(
            "stage \"{}\" asks for a recording, and nothing in this model has particles to record",
            st.name
        )));
    }
    // the model its checkpoints are stamped with, to say what differs if it changes
    std::fs::create_dir_all(&dir).map_err(|e| IoError::file("creating", &dir, e))?;
    write_model_record(loaded, Some(k), &dir)?;
    let mut stage = st.plan.stage(sim)?;
    let wall = Instant::now();
    let count = plan.stages.len();
    let progress = &mut *hooks.progress;
    let (picture, plots) = (&mut hooks.picture, &mut hooks.plots);
    let mut summary = None;
    // the stage's files and summary at its end, before its final checkpoint (see
    // `run_stage_with`): a chain killed before that checkpoint reruns the stage's end from
    // the checkpoint before, one killed after it finds the stage done
    let mut results = |sim: &mut Simulation, stage: &mut dyn Stage, run: &StageRun| {
        // a stage resumed at its end (its summary lost) has not stepped since the restore:
        // its picture and counts are those of its state's contacts
        if run.resumed && run.outcome.stats.steps == 0 {
            crate::runner::observe(sim)?;
        }
        stage.finish(sim)?;
        let mut files = vec![run.checkpoint.clone(), run.series.clone()];
        files.extend(run.recording.clone());
        let areas = stage.areas(sim);
        if let Some(png) = picture(sim, &st.name, &areas).map_err(StageError::Config)? {
            let p = dir.join("final.png");
            mbs_io::write_atomic(&p, &png).map_err(|e| IoError::file("writing", &p, e))?;
            files.push(p);
        }
        files.extend(plots(&run.series, &dir.join(PLOTS_DIR)).map_err(StageError::Config)?);
        files.extend(stage.write_files(sim, &dir)?);
        files.push(dir.join(SUMMARY_FILE));
        files.push(dir.join("summary.txt"));
        let s = StageSummary {
            number: k + 1,
            name: st.name.clone(),
            kind: st.kind.clone(),
            started_at_s: start,
            ended_at_s: sim.time(),
            stopped: match &run.outcome.ending {
                Ending::EndTime => format!("at its end time t = {:.6} s", sim.time()),
                Ending::Stopped(reason) => reason.clone(),
            },
            steps: run.outcome.stats.steps,
            rejected: run.outcome.stats.rejected,
            wall_seconds: wall.elapsed().as_secs_f64(),
            resumed: run.resumed,
            motion_hash: format!("{:016x}", sim.motion_hash()),
            results: stage.results(sim),
            files,
        };
        let txt = dir.join("summary.txt");
        mbs_io::write_atomic(&txt, s.to_string().as_bytes())
            .map_err(|e| IoError::file("writing", &txt, e))?;
        mbs_io::write_json(&dir.join(SUMMARY_FILE), &s)?;
        summary = Some(s);
        Ok(())
    };
    run_stage_with(
        sim,
        stage.as_mut(),
        &scfg,
        record.as_ref(),
        &mut |t| {
            progress(&ChainProgress {
                stage: &st.name,
                index: k,
                count,
                start,
                end: scfg.end_time,
                t,
            })
        },
        &mut results,
    )?;
    summary.ok_or_else(|| StageError::Config(format!("stage \"{}\" wrote no summary", st.name)))
}

// Whether stage `st` is done: its summary is that of the state its checkpoint holds. The
// summary is written before the stage's final checkpoint, so a summary beside an earlier
// checkpoint (a chain killed between the two) is not.
fn is_done(cfg: &ChainConfig, st: &PlannedStage) -> Result<bool, StageError> {
    let dir = stage_dir(cfg, st);
    let Ok(text) = std::fs::read_to_string(dir.join(SUMMARY_FILE)) else {
        return Ok(false);
    };
    let summary: Option<serde_json::Value> = serde_json::from_str(&text).ok();
    let Some(hash) = summary.as_ref().and_then(|v| v["motion_hash"].as_str()) else {
        return Ok(false);
    };
    Ok(checkpoint::read_if_present(&dir.join(CHECKPOINT_FILE))?
        .is_some_and(|c| format!("{:016x}", c.state.motion_hash()) == hash))
}
