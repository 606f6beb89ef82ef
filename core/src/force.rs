//! Force elements: functions from the coordinates of their attachments to generalized forces.
//!
//! An element is attached to *ports*: a body (its coordinates are the centre of mass `(u, w)`
//! and the angle `phi`, 3 values), the base (3 values, always zero) or a joint coordinate (1
//! value). It returns the generalized force on each port (force (N) and moment about the centre
//! of mass (N m) for a body; force or torque for a dof) and, when asked, its Jacobians
//! `K = -df/dx` and `R = -df/dx'` (the Chrono sign convention). The default Jacobian is central
//! finite differences; the built-ins override it with analytic blocks and the tests compare both.

use crate::drive::Drive;
use crate::math::{Vec2, cross, perp, rotate};
use crate::model::{BodyId, DofId};
use serde::{Deserialize, Serialize};

/// What a port of a force element is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Port {
    /// A main-system body (3 coordinates).
    Body(BodyId),
    /// The base (3 coordinates, fixed at zero; forces on it are discarded).
    Ground,
    /// A joint coordinate (1 coordinate).
    Dof(DofId),
}

impl Port {
    /// Number of coordinates of the port.
    pub fn size(&self) -> usize {
        match self {
            Port::Body(_) | Port::Ground => 3,
            Port::Dof(_) => 1,
        }
    }
}

/// The kind of attachment an element expects at a port.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PortKind {
    /// A body or the base.
    Body,
    /// A joint coordinate.
    Dof,
}

/// Inputs of one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct ForceInput<'a> {
    /// Time (s).
    pub t: f64,
    /// Port coordinates, concatenated in port order (m, rad).
    pub x: &'a [f64],
    /// Their rates (m/s, rad/s).
    pub xd: &'a [f64],
    /// The element's committed internal state (n_state).
    pub state: &'a [f64],
}

/// An error raised by a force element (the caller adds the element's name).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ForceError {
    /// What went wrong.
    pub message: String,
}

impl ForceError {
    /// An error with a message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }
}

/// A force element. Implementations are stateless functions of their inputs; internal state
/// that evolves is declared by [`ForceElement::n_state`], lives in the simulation state and is
/// advanced only when a step is accepted ([`ForceElement::commit`]).
pub trait ForceElement: Send + Sync {
    /// The element's kind, e.g. `"spring_damper"` or a plugin's name.
    fn kind(&self) -> &str;

    /// The kind of attachment each port expects.
    fn port_kinds(&self) -> Vec<PortKind>;

    /// Number of internal state values (default none).
    fn n_state(&self) -> usize {
        0
    }

    /// Writes the initial internal state (n_state).
    fn init_state(&self, _state: &mut [f64]) {}

    /// `(t, x, x', state) => f`: generalized forces on the ports, `f.len() == x.len()`.
    fn eval(&self, input: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError>;

    /// `K = -df/dx`, `R = -df/dx'`, row-major `n x n`. Default: central finite differences.
    fn jacobian(
        &self,
        input: &ForceInput<'_>,
        k: &mut [f64],
        r: &mut [f64],
    ) -> Result<(), ForceError> {
        finite_difference_jacobian(self, input, k, r)
    }

    /// Potential energy stored in the element (J), when it has one; used for energy checks.
    fn potential_energy(&self, _input: &ForceInput<'_>) -> Option<f64> {
        None
    }

    /// True when [`ForceElement::jacobian`] is analytic rather than the default.
    fn has_analytic_jacobian(&self) -> bool {
        false
    }

    /// At an accepted step of length `h` (s) ending at `input`, writes the new internal state.
    fn commit(
        &self,
        input: &ForceInput<'_>,
        _h: f64,
        state_out: &mut [f64],
    ) -> Result<(), ForceError> {
        state_out.copy_from_slice(input.state);
        Ok(())
    }
}

/// A named force element with its attachments, as stored in the model.
pub struct ForceSlot {
    /// Unique name.
    pub name: String,
    /// Attachments, one per [`ForceElement::port_kinds`] entry.
    pub ports: Vec<Port>,
    /// The element.
    pub element: Box<dyn ForceElement>,
}

/// Central finite-difference Jacobians of an element, with steps relative to each coordinate.
pub fn finite_difference_jacobian<F: ForceElement + ?Sized>(
    elem: &F,
    input: &ForceInput<'_>,
    k: &mut [f64],
    r: &mut [f64],
) -> Result<(), ForceError> {
    let n = input.x.len();
    let mut xp = input.x.to_vec();
    let mut xdp = input.xd.to_vec();
    let mut fp = vec![0.0; n];
    let mut fm = vec![0.0; n];
    for j in 0..n {
        for (which, out) in [(0, &mut *k), (1, &mut *r)] {
            let base = if which == 0 { input.x[j] } else { input.xd[j] };
            let step = 1e-6 * (1.0 + base.abs());
            let set = |xp: &mut Vec<f64>, xdp: &mut Vec<f64>, v: f64| {
                if which == 0 { xp[j] = v } else { xdp[j] = v }
            };
            set(&mut xp, &mut xdp, base + step);
            elem.eval(
                &ForceInput {
                    x: &xp,
                    xd: &xdp,
                    ..*input
                },
                &mut fp,
            )?;
            set(&mut xp, &mut xdp, base - step);
            elem.eval(
                &ForceInput {
                    x: &xp,
                    xd: &xdp,
                    ..*input
                },
                &mut fm,
            )?;
            set(&mut xp, &mut xdp, base);
            for i in 0..n {
                out[i * n + j] = -(fp[i] - fm[i]) / (2.0 * step);
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// built-in elements

/// Uniform gravity on the bodies of its ports: `f = m g`, no moment (`K = R = 0`).
#[derive(Clone, Debug)]
pub struct Gravity {
    g: Vec2,
    masses: Vec<f64>,
}

impl Gravity {
    /// Gravity `g` (m/s^2) on bodies of the given masses (kg), one per port.
    pub fn new(g: Vec2, masses: Vec<f64>) -> Self {
        Self { g, masses }
    }
}

impl ForceElement for Gravity {
    fn kind(&self) -> &str {
        "gravity"
    }
    fn port_kinds(&self) -> Vec<PortKind> {
        vec![PortKind::Body; self.masses.len()]
    }
    fn eval(&self, _input: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        for (i, m) in self.masses.iter().enumerate() {
            f[3 * i] = m * self.g.x;
            f[3 * i + 1] = m * self.g.y;
            f[3 * i + 2] = 0.0;
        }
        Ok(())
    }
    fn jacobian(&self, _: &ForceInput<'_>, k: &mut [f64], r: &mut [f64]) -> Result<(), ForceError> {
        k.fill(0.0);
        r.fill(0.0);
        Ok(())
    }
    fn potential_energy(&self, inp: &ForceInput<'_>) -> Option<f64> {
        Some(
            self.masses
                .iter()
                .enumerate()
                .map(|(i, m)| -m * (self.g.x * inp.x[3 * i] + self.g.y * inp.x[3 * i + 1]))
                .sum(),
        )
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}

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

/// Point-to-point linear spring-damper between a point of body A and a point of body B (either
/// may be the base, whose points are then absolute).
///
/// With `d = p_B - p_A`, `L = |d|`, `n = d / L`: the tension `F = k (L - L0) + c L' + preload`
/// pulls A by `F n` at `p_A` and B by `-F n` at `p_B`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointSpringDamper {
    /// Attachment on A relative to its centre of mass, in A's frame (m).
    pub point_a: Vec2,
    /// Attachment on B relative to its centre of mass, in B's frame (m).
    pub point_b: Vec2,
    /// Stiffness (N/m).
    pub stiffness: f64,
    /// Damping (N s/m).
    pub damping: f64,
    /// Free length (m).
    pub free_length: f64,
    /// Constant tension added (N).
    pub preload: f64,
}

// geometry of a point-to-point element at one configuration
struct PointPair {
    s_a: Vec2,   // d p_A / d phi_A = perp(R_A r_A)
    s_b: Vec2,   // d p_B / d phi_B
    rho_a: Vec2, // R_A r_A
    rho_b: Vec2,
    d: Vec2,
    len: f64,
    n: Vec2,
    w: Vec2, // relative velocity v_pB - v_pA
}

impl PointSpringDamper {
    fn pair(&self, x: &[f64], xd: &[f64]) -> Result<PointPair, ForceError> {
        let rho_a = rotate(self.point_a, x[2]);
        let rho_b = rotate(self.point_b, x[5]);
        let pa = Vec2::new(x[0], x[1]) + rho_a;
        let pb = Vec2::new(x[3], x[4]) + rho_b;
        let d = pb - pa;
        let len = d.norm();
        let scale = self
            .free_length
            .abs()
            .max(rho_a.norm() + rho_b.norm())
            .max(1e-300);
        if len <= 1e-12 * scale {
            return Err(ForceError::new(
                "the two attachment points coincide: the spring direction is undefined",
            ));
        }
        let s_a = perp(rho_a);
        let s_b = perp(rho_b);
        let va = Vec2::new(xd[0], xd[1]) + xd[2] * s_a;
        let vb = Vec2::new(xd[3], xd[4]) + xd[5] * s_b;
        Ok(PointPair {
            s_a,
            s_b,
            rho_a,
            rho_b,
            d,
            len,
            n: d / len,
            w: vb - va,
        })
    }

    // the 2x6 matrix D = d(d)/du = [-I, -s_a, I, s_b], as six columns
    fn d_columns(p: &PointPair) -> [Vec2; 6] {
        [
            Vec2::new(-1.0, 0.0),
            Vec2::new(0.0, -1.0),
            -p.s_a,
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            p.s_b,
        ]
    }
}

impl ForceElement for PointSpringDamper {
    fn kind(&self) -> &str {
        "point_spring_damper"
    }
    fn port_kinds(&self) -> Vec<PortKind> {
        vec![PortKind::Body, PortKind::Body]
    }
    fn eval(&self, inp: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        let p = self.pair(inp.x, inp.xd)?;
        let rate = p.n.dot(&p.w);
        let tension =
            self.stiffness * (p.len - self.free_length) + self.damping * rate + self.preload;
        // g = -F D^T n
        for (i, col) in Self::d_columns(&p).iter().enumerate() {
            f[i] = -tension * col.dot(&p.n);
        }
        Ok(())
    }

    fn jacobian(
        &self,
        inp: &ForceInput<'_>,
        k: &mut [f64],
        r: &mut [f64],
    ) -> Result<(), ForceError> {
        let p = self.pair(inp.x, inp.xd)?;
        let cols = Self::d_columns(&p);
        let rate = p.n.dot(&p.w);
        let tension =
            self.stiffness * (p.len - self.free_length) + self.damping * rate + self.preload;
        // dn/du = P D / L with P = I - n n^T
        let proj = |v: Vec2| v - p.n * p.n.dot(&v);
        // d w / d u (positions): only the angles enter, through d s / d phi = -rho
        let mut dw = [Vec2::zeros(); 6];
        dw[2] = inp.xd[2] * p.rho_a;
        dw[5] = -inp.xd[5] * p.rho_b;
        let dtn: Vec<f64> = cols.iter().map(|c| c.dot(&p.n)).collect(); // D^T n
        for j in 0..6 {
            let dn_j = proj(cols[j]) / p.len;
            let dlen_j = p.n.dot(&cols[j]);
            let drate_j = p.w.dot(&dn_j) + p.n.dot(&dw[j]);
            let dtension_j = self.stiffness * dlen_j + self.damping * drate_j;
            for i in 0..6 {
                // K = (D^T n) dF/du + F d(D^T)/du n + F D^T dn/du
                let mut kij = dtn[i] * dtension_j + tension * cols[i].dot(&dn_j);
                if i == j && i == 2 {
                    kij += tension * p.rho_a.dot(&p.n);
                }
                if i == j && i == 5 {
                    kij -= tension * p.rho_b.dot(&p.n);
                }
                k[i * 6 + j] = kij;
                r[i * 6 + j] = dtn[i] * self.damping * dlen_j;
            }
        }
        let _ = p.d;
        Ok(())
    }

    fn potential_energy(&self, inp: &ForceInput<'_>) -> Option<f64> {
        let p = self.pair(inp.x, inp.xd).ok()?;
        let e = p.len - self.free_length;
        Some(0.5 * self.stiffness * e * e + self.preload * p.len)
    }

    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    fn compare(elem: &dyn ForceElement, x: &[f64], xd: &[f64], t: f64) {
        let n = x.len();
        let state = vec![0.0; elem.n_state()];
        let inp = ForceInput {
            t,
            x,
            xd,
            state: &state,
        };
        let (mut ka, mut ra) = (vec![0.0; n * n], vec![0.0; n * n]);
        let (mut kf, mut rf) = (vec![0.0; n * n], vec![0.0; n * n]);
        elem.jacobian(&inp, &mut ka, &mut ra).unwrap();
        finite_difference_jacobian(elem, &inp, &mut kf, &mut rf).unwrap();
        let scale = kf.iter().chain(&rf).fold(1.0f64, |m, v| m.max(v.abs()));
        for i in 0..n * n {
            assert!(
                (ka[i] - kf[i]).abs() <= 1e-6 * scale,
                "{} K[{}][{}]: analytic {} vs fd {}",
                elem.kind(),
                i / n,
                i % n,
                ka[i],
                kf[i]
            );
            assert!(
                (ra[i] - rf[i]).abs() <= 1e-6 * scale,
                "{} R[{}][{}]: analytic {} vs fd {}",
                elem.kind(),
                i / n,
                i % n,
                ra[i],
                rf[i]
            );
        }
    }

    #[test]
    fn point_spring_damper_jacobian_matches_finite_differences() {
        let e = PointSpringDamper {
            point_a: Vec2::new(0.1, -0.05),
            point_b: Vec2::new(-0.2, 0.03),
            stiffness: 1.5e4,
            damping: 120.0,
            free_length: 0.4,
            preload: 30.0,
        };
        compare(
            &e,
            &[0.0, 0.1, 0.3, 0.5, -0.2, -0.7],
            &[0.2, -0.1, 1.5, -0.3, 0.4, 2.0],
            0.0,
        );
    }

    #[test]
    fn body_force_jacobian_matches_finite_differences_in_both_frames() {
        for frame in [ForceFrame::World, ForceFrame::Body] {
            let e = BodyForce {
                force: Vec2::new(3.0, -10.0),
                moment: 0.5,
                point: Vec2::new(0.2, 0.1),
                frame,
                drive: Some(Drive::Sine {
                    amplitude: 1.0,
                    frequency: 2.0,
                    phase: 0.1,
                    offset: 0.5,
                }),
            };
            compare(&e, &[0.1, 0.2, 0.8], &[0.0, 0.0, 0.0], 0.3);
        }
    }

    #[test]
    fn joint_spring_damper_and_damping_jacobians_match_finite_differences() {
        let s = JointSpringDamper {
            stiffness: 200.0,
            damping: 3.0,
            free_value: 0.1,
            preload: 1.0,
        };
        compare(&s, &[0.3], &[-0.2], 0.0);
        let d = BodyDamping {
            linear: 7.5,
            angular: 1.3,
        };
        compare(&d, &[0.0, 0.0, 0.0], &[0.3, -0.2, 4.0], 0.0);
        let g = Gravity::new(Vec2::new(0.0, -9.81), vec![2.0, 3.0]);
        compare(&g, &[0.0; 6], &[0.0; 6], 0.0);
    }
}
