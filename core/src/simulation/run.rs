//! The one run loop: steps to an end time, asking the observers after every accepted step
//! whether to go on.

use super::Simulation;
use crate::error::CoreError;
use crate::integrator::RunStats;
use crate::observer::{StepObserver, Stop};
use std::ops::ControlFlow;

/// Why a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// It reached its end time.
    EndTime,
    /// An observer's criterion was met, for this reason.
    Stopped(String),
}

/// What a run did and why it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Totals of the accepted steps of this run.
    pub stats: RunStats,
    /// Why it ended.
    pub ending: Ending,
}

impl Simulation {
    /// Steps until `t_end` (s) or until `observer` stops the run; `observer` sees every
    /// accepted step. The last step is shortened to end exactly at `t_end`, and a step that
    /// lands on `t_end` up to round-off is taken whole, so that a run split at a multiple of
    /// the step takes the same steps as an uninterrupted one. An observer's failure fails the
    /// run ([`CoreError::Observer`]); the state is then that of the step it saw.
    pub fn run_until(
        &mut self,
        t_end: f64,
        observer: &mut dyn StepObserver,
    ) -> Result<RunOutcome, CoreError> {
        let mut stats = RunStats::default();
        let eps = 1e-12 * t_end.abs().max(1.0);
        while self.state.t < t_end - eps {
            let remaining = t_end - self.state.t;
            let step = if remaining < self.planned_step() * (1.0 - 1e-9) {
                self.step_limited(remaining)?
            } else {
                self.step()?
            };
            stats.add(&step);
            match observer.after_step(self, &step) {
                ControlFlow::Continue(()) => {}
                ControlFlow::Break(Stop::Done(reason)) => {
                    return Ok(RunOutcome {
                        stats,
                        ending: Ending::Stopped(reason),
                    });
                }
                ControlFlow::Break(Stop::Failed(e)) => return Err(CoreError::Observer(e)),
            }
        }
        Ok(RunOutcome {
            stats,
            ending: Ending::EndTime,
        })
    }
}
