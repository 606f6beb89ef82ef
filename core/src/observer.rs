//! Read-only hooks called after every accepted step.

use crate::integrate::StepStats;
use crate::simulation::Simulation;

/// An observer of accepted steps: recorders, statistics, progress, checkpoints. Observers only
/// read; `impl StepObserver for ()` observes nothing.
pub trait StepObserver {
    /// Called after each accepted step. An error stops the run and is reported.
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Result<(), String>;
}

impl StepObserver for () {
    fn after_step(&mut self, _: &Simulation, _: &StepStats) -> Result<(), String> {
        Ok(())
    }
}

impl<F: FnMut(&Simulation, &StepStats) -> Result<(), String>> StepObserver for F {
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Result<(), String> {
        self(sim, stats)
    }
}
