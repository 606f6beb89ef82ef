//! `[integrator]`: method, step, Newton and adaptive-step options completed with the core's
//! defaults (or those a subsystem's section proposes, see [`super::sections`]) and checked by the core's
//! one validator ([`mbs_core::SimOptions::validate`]), whose error is located at the key.

use super::Compiler;
use crate::error::ModelError;
use crate::limits::{MAX_TIME, shown};
use crate::schema::IntegratorSection;
use crate::source::ElemPath;
use mbs_core::{AdaptiveOptions, NewtonOptions, SimOptions};

impl Compiler<'_> {
    // the file's options, completed and checked
    pub(super) fn sim_options(&self) -> Result<SimOptions, ModelError> {
        let d = SimOptions::default();
        let s: &IntegratorSection = &self.file.integrator;
        // a section's defaults (a granular medium runs explicit at half its stable step)
        let proposed = self.integrator_defaults();
        let method = s.method.unwrap_or(proposed.map_or(d.method, |p| p.method));
        let auto_step = match (s.auto_step, proposed) {
            (None, Some(p)) if method.is_explicit() && s.step.is_none() => p.auto_step,
            (given, _) => given,
        };
        let options = SimOptions {
            method,
            jacobian: s.jacobian.unwrap_or(d.jacobian),
            jacobian_update: s.jacobian_update.unwrap_or(d.jacobian_update),
            step: s.step.unwrap_or(d.step),
            auto_step,
            newton: NewtonOptions {
                tolerance: s.newton_tolerance.unwrap_or(d.newton.tolerance),
                max_iterations: s.newton_max_iterations.unwrap_or(d.newton.max_iterations),
                max_halvings: s.max_halvings.unwrap_or(d.newton.max_halvings),
            },
            adaptive: s.adaptive.as_ref().map(|a| AdaptiveOptions {
                tolerance: a.tolerance,
                min_step: a.min_step,
                max_step: a.max_step,
            }),
            end_time: s.end_time.unwrap_or(d.end_time),
        };
        options.validate().map_err(|e| {
            let mut p = ElemPath::root().key("integrator");
            for key in e.option().split('.') {
                p = p.key(key);
            }
            self.invalid(&p, e.to_string())
        })?;
        if options.end_time > MAX_TIME {
            return Err(self.invalid(
                &ElemPath::root().key("integrator").key("end_time"),
                format!(
                    "`end_time` must be at most {MAX_TIME:e} s, got {} s",
                    shown(options.end_time)
                ),
            ));
        }
        Ok(options)
    }
}
