//! Errors of the core.

use crate::observer::ObserverError;
use crate::options::OptionsError;

/// What can go wrong while building or running a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A coordinate became NaN or infinite.
    #[error("at t = {t:.6e} s the {what} of {dof} in subsystem \"{subsystem}\" is not finite")]
    NonFinite {
        /// Subsystem name.
        subsystem: String,
        /// Description of the coordinate.
        dof: String,
        /// "position" or "velocity".
        what: &'static str,
        /// Time (s).
        t: f64,
    },
    /// An accepted step failed a physical check ([`crate::Subsystem::check_physics`]): the
    /// run is diverging, and the state is the step's start.
    #[error("{0}")]
    Unphysical(Box<UnphysicalStep>),
    /// Newton did not converge even after halving the step the allowed number of times.
    #[error(
        "the step at t = {t:.6e} s failed to converge after {halvings} halvings (last step {h:.3e} s): {reason}"
    )]
    StepFailed {
        /// Time at the start of the step (s).
        t: f64,
        /// Last step size tried (s).
        h: f64,
        /// Halvings done.
        halvings: u32,
        /// Why the last attempt failed.
        reason: String,
    },
    /// The step to take is zero, negative or NaN.
    #[error("at t = {t:.6e} s the step to take is not positive ({h} s)")]
    StepNotPositive {
        /// Time (s).
        t: f64,
        /// The step (s).
        h: f64,
    },
    /// A fixed explicit step above the stable step of the stiffest element.
    #[error(
        "the step {step:.3e} s is {:.2}x the explicit stable step {stable:.3e} s of the stiffest contact: such a step diverges or never comes to rest",
        step / stable
    )]
    UnstableStep {
        /// The chosen step (s).
        step: f64,
        /// The stable step (s): 2 / the largest natural frequency.
        stable: f64,
    },
    /// A step so small that adding it to the time changes nothing.
    #[error("the step {step:e} s does not advance the time {t} s (it is below its rounding)")]
    StepTooSmall {
        /// The step (s).
        step: f64,
        /// The time it fails to advance (s).
        t: f64,
    },
    /// A step so small that the run would take more steps than any machine does.
    #[error(
        "the step {step:.3e} s would take {steps:.2e} steps to reach {end} s, more than {max:.0e}{}",
        cause.as_ref().map_or(String::new(), |c| format!(": the stiffest element is {c}"))
    )]
    TooManySteps {
        /// The step (s).
        step: f64,
        /// The steps the run would take.
        steps: f64,
        /// The end time (s).
        end: f64,
        /// The most steps a run may take.
        max: f64,
        /// The model input that sets the step, when known.
        cause: Option<String>,
    },
    /// A Newton matrix block is singular.
    #[error("singular Newton matrix in the block starting at dof {dof}")]
    SingularJacobian {
        /// First global dof of the block.
        dof: usize,
    },
    /// The main system's mass matrix is singular at the current configuration.
    #[error("the mass matrix of the main system is singular at t = {t:.6e} s")]
    SingularMass {
        /// Time (s).
        t: f64,
    },
    /// The sparse solver failed.
    #[error("sparse linear solver: {0}")]
    Linear(String),
    /// A force element failed.
    #[error("force element \"{element}\": {message}")]
    Force {
        /// Element name.
        element: String,
        /// What it said.
        message: String,
    },
    /// A subsystem failed.
    #[error("subsystem \"{subsystem}\": {message}")]
    Subsystem {
        /// Subsystem name.
        subsystem: String,
        /// What it said.
        message: String,
    },
    /// A saved state does not fit the model.
    #[error("cannot restore the state: {0}")]
    Restore(String),
    /// An observer failed and stopped the run.
    #[error("an observer failed")]
    Observer(#[source] ObserverError),
    /// Bad options.
    #[error("invalid option `{}`", .0.option())]
    Options(#[from] OptionsError),
    /// A schedule edit names a drive or force element the model does not have, or a
    /// schedule does not fit the model.
    #[error("schedule: {0}")]
    Schedule(String),
    /// A handle of another simulation.
    #[error("the handle names subsystem {index}, which is not a {type_name} in this simulation")]
    Handle {
        /// The handle's index.
        index: usize,
        /// The type it names.
        type_name: &'static str,
    },
}

/// A step refused by a physical check: which body, what, how far beyond the limit, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct UnphysicalStep {
    /// Subsystem name.
    pub subsystem: String,
    /// The body.
    pub element: String,
    /// What was measured.
    pub quantity: String,
    /// Its value (in `unit`).
    pub value: f64,
    /// The limit (in `unit`).
    pub limit: f64,
    /// Unit, with a leading space, or empty.
    pub unit: String,
    /// Time of the step's start, the state kept (s).
    pub t: f64,
    /// The likely cause, e.g. the step against the stable step.
    pub cause: String,
}

impl std::fmt::Display for UnphysicalStep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the step from t = {:.6e} s was refused: {} in subsystem \"{}\" reached a {} of \
             {:.3e}{}, beyond the {:.3e}{} a stable run stays under; {}",
            self.t,
            self.element,
            self.subsystem,
            self.quantity,
            self.value,
            self.unit,
            self.limit,
            self.unit,
            self.cause
        )
    }
}
