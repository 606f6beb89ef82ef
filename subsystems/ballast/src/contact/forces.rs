//! The forces of one contact: the law evaluated at the contact's rates, and the wrenches it
//! gives on the vertex and the edge body.

use super::body::{Pose, Twist};
use super::geometry::{Frame, Geometry, frame};
use crate::dual::{Scalar, V2};
use crate::law::{ContactLaw, LawInput, LawOutput, PairConstants};
use mbs_core::Vec2;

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
pub(super) fn wrenches<S: Scalar>(f: &Frame<S>, normal: S, tangential: S) -> ([S; 3], [S; 3]) {
    let force = f.n.scale(normal) + f.t.scale(tangential);
    (
        [force.x, force.y, f.r_v.cross(force)],
        [-force.x, -force.y, -f.r_e.cross(force)],
    )
}

// the rates of a frame and the law's answer at their values
#[inline]
pub(super) fn evaluate<S: Scalar>(
    law: &dyn ContactLaw,
    k: &PairConstants,
    f: &Frame<S>,
    tv: &Twist,
    te: &Twist,
    history: f64,
    h: f64,
) -> (S, S, LawOutput) {
    let (rate, slip) = rates(f, tv, te);
    let input = LawInput {
        penetration: f.delta.val(),
        penetration_rate: rate.val(),
        slip_rate: slip.val(),
        history,
        h,
    };
    let out = match law.as_builtin() {
        Some(builtin) => builtin.evaluate(k, &input),
        None => law.evaluate(k, &input),
    };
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
