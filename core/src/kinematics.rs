//! Kinematics of the joint tree: `(q, q', t) => (poses, twists, body Jacobians, bias terms)`.
//!
//! Each body's frame is its parent's frame followed by the elementary transformations of its
//! joint. Walking the chain we carry the frame origin `o`, angle `theta`, their velocities and
//! their accelerations at `q'' = 0` (the bias: Coriolis, centripetal and drive terms):
//!
//! ```text
//!   translation s along local axis e, a = R(theta) e:
//!     o   += a s
//!     vo  += omega x (a s) + a s'
//!     ao  += alpha x (a s) - omega^2 a s + 2 omega x (a s') + a s''
//!   rotation s:  theta += s,  omega += s',  alpha += s''
//! ```
//! (`s'' = 0` for a degree of freedom: its acceleration is the unknown.) The Jacobian column of
//! dof `k` at a point `p` is `(a_k, 0)` for a translation and `(perp(p - o_k), 1)` for a rotation
//! about the origin `o_k` it acts at: the serial-chain formulas of robotics, in the plane.

use crate::drive::DriveValue;
use crate::math::{Vec2, Vec3, cross_sv, perp, rotate};
use crate::model::{BodyId, ElementaryAxis, Model, ModelBuildError, Motion};

/// How one degree of freedom moves the points downstream of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DofAxis {
    /// Translation along the world direction `axis`.
    Translation {
        /// Unit direction (world).
        axis: Vec2,
    },
    /// Rotation about the world point `origin`.
    Rotation {
        /// Centre of rotation (world, m).
        origin: Vec2,
    },
}

/// A degree of freedom on the path from the base to a body, in path order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathDof {
    /// Global dof index (main-system dofs come first in the global vector).
    pub dof: usize,
    /// Its axis at the current configuration.
    pub axis: DofAxis,
}

impl PathDof {
    /// Jacobian column `(du, dw, dphi)` of the point `p` (world) for this dof.
    #[inline]
    pub fn column(&self, p: Vec2) -> Vec3 {
        match self.axis {
            DofAxis::Translation { axis } => Vec3::new(axis.x, axis.y, 0.0),
            DofAxis::Rotation { origin } => {
                let c = perp(p - origin);
                Vec3::new(c.x, c.y, 1.0)
            }
        }
    }
}

/// Kinematic quantities of one body at the current `(q, q', t)`.
#[derive(Clone, Debug, Default)]
pub struct BodyKinematics {
    /// Pose of the body frame in the world: origin (m) and angle (rad).
    pub frame: crate::math::Pose2,
    /// Centre of mass in the world (m).
    pub com: Vec2,
    /// Velocity of the centre of mass (m/s).
    pub vel: Vec2,
    /// Angular velocity (rad/s).
    pub omega: f64,
    /// Acceleration of `(com, angle)` at `q'' = 0` (m/s^2, rad/s^2).
    pub bias: Vec3,
    /// Degrees of freedom that move the body, base first.
    pub path: Vec<PathDof>,
    /// Jacobian of `(com, angle)` with respect to the dofs of `path` (one column each).
    pub columns: Vec<(usize, Vec3)>,
}

/// Computes the kinematics of every body (tree order) at `(q, v, t)`, every drive evaluated
/// at the model time `t`; `out` is resized.
pub fn compute(model: &Model, q: &[f64], v: &[f64], t: f64, out: &mut Vec<BodyKinematics>) {
    let drives: Vec<DriveValue> = model.drives.iter().map(|d| d.drive.eval(t)).collect();
    compute_with_drives(model, q, v, &drives, out);
}

/// Computes the kinematics of every body (tree order) at `(q, v)` with the drives at the
/// values `drives` (one per [`Model::drives`], e.g. from a [`crate::schedule::Schedule`]);
/// `out` is resized.
pub fn compute_with_drives(
    model: &Model,
    q: &[f64],
    v: &[f64],
    drives: &[DriveValue],
    out: &mut Vec<BodyKinematics>,
) {
    out.resize_with(model.bodies.len(), Default::default);
    for (bi, joint) in model.joints.iter().enumerate() {
        // start from the parent's frame (or the base)
        let (mut o, mut theta, mut vo, mut omega, mut ao, mut alpha, mut path) = match joint.parent
        {
            None => (
                Vec2::zeros(),
                0.0,
                Vec2::zeros(),
                0.0,
                Vec2::zeros(),
                0.0,
                Vec::new(),
            ),
            Some(p) => {
                let k = &out[p.0];
                let fo = k.frame.pos;
                // velocity and bias of the parent's frame origin from its com values
                let r = fo - k.com;
                let vo = k.vel + cross_sv(k.omega, r);
                let alpha = k.bias.z;
                let ao = Vec2::new(k.bias.x, k.bias.y) + cross_sv(alpha, r) - k.omega * k.omega * r;
                (fo, k.frame.angle, vo, k.omega, ao, alpha, k.path.clone())
            }
        };
        for e in &joint.chain {
            let (s, sd, sdd, dof) = match e.motion {
                Motion::Constant(c) => (c, 0.0, 0.0, None),
                Motion::Dof(d) => (q[d.0], v[d.0], 0.0, Some(d.0)),
                Motion::Driven(d) => {
                    let dv = drives[d.0];
                    (dv.value, dv.rate, dv.accel, None)
                }
            };
            match e.axis {
                ElementaryAxis::TranslateU | ElementaryAxis::TranslateW => {
                    let local = if e.axis == ElementaryAxis::TranslateU {
                        Vec2::new(1.0, 0.0)
                    } else {
                        Vec2::new(0.0, 1.0)
                    };
                    let a = rotate(local, theta);
                    if let Some(d) = dof {
                        path.push(PathDof {
                            dof: d,
                            axis: DofAxis::Translation { axis: a },
                        });
                    }
                    let disp = a * s;
                    ao += cross_sv(alpha, disp) - omega * omega * disp
                        + 2.0 * cross_sv(omega, a * sd)
                        + a * sdd;
                    vo += cross_sv(omega, disp) + a * sd;
                    o += disp;
                }
                ElementaryAxis::Rotate => {
                    if let Some(d) = dof {
                        path.push(PathDof {
                            dof: d,
                            axis: DofAxis::Rotation { origin: o },
                        });
                    }
                    theta += s;
                    omega += sd;
                    alpha += sdd;
                }
            }
        }
        let body = &model.bodies[bi];
        let rc = rotate(body.com, theta);
        let com = o + rc;
        let k = &mut out[bi];
        k.frame = crate::math::Pose2::new(o, theta);
        k.com = com;
        k.vel = vo + cross_sv(omega, rc);
        k.omega = omega;
        let acc = ao + cross_sv(alpha, rc) - omega * omega * rc;
        k.bias = Vec3::new(acc.x, acc.y, alpha);
        k.columns.clear();
        k.columns
            .extend(path.iter().map(|pd| (pd.dof, pd.column(com))));
        k.path = path;
    }
}

/// `-d(J^T f)/dq` for a force `f` (N) applied at the centre of mass of a body with kinematics
/// `k`: the geometric stiffness of a configuration-dependent Jacobian, `nq x nq` row-major,
/// accumulated into `out` scaled by `scale`.
///
/// With `p` the point, path order `i(k)`, and `perp(perp(r)) = -r`:
/// `d col_k / d q_j` is, for a translation `k`: `perp(a_k)` if `j` is an upstream rotation,
/// else 0; for a rotation `k`: `-(p - o_k)` if `j` is an upstream rotation, 0 if an upstream
/// translation, and `d perp(p - o_k)/dq_j = perp(col_j(p))` if `j` is at or after `k`.
pub fn add_geometric_stiffness(
    k: &BodyKinematics,
    f: Vec2,
    nq: usize,
    scale: f64,
    out: &mut [f64],
) {
    let p = k.com;
    for (ik, dk) in k.path.iter().enumerate() {
        for (ij, dj) in k.path.iter().enumerate() {
            let dcol = match (dk.axis, dj.axis) {
                (DofAxis::Translation { axis }, DofAxis::Rotation { .. }) if ij < ik => perp(axis),
                (DofAxis::Translation { .. }, _) => Vec2::zeros(),
                (DofAxis::Rotation { origin }, DofAxis::Rotation { .. }) if ij < ik => {
                    -(p - origin)
                }
                (DofAxis::Rotation { .. }, DofAxis::Translation { .. }) if ij < ik => Vec2::zeros(),
                (DofAxis::Rotation { .. }, _) => {
                    let c = dj.column(p);
                    perp(Vec2::new(c.x, c.y))
                }
            };
            out[dk.dof * nq + dj.dof] -= scale * dcol.dot(&f);
        }
    }
}

/// Checks that the mass matrix at the initial configuration is positive definite, naming the
/// first dof that moves no inertia.
pub fn check_dofs_have_inertia(model: &Model) -> Result<(), ModelBuildError> {
    let nq = model.nq();
    if nq == 0 {
        return Ok(());
    }
    let q: Vec<f64> = model.dofs.iter().map(|d| d.initial_value).collect();
    let v = vec![0.0; nq];
    let mut kin = Vec::new();
    compute(model, &q, &v, 0.0, &mut kin);
    let m = mass_matrix(model, &kin);
    let scale = (0..nq).map(|i| m[(i, i)]).fold(0.0, f64::max);
    for i in 0..nq {
        if m[(i, i)] <= 1e-12 * scale || scale == 0.0 {
            return Err(ModelBuildError::MasslessDof {
                dof: model.dofs[i].name.clone(),
            });
        }
    }
    if m.clone().cholesky().is_none() {
        // dependent dofs (e.g. two rotations about the same point of a massless chain)
        return Err(ModelBuildError::MasslessDof {
            dof: model.dofs[nq - 1].name.clone(),
        });
    }
    Ok(())
}

/// The joint-space mass matrix `M = sum_b J_b^T diag(m, m, J) J_b` (nq x nq).
pub fn mass_matrix(model: &Model, kin: &[BodyKinematics]) -> nalgebra::DMatrix<f64> {
    let nq = model.nq();
    let mut m = nalgebra::DMatrix::zeros(nq, nq);
    for (b, k) in kin.iter().enumerate() {
        let body = &model.bodies[b];
        let w = [body.mass, body.mass, body.inertia];
        for &(i, ci) in &k.columns {
            for &(j, cj) in &k.columns {
                m[(i, j)] += w[0] * ci.x * cj.x + w[1] * ci.y * cj.y + w[2] * ci.z * cj.z;
            }
        }
    }
    m
}

/// Looks up a body's kinematics.
pub fn body(kin: &[BodyKinematics], b: BodyId) -> &BodyKinematics {
    &kin[b.0]
}
