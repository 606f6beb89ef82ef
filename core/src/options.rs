//! The options of a run, kept apart from the model (MuJoCo keeps `mjOption` apart from
//! `mjModel` the same way): an integrator chosen on the command line changes the options and
//! never recompiles the model.
//!
//! [`SimOptions::validate`] is the one place where options are checked; the model loader, the
//! command line and [`crate::Simulation`] all call it.

use crate::assembly::JacobianPolicy;
use crate::integrator::Method;
use serde::{Deserialize, Serialize};

/// When the Newton matrix is rebuilt and refactorized.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JacobianUpdate {
    /// At every Newton iteration (full Newton).
    #[default]
    EveryIteration,
    /// Once per step, at the predictor (modified Newton).
    EveryStep,
}

/// Options of the Newton iterations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NewtonOptions {
    /// Convergence when every position correction is below `tolerance` times its dof's scale
    /// (dimensionless; relative to particle or body size).
    pub tolerance: f64,
    /// Iterations before the step is rejected.
    pub max_iterations: u32,
    /// Halvings of a rejected step before the run fails.
    pub max_halvings: u32,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-6,
            max_iterations: 12,
            max_halvings: 10,
        }
    }
}

/// Options of the adaptive step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveOptions {
    /// Tolerated local error, relative to each dof's scale (dimensionless).
    pub tolerance: f64,
    /// Smallest step (s).
    pub min_step: f64,
    /// Largest step (s).
    pub max_step: f64,
}

/// Integrator and step options of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimOptions {
    /// Method.
    pub method: Method,
    /// Jacobian of the implicit methods.
    pub jacobian: JacobianPolicy,
    /// When the Jacobian is rebuilt.
    pub jacobian_update: JacobianUpdate,
    /// Step (s). Ignored when `auto_step` is set and a subsystem reports its stiffest frequency.
    pub step: f64,
    /// For explicit methods: pick `h = auto_step * 2 / omega_max` from the stiffest contact.
    pub auto_step: Option<f64>,
    /// Newton options.
    pub newton: NewtonOptions,
    /// Adaptive step from a local error estimate (implicit methods).
    pub adaptive: Option<AdaptiveOptions>,
    /// End time of a run (s).
    pub end_time: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            method: Method::default(),
            jacobian: JacobianPolicy::default(),
            jacobian_update: JacobianUpdate::default(),
            step: 1e-3,
            auto_step: None,
            newton: NewtonOptions::default(),
            adaptive: None,
            end_time: 1.0,
        }
    }
}

/// Why options cannot run. Each variant names the option as the model file's
/// `[integrator]` section spells it ([`OptionsError::option`]) and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptionsError {
    /// A step, time or tolerance is zero, negative or not finite.
    #[error("`{key}` must be positive and finite, got {value}{unit}")]
    NotPositive {
        /// The option's path, e.g. `step` or `adaptive.min_step`.
        option: &'static str,
        /// Its last key, as the message names it.
        key: &'static str,
        /// The value given.
        value: f64,
        /// The value's unit as printed, e.g. `" s"`, or `""`.
        unit: &'static str,
    },
    /// The safety factor of the automatic step is outside `(0, 1]`.
    #[error("the automatic step's safety factor must be in (0, 1], got {value}")]
    AutoStep {
        /// The value given.
        value: f64,
    },
    /// No Newton iteration allowed.
    #[error("`newton_max_iterations` must be at least 1")]
    NoIterations,
    /// More halvings than a step can take before it is below any time's rounding.
    #[error(
        "`max_halvings` must be at most {MAX_HALVINGS} (a step halved {MAX_HALVINGS} times is below the rounding of any time), got {value}"
    )]
    TooManyHalvings {
        /// The value given.
        value: u32,
    },
    /// The adaptive step was asked of an explicit method.
    #[error(
        "the adaptive step needs an implicit method (implicit-euler, bdf2 or park), not {method}"
    )]
    AdaptiveNeedsImplicit {
        /// The explicit method's name.
        method: &'static str,
    },
    /// The adaptive step's bounds are crossed.
    #[error("`max_step` ({max} s) must not be below `min_step` ({min} s)")]
    AdaptiveBounds {
        /// Smallest step (s).
        min: f64,
        /// Largest step (s).
        max: f64,
    },
}

impl OptionsError {
    /// The option at fault, as a path in the `[integrator]` section (`adaptive.max_step`).
    pub fn option(&self) -> &'static str {
        match self {
            OptionsError::NotPositive { option, .. } => option,
            OptionsError::AutoStep { .. } => "auto_step",
            OptionsError::NoIterations => "newton_max_iterations",
            OptionsError::TooManyHalvings { .. } => "max_halvings",
            OptionsError::AdaptiveNeedsImplicit { .. } => "adaptive",
            OptionsError::AdaptiveBounds { .. } => "adaptive.max_step",
        }
    }
}

/// The most halvings of a failed step: 2^-60 of any step is below the rounding of the time.
pub const MAX_HALVINGS: u32 = 60;

impl SimOptions {
    /// Checks every option: steps, times and tolerances positive and finite, the safety
    /// factor in `(0, 1]`, at least one Newton iteration, an adaptive step only for implicit
    /// methods and with `min_step <= max_step`. The model loader, the command line and
    /// [`crate::Simulation`] all check options here.
    pub fn validate(&self) -> Result<(), OptionsError> {
        let positive = |option, key, value: f64, unit| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(OptionsError::NotPositive {
                    option,
                    key,
                    value,
                    unit,
                })
            }
        };
        positive("step", "step", self.step, " s")?;
        positive("end_time", "end_time", self.end_time, " s")?;
        positive(
            "newton_tolerance",
            "newton_tolerance",
            self.newton.tolerance,
            "",
        )?;
        if let Some(value) = self.auto_step
            && !(value > 0.0 && value <= 1.0)
        {
            return Err(OptionsError::AutoStep { value });
        }
        if self.newton.max_iterations == 0 {
            return Err(OptionsError::NoIterations);
        }
        if self.newton.max_halvings > MAX_HALVINGS {
            return Err(OptionsError::TooManyHalvings {
                value: self.newton.max_halvings,
            });
        }
        if let Some(ad) = self.adaptive {
            if self.method.is_explicit() {
                return Err(OptionsError::AdaptiveNeedsImplicit {
                    method: self.method.name(),
                });
            }
            positive("adaptive.tolerance", "tolerance", ad.tolerance, "")?;
            positive("adaptive.min_step", "min_step", ad.min_step, "")?;
            positive("adaptive.max_step", "max_step", ad.max_step, "")?;
            if ad.max_step < ad.min_step {
                return Err(OptionsError::AdaptiveBounds {
                    min: ad.min_step,
                    max: ad.max_step,
                });
            }
        }
        Ok(())
    }
}
