//! What a stage is to the runner.

use crate::error::StageError;
use mbs_core::{Flow, Simulation, StepStats};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// A stage of a study: filling, compaction, loading, or plain integration.
pub trait Stage {
    /// The kind, as a checkpoint's stage record names it (`fill`).
    fn kind(&self) -> &'static str;

    /// The columns of the time series after `t_s` and `step`, units in the names
    /// (`kinetic_energy_J`).
    fn columns(&self, sim: &Simulation) -> Vec<String>;

    /// Appends the values of [`Stage::columns`] at the current state.
    fn row(&self, sim: &Simulation, out: &mut Vec<f64>);

    /// Called after every accepted step, before it is recorded: the stage's end criterion,
    /// which may stop the run with a reason. It may update the stage's own record.
    fn after_step(&mut self, _sim: &Simulation, _stats: &StepStats) -> Flow {
        ControlFlow::Continue(())
    }

    /// What the stage keeps in a checkpoint (its criterion's progress), in its own format.
    fn save(&self) -> Vec<u8> {
        Vec::new()
    }

    /// Takes back what [`Stage::save`] kept.
    fn restore(&mut self, _payload: &[u8]) -> Result<(), StageError> {
        Ok(())
    }

    /// What the stage found, for its summary: a JSON object whose keys carry their units
    /// (`shrinkage`, `top_level_m`); `Null` when it reports nothing of its own.
    fn results(&self, _sim: &Simulation) -> serde_json::Value {
        serde_json::Value::Null
    }

    /// Writes the stage's own files into `dir` at its end (a force-displacement table) and
    /// returns their paths.
    fn write_files(&self, _sim: &Simulation, _dir: &Path) -> Result<Vec<PathBuf>, StageError> {
        Ok(Vec::new())
    }
}
