//! `[integrator]` and `[output]`: how a model runs and what its time series records.

use mbs_core::{JacobianPolicy, JacobianUpdate, Method};
use serde::{Deserialize, Serialize};

/// `[integrator]`: method, step and Newton options. Every key is optional; an omitted key takes
/// the value of [`mbs_core::SimOptions::default`], except in a model with a `[ballast]`
/// section, where the method defaults to velocity Verlet and an explicit method without `step`
/// or `auto_step` takes the automatic step with safety 0.5 (docs/integrator-study.md).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSection {
    /// `"symplectic-euler"`, `"velocity-verlet"`, `"implicit-euler"`, `"bdf2"` or `"park"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<Method>,
    /// Jacobian of the implicit methods: `"block-diagonal"`, `"full"` or `"none"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jacobian: Option<JacobianPolicy>,
    /// When the Jacobian is rebuilt: `"every-iteration"` or `"every-step"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jacobian_update: Option<JacobianUpdate>,
    /// Step (s), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Safety factor in (0, 1] of the automatic step of explicit methods (dimensionless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub auto_step: Option<f64>,
    /// End time of a run (s), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_time: Option<f64>,
    /// Newton tolerance on position corrections, relative to each dof's scale (dimensionless), > 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub newton_tolerance: Option<f64>,
    /// Newton iterations before a step is rejected, >= 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub newton_max_iterations: Option<u32>,
    /// Halvings of a rejected step before the run fails.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_halvings: Option<u32>,
    /// `[integrator.adaptive]`: adaptive step of the implicit methods.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<AdaptiveSection>,
}

impl IntegratorSection {
    pub(super) fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}

/// `[integrator.adaptive]`: step control from a local error estimate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSection {
    /// Tolerated local error relative to each dof's scale (dimensionless), > 0.
    pub tolerance: f64,
    /// Smallest step (s), > 0.
    pub min_step: f64,
    /// Largest step (s), >= `min_step`.
    pub max_step: f64,
}

/// `[output]`: what the CSV time series records.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Record every n-th accepted step (>= 1, default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub every: Option<u64>,
    /// Names of the dofs to record (value and rate); default all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dofs: Option<Vec<String>>,
    /// Also record kinetic and potential energy (J); default false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy: Option<bool>,
}

impl OutputSection {
    pub(super) fn is_empty(&self) -> bool {
        *self == Self::default()
    }
}
