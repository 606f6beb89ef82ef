//! The stage runner: one loop for every stage, with its series, checkpoints, resume and
//! failure state.
//!
//! A stage that edits the simulation as time passes (pours particles) names the time of its
//! next edit ([`Stage::next_edit`]): the runner integrates to it, the last step shortened to
//! end on it, and calls [`Stage::edit`] between that step and the next; the series, the
//! checkpoints and the criterion go on over the edits as over one run.
//!
//! After every accepted step the stage's criterion is asked first (it may update the stage's
//! record), then the step is recorded: a series row when the run's step number is a multiple
//! of `series_every` (a grid that a resumed run shares), and a checkpoint, with the stage's
//! record, once `checkpoint_every` of model time has passed since the last one: the series is
//! written and synced first, so that no checkpoint is ever newer than the series beside it.
//! At the end the series gets the final state's row and a last checkpoint is written. A
//! resumed stage keeps the rows of its series up to its checkpoint that lie on the grid, and
//! continues to the bits of an uninterrupted run; one whose criterion already held at its
//! checkpoint (a stage killed after its last checkpoint) takes no step. The temporary files
//! of a process that died in the stage's directory are removed when it starts.

use crate::error::StageError;
use crate::recording::Camera;
use crate::stage::Stage;
use mbs_core::{Ending, Flow, RunOutcome, RunStats, Simulation, StepObserver, StepStats, Stop};
use mbs_io::checkpoint::ModelStamp;
use mbs_io::{IoError, Series, StageRecord, checkpoint};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// How a stage runs and where its files go.
#[derive(Clone, Debug)]
pub struct StageConfig {
    /// Name of the stage, in its checkpoint record.
    pub name: String,
    /// Directory of its files (created when missing).
    pub out_dir: PathBuf,
    /// File name of its time series, e.g. `fill.csv`.
    pub series_file: String,
    /// File name of its checkpoint, e.g. `checkpoint.mbs`.
    pub checkpoint_file: String,
    /// Model time at which the stage ends unless its criterion ends it first (s).
    pub end_time: f64,
    /// A series row every this many accepted steps of the run (at least 1).
    pub series_every: u64,
    /// A checkpoint every this much model time (s); `None`: at the end only.
    pub checkpoint_every: Option<f64>,
    /// The model the checkpoints belong to, stamped into them.
    pub model: Option<ModelStamp>,
    /// The recording the stage makes, if any.
    pub record: Option<crate::recording::Recording>,
}

/// The stamp of a loaded model for its checkpoints: its name and fingerprint.
pub fn model_stamp(loaded: &mbs_models::LoadedModel) -> ModelStamp {
    ModelStamp {
        name: loaded.model.name.clone(),
        fingerprint: loaded.fingerprint(),
    }
}

/// File name of the last good state saved when a simulation fails.
pub const FAILURE_FILE: &str = "failure-state.mbs";

/// What a stage run did.
#[derive(Clone, Debug)]
pub struct StageRun {
    /// Steps taken and why the run ended.
    pub outcome: RunOutcome,
    /// Model time at which the stage started (s).
    pub started_at: f64,
    /// True when the stage continued from a checkpoint's record.
    pub resumed: bool,
    /// The time series written.
    pub series: PathBuf,
    /// The checkpoint written at the end.
    pub checkpoint: PathBuf,
    /// The recording, when the stage made one.
    pub recording: Option<PathBuf>,
}

impl StageConfig {
    /// Checks the numbers: a positive finite end time, a positive checkpoint interval.
    pub fn validate(&self) -> Result<(), StageError> {
        if !(self.end_time > 0.0 && self.end_time.is_finite()) {
            return Err(StageError::Config(format!(
                "the end time must be positive, got {} s",
                self.end_time
            )));
        }
        if let Some(c) = self.checkpoint_every
            && !(c > 0.0 && c.is_finite())
        {
            return Err(StageError::Config(format!(
                "the checkpoint interval must be positive, got {c} s"
            )));
        }
        Ok(())
    }

    fn path(&self, file: &str) -> PathBuf {
        self.out_dir.join(file)
    }
}

/// Runs `stage` on `sim` until its end time or its criterion; `resumed` is the stage record of
/// the checkpoint `sim` was restored from, if any; `progress` hears the model time after every
/// step (a progress bar).
pub fn run_stage(
    sim: &mut Simulation,
    stage: &mut dyn Stage,
    cfg: &StageConfig,
    resumed: Option<&StageRecord>,
    progress: &mut dyn FnMut(f64),
) -> Result<StageRun, StageError> {
    run_stage_with(sim, stage, cfg, resumed, progress, &mut |_, _, _| Ok(()))
}

/// The caller's result files of a stage, written by [`run_stage_with`] before its final
/// checkpoint.
pub type StageResults<'a> =
    dyn FnMut(&mut Simulation, &mut dyn Stage, &StageRun) -> Result<(), StageError> + 'a;

/// [`run_stage`], with the caller's own result files (a picture, the summaries) written by
/// `results` after the series and before the final checkpoint: a run killed before that
/// checkpoint is resumed from the one before and writes them again, one killed after it had
/// written them all, so a resume that finds the stage ended has nothing to redo.
pub fn run_stage_with(
    sim: &mut Simulation,
    stage: &mut dyn Stage,
    cfg: &StageConfig,
    resumed: Option<&StageRecord>,
    progress: &mut dyn FnMut(f64),
    results: &mut StageResults<'_>,
) -> Result<StageRun, StageError> {
    cfg.validate()?;
    std::fs::create_dir_all(&cfg.out_dir)
        .map_err(|e| IoError::file("creating", &cfg.out_dir, e))?;
    mbs_io::remove_stale_temporaries(&cfg.out_dir);
    let started_at = match resumed {
        Some(r) => {
            if r.kind != stage.kind() {
                return Err(StageError::RecordKind {
                    expected: stage.kind().into(),
                    found: r.kind.clone(),
                });
            }
            stage.restore(&r.payload)?;
            r.started_at
        }
        None => sim.time(),
    };
    // a stage resumed from its last checkpoint, its criterion already met or its end time
    // reached, takes no step: its series keeps the final row it wrote
    let ended = match resumed {
        Some(_) => match stage.after_step(sim, &StepStats::default()) {
            ControlFlow::Break(Stop::Done(reason)) => Some(reason),
            _ => None,
        },
        None => None,
    };
    let no_step = resumed.is_some()
        && (ended.is_some() || sim.time() >= cfg.end_time - 1e-12 * cfg.end_time.abs().max(1.0));
    let every = cfg.series_every.max(1);
    let series_path = cfg.path(&cfg.series_file);
    let mut series = open_series(
        sim,
        stage,
        &series_path,
        every,
        resumed.map(|_| started_at),
        no_step,
    );
    if series.is_empty() {
        // the first record of a stage is the same whether its start state was restored or
        // stepped to (Simulation::observe)
        observe(sim)?;
        series.push(row(sim, stage));
    }
    let camera = match &cfg.record {
        Some(r) => Some(Camera::start(r, sim, &cfg.name, resumed.is_some(), &|s| {
            stage.areas(s)
        })?),
        None => None,
    };
    let mut rec = Recorder {
        stage,
        series,
        every,
        cfg,
        started_at,
        next_checkpoint: cfg.checkpoint_every.map(|c| sim.time() + c),
        progress,
        camera,
    };
    let run = match ended {
        Some(reason) => Ok(RunOutcome {
            stats: RunStats::default(),
            ending: Ending::Stopped(reason),
        }),
        None => integrate(sim, &mut rec, cfg.end_time),
    };
    let outcome = match run {
        Ok(o) => o,
        Err(Interrupted::Simulation(e)) => {
            let _ = rec.series.flush();
            if let Some(c) = &mut rec.camera {
                let _ = c.flush();
            }
            return Err(save_failure(
                sim,
                &rec.record(),
                cfg.model.as_ref(),
                &cfg.out_dir,
                e,
            ));
        }
        Err(Interrupted::Edit(e)) => {
            let _ = rec.series.flush();
            return Err(e);
        }
    };
    if rec.series.rows().last().map(|r| r[0]) != Some(sim.time()) {
        rec.series.push(row(sim, rec.stage));
    }
    let recording = match rec.camera.take() {
        Some(c) => Some(c.finish(sim, &|s| rec.stage.areas(s))?),
        None => None,
    };
    rec.series
        .flush()
        .map_err(|e| IoError::file("writing", &series_path, e))?;
    let checkpoint = cfg.path(&cfg.checkpoint_file);
    let run = StageRun {
        outcome,
        started_at,
        resumed: resumed.is_some(),
        series: series_path,
        checkpoint,
        recording,
    };
    results(sim, &mut *rec.stage, &run)?;
    mbs_io::kill_point("before-final-checkpoint");
    checkpoint::write(
        &run.checkpoint,
        sim,
        Some(&rec.record()),
        cfg.model.as_ref(),
    )?;
    mbs_io::kill_point("after-final-checkpoint");
    Ok(run)
}

/// [`Simulation::observe`] for a stage that has not stepped: a failure has no newer state
/// to save than the stage's start.
pub(crate) fn observe(sim: &mut Simulation) -> Result<(), StageError> {
    sim.observe().map_err(|source| StageError::Simulation {
        source,
        saved: Err("nothing to save: the stage had not taken a step".into()),
    })
}

// why the integration of a stage stopped short
enum Interrupted {
    Simulation(mbs_core::CoreError),
    Edit(StageError),
}

// integrates to `end` (s) or to the stage's criterion, stopping at each edit the stage asks
// for to make it
fn integrate(
    sim: &mut Simulation,
    rec: &mut Recorder<'_>,
    end: f64,
) -> Result<RunOutcome, Interrupted> {
    let mut stats = RunStats::default();
    loop {
        let edit = rec.stage.next_edit(sim).filter(|&t| t < end);
        let part = sim
            .run_until(edit.unwrap_or(end), &mut *rec)
            .map_err(Interrupted::Simulation)?;
        add_run(&mut stats, &part.stats);
        if edit.is_none() || matches!(part.ending, Ending::Stopped(_)) {
            return Ok(RunOutcome {
                stats,
                ending: part.ending,
            });
        }
        let now = sim.time();
        rec.stage.edit(sim).map_err(Interrupted::Edit)?;
        if let Some(next) = rec.stage.next_edit(sim)
            && next <= now
            && next < end
        {
            return Err(Interrupted::Edit(StageError::Config(format!(
                "the {} stage asks for an edit at t = {next} s again after its edit at t = {now} s",
                rec.stage.kind()
            ))));
        }
    }
}

// the totals of two runs, one after the other
fn add_run(total: &mut RunStats, part: &RunStats) {
    if part.steps == 0 {
        return;
    }
    if total.steps == 0 {
        *total = *part;
        return;
    }
    total.steps += part.steps;
    total.newton_iterations += part.newton_iterations;
    total.jacobian_updates += part.jacobian_updates;
    total.rejected += part.rejected;
    total.evaluations += part.evaluations;
    total.min_step = total.min_step.min(part.min_step);
    total.max_step = total.max_step.max(part.max_step);
}

// the series of a fresh stage, or a resumed stage's rows up to its checkpoint: its first row
// (at `started_at`, the stage's start) and those that lie on the grid of step numbers, and the
// final row of the checkpoint's own state when the stage had ended there (`ended`)
fn open_series(
    sim: &Simulation,
    stage: &dyn Stage,
    path: &Path,
    every: u64,
    started_at: Option<f64>,
    ended: bool,
) -> Series {
    let mut header = vec!["t_s".to_string(), "step".to_string()];
    header.extend(stage.columns(sim));
    let Some(started_at) = started_at else {
        return Series::new(path.to_path_buf(), header);
    };
    let steps = sim.state().stats.steps;
    let mut s = Series::resume(path.to_path_buf(), header, sim.time());
    s.retain(|r| {
        let k = r[1] as u64;
        k <= steps && (k.is_multiple_of(every) || r[0] == started_at || (ended && k == steps))
    });
    s
}

// one row: time, the run's step number, the stage's columns
fn row(sim: &Simulation, stage: &dyn Stage) -> Vec<f64> {
    let mut r = vec![sim.time(), sim.state().stats.steps as f64];
    stage.row(sim, &mut r);
    r
}

// saves the last good state after a failure and says where it is
fn save_failure(
    sim: &Simulation,
    record: &StageRecord,
    model: Option<&ModelStamp>,
    out: &Path,
    source: mbs_core::CoreError,
) -> StageError {
    let p = out.join(FAILURE_FILE);
    let saved = checkpoint::write(&p, sim, Some(record), model)
        .map(|()| p)
        .map_err(|e| {
            let mut s = e.to_string();
            let mut src = std::error::Error::source(&e);
            while let Some(x) = src {
                s.push_str(&format!(": {x}"));
                src = x.source();
            }
            s
        });
    // an observer that could not write its files is an output failure, not the simulation's
    let output = matches!(&source, mbs_core::CoreError::Observer(o)
        if (o.0.as_ref() as &(dyn std::error::Error + 'static)).downcast_ref::<IoError>().is_some());
    if output {
        StageError::Output { source, saved }
    } else {
        StageError::Simulation { source, saved }
    }
}

// the stage's criterion, then the series and the checkpoints, after every step
struct Recorder<'a> {
    stage: &'a mut dyn Stage,
    series: Series,
    every: u64,
    cfg: &'a StageConfig,
    started_at: f64,
    next_checkpoint: Option<f64>,
    progress: &'a mut dyn FnMut(f64),
    camera: Option<Camera>,
}

impl Recorder<'_> {
    fn record(&self) -> StageRecord {
        StageRecord {
            kind: self.stage.kind().into(),
            name: self.cfg.name.clone(),
            started_at: self.started_at,
            payload: self.stage.save(),
        }
    }
}

impl StepObserver for Recorder<'_> {
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        let flow = self.stage.after_step(sim, stats);
        if sim.state().stats.steps.is_multiple_of(self.every) {
            self.series.push(row(sim, self.stage));
        }
        // the frame before the checkpoint: a resumed recording holds every frame up to it
        let stage = &*self.stage;
        if let Some(c) = &mut self.camera
            && let Err(e) = c.after_step(sim, &|s| stage.areas(s))
        {
            return ControlFlow::Break(Stop::failed(e));
        }
        if let Some(next) = self.next_checkpoint
            && sim.time() >= next
        {
            self.next_checkpoint = self.cfg.checkpoint_every.map(|c| sim.time() + c);
            // a resumed recording keeps the frames up to the checkpoint: they must be written
            if let Some(c) = &mut self.camera
                && let Err(e) = c.flush()
            {
                return ControlFlow::Break(Stop::failed(e));
            }
            // the series first, synced, then the checkpoint: a kill between the two leaves a
            // series that reaches past the checkpoint, which a resume cuts back to it
            let series = self.cfg.path(&self.cfg.series_file);
            if let Err(e) = self.series.flush() {
                return ControlFlow::Break(Stop::failed(IoError::file("writing", series, e)));
            }
            mbs_io::kill_point("between-series-and-checkpoint");
            let path = self.cfg.path(&self.cfg.checkpoint_file);
            if let Err(e) =
                checkpoint::write(&path, sim, Some(&self.record()), self.cfg.model.as_ref())
            {
                return ControlFlow::Break(Stop::failed(e));
            }
            mbs_io::kill_point("after-checkpoint");
        }
        (self.progress)(sim.time());
        flow
    }
}
