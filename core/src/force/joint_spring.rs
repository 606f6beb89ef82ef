//! A spring-damper on one joint coordinate.

use super::{ForceElement, ForceError, ForceInput, PortKind};
use serde::{Deserialize, Serialize};

/// Linear spring-damper on one joint coordinate:
/// `f = -stiffness (q - free_value) - damping q' + preload`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointSpringDamper {
    /// Stiffness (N/m or N m/rad).
    pub stiffness: f64,
    /// Damping (N s/m or N m s/rad).
    pub damping: f64,
    /// Coordinate at which the spring is relaxed (m or rad).
    pub free_value: f64,
    /// Constant force or torque added (N or N m).
    pub preload: f64,
}

impl ForceElement for JointSpringDamper {
    fn kind(&self) -> &str {
        "joint_spring_damper"
    }
    fn port_kinds(&self) -> Vec<PortKind> {
        vec![PortKind::Dof]
    }
    fn eval(&self, inp: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        f[0] = -self.stiffness * (inp.x[0] - self.free_value) - self.damping * inp.xd[0]
            + self.preload;
        Ok(())
    }
    fn jacobian(&self, _: &ForceInput<'_>, k: &mut [f64], r: &mut [f64]) -> Result<(), ForceError> {
        k[0] = self.stiffness;
        r[0] = self.damping;
        Ok(())
    }
    fn potential_energy(&self, inp: &ForceInput<'_>) -> Option<f64> {
        let e = inp.x[0] - self.free_value;
        Some(0.5 * self.stiffness * e * e - self.preload * inp.x[0])
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}
