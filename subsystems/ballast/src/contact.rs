//! Contacts: the frozen feature pairs of a step, their geometry at any configuration, and the
//! forces and exact Jacobian blocks of a contact law.
//!
//! A contact joins a *vertex body* V (whose vertex, or disk, penetrates) and an *edge body* E.
//! Its feature data is copied from the shapes at detection, in the bodies' own frames (origin
//! at the centre of mass), so that the geometry can be re-evaluated at every Newton iterate:
//!
//! ```text
//!   vertex-edge:  p = x_V + R_V rho,  q = x_E + R_E q_i,  n = R_E n_i,  t = perp(n)
//!                 Delta = -(p - q) . n,            point p
//!   disk-edge:    Delta = r - (x_V - q) . n,       point x_V - r n
//!   disk-vertex:  d = x_V - (x_E + R_E v),  n = d/|d|,  Delta = r - |d|,  point at the vertex
//!   disk-disk:    d = x_V - x_E,  n = d/|d|,  Delta = r_V + r_E - |d|,  point mid-overlap
//!   (t = perp(n) = (-n_y, n_x) always: along the edge of a counter-clockwise outline)
//! ```
//! With `r_V = point - x_V`, `r_E = point - x_E`, the relative velocity at the point is
//! `v_rel = v_V + w_V x r_V - v_E - w_E x r_E`, `Delta' = -n . v_rel`, `v_t = t . v_rel`; the
//! force `N n + F t` acts on V at the point and its opposite on E (Newton's third law exactly,
//! moments about each centre of mass).

use crate::dual::{Dual6, Scalar, V2};
use crate::law::{ContactLaw, LawInput, LawOutput, PairConstants};
use mbs_core::Vec2;
use serde::{Deserialize, Serialize};

/// Feature data of a contact, in the frames of its bodies (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Geometry {
    /// A polygon vertex `rho` (V frame) in the sensitivity area of edge `(q, n)` (E frame).
    VertexEdge {
        /// The vertex, V frame.
        rho: Vec2,
        /// Start of the edge, E frame.
        q: Vec2,
        /// Outward normal of the edge, E frame; the edge runs along `perp(n) = (-n_y, n_x)`
        /// (counter-clockwise outlines).
        n: Vec2,
    },
    /// A disk of radius `radius` against an edge.
    DiskEdge {
        /// Disk radius (m).
        radius: f64,
        /// Start of the edge, E frame.
        q: Vec2,
        /// Outward normal of the edge, E frame (the edge runs along `perp(n)`).
        n: Vec2,
    },
    /// A disk against a polygon vertex.
    DiskVertex {
        /// Disk radius (m).
        radius: f64,
        /// The vertex, E frame.
        vertex: Vec2,
    },
    /// Two disks.
    DiskDisk {
        /// Radius of V's disk (m).
        radius_v: f64,
        /// Radius of E's disk (m).
        radius_e: f64,
    },
}

/// A body pose as the geometry needs it: centre of mass and the cosine and sine of the angle.
#[derive(Clone, Copy, Debug)]
pub struct Pose<S> {
    /// Centre of mass (m).
    pub pos: V2<S>,
    /// `cos(phi)`.
    pub c: S,
    /// `sin(phi)`.
    pub s: S,
}

impl Pose<f64> {
    /// From position (m) and angle (rad).
    #[inline]
    pub fn new(x: f64, y: f64, phi: f64) -> Self {
        let (s, c) = phi.sin_cos();
        Self {
            pos: V2::new(x, y),
            c,
            s,
        }
    }

    /// As dual numbers whose variables are slots `k..k+3`.
    #[inline]
    pub fn dual(&self, k: usize) -> Pose<Dual6> {
        let mut dc = [0.0; 6];
        dc[k + 2] = -self.s;
        let mut ds = [0.0; 6];
        ds[k + 2] = self.c;
        Pose {
            pos: V2::new(Dual6::var(self.pos.x, k), Dual6::var(self.pos.y, k + 1)),
            c: Dual6::with(self.c, dc),
            s: Dual6::with(self.s, ds),
        }
    }
}

/// Velocity of a body's centre of mass (m/s) and its angular velocity (rad/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Twist {
    /// Velocity of the centre of mass (m/s).
    pub vel: Vec2,
    /// Angular velocity (rad/s).
    pub omega: f64,
}

/// Geometry of a contact at one configuration.
#[derive(Clone, Copy, Debug)]
pub struct Frame<S> {
    /// Penetration (m).
    pub delta: S,
    /// Unit normal out of E towards V.
    pub n: V2<S>,
    /// Unit tangent.
    pub t: V2<S>,
    /// Application point relative to V's centre of mass (m).
    pub r_v: V2<S>,
    /// Application point relative to E's centre of mass (m).
    pub r_e: V2<S>,
}

/// The contact frame of `g` for the poses of V and E.
#[inline]
pub fn frame<S: Scalar>(g: &Geometry, pv: &Pose<S>, pe: &Pose<S>) -> Frame<S> {
    match *g {
        Geometry::VertexEdge { rho, q, n } => {
            let rv = V2::rotated(rho, pv.c, pv.s);
            let p = pv.pos + rv;
            let qw = pe.pos + V2::rotated(q, pe.c, pe.s);
            let nw = V2::rotated(n, pe.c, pe.s);
            Frame {
                delta: -(p - qw).dot(nw),
                n: nw,
                // R perp(n) = perp(R n), to the bit
                t: nw.perp(),
                r_v: rv,
                r_e: p - pe.pos,
            }
        }
        Geometry::DiskEdge { radius, q, n } => {
            let qw = pe.pos + V2::rotated(q, pe.c, pe.s);
            let nw = V2::rotated(n, pe.c, pe.s);
            let rv = nw.scale(S::cst(-radius));
            Frame {
                delta: -(pv.pos - qw).dot(nw) + radius,
                n: nw,
                // R perp(n) = perp(R n), to the bit
                t: nw.perp(),
                r_v: rv,
                r_e: pv.pos + rv - pe.pos,
            }
        }
        Geometry::DiskVertex { radius, vertex } => {
            let re = V2::rotated(vertex, pe.c, pe.s);
            let d = pv.pos - pe.pos - re;
            let len = d.dot(d).sqrt();
            let nw = d.scale(S::cst(1.0) / len);
            Frame {
                delta: -len + radius,
                n: nw,
                t: nw.perp(),
                r_v: -d,
                r_e: re,
            }
        }
        Geometry::DiskDisk { radius_v, radius_e } => {
            let d = pv.pos - pe.pos;
            let len = d.dot(d).sqrt();
            let nw = d.scale(S::cst(1.0) / len);
            let delta = -len + (radius_v + radius_e);
            // the middle of the overlap along the centre line
            let a = -delta * 0.5 + radius_v;
            let rv = nw.scale(-a);
            Frame {
                delta,
                n: nw,
                t: nw.perp(),
                r_v: rv,
                r_e: d + rv,
            }
        }
    }
}

/// What a contact law answered, without the partial derivatives (those are the Jacobian's
/// and are not kept per contact).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawForces {
    /// Normal force `N >= 0` (N).
    pub normal: f64,
    /// Tangential force `F` (N), along the contact tangent, on the vertex body.
    pub tangential: f64,
    /// Tangential displacement to commit if the step is accepted (m).
    pub history: f64,
    /// True while sticking.
    pub sticking: bool,
}

impl From<&LawOutput> for LawForces {
    fn from(o: &LawOutput) -> Self {
        Self {
            normal: o.normal,
            tangential: o.tangential,
            history: o.history,
            sticking: o.sticking,
        }
    }
}

/// The generalized forces of one contact: on V and on E, each `(F_u, F_w, M)` (N, N m).
///
/// The force on E is the negation of the force on V (Newton's third law, exact in floating
/// point), so only E's moment is kept: [`ContactForces::on_e`] rebuilds the rest.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForces {
    /// On the vertex body.
    pub on_v: [f64; 3],
    /// The moment on the edge body about its centre of mass (N m).
    pub e_moment: f64,
    /// The law's forces and the history to commit.
    pub law: LawForces,
    /// Penetration (m).
    pub penetration: f64,
    /// Unit normal (world).
    pub normal: Vec2,
    /// Application point relative to V's centre (m).
    pub r_v: Vec2,
}

impl ContactForces {
    /// On the edge body: `(-F_u, -F_w, M_E)` with `F` the force on the vertex body.
    #[inline]
    pub fn on_e(&self) -> [f64; 3] {
        [-self.on_v[0], -self.on_v[1], self.e_moment]
    }
}

#[inline]
fn rates<S: Scalar>(f: &Frame<S>, tv: &Twist, te: &Twist) -> (S, S) {
    let vv = V2::cst(tv.vel) + f.r_v.perp().scale(S::cst(tv.omega));
    let ve = V2::cst(te.vel) + f.r_e.perp().scale(S::cst(te.omega));
    let vrel = vv - ve;
    (-f.n.dot(vrel), f.t.dot(vrel))
}

#[inline]
fn wrenches<S: Scalar>(f: &Frame<S>, normal: S, tangential: S) -> ([S; 3], [S; 3]) {
    let force = f.n.scale(normal) + f.t.scale(tangential);
    (
        [force.x, force.y, f.r_v.cross(force)],
        [-force.x, -force.y, -f.r_e.cross(force)],
    )
}

// the rates of a frame and the law's answer at their values
#[inline]
fn evaluate<S: Scalar>(
    law: &dyn ContactLaw,
    k: &PairConstants,
    f: &Frame<S>,
    tv: &Twist,
    te: &Twist,
    history: f64,
    h: f64,
) -> (S, S, LawOutput) {
    let (rate, slip) = rates(f, tv, te);
    let out = law.evaluate(
        k,
        &LawInput {
            penetration: f.delta.val(),
            penetration_rate: rate.val(),
            slip_rate: slip.val(),
            history,
            h,
        },
    );
    (rate, slip, out)
}

/// Forces of a contact at poses `(pv, pe)` and twists `(tv, te)`.
#[inline]
pub fn forces(
    law: &dyn ContactLaw,
    k: &PairConstants,
    g: &Geometry,
    pv: &Pose<f64>,
    pe: &Pose<f64>,
    tv: &Twist,
    te: &Twist,
    history: f64,
    h: f64,
) -> ContactForces {
    let f = frame(g, pv, pe);
    if f.delta <= 0.0 {
        return ContactForces {
            penetration: f.delta,
            normal: f.n.val(),
            r_v: f.r_v.val(),
            ..Default::default()
        };
    }
    let (_, _, out) = evaluate(law, k, &f, tv, te, history, h);
    let (on_v, on_e) = wrenches(&f, out.normal, out.tangential);
    debug_assert!((0..2).all(|k| on_e[k].to_bits() == (-on_v[k]).to_bits()));
    ContactForces {
        on_v,
        e_moment: on_e[2],
        law: LawForces::from(&out),
        penetration: f.delta,
        normal: f.n.val(),
        r_v: f.r_v.val(),
    }
}

/// `K = -dg/du` and `R = -dg/du'` of a contact, 6x6 row-major over `(u_V, u_E)` (rows: the
/// generalized forces on V then E; columns: V's then E's coordinates).
pub fn jacobian(
    law: &dyn ContactLaw,
    k: &PairConstants,
    g: &Geometry,
    pv: &Pose<f64>,
    pe: &Pose<f64>,
    tv: &Twist,
    te: &Twist,
    history: f64,
    h: f64,
    kmat: &mut [f64; 36],
    rmat: &mut [f64; 36],
) {
    kmat.fill(0.0);
    rmat.fill(0.0);
    let (dv, de) = (pv.dual(0), pe.dual(3));
    let f = frame(g, &dv, &de);
    if f.delta.v <= 0.0 {
        return;
    }
    let (rate, slip, out) = evaluate(law, k, &f, tv, te, history, h);
    if out.normal <= 0.0 {
        return;
    }
    // chain rule through the law's partials
    let mut dn = [0.0; 6];
    let mut dt = [0.0; 6];
    for j in 0..6 {
        dn[j] = out.dn_dpen * f.delta.d[j] + out.dn_drate * rate.d[j];
        dt[j] = out.dt_dpen * f.delta.d[j] + out.dt_drate * rate.d[j] + out.dt_dslip * slip.d[j];
    }
    let (gv, ge) = wrenches(
        &f,
        Dual6::with(out.normal, dn),
        Dual6::with(out.tangential, dt),
    );
    let rows = [gv[0], gv[1], gv[2], ge[0], ge[1], ge[2]];
    for (i, r) in rows.iter().enumerate() {
        for j in 0..6 {
            kmat[i * 6 + j] = -r.d[j];
        }
    }
    // velocity derivatives: g depends on u' only through N and F
    let (n, t, rv, re) = (f.n.val(), f.t.val(), f.r_v.val(), f.r_e.val());
    let cross = mbs_core::math::cross;
    let gn = [n.x, n.y, cross(rv, n), -n.x, -n.y, -cross(re, n)];
    let gt = [t.x, t.y, cross(rv, t), -t.x, -t.y, -cross(re, t)];
    // d Delta'/du' = -gn, d v_t/du' = gt
    for i in 0..6 {
        for j in 0..6 {
            let dn_dv = -out.dn_drate * gn[j];
            let dt_dv = -out.dt_drate * gn[j] + out.dt_dslip * gt[j];
            rmat[i * 6 + j] = -(gn[i] * dn_dv + gt[i] * dt_dv);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::LinearViscoelasticCoulomb;

    fn constants() -> PairConstants {
        PairConstants {
            stiffness: 2e5,
            damping: 40.0,
            stick_stiffness: 1.5e5,
            stick_damping: 25.0,
            friction: 0.5,
        }
    }

    fn fd_check(g: Geometry, pv: [f64; 3], pe: [f64; 3], tv: Twist, te: Twist, history: f64) {
        let law = LinearViscoelasticCoulomb;
        let k = constants();
        let h = 1e-4;
        let (mut ka, mut ra) = ([0.0; 36], [0.0; 36]);
        let pose = |u: [f64; 3]| Pose::new(u[0], u[1], u[2]);
        jacobian(
            &law,
            &k,
            &g,
            &pose(pv),
            &pose(pe),
            &tv,
            &te,
            history,
            h,
            &mut ka,
            &mut ra,
        );
        let g_of = |u: [f64; 6], v: [f64; 6]| {
            let tv = Twist {
                vel: Vec2::new(v[0], v[1]),
                omega: v[2],
            };
            let te = Twist {
                vel: Vec2::new(v[3], v[4]),
                omega: v[5],
            };
            let f = forces(
                &law,
                &k,
                &g,
                &pose([u[0], u[1], u[2]]),
                &pose([u[3], u[4], u[5]]),
                &tv,
                &te,
                history,
                h,
            );
            [
                f.on_v[0],
                f.on_v[1],
                f.on_v[2],
                f.on_e()[0],
                f.on_e()[1],
                f.on_e()[2],
            ]
        };
        let u0 = [pv[0], pv[1], pv[2], pe[0], pe[1], pe[2]];
        let v0 = [tv.vel.x, tv.vel.y, tv.omega, te.vel.x, te.vel.y, te.omega];
        let scale = ka.iter().chain(&ra).fold(1e-300f64, |m, x| m.max(x.abs()));
        for j in 0..6 {
            for (which, base) in [(0, u0), (1, v0)] {
                let eps = if which == 0 { 1e-9 } else { 1e-7 };
                let (mut p, mut m) = (base, base);
                p[j] += eps;
                m[j] -= eps;
                let (fp, fm) = if which == 0 {
                    (g_of(p, v0), g_of(m, v0))
                } else {
                    (g_of(u0, p), g_of(u0, m))
                };
                for i in 0..6 {
                    let fd = -(fp[i] - fm[i]) / (2.0 * eps);
                    let an = if which == 0 {
                        ka[i * 6 + j]
                    } else {
                        ra[i * 6 + j]
                    };
                    assert!(
                        (an - fd).abs() <= 1e-5 * scale,
                        "{g:?} {} [{i}][{j}]: analytic {an} fd {fd}",
                        if which == 0 { "K" } else { "R" }
                    );
                }
            }
        }
    }

    #[test]
    fn vertex_edge_jacobian_matches_finite_differences_sticking_and_sliding() {
        let g = Geometry::VertexEdge {
            rho: Vec2::new(0.02, -0.03),
            q: Vec2::new(-0.05, 0.04),
            n: Vec2::new(0.0, 1.0),
        };
        // V's vertex sits 1e-4 below E's top edge
        let pe = [0.0, 0.0, 0.0];
        let pv = [0.01, 0.04 + 0.03 - 1e-4, 0.0];
        for (tv, hist) in [
            (
                Twist {
                    vel: Vec2::new(1e-5, -0.01),
                    omega: 0.1,
                },
                0.0,
            ),
            (
                Twist {
                    vel: Vec2::new(0.5, -0.01),
                    omega: 2.0,
                },
                1e-5,
            ),
        ] {
            fd_check(
                g,
                pv,
                pe,
                tv,
                Twist {
                    vel: Vec2::new(0.0, 0.02),
                    omega: -0.3,
                },
                hist,
            );
        }
    }

    #[test]
    fn rotated_vertex_edge_jacobian_matches_finite_differences() {
        let g = Geometry::VertexEdge {
            rho: Vec2::new(0.02, -0.03),
            q: Vec2::new(-0.05, 0.04),
            n: Vec2::new(0.6, 0.8),
        };
        let pe = [0.1, -0.2, 0.4];
        // place V's vertex just inside E's edge line
        let pose_e = Pose::new(pe[0], pe[1], pe[2]);
        let qw = pose_e.pos.val() + mbs_core::math::rotate(Vec2::new(-0.05, 0.04), pe[2]);
        let nw = mbs_core::math::rotate(Vec2::new(0.6, 0.8), pe[2]);
        let target = qw - nw * 2e-4;
        let phi_v: f64 = -0.7;
        let xv = target - mbs_core::math::rotate(Vec2::new(0.02, -0.03), phi_v);
        fd_check(
            g,
            [xv.x, xv.y, phi_v],
            pe,
            Twist {
                vel: Vec2::new(0.03, -0.2),
                omega: 1.0,
            },
            Twist {
                vel: Vec2::new(-0.1, 0.0),
                omega: 0.5,
            },
            -3e-6,
        );
    }

    #[test]
    fn disk_jacobians_match_finite_differences() {
        let tv = Twist {
            vel: Vec2::new(0.02, -0.1),
            omega: 3.0,
        };
        let te = Twist {
            vel: Vec2::new(-0.01, 0.05),
            omega: -1.0,
        };
        fd_check(
            Geometry::DiskDisk {
                radius_v: 0.01,
                radius_e: 0.015,
            },
            [0.0, 0.0249, 0.3],
            [0.0003, 0.0, -0.2],
            tv,
            te,
            2e-6,
        );
        fd_check(
            Geometry::DiskEdge {
                radius: 0.01,
                q: Vec2::new(-0.05, 0.02),
                n: Vec2::new(0.0, 1.0),
            },
            [0.003, 0.0299, 0.0],
            [0.0, 0.0, 0.1],
            tv,
            te,
            0.0,
        );
        fd_check(
            Geometry::DiskVertex {
                radius: 0.01,
                vertex: Vec2::new(0.05, 0.02),
            },
            [0.058, 0.027, 0.0],
            [0.0, 0.0, 0.05],
            tv,
            te,
            1e-6,
        );
    }

    #[test]
    fn contact_forces_obey_newtons_third_law_with_moments_about_each_centre() {
        let law = LinearViscoelasticCoulomb;
        let g = Geometry::VertexEdge {
            rho: Vec2::new(0.02, -0.03),
            q: Vec2::new(-0.05, 0.04),
            n: Vec2::new(0.0, 1.0),
        };
        let pv = Pose::new(0.01, 0.0699, 0.0);
        let pe = Pose::new(0.0, 0.0, 0.0);
        let f = forces(
            &law,
            &constants(),
            &g,
            &pv,
            &pe,
            &Twist {
                vel: Vec2::new(0.1, -0.1),
                omega: 0.0,
            },
            &Twist::default(),
            0.0,
            1e-4,
        );
        assert!(f.law.normal > 0.0);
        assert_eq!(f.on_v[0], -f.on_e()[0]);
        assert_eq!(f.on_v[1], -f.on_e()[1]);
        // total moment about the origin vanishes: M_v + r_cv x F + M_e + r_ce x (-F) = 0
        let fv = Vec2::new(f.on_v[0], f.on_v[1]);
        let total = f.on_v[2] + mbs_core::math::cross(pv.pos.val(), fv) + f.on_e()[2]
            - mbs_core::math::cross(pe.pos.val(), fv);
        assert!(total.abs() < 1e-12 * fv.norm());
    }
}
