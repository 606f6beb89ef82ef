//! `ballast run`: plain integration to the end time, with a time series of the recorded dofs
//! and energies, a summary and the final state.

use super::{
    Failure, check_step, end_time, fresh_simulation, input, load, plots, recording, stage_failure,
    write_summary,
};
use crate::cli::RunArgs;
use crate::progress::Progress;
use mbs_core::{DofKind, RunStats, Simulation};
use mbs_stages::{PlainRun, StageConfig, run_stage};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// A main-system dof at the end of a run.
#[derive(Debug, Clone, serde::Serialize)]
pub struct DofEnd {
    /// Its value (m or rad, as `unit` says).
    pub value: f64,
    /// Its rate (m/s or rad/s).
    pub rate: f64,
    /// The unit of the value: `m` for a translation, `rad` for a rotation.
    pub unit: &'static str,
}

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
    /// Potential energy at the end (J): the force elements', and a medium's (its particles'
    /// weight and its contacts' springs).
    pub potential_energy: f64,
    /// Their sum at the end (J): what the run kept of the model's energy.
    pub total_energy: f64,
    /// Every main-system dof at the end, by name.
    pub dofs: BTreeMap<String, DofEnd>,
    /// What the run found of the model's medium, when it has one: top level (m), shrinkage
    /// and porosity at the start and the end, particles, loaded contacts, coordination, the
    /// particles' kinetic energy (J) and largest speed (m/s).
    #[serde(skip_serializing_if = "serde_json::Value::is_null")]
    pub medium: serde_json::Value,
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
            "energy     kinetic {:.6e} J, potential {:.6e} J, total {:.6e} J",
            self.kinetic_energy, self.potential_energy, self.total_energy
        )?;
        for (name, d) in &self.dofs {
            writeln!(
                f,
                "dof        {name} = {:.6e} {u}, rate {:.6e} {u}/s",
                d.value,
                d.rate,
                u = d.unit
            )?;
        }
        if let serde_json::Value::Object(m) = &self.medium {
            for (k, v) in m {
                match v.as_f64() {
                    Some(x) if v.is_f64() => writeln!(f, "medium     {k:<20} {x:.6e}")?,
                    _ => writeln!(f, "medium     {k:<20} {v}")?,
                }
            }
        }
        for p in &self.files {
            writeln!(f, "wrote      {}", p.display())?;
        }
        Ok(())
    }
}

// every main-system dof's value and rate now
fn dof_ends(sim: &Simulation) -> BTreeMap<String, DofEnd> {
    let s = sim.state();
    sim.model()
        .dofs
        .iter()
        .enumerate()
        .map(|(i, d)| {
            let unit = match d.kind {
                DofKind::Translation => "m",
                DofKind::Rotation => "rad",
            };
            let end = DofEnd {
                value: s.q[i],
                rate: s.v[i],
                unit,
            };
            (d.name.clone(), end)
        })
        .collect()
}

/// `ballast run`: writes `series.csv`, `summary.json`, `summary.txt` and the final state
/// `state.mbs` (a checkpoint) into the output directory; with `--record-*` a recording
/// `record.xva`, with `--plots` the series' plots in `plots/`. A model with a medium records
/// the medium's series and its energies besides the dofs
/// ([`mbs_ballast::stages::MediumRun`]).
pub fn run(args: &RunArgs, quiet: bool) -> Result<RunSummary, Failure> {
    let loaded = input(load(&args.model, &args.integrator))?;
    let mut sim = fresh_simulation(&loaded)?;
    let until = end_time(args.until, &loaded.options);
    check_step(&sim, &loaded, &args.integrator, until)?;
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
    let mut stage = mbs_ballast::stages::plain_run(
        &sim,
        PlainRun {
            dofs: loaded.output.dofs.clone(),
            energy: loaded.output.energy,
        },
    );
    let mut progress = Progress::new("run", 0.0, cfg.end_time, quiet);
    let start = Instant::now();
    let run = run_stage(&mut sim, stage.as_mut(), &cfg, None, &mut |t| {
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
        total_energy: sim.kinetic_energy() + sim.potential_energy(),
        dofs: dof_ends(&sim),
        medium: stage.results(&sim),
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
