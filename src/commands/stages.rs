//! `ballast stages`: the chain of a model's `[[stages]]`, each stage in `DIR/NN-name/`.

use super::{Failure, check_step, colouring, input, load, stage_failure, write_summary};
use crate::cli::StagesArgs;
use crate::progress::Progress;
use mbs_ballast::Ballast;
use mbs_ballast::record::still_png;
use mbs_io::record::AreaRecord;
use mbs_io::record::colour::Colouring;
use mbs_models::LoadedModel;
use mbs_stages::chain::{ChainConfig, ChainHooks, ChainProgress, ChainReport};
use mbs_stages::{ChainPlan, StageError, compile_chain, run_chain};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The result of `ballast stages`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StagesSummary {
    /// The chain's report: each stage run, and those skipped as done.
    pub report: ChainReport,
    /// Wall time of this invocation (s).
    pub wall_seconds: f64,
    /// The chain's directory.
    pub out: PathBuf,
}

impl std::fmt::Display for StagesSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "model       {}", self.report.model)?;
        for note in &self.report.forced {
            writeln!(f, "forced      {note}")?;
        }
        for s in &self.report.skipped {
            writeln!(f, "skipped     {s} (done)")?;
        }
        for s in &self.report.stages {
            writeln!(f)?;
            write!(f, "{s}")?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "chain       {} stages in {:.3} s wall; results in {}",
            self.report.stages.len(),
            self.wall_seconds,
            self.out.display()
        )
    }
}

/// How the pictures of a chain's stages are drawn.
#[derive(Clone, Copy, Debug)]
pub struct Pictures {
    /// The width of each stage's `final.png` (pixels).
    pub width: u32,
    /// The particles' colours.
    pub colours: Colouring,
    /// Whether the occupied area and the porosity windows are marked.
    pub mark_areas: bool,
}

impl Default for Pictures {
    fn default() -> Self {
        Pictures {
            width: 1200,
            colours: Colouring::Ramp(mbs_io::record::colour::Source::Force),
            mark_areas: true,
        }
    }
}

/// Runs `plan`, the chain of `loaded`, as `cfg` says, with a picture of the medium and the
/// plots of the series at each stage's end and (unless `quiet`) a progress bar per stage;
/// `observe` sees every step's progress too.
pub fn run_chain_with_pictures(
    loaded: &LoadedModel,
    plan: &ChainPlan,
    cfg: &ChainConfig,
    pictures: &Pictures,
    quiet: bool,
    mut observe: Option<&mut dyn FnMut(&ChainProgress<'_>)>,
) -> Result<ChainReport, StageError> {
    let p = *pictures;
    let picture = move |sim: &mbs_core::Simulation,
                        stage: &str,
                        areas: &[AreaRecord]|
          -> Result<Option<Vec<u8>>, String> {
        match sim.find::<Ballast>() {
            Some(_) => still_png(sim, stage, areas, &p.colours, p.width, p.mark_areas)
                .map(Some)
                .map_err(|e| e.to_string()),
            None => Ok(None),
        }
    };
    let plots = |series: &Path, dir: &Path| -> Result<Vec<PathBuf>, String> {
        mbs_io::plot_series_set(series, dir).map_err(|e| e.to_string())
    };
    let mut bar: Option<(String, Progress)> = None;
    let mut progress = |p: &ChainProgress<'_>| {
        let label = format!("{}/{} {}", p.index + 1, p.count, p.stage);
        if bar.as_ref().is_none_or(|(l, _)| *l != label) {
            if let Some((_, b)) = &bar {
                b.finish();
            }
            bar = Some((label.clone(), Progress::new(&label, p.start, p.end, quiet)));
        }
        if let Some((_, b)) = &mut bar {
            b.update(p.t);
        }
        if let Some(o) = observe.as_mut() {
            o(p);
        }
    };
    let mut hooks = ChainHooks {
        frames: Some(std::sync::Arc::new(mbs_ballast::record::MediumFrames)),
        picture: &picture,
        progress: &mut progress,
        plots: &plots,
    };
    let report = run_chain(loaded, plan, cfg, &mut hooks);
    if let Some((_, b)) = &bar {
        b.finish();
    }
    report
}

/// Runs the chain of `args.model` into `args.out`.
pub fn stages(args: &StagesArgs, quiet: bool) -> Result<StagesSummary, Failure> {
    let loaded = input(load(&args.model, &args.integrator))?;
    let plan = input(compile_chain(&loaded, &mbs_ballast::stages::kinds()))?;
    // the chain's step, checked on the model's simulation at its start, to the chain's end
    let chain_end: f64 = plan.stages.iter().map(|s| s.duration).sum();
    check_step(
        &input(loaded.simulation())?,
        &loaded,
        &args.integrator,
        chain_end,
    )?;
    let cfg = ChainConfig {
        out: args.out.clone(),
        from: args.from.clone(),
        only: args.only.clone(),
        resume: args.resume,
        checkpoint_every: args.checkpoint_every,
        force_model_change: args.force_model_change,
    };
    let pictures = Pictures {
        width: args.picture_width,
        colours: colouring(&args.colours)?,
        mark_areas: !args.colours.no_areas,
    };
    let start = Instant::now();
    let report = run_chain_with_pictures(&loaded, &plan, &cfg, &pictures, quiet, None);
    let report = report.map_err(stage_failure)?;
    let summary = StagesSummary {
        report,
        wall_seconds: start.elapsed().as_secs_f64(),
        out: args.out.clone(),
    };
    write_summary(&args.out, &summary)?;
    Ok(summary)
}
