//! `ballast fill`: the filling stage with checkpoints, resumable, then a picture and a summary.

use super::{
    Failure, check_step, colouring, end_time, fresh_simulation, input, load, plots, recording,
    stage_failure, write_summary,
};
use crate::cli::FillArgs;
use crate::progress::Progress;
use anyhow::Context;
use mbs_ballast::record::still_png;
use mbs_ballast::stages::{Fill, FillReport};
use mbs_io::checkpoint;
use mbs_stages::{StageConfig, run_stage};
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
}

impl std::fmt::Display for FillSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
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
/// uninterrupted fill.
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
        && !args.force_model_change
    {
        return Err(Failure::Input(anyhow::anyhow!(
            "--resume: {} is a state of the model \"{}\" (fingerprint {:016x}), not of {} (\"{}\", fingerprint {:016x}): another model, or this file edited since; pass --force-model-change to continue it under this one",
            checkpoint_path.display(),
            theirs.name,
            theirs.fingerprint,
            args.model.display(),
            stamp.name,
            stamp.fingerprint
        )));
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
        &args.model,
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
        end_time: end_time(args.until, &loaded.options),
        series_every: loaded.output.every,
        checkpoint_every: Some(args.checkpoint_every),
        model: Some(stamp),
        record: recording(&args.record, out)?,
    };
    input(cfg.validate())?;
    let mut progress = Progress::new("fill", sim.time(), cfg.end_time, quiet);
    let start = Instant::now();
    let record = resumed.as_ref().and_then(|c| c.stage.as_ref());
    let run = run_stage(&mut sim, &mut stage, &cfg, record, &mut |t| {
        progress.update(t)
    });
    progress.finish();
    let run = run.map_err(stage_failure)?;
    let png = out.join("final.png");
    let picture = input(still_png(
        &sim,
        "fill",
        &[],
        &colouring(&args.colours)?,
        args.picture_width,
        !args.colours.no_areas,
    ))?;
    input(
        mbs_io::write_atomic(&png, &picture).map_err(|e| mbs_io::IoError::file("writing", &png, e)),
    )?;
    let summary = FillSummary {
        model: loaded.model.name.clone(),
        method: sim.options().method.name().into(),
        plane: loaded.model.plane.to_string(),
        report: stage.report(&sim, &run.outcome),
        wall_seconds: start.elapsed().as_secs_f64(),
        resumed: run.resumed,
        motion_hash: format!("{:016x}", sim.motion_hash()),
        files: [run.checkpoint, run.series.clone()]
            .into_iter()
            .chain(run.recording)
            .chain([png, out.join("summary.json"), out.join("summary.txt")])
            .chain(plots(args.plots, &run.series, out)?)
            .collect(),
    };
    write_summary(out, &summary)?;
    Ok(summary)
}
