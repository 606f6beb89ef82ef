//! One accepted step: attempts by the chosen method, halving on failure, the growth of the
//! step back to the nominal one, and the adaptive controller's next step.

use crate::error::CoreError;
use crate::integrator::StepStats;
use crate::simulation::Simulation;

/// Why an attempt at a step failed (the step is then halved).
pub(crate) enum Attempt {
    Accepted { a: Vec<f64>, stats: StepStats },
    Rejected { reason: String, stats: StepStats },
}

impl Simulation {
    /// Advances by one accepted step. On error the time, the coordinates and the integrator
    /// history are the last good ones; a subsystem may have refreshed parts of its own state
    /// that change no later result (the Ballast subsystem's broad-phase boxes, which a failed
    /// attempt may have moved to where the particles were going).
    pub fn step(&mut self) -> Result<StepStats, CoreError> {
        self.step_limited(f64::INFINITY)
    }

    /// The step the next attempt will try (s): the current one, bounded by the nominal step
    /// or by the adaptive step's largest.
    pub fn planned_step(&self) -> f64 {
        self.planned_from(self.nominal_step())
    }

    // the planned step for a nominal step already known
    fn planned_from(&self, nominal: f64) -> f64 {
        match self.options.adaptive {
            Some(ad) => self.state.h.min(ad.max_step),
            None => self.state.h.min(nominal),
        }
    }

    /// Advances by one accepted step of at most `h_max` (s).
    pub fn step_limited(&mut self, h_max: f64) -> Result<StepStats, CoreError> {
        self.setup();
        let method = self.options.method;
        let nominal = self.nominal_step();
        let planned = self.planned_from(nominal);
        let limited = h_max < planned;
        let mut h = planned.min(h_max);
        if !(h > 0.0) {
            return Err(CoreError::StepNotPositive { t: self.state.t, h });
        }
        let mut total = StepStats::default();
        let mut halvings = 0;
        loop {
            let attempt = if method.is_explicit() {
                self.explicit_attempt(method, h)?
            } else {
                self.implicit_attempt(h)?
            };
            match attempt {
                Attempt::Accepted { a, stats } => {
                    total.newton_iterations = stats.newton_iterations;
                    total.jacobian_updates += stats.jacobian_updates;
                    total.evaluations += stats.evaluations;
                    total.rejected = halvings;
                    total.h = h;
                    let next_h = if limited && halvings == 0 {
                        // a step shortened to reach an end time leaves the plan unchanged
                        planned
                    } else {
                        self.next_step_size(h, halvings > 0, nominal)
                    };
                    self.accept(h, a)?;
                    self.state.h = next_h;
                    self.state.stats.add(&total);
                    return Ok(total);
                }
                Attempt::Rejected { reason, stats } => {
                    total.jacobian_updates += stats.jacobian_updates;
                    total.evaluations += stats.evaluations;
                    halvings += 1;
                    if halvings > self.options.newton.max_halvings {
                        return Err(CoreError::StepFailed {
                            t: self.state.t,
                            h,
                            halvings: halvings - 1,
                            reason,
                        });
                    }
                    h *= 0.5;
                }
            }
        }
    }

    // the step after an accepted one: grow back towards the nominal step after halvings, or
    // follow the adaptive controller (which has already set ws.q)
    pub(crate) fn next_step_size(&mut self, h: f64, halved: bool, nominal: f64) -> f64 {
        if self.options.adaptive.is_some() {
            return self.ws.adaptive_next.take().unwrap_or(h);
        }
        let hist = &mut self.state.history;
        if halved {
            hist.good_steps = 0;
            return h;
        }
        if h < nominal {
            hist.good_steps += 1;
            if hist.good_steps >= 4 {
                hist.good_steps = 0;
                return (2.0 * h).min(nominal);
            }
            return h;
        }
        nominal
    }
}
