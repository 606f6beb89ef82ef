//! `ballast fill`: the filling stage with checkpoints, resumable, then a picture and a summary.

use super::{
    Failure, check_step, colouring, end_time, fresh_simulation, input, load, recording,
    stage_failure,
};
use crate::cli::FillArgs;
use crate::progress::Progress;
use anyhow::Context;
use mbs_ballast::record::still_png;
use mbs_ballast::stages::{Fill, FillReport, FillStop};
use mbs_core::Simulation;
use mbs_io::IoError;
use mbs_io::checkpoint;
use mbs_stages::{PausedAt, Stage, StageConfig, StageError, StageRun, run_stage_with};
use std::path::PathBuf;
use std::time::Instant;

/// The result of `ballast fill`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct FillSummary {
    /// Model name.
    pub model: String,
    /// Method.
    pub method: String,
    /// The plane of 3-D space the medium lies in (`YZ`, `XZ` or `XY`): its first letter is
    /// the axis of `u`, the second that of `w`, in every result below.
    pub plane: String,
    /// The stage's report.
    pub report: FillReport,
    /// Wall time of this invocation (s).
    pub wall_seconds: f64,
    /// True when the run continued from a checkpoint.
    pub resumed: bool,
    /// Hash of the final time, coordinates and velocities, bit for bit (the same on any
    /// number of threads; unchanged by a change of the checkpoint's format).
    pub motion_hash: String,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// The summary of a fill that had already ended when it was resumed, as it was written
    /// then (printed instead of this one).
    #[serde(skip)]
    pub existing: Option<String>,
}

impl std::fmt::Display for FillSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(text) = &self.existing {
            writeln!(f, "the fill had already ended; its summary:")?;
            return write!(f, "{text}");
        }
        let r = &self.report;
        writeln!(f, "model       {}", self.model)?;
        let axes: Vec<char> = self.plane.chars().collect();
        if let [u, w] = axes.as_slice() {
            writeln!(f, "plane       {} (u along {u}, w along {w})", self.plane)?;
        }
        writeln!(f, "stopped     {}", r.stopped())?;
        writeln!(
            f,
            "integrator  {}: {} steps, {:.2} Newton iterations per step, {} rejected, {:.3} s wall{}",
            self.method,
            r.run.steps,
            r.run.iterations_per_step(),
            r.run.rejected,
            self.wall_seconds,
            if self.resumed { " (resumed)" } else { "" }
        )?;
        write!(f, "{r}")?;
        for p in &self.files {
            writeln!(f, "wrote       {}", p.display())?;
        }
        Ok(())
    }
}

/// `ballast fill`: writes `checkpoint.mbs`, `fill.csv`, `final.png` and the summaries into the
/// output directory; `--resume` continues from its checkpoint to the bits of an
/// uninterrupted fill, and of a fill that had already ended prints its summary and changes
/// nothing.
pub fn fill(args: &FillArgs, quiet: bool) -> Result<FillSummary, Failure> {
    let loaded = input(load(&args.model, &args.integrator))?;
    let out = &args.out;
    let checkpoint_path = out.join("checkpoint.mbs");
    let resumed = match args.resume {
        true => Some(
            input(checkpoint::read_if_present(&checkpoint_path))?.ok_or_else(|| {
                Failure::Input(anyhow::anyhow!(
                    "--resume: there is no checkpoint {} to continue from (run without --resume to start afresh)",
                    checkpoint_path.display()
                ))
            })?,
        ),
        false => None,
    };
    // a checkpoint of another model continues only when asked
    let stamp = mbs_stages::model_stamp(&loaded);
    if let Some(theirs) = resumed.as_ref().and_then(|c| c.model.as_ref())
        && *theirs != stamp
    {
        let differs = mbs_stages::what_differs(&loaded, None, theirs, out);
        if !args.force_model_change {
            return Err(Failure::Input(anyhow::anyhow!(
                "--resume: {} is a state of the model \"{}\" (fingerprint {:016x}), not of {} (\"{}\", fingerprint {:016x}): another model, or this file edited since; pass --force-model-change to continue it under this one. What differs:\n{differs}",
                checkpoint_path.display(),
                theirs.name,
                theirs.fingerprint,
                args.model.display(),
                stamp.name,
                stamp.fingerprint
            )));
        }
        eprintln!(
            "warning: --force-model-change: {} continues under {}, which differs from the model it was written under:\n{differs}",
            checkpoint_path.display(),
            args.model.display()
        );
    }
    let mut sim = match &resumed {
        Some(c) => input(
            loaded
                .restore(c.state.clone())
                .with_context(|| format!("resuming from {}", checkpoint_path.display())),
        )?,
        None => fresh_simulation(&loaded)?,
    };
    check_step(
        &sim,
        &loaded,
        &args.integrator,
        end_time(args.until, &loaded.options),
    )?;
    let mut stage =
        input(Fill::new(&sim).map_err(|e| {
            anyhow::anyhow!("{}: {e}; `ballast fill` needs one", args.model.display())
        }))?;
    let cfg = StageConfig {
        name: "fill".into(),
        out_dir: out.clone(),
        series_file: "fill.csv".into(),
        checkpoint_file: "checkpoint.mbs".into(),
        // `--until` pauses after a whole step (see `PausedAt`); the end time is the model's
        end_time: loaded
            .options
            .end_time
            .max(end_time(args.until, &loaded.options)),
        series_every: loaded.output.every,
        checkpoint_every: Some(args.checkpoint_every),
        model: Some(stamp),
        record: recording(&args.record, out)?,
    };
    input(cfg.validate())?;
    // the model the checkpoints are stamped with, to say what differs if it changes
    input(
        std::fs::create_dir_all(out)
            .with_context(|| format!("creating the output directory {}", out.display())),
    )?;
    input(mbs_stages::write_model_record(&loaded, None, out))?;
    let mut progress = Progress::new("fill", sim.time(), cfg.end_time, quiet);
    let start = Instant::now();
    let record = resumed.as_ref().and_then(|c| c.stage.as_ref());
    let colours = colouring(&args.colours)?;
    let reporter = stage.clone();
    let mut summary = None;
    // the picture and the summaries, before the final checkpoint (see `run_stage_with`)
    let mut paused = PausedAt {
        inner: &mut stage,
        at: end_time(args.until, &loaded.options),
    };
    let mut results = |sim: &mut Simulation, stage: &mut dyn Stage, run: &StageRun| {
        let s = fill_summary(sim, &reporter, stage, run, args, &colours, &loaded, start)?;
        summary = Some(s);
        Ok(())
    };
    let run = run_stage_with(
        &mut sim,
        &mut paused,
        &cfg,
        record,
        &mut |t| progress.update(t),
        &mut results,
    );
    progress.finish();
    run.map_err(stage_failure)?;
    summary.ok_or_else(|| Failure::Input(anyhow::anyhow!("the fill wrote no summary")))
}

// writes the fill's picture and summaries, or, for a fill that had ended before it was
// resumed (no step taken), reads the summary it wrote then and changes nothing
fn fill_summary(
    sim: &Simulation,
    fill: &Fill,
    stage: &dyn Stage,
    run: &StageRun,
    args: &FillArgs,
    colours: &mbs_io::record::colour::Colouring,
    loaded: &mbs_models::LoadedModel,
    start: Instant,
) -> Result<FillSummary, StageError> {
    let out = &args.out;
    // at rest by the running stage's own criterion (a pause is not rest), with the
    // integrator totals of the whole fill, also when it was resumed: those of the state
    let at_rest = stage.results(sim)["at_rest"].as_bool() == Some(true);
    let stop = match at_rest {
        true => FillStop::AtRest(sim.time()),
        false => FillStop::EndTime,
    };
    let txt = out.join("summary.txt");
    let mut summary = FillSummary {
        model: loaded.model.name.clone(),
        method: sim.options().method.name().into(),
        plane: loaded.model.plane.to_string(),
        report: mbs_ballast::stages::fill::report(sim, fill.ballast(), stop, sim.state().stats),
        wall_seconds: start.elapsed().as_secs_f64(),
        resumed: run.resumed,
        motion_hash: format!("{:016x}", sim.motion_hash()),
        files: Vec::new(),
        existing: None,
    };
    if run.resumed
        && run.outcome.stats.steps == 0
        && out.join("summary.json").is_file()
        && let Ok(existing) = std::fs::read_to_string(&txt)
    {
        summary.existing = Some(existing);
        return Ok(summary);
    }
    let png = out.join("final.png");
    let picture = still_png(
        sim,
        "fill",
        &[],
        colours,
        args.picture_width,
        !args.colours.no_areas,
    )?;
    mbs_io::write_atomic(&png, &picture).map_err(|e| IoError::file("writing", &png, e))?;
    let plots = match args.plots {
        true => mbs_io::plot_series_set(&run.series, &out.join("plots"))?,
        false => Vec::new(),
    };
    summary.files = [run.checkpoint.clone(), run.series.clone()]
        .into_iter()
        .chain(run.recording.clone())
        .chain([png, out.join("summary.json"), txt.clone()])
        .chain(plots)
        .collect();
    mbs_io::write_json(&out.join("summary.json"), &summary)?;
    mbs_io::write_atomic(&txt, summary.to_string().as_bytes())
        .map_err(|e| IoError::file("writing", &txt, e))?;
    Ok(summary)
}
