//! The subcommands, one file each, thin over the library crates: a model is loaded by
//! `mbs-models`, the command line's integrator options replace the model's (the model is not
//! compiled again), and stages run through `mbs-stages`.

mod bench;
mod check;
mod export;
mod export_frames;
mod fill;
mod geometry;
mod modes;
mod play;
mod run;
mod stages;
mod sweep;
mod view;

pub use bench::bench;
pub use check::check;
pub use export::export;
pub use export_frames::{ExportFramesSummary, export_frames};
pub use fill::{FillSummary, fill};
pub use geometry::geometry;
pub use modes::{ModesSummary, modes};
pub use play::{PlaySummary, play};
pub use run::{RunSummary, run};
pub use stages::{Pictures, StagesSummary, run_chain_with_pictures, stages};
pub use sweep::{
    PlanSummary, RunOneSummary, sweep, sweep_context, sweep_gather, sweep_plan, sweep_probe,
    sweep_run_one,
};
pub use view::{ViewSummary, view};

use crate::cli::{ColourArgs, FrameArgs, IntegratorArgs, RecordArgs};
use anyhow::{Context, Result, anyhow};
use mbs_ballast::record::MediumFrames;
use mbs_core::{JacobianPolicy, Method, SimOptions};
use mbs_io::record::colour::{Channel, Colouring};
use mbs_models::{LoadOptions, LoadedModel, SectionRegistry};
use mbs_stages::recording::{FrameSource, RecordKeys, Recording, recording_in};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How a command failed, for the exit code.
#[derive(Debug, thiserror::Error)]
pub enum Failure {
    /// Bad input: a model, file or option the user can fix (exit code 1).
    #[error(transparent)]
    Input(anyhow::Error),
    /// The simulation failed; the last good state was saved (exit code 3).
    #[error(transparent)]
    Simulation(anyhow::Error),
}

impl Failure {
    /// The process exit code of this failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            Failure::Input(_) => 1,
            Failure::Simulation(_) => 3,
        }
    }
}

/// Bad input, keeping the error's chain of sources.
pub(crate) fn input<T, E: Into<anyhow::Error>>(r: Result<T, E>) -> Result<T, Failure> {
    r.map_err(|e| Failure::Input(e.into()))
}

/// A stage's failure: the simulation's (its last good state saved), or bad input.
pub(crate) fn stage_failure(e: mbs_stages::StageError) -> Failure {
    match e {
        e @ mbs_stages::StageError::Simulation { .. } => Failure::Simulation(e.into()),
        e => Failure::Input(e.into()),
    }
}

/// The sections of model files that the subsystems this command ships compile.
pub fn sections() -> SectionRegistry {
    SectionRegistry::new().with(mbs_ballast::BallastSection)
}

/// Loads a model (with [`sections`]) and applies the command line's integrator options to
/// its options.
pub fn load(path: &Path, args: &IntegratorArgs) -> Result<LoadedModel> {
    let options = LoadOptions {
        plugin_dirs: args.plugin_dirs.clone(),
        sections: sections(),
    };
    let mut loaded = mbs_models::load_with(path, &options)?;
    loaded.options = overridden(loaded.options, args)?;
    Ok(loaded)
}

/// `options` with the command line's method, Jacobian policy and step, checked.
pub fn overridden(mut o: SimOptions, args: &IntegratorArgs) -> Result<SimOptions> {
    if let Some(m) = &args.integrator {
        o.method = m.parse::<Method>().map_err(|e| anyhow!(e))?;
        if o.method.is_explicit() {
            o.adaptive = None;
        }
    }
    if let Some(j) = &args.jacobian {
        o.jacobian = j.parse::<JacobianPolicy>().map_err(|e| anyhow!(e))?;
    }
    if let Some(h) = args.step {
        o.step = h;
        o.auto_step = None;
    }
    o.validate()
        .context("the command line's integrator options")?;
    Ok(o)
}

/// The simulation of a loaded model at t = 0; a model with stages starts as its chain does
/// (the stages' drives held, their force elements off), so that no stage's motion runs from
/// t = 0 outside the chain.
pub(crate) fn fresh_simulation(loaded: &LoadedModel) -> Result<mbs_core::Simulation, Failure> {
    let mut sim = input(loaded.simulation())?;
    if !loaded.stages.is_empty() {
        let plan = input(mbs_stages::compile_chain(
            loaded,
            &mbs_ballast::stages::kinds(),
        ))?;
        input(mbs_stages::chain::initial_schedule(&mut sim, &plan))?;
    }
    Ok(sim)
}

/// Refuses, before a run of `loaded` to `end_time` (s), a step that cannot advance the time
/// or, unless `--allow-unstable-step`, a fixed explicit step above the stable step, naming
/// where the step came from: `--step`, or the model file's line of the step or, for an
/// automatic step too small to run, of the element that makes it so.
pub(crate) fn check_step(
    sim: &mbs_core::Simulation,
    loaded: &LoadedModel,
    args: &IntegratorArgs,
    end_time: f64,
) -> Result<(), Failure> {
    sim.check_step(end_time, args.allow_unstable_step)
        .map_err(|e| {
            let hint = match e {
                mbs_core::CoreError::UnstableStep { .. } => {
                    "; lower it, use integrator.auto_step, or pass --allow-unstable-step"
                }
                _ => "",
            };
            let element = match (&e, sim.options().auto_step) {
                (
                    mbs_core::CoreError::TooManySteps {
                        cause: Some(cause), ..
                    },
                    Some(_),
                ) => cause.clone(),
                (_, Some(_)) => "integrator.auto_step".into(),
                (_, None) => "integrator.step".into(),
            };
            let source = match args.step {
                Some(_) => "--step".to_string(),
                None => loaded.locate(&element).to_string(),
            };
            Failure::Input(anyhow!("{source}: {e}{hint}"))
        })
}

/// The end time of a run: `--until`, else the options'.
pub(crate) fn end_time(until: Option<f64>, options: &SimOptions) -> f64 {
    until.unwrap_or(options.end_time)
}

/// Writes a summary as `summary.json` and `summary.txt` in `out`.
pub(crate) fn write_summary<T: serde::Serialize + std::fmt::Display>(
    out: &Path,
    summary: &T,
) -> Result<(), Failure> {
    input(mbs_io::write_json(&out.join("summary.json"), summary))?;
    let txt = out.join("summary.txt");
    input(
        mbs_io::write_atomic(&txt, summary.to_string().as_bytes())
            .map_err(|e| mbs_io::IoError::file("writing", &txt, e)),
    )
}

/// The recording the command line asks for (`--record-interval`, `--record-every`,
/// `--record-contacts`), into `out/record.xva`; `None` without one.
pub fn recording(args: &RecordArgs, out: &Path) -> Result<Option<Recording>, Failure> {
    let keys = RecordKeys {
        every: args.record_every,
        interval: args.record_interval,
        contacts: args.record_contacts,
    };
    if keys.every.is_none() && keys.interval.is_none() {
        if keys.contacts {
            return Err(Failure::Input(anyhow!(
                "--record-contacts: give --record-interval S or --record-every N too"
            )));
        }
        return Ok(None);
    }
    keys.check()
        .map_err(|m| Failure::Input(anyhow!("--record-interval/--record-every: {m}")))?;
    let source: Arc<dyn FrameSource> = Arc::new(MediumFrames);
    Ok(recording_in(out, Some(keys), Some(&source)))
}

/// With `on` (`--plots`), the plots of the series at `series` in `out/plots/`; the files
/// written.
pub fn plots(on: bool, series: &Path, out: &Path) -> Result<Vec<PathBuf>, Failure> {
    match on {
        true => input(mbs_io::plot_series_set(series, &out.join("plots"))),
        false => Ok(Vec::new()),
    }
}

/// The colouring the command line asks for: a preset (`--colour`, by force when none), or the
/// manual's three channels (`--red`, `--green`, `--blue`).
pub fn colouring(args: &ColourArgs) -> Result<Colouring, Failure> {
    let bad = |flag: &str, m: String| Failure::Input(anyhow!("{flag}: {m}"));
    if let (Some(r), Some(g), Some(b)) = (&args.red, &args.green, &args.blue) {
        let ch = |flag: &str, s: &str| s.parse::<Channel>().map_err(|m| bad(flag, m));
        return Ok(Colouring::Channels([
            ch("--red", r)?,
            ch("--green", g)?,
            ch("--blue", b)?,
        ]));
    }
    Colouring::preset(args.colour.as_deref().unwrap_or("force")).map_err(|m| bad("--colour", m))
}

/// The frames the command line asks for (`--increment`, `--from`, `--to`); an increment of 0
/// is refused.
pub fn frame_pick(args: &FrameArgs) -> Result<mbs_io::record::FramePick, Failure> {
    if args.increment == 0 {
        return Err(Failure::Input(anyhow!("--increment: give at least 1")));
    }
    Ok(mbs_io::record::FramePick {
        increment: args.increment,
        from: args.from,
        to: args.to,
    })
}
