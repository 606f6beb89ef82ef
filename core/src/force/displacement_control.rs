//! Displacement control of a body: a stiff spring-dashpot along one direction that pulls the
//! body's centre of mass to a target moving from where the body was when the element was
//! switched on, as the crosshead of a testing machine moves a specimen.
//!
//! With the reference point `x0` (the element's state, set when it is switched on), the unit
//! direction `e` and the prescribed displacement `d(tau)` (a drive of the element's time):
//!
//! ```text
//!   error      s  = (x0 + d e - x) . e           s' = d' - x' . e
//!   force      F  = (k s + c s') e               on the body's centre of mass
//!   Jacobian   K  = -dF/dx  = k e e^T            R = -dF/dx' = c e e^T
//! ```
//!
//! Across `e` the body is free. The force is the load the "machine" applies; `k` should be
//! stiff against what it pushes (so that the body follows `d` within `F / k`) and soft enough
//! for the step (`sqrt(k / m)` below the contacts' partial frequencies).

use super::{ForceElement, ForceError, ForceInput, PortKind};
use crate::drive::Drive;
use crate::math::Vec2;
use serde::{Deserialize, Serialize};

/// A body moved along `direction` by `displacement` through a spring-dashpot; its state is
/// the reference point `(u0, w0)` (m), NaN until set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DisplacementControl {
    /// Unit direction of the displacement (world).
    pub direction: Vec2,
    /// The prescribed displacement along `direction` (m) as a function of the element's time.
    pub displacement: Drive,
    /// Stiffness of the control spring (N/m).
    pub stiffness: f64,
    /// Damping of the control (N s/m).
    pub damping: f64,
}

impl DisplacementControl {
    // the error s and its rate
    fn error(&self, inp: &ForceInput<'_>) -> Result<(f64, f64), ForceError> {
        let (u0, w0) = (inp.state[0], inp.state[1]);
        if !(u0.is_finite() && w0.is_finite()) {
            return Err(ForceError::new(
                "the reference point of the displacement control was never set (set it when the element is switched on)",
            ));
        }
        let d = self.displacement.eval(inp.t);
        let e = self.direction;
        let x = Vec2::new(inp.x[0], inp.x[1]);
        let v = Vec2::new(inp.xd[0], inp.xd[1]);
        let target = Vec2::new(u0, w0) + e * d.value;
        Ok(((target - x).dot(&e), d.rate - v.dot(&e)))
    }
}

impl ForceElement for DisplacementControl {
    fn kind(&self) -> &str {
        "displacement_control"
    }

    fn port_kinds(&self) -> Vec<PortKind> {
        vec![PortKind::Body]
    }

    fn n_state(&self) -> usize {
        2
    }

    fn init_state(&self, state: &mut [f64]) {
        state.fill(f64::NAN);
    }

    fn eval(&self, inp: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        let (s, sd) = self.error(inp)?;
        let force = self.direction * (self.stiffness * s + self.damping * sd);
        f[0] = force.x;
        f[1] = force.y;
        f[2] = 0.0;
        Ok(())
    }

    fn jacobian(&self, _: &ForceInput<'_>, k: &mut [f64], r: &mut [f64]) -> Result<(), ForceError> {
        k.fill(0.0);
        r.fill(0.0);
        let e = [self.direction.x, self.direction.y];
        for i in 0..2 {
            for j in 0..2 {
                k[3 * i + j] = self.stiffness * e[i] * e[j];
                r[3 * i + j] = self.damping * e[i] * e[j];
            }
        }
        Ok(())
    }

    fn has_analytic_jacobian(&self) -> bool {
        true
    }

    fn potential_energy(&self, inp: &ForceInput<'_>) -> Option<f64> {
        let (s, _) = self.error(inp).ok()?;
        Some(0.5 * self.stiffness * s * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::force::finite_difference_jacobian;

    fn element() -> DisplacementControl {
        DisplacementControl {
            direction: Vec2::new(0.6, -0.8),
            displacement: Drive::Linear {
                offset: 0.0,
                rate: 0.01,
            },
            stiffness: 3.0e6,
            damping: 2.0e3,
        }
    }

    #[test]
    fn the_analytic_jacobian_matches_finite_differences() {
        let el = element();
        let state = [0.1, 0.4];
        let inp = ForceInput {
            t: 0.7,
            x: &[0.11, 0.38, 0.2],
            xd: &[0.003, -0.002, 0.5],
            state: &state,
        };
        let (mut k, mut r) = (vec![0.0; 9], vec![0.0; 9]);
        el.jacobian(&inp, &mut k, &mut r).unwrap();
        let (mut kf, mut rf) = (vec![0.0; 9], vec![0.0; 9]);
        finite_difference_jacobian(&el, &inp, &mut kf, &mut rf).unwrap();
        for i in 0..9 {
            assert!(
                (k[i] - kf[i]).abs() < 1e-6 * el.stiffness,
                "K[{i}]: {} vs {}",
                k[i],
                kf[i]
            );
            assert!(
                (r[i] - rf[i]).abs() < 1e-6 * el.damping,
                "R[{i}]: {} vs {}",
                r[i],
                rf[i]
            );
        }
    }

    #[test]
    fn a_body_at_its_target_feels_no_force_and_an_unset_reference_is_an_error() {
        let el = element();
        let state = [0.1, 0.4];
        // at t = 2 s the target is 2 cm along the direction, moving at the drive's rate
        let e = el.direction;
        let x = Vec2::new(0.1, 0.4) + e * 0.02;
        let v = e * 0.01;
        let inp = ForceInput {
            t: 2.0,
            x: &[x.x, x.y, 0.0],
            xd: &[v.x, v.y, 0.0],
            state: &state,
        };
        let mut f = [1.0; 3];
        el.eval(&inp, &mut f).unwrap();
        assert!(f.iter().all(|x| x.abs() < 1e-9), "{f:?}");
        let unset = [f64::NAN; 2];
        let inp = ForceInput {
            state: &unset,
            ..inp
        };
        assert!(el.eval(&inp, &mut f).is_err());
    }
}
