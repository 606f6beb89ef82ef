//! `ballast run`: plain integration to the end time, with a time series of the recorded dofs
//! and energies, a summary and the final state.

use super::{
    Failure, check_step, end_time, fresh_simulation, input, load, plots, recording, stage_failure,
    write_summary,
};
use crate::cli::RunArgs;
use crate::progress::Progress;
use mbs_core::RunStats;
use mbs_stages::{PlainRun, StageConfig, run_stage};
use std::path::PathBuf;
use std::time::Instant;

/// The result of `ballast run`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunSummary {
    /// Model name.
    pub model: String,
    /// Method.
    pub method: String,
    /// Jacobian policy.
    pub jacobian: String,
    /// Final model time (s).
    pub time: f64,
    /// Integrator totals.
    pub run: RunStats,
    /// Mean Newton iterations per step.
    pub newton_iterations_per_step: f64,
    /// Wall time (s).
    pub wall_seconds: f64,
    /// Kinetic energy at the end (J).
    pub kinetic_energy: f64,
    /// Potential energy of the force elements at the end (J).
    pub potential_energy: f64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let r = &self.run;
        writeln!(f, "model      {}", self.model)?;
        writeln!(f, "method     {} (jacobian {})", self.method, self.jacobian)?;
        writeln!(
            f,
            "time       {:.6} s in {:.3} s of wall time",
            self.time, self.wall_seconds
        )?;
        writeln!(
            f,
            "steps      {} accepted, {} rejected, step {:.3e} .. {:.3e} s",
            r.steps, r.rejected, r.min_step, r.max_step
        )?;
        writeln!(
            f,
            "newton     {:.2} iterations per step, {} Jacobian updates, {} force evaluations",
            self.newton_iterations_per_step, r.jacobian_updates, r.evaluations
        )?;
        writeln!(
            f,
            "energy     kinetic {:.6e} J, potential {:.6e} J",
            self.kinetic_energy, self.potential_energy
        )?;
        for p in &self.files {
            writeln!(f, "wrote      {}", p.display())?;
        }
        Ok(())
    }
}

/// `ballast run`: writes `series.csv`, `summary.json`, `summary.txt` and the final state
/// `state.mbs` (a checkpoint) into the output directory; with `--record-*` a recording
/// `record.xva`, with `--plots` the series' plots in `plots/`.
pub fn run(args: &RunArgs, quiet: bool) -> Result<RunSummary, Failure> {
    let loaded = input(load(&args.model, &args.integrator))?;
    let mut sim = fresh_simulation(&loaded)?;
    let until = end_time(args.until, &loaded.options);
    check_step(&sim, &args.model, &args.integrator, until)?;
    let cfg = StageConfig {
        name: "run".into(),
        out_dir: args.out.clone(),
        series_file: "series.csv".into(),
        checkpoint_file: "state.mbs".into(),
        end_time: end_time(args.until, &loaded.options),
        series_every: loaded.output.every,
        checkpoint_every: None,
        model: Some(mbs_stages::model_stamp(&loaded)),
        record: recording(&args.record, &args.out)?,
    };
    let mut stage = PlainRun {
        dofs: loaded.output.dofs.clone(),
        energy: loaded.output.energy,
    };
    let mut progress = Progress::new("run", 0.0, cfg.end_time, quiet);
    let start = Instant::now();
    let run = run_stage(&mut sim, &mut stage, &cfg, None, &mut |t| {
        progress.update(t)
    });
    progress.finish();
    let run = run.map_err(stage_failure)?;
    let o = sim.options();
    let summary = RunSummary {
        model: loaded.model.name.clone(),
        method: o.method.name().into(),
        jacobian: o.jacobian.name().into(),
        time: sim.time(),
        newton_iterations_per_step: run.outcome.stats.iterations_per_step(),
        run: run.outcome.stats,
        wall_seconds: start.elapsed().as_secs_f64(),
        kinetic_energy: sim.kinetic_energy(),
        potential_energy: sim.potential_energy(),
        files: [run.series.clone(), run.checkpoint]
            .into_iter()
            .chain(run.recording)
            .chain([args.out.join("summary.json"), args.out.join("summary.txt")])
            .chain(plots(args.plots, &run.series, &args.out)?)
            .collect(),
    };
    write_summary(&args.out, &summary)?;
    Ok(summary)
}
