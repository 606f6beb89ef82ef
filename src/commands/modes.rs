//! `ballast modes`: the linear analysis of a checkpoint's state (or a model's initial state),
//! written as frequencies.csv, summary.json and .txt, and a picture per mode.

use super::{Failure, fresh_simulation, input, load, write_summary};
use crate::cli::{IntegratorArgs, ModesArgs};
use anyhow::{Context, anyhow};
use mbs_ballast::modal::{ModalReport, files, planned_vibrations, report};
use mbs_ballast::stages::kinds::solver_named;
use mbs_core::Simulation;
use mbs_core::analysis::modes::ModalOptions;
use mbs_io::checkpoint;
use mbs_models::LoadedModel;
use std::path::{Path, PathBuf};

/// The result of `ballast modes`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ModesSummary {
    /// Model name.
    pub model: String,
    /// What was analysed: the checkpoint or the model file.
    pub state: PathBuf,
    /// The analysis.
    pub report: ModalReport,
    /// Wall time of the command: loading, restoring, the analysis and the files (s).
    pub wall_seconds: f64,
    /// Peak resident memory of the process (bytes; 0 where the system does not say).
    pub peak_memory_bytes: u64,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl std::fmt::Display for ModesSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "model       {}", self.model)?;
        writeln!(f, "state       {}", self.state.display())?;
        write!(f, "{}", files::summary_text(&self.report))?;
        writeln!(
            f,
            "command     {:.3} s wall, peak memory {:.1} MB",
            self.wall_seconds,
            self.peak_memory_bytes as f64 / 1e6
        )?;
        for p in &self.files {
            writeln!(f, "wrote       {}", p.display())?;
        }
        Ok(())
    }
}

/// `ballast modes`.
pub fn modes(args: &ModesArgs) -> Result<ModesSummary, Failure> {
    let wall = std::time::Instant::now();
    let is_model = args.target.extension().is_some_and(|e| e == "toml");
    let model_path = match (&args.model, is_model) {
        (Some(m), _) => m.clone(),
        (None, true) => args.target.clone(),
        (None, false) => {
            return Err(Failure::Input(anyhow!(
                "{}: a checkpoint does not name its model: give it with --model MODEL",
                args.target.display()
            )));
        }
    };
    let integrator = IntegratorArgs {
        plugin_dirs: args.plugin_dirs.clone(),
        ..Default::default()
    };
    let loaded = input(load(&model_path, &integrator))?;
    let options = options(args)?;
    let vibrations = match args.vibration_frequency {
        Some(f) if f > 0.0 && f.is_finite() => vec![f],
        Some(f) => {
            return Err(Failure::Input(anyhow!(
                "--vibration-frequency {f}: the frequency must be positive (Hz)"
            )));
        }
        None => planned_vibrations(&loaded),
    };
    let mut sim = if is_model {
        fresh_simulation(&loaded)?
    } else {
        restored(&args.target, &loaded, &model_path)?
    };
    let r = input(report(&mut sim, &options, &vibrations))?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    let pictures = args.pictures.unwrap_or(4.min(args.count));
    let mut written = input(files::write(&r, &sim, &args.out, pictures, args.width))?;
    written.push(args.out.join("summary.json"));
    written.push(args.out.join("summary.txt"));
    let summary = ModesSummary {
        model: sim.model().name.clone(),
        state: args.target.clone(),
        report: r,
        wall_seconds: wall.elapsed().as_secs_f64(),
        peak_memory_bytes: crate::bench::peak_memory(),
        files: written,
    };
    write_summary(&args.out, &summary)?;
    Ok(summary)
}

// the analysis the command line asks for
fn options(args: &ModesArgs) -> Result<ModalOptions, Failure> {
    let solver = solver_named(&args.solver).ok_or_else(|| {
        Failure::Input(anyhow!(
            "--solver {}: expected auto, dense or sparse",
            args.solver
        ))
    })?;
    if args.count == 0 {
        return Err(Failure::Input(anyhow!(
            "--count: ask for at least one mode"
        )));
    }
    Ok(ModalOptions {
        count: args.count,
        solver,
        damped: args.damped,
        ..Default::default()
    })
}

// the simulation of a checkpoint under its model
fn restored(path: &Path, loaded: &LoadedModel, model_path: &Path) -> Result<Simulation, Failure> {
    restore_checkpoint(path, input(checkpoint::read(path))?, loaded, model_path)
}

/// The simulation of checkpoint `c`, read from `path`, under its model: refused when its
/// stamp names another model, or (an unstamped checkpoint) when its medium does not fit the
/// model's box.
pub(super) fn restore_checkpoint(
    path: &Path,
    c: checkpoint::Checkpoint,
    loaded: &LoadedModel,
    model_path: &Path,
) -> Result<Simulation, Failure> {
    let here = mbs_stages::model_stamp(loaded);
    if let Some(stamp) = c.model.as_ref().filter(|s| **s != here) {
        return Err(Failure::Input(anyhow!(
            "{} is a state of the model \"{}\" (fingerprint {:016x}), not of {} (\"{}\", fingerprint {:016x}){}",
            path.display(),
            stamp.name,
            stamp.fingerprint,
            model_path.display(),
            here.name,
            here.fingerprint,
            if stamp.name == here.name {
                ": the model file's values changed since the checkpoint was written"
            } else {
                ""
            }
        )));
    }
    let not_ours = || {
        format!(
            "{} is not a state of the model {}",
            path.display(),
            model_path.display()
        )
    };
    // a checkpoint written inside a stage runs under that stage's model
    let stage = c
        .stage
        .as_ref()
        .and_then(|r| loaded.stages.iter().position(|s| s.name == r.name));
    let sim = match stage {
        Some(k) => loaded.restore_at(k, c.state),
        None => loaded.restore(c.state),
    };
    let sim = input(sim.with_context(not_ours))?;
    input(mbs_ballast::modal::check_state_fits(&sim).with_context(not_ours))?;
    Ok(sim)
}
