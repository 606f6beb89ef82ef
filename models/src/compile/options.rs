//! `[integrator]`: method, step, Newton and adaptive-step options checked and completed with
//! the core's defaults (or those of a granular medium, see [`super::ballast`]).

use super::Compiler;
use super::ballast::GRANULAR_AUTO_STEP;
use crate::error::ModelError;
use crate::schema::{AdaptiveSection, IntegratorSection};
use crate::source::ElemPath;
use mbs_core::integrate::{AdaptiveOptions, NewtonOptions};
use mbs_core::{Method, SimOptions};

impl Compiler<'_> {
    // the options of the load, else those of the file
    pub(super) fn sim_options(&self) -> Result<SimOptions, ModelError> {
        if let Some(o) = self.options.options {
            return Ok(o);
        }
        let d = SimOptions::default();
        let s: &IntegratorSection = &self.file.integrator;
        let p = ElemPath::root().key("integrator");
        let positive = |v: Option<f64>, key: &str, unit: &str, default: f64| match v {
            None => Ok(default),
            Some(x) if x.is_finite() && x > 0.0 => Ok(x),
            Some(x) => Err(self.invalid(
                &p.clone().key(key),
                format!("`{key}` must be positive and finite, got {x}{unit}"),
            )),
        };
        let granular = self.granular();
        let method = s.method.unwrap_or(if granular {
            Method::VelocityVerlet
        } else {
            d.method
        });
        let step = positive(s.step, "step", " s", d.step)?;
        let end_time = positive(s.end_time, "end_time", " s", d.end_time)?;
        let tolerance = positive(
            s.newton_tolerance,
            "newton_tolerance",
            "",
            d.newton.tolerance,
        )?;
        let auto_step = match s.auto_step {
            Some(f) if !(f > 0.0 && f <= 1.0) => {
                return Err(self.invalid(
                    &p.clone().key("auto_step"),
                    format!("the automatic step's safety factor must be in (0, 1], got {f}"),
                ));
            }
            None if granular && method.is_explicit() && s.step.is_none() => {
                Some(GRANULAR_AUTO_STEP)
            }
            other => other,
        };
        let max_iterations = s.newton_max_iterations.unwrap_or(d.newton.max_iterations);
        if max_iterations == 0 {
            return Err(self.invalid(
                &p.clone().key("newton_max_iterations"),
                "`newton_max_iterations` must be at least 1",
            ));
        }
        let adaptive = match &s.adaptive {
            None => None,
            Some(a) => Some(self.adaptive(a, method, &p.clone().key("adaptive"))?),
        };
        Ok(SimOptions {
            method,
            jacobian: s.jacobian.unwrap_or(d.jacobian),
            jacobian_update: s.jacobian_update.unwrap_or(d.jacobian_update),
            step,
            auto_step,
            newton: NewtonOptions {
                tolerance,
                max_iterations,
                max_halvings: s.max_halvings.unwrap_or(d.newton.max_halvings),
            },
            adaptive,
            end_time,
        })
    }

    // `[integrator.adaptive]`, at `ap`: positive bounds for an implicit method
    fn adaptive(
        &self,
        a: &AdaptiveSection,
        method: Method,
        ap: &ElemPath,
    ) -> Result<AdaptiveOptions, ModelError> {
        if method.is_explicit() {
            return Err(self.invalid(
                ap,
                format!(
                    "the adaptive step needs an implicit method (implicit-euler, bdf2 or park), not {}",
                    method.name()
                ),
            ));
        }
        for (key, v) in [
            ("tolerance", a.tolerance),
            ("min_step", a.min_step),
            ("max_step", a.max_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(self.invalid(
                    &ap.clone().key(key),
                    format!("`{key}` must be positive and finite, got {v}"),
                ));
            }
        }
        if a.max_step < a.min_step {
            return Err(self.invalid(
                &ap.clone().key("max_step"),
                format!(
                    "`max_step` ({} s) must not be below `min_step` ({} s)",
                    a.max_step, a.min_step
                ),
            ));
        }
        Ok(AdaptiveOptions {
            tolerance: a.tolerance,
            min_step: a.min_step,
            max_step: a.max_step,
        })
    }
}
