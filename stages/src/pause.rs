//! A stage paused at a time: `--until T` of a command that a `--resume` may continue.
//!
//! An end time shortens the last step to land on it, which changes the trajectory: a run to
//! `T` resumed to `T2` would not be the run to `T2`. A pause instead stops after the first
//! whole step that reaches `T`, so its checkpoint lies on the uninterrupted trajectory and a
//! resumed run continues it bit for bit. Everything else is the wrapped stage's.

use crate::error::StageError;
use crate::stage::Stage;
use mbs_core::{Flow, Simulation, StepStats, Stop};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// `inner`, stopped after the first step that reaches `at` (s) unless it ends first.
pub struct PausedAt<'a> {
    /// The stage that runs.
    pub inner: &'a mut dyn Stage,
    /// The model time to pause at (s).
    pub at: f64,
}

impl Stage for PausedAt<'_> {
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        self.inner.columns(sim)
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        self.inner.row(sim, out)
    }

    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        match self.inner.after_step(sim, stats) {
            // a step that lands on `at` up to round-off reaches it, as at an end time
            ControlFlow::Continue(()) if sim.time() >= self.at - 1e-12 * self.at.abs().max(1.0) => {
                ControlFlow::Break(Stop::Done(format!(
                    "paused at t = {:.6} s, the first step at or after {} s",
                    sim.time(),
                    self.at
                )))
            }
            flow => flow,
        }
    }

    fn next_edit(&self, sim: &Simulation) -> Option<f64> {
        self.inner.next_edit(sim)
    }

    fn edit(&mut self, sim: &mut Simulation) -> Result<(), StageError> {
        self.inner.edit(sim)
    }

    fn finish(&mut self, sim: &mut Simulation) -> Result<(), StageError> {
        self.inner.finish(sim)
    }

    fn save(&self) -> Vec<u8> {
        self.inner.save()
    }

    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        self.inner.restore(payload)
    }

    fn results(&self, sim: &Simulation) -> serde_json::Value {
        self.inner.results(sim)
    }

    fn write_files(&self, sim: &Simulation, dir: &Path) -> Result<Vec<PathBuf>, StageError> {
        self.inner.write_files(sim, dir)
    }

    fn areas(&self, sim: &Simulation) -> Vec<mbs_io::record::AreaRecord> {
        self.inner.areas(sim)
    }
}
