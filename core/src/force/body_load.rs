//! Loads on one body: a force and moment (constant or driven), and viscous damping.

use super::{ForceElement, ForceError, ForceInput, PortKind};
use crate::drive::Drive;
use crate::math::{Vec2, cross, perp, rotate};
use serde::{Deserialize, Serialize};

/// In which frame a [`BodyForce`] is given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceFrame {
    /// Fixed directions in the plane.
    #[default]
    World,
    /// Directions that turn with the body.
    Body,
}

/// A force and a moment on a body, constant or scaled by a drive:
/// `F(t) = s(t) force` applied at `point` (relative to the centre of mass, body frame),
/// `M(t) = s(t) moment`, with `s(t)` the drive's value (1 without a drive).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyForce {
    /// Force (N), in `frame`.
    pub force: Vec2,
    /// Moment (N m).
    pub moment: f64,
    /// Point of application relative to the centre of mass, body frame (m).
    pub point: Vec2,
    /// Frame of `force`.
    pub frame: ForceFrame,
    /// Optional time scaling.
    pub drive: Option<Drive>,
}

impl ForceElement for BodyForce {
    fn kind(&self) -> &str {
        "body_force"
    }
    fn port_kinds(&self) -> Vec<PortKind> {
        vec![PortKind::Body]
    }
    fn eval(&self, inp: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        let s = self.drive.as_ref().map_or(1.0, |d| d.eval(inp.t).value);
        let phi = inp.x[2];
        let fw = match self.frame {
            ForceFrame::World => self.force * s,
            ForceFrame::Body => rotate(self.force, phi) * s,
        };
        let r = rotate(self.point, phi);
        f[0] = fw.x;
        f[1] = fw.y;
        f[2] = cross(r, fw) + self.moment * s;
        Ok(())
    }
    fn jacobian(
        &self,
        inp: &ForceInput<'_>,
        k: &mut [f64],
        r: &mut [f64],
    ) -> Result<(), ForceError> {
        k.fill(0.0);
        r.fill(0.0);
        let s = self.drive.as_ref().map_or(1.0, |d| d.eval(inp.t).value);
        let phi = inp.x[2];
        let rr = rotate(self.point, phi);
        match self.frame {
            ForceFrame::World => {
                let fw = self.force * s;
                // dM/dphi = cross(perp(r), F)
                k[8] = -cross(perp(rr), fw);
            }
            ForceFrame::Body => {
                let fw = rotate(self.force, phi) * s;
                let dfw = perp(fw);
                k[2] = -dfw.x;
                k[5] = -dfw.y;
                // M = cross(R r, R F) does not depend on phi
            }
        }
        Ok(())
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}

/// Linear viscous damping of a body's absolute motion: `F = -linear v`, `M = -angular omega`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyDamping {
    /// Translational damping (N s/m).
    pub linear: f64,
    /// Rotational damping (N m s/rad).
    pub angular: f64,
}

impl ForceElement for BodyDamping {
    fn kind(&self) -> &str {
        "body_damping"
    }
    fn port_kinds(&self) -> Vec<PortKind> {
        vec![PortKind::Body]
    }
    fn eval(&self, inp: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        f[0] = -self.linear * inp.xd[0];
        f[1] = -self.linear * inp.xd[1];
        f[2] = -self.angular * inp.xd[2];
        Ok(())
    }
    fn jacobian(&self, _: &ForceInput<'_>, k: &mut [f64], r: &mut [f64]) -> Result<(), ForceError> {
        k.fill(0.0);
        r.fill(0.0);
        r[0] = self.linear;
        r[4] = self.linear;
        r[8] = self.angular;
        Ok(())
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}
