//! Observers of accepted steps: recorders, statistics, progress, checkpoints and end
//! criteria. They read the simulation and steer the run: each returns [`Flow`], continue or
//! stop with a reason, and [`crate::Simulation::run_until`] is the one run loop that obeys
//! them. Observers never change the state.

use crate::integrator::StepStats;
use crate::simulation::Simulation;
use std::ops::ControlFlow;
use std::sync::Arc;

/// Why an observer stops a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Stop {
    /// A criterion was met (the medium is at rest, a force was reached): the run ends
    /// normally, with this reason.
    Done(String),
    /// The observer failed (a checkpoint could not be written): the run fails with this
    /// error.
    Failed(ObserverError),
}

impl Stop {
    /// A failure from any error, keeping its chain of sources.
    pub fn failed(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        Stop::Failed(ObserverError(Arc::new(e)))
    }
}

/// What an observer says after a step: go on, or stop with a [`Stop`].
pub type Flow = ControlFlow<Stop>;

/// An observer's error, shared so that [`crate::CoreError`] stays `Clone`; its display and
/// sources are those of the error it wraps.
#[derive(Debug, Clone)]
pub struct ObserverError(pub Arc<dyn std::error::Error + Send + Sync>);

impl std::fmt::Display for ObserverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for ObserverError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

impl PartialEq for ObserverError {
    fn eq(&self, other: &Self) -> bool {
        self.0.to_string() == other.0.to_string()
    }
}

/// An observer of accepted steps. `()` observes nothing; a closure
/// `FnMut(&Simulation, &StepStats) -> Flow` is an observer; a pair `(a, b)` calls both, in
/// order, and stops when either stops (a failure before a criterion, the first criterion
/// otherwise).
pub trait StepObserver {
    /// Called after each accepted step.
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow;
}

impl StepObserver for () {
    fn after_step(&mut self, _: &Simulation, _: &StepStats) -> Flow {
        ControlFlow::Continue(())
    }
}

impl<F: FnMut(&Simulation, &StepStats) -> Flow> StepObserver for F {
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        self(sim, stats)
    }
}

impl<A: StepObserver, B: StepObserver> StepObserver for (A, B) {
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        let a = self.0.after_step(sim, stats);
        let b = self.1.after_step(sim, stats);
        match (a, b) {
            (ControlFlow::Break(Stop::Failed(e)), _) | (_, ControlFlow::Break(Stop::Failed(e))) => {
                ControlFlow::Break(Stop::Failed(e))
            }
            (ControlFlow::Break(s), _) | (_, ControlFlow::Break(s)) => ControlFlow::Break(s),
            _ => ControlFlow::Continue(()),
        }
    }
}

impl StepObserver for &mut dyn StepObserver {
    fn after_step(&mut self, sim: &Simulation, stats: &StepStats) -> Flow {
        (**self).after_step(sim, stats)
    }
}
