//! A point-to-point spring-damper between two bodies.

use super::{ForceElement, ForceError, ForceInput, PortKind};
use crate::math::{Vec2, perp, rotate};
use serde::{Deserialize, Serialize};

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
