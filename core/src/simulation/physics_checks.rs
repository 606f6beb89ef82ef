//! The physical checks of every accepted step, and the state they keep when one fails.
//!
//! Each subsystem measures its bodies after an attempt is accepted and before it is committed
//! ([`crate::Subsystem::check_physics`]). A step whose worst quantity reaches its limit is
//! refused with [`CoreError::Unphysical`], and the state is then the step's start:
//! - a finding about the new state (a speed, a position) leaves a start that passed every
//!   check one step earlier;
//! - a finding about the last force evaluation (contact depths) is about the new state under
//!   velocity Verlet and the implicit methods, which evaluate there, and the start then
//!   passed every check too. Symplectic Euler evaluates at the step's start, so it finds a
//!   state's contacts too deep only in the step after it; the state kept is then that start,
//!   whose positions and speeds passed and whose contacts are the first beyond the limit, by
//!   at most one step's growth. The message says so. (Going back one more step would need a
//!   copy of the whole medium before every step.)

use super::Simulation;
use crate::error::{CoreError, UnphysicalStep};
use crate::integrator::Method;
use crate::subsystem::{Coords, Sanity, Seen, StepContext, Unphysical};

impl Simulation {
    /// Switches the physical checks of every step on (the default) or off. Off, a diverging
    /// run goes on until a coordinate is no longer finite.
    pub fn set_physics_checks(&mut self, on: bool) {
        self.checks_physics = on;
    }

    /// Whether the physical checks run.
    pub fn physics_checks(&self) -> bool {
        self.checks_physics
    }

    // the checks of the accepted attempt in the workspace's (q, v), ending at t + h
    pub(crate) fn check_physics_of_step(&mut self, ctx: &StepContext) -> Result<(), CoreError> {
        if !self.checks_physics {
            return Ok(());
        }
        let mut worst: Option<(usize, Sanity)> = None;
        let ws = &self.ws;
        for (i, s) in self.subsystems.iter_mut().enumerate() {
            let r = ws.offsets[i + 1]..ws.offsets[i + 1] + ws.layout[i + 1];
            let x = Coords {
                q: &ws.q[r.clone()],
                v: &ws.v[r],
            };
            let sanity = s.check_physics(ctx, x, &self.main);
            if worst
                .as_ref()
                .is_none_or(|(_, w)| sanity.ratio() > w.ratio())
            {
                worst = Some((i, sanity));
            }
        }
        let Some((i, sanity)) = worst else {
            return Ok(());
        };
        let Some(found) = sanity.failure().cloned() else {
            return Ok(());
        };
        let kept = if found.seen == Seen::LastEvaluation
            && self.options.method == Method::SymplecticEuler
        {
            "; symplectic Euler measures a state's contacts in the step after it, so the state \
             kept is the first whose contacts are this deep (its positions and speeds passed)"
        } else {
            ""
        };
        Err(CoreError::Unphysical(Box::new(UnphysicalStep {
            subsystem: self.subsystems[i].name().to_string(),
            element: found.element.clone(),
            quantity: found.quantity.clone(),
            value: found.value,
            limit: found.limit,
            unit: unit(&found),
            t: self.state.t,
            cause: format!("{}{kept}", self.likely_cause(ctx.h, found.hint.as_deref())),
        })))
    }

    // what most likely makes a run diverge at step `h` (s)
    fn likely_cause(&self, h: f64, hint: Option<&str>) -> String {
        let stiffest = self
            .subsystems
            .iter()
            .find_map(|s| s.stiffest_element(self.options.method));
        let stable = self
            .stable_step()
            .filter(|_| self.options.method.is_explicit());
        let Some(stable) = stable else {
            // an implicit method has no stable step to blame
            return match (hint, stiffest) {
                (Some(hint), _) => format!("at the step {h:.3e} s, {hint}"),
                (None, Some(s)) => format!(
                    "at the step {h:.3e} s the energy comes from the model: a drive, a force \
                     element or a stiff input such as `{s}`"
                ),
                (None, None) => format!(
                    "at the step {h:.3e} s the energy comes from the model: a drive, a force \
                     element or a stiff input"
                ),
            };
        };
        if h > stable {
            return format!(
                "the step {h:.3e} s is {:.2}x the stable step {stable:.3e} s (the automatic step, \
                 `auto_step` in [integrator], keeps under it)",
                h / stable
            );
        }
        match hint {
            Some(hint) => format!(
                "the step {h:.3e} s is {:.2}x the stable step {stable:.3e} s, so {hint}",
                h / stable
            ),
            None => format!(
                "the step {h:.3e} s is {:.2}x the stable step {stable:.3e} s, so the energy \
                     comes from the model: a drive, a force element or a stiff input{}",
                h / stable,
                stiffest.map_or(String::new(), |s| format!(" such as `{s}`"))
            ),
        }
    }
}

// the unit as the message prints it: after the number, with a space
fn unit(u: &Unphysical) -> String {
    if u.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", u.unit)
    }
}
