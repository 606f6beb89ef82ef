//! Small planar algebra: vectors, poses, the 2-D cross product.
//!
//! Everything is `f64` and SI. The plane's axes are called `u` (horizontal) and `w` (vertical,
//! against gravity); in code they are the `x` and `y` components of a [`Vec2`].

use serde::{Deserialize, Serialize};

/// A planar vector `(u, w)`, in metres unless a field says otherwise.
pub type Vec2 = nalgebra::Vector2<f64>;
/// A 3x3 matrix, used for per-body blocks over `(u, w, phi)`.
pub type Mat3 = nalgebra::Matrix3<f64>;
/// A 3-vector over `(u, w, phi)`: a body's coordinates, twist or wrench.
pub type Vec3 = nalgebra::Vector3<f64>;

/// The 2-D cross product `a.x b.y - a.y b.x` (the normal component of `a x b`).
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `omega x r` for an angular velocity `omega` about the plane normal: `(-omega r.y, omega r.x)`.
#[inline]
pub fn cross_sv(omega: f64, r: Vec2) -> Vec2 {
    Vec2::new(-omega * r.y, omega * r.x)
}

/// `r` rotated by +90 degrees: `(-r.y, r.x)`.
#[inline]
pub fn perp(r: Vec2) -> Vec2 {
    Vec2::new(-r.y, r.x)
}

/// `r` rotated by `angle` radians (counter-clockwise).
#[inline]
pub fn rotate(r: Vec2, angle: f64) -> Vec2 {
    let (s, c) = angle.sin_cos();
    Vec2::new(c * r.x - s * r.y, s * r.x + c * r.y)
}

/// `r` rotated by the rotation whose sine and cosine are given.
#[inline]
pub fn rotate_sc(r: Vec2, s: f64, c: f64) -> Vec2 {
    Vec2::new(c * r.x - s * r.y, s * r.x + c * r.y)
}

/// A planar pose: position of a frame's origin (m) and its rotation (rad, counter-clockwise).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Pose2 {
    /// Origin of the frame in the parent frame (m).
    pub pos: Vec2,
    /// Rotation of the frame relative to the parent frame (rad).
    pub angle: f64,
}

impl Pose2 {
    /// The identity pose.
    pub const IDENTITY: Pose2 = Pose2 {
        pos: Vec2::new(0.0, 0.0),
        angle: 0.0,
    };

    /// A pose from its origin and angle.
    pub fn new(pos: Vec2, angle: f64) -> Self {
        Self { pos, angle }
    }

    /// Maps a point given in this frame to the parent frame.
    #[inline]
    pub fn transform_point(&self, p: Vec2) -> Vec2 {
        self.pos + rotate(p, self.angle)
    }

    /// Maps a direction given in this frame to the parent frame.
    #[inline]
    pub fn transform_vector(&self, d: Vec2) -> Vec2 {
        rotate(d, self.angle)
    }

    /// Maps a point given in the parent frame into this frame.
    #[inline]
    pub fn inverse_transform_point(&self, p: Vec2) -> Vec2 {
        rotate(p - self.pos, -self.angle)
    }
}

/// Velocity of a planar rigid body: velocity of a reference point (m/s) and angular velocity (rad/s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Twist2 {
    /// Velocity of the reference point (m/s).
    pub vel: Vec2,
    /// Angular velocity about the plane normal (rad/s).
    pub omega: f64,
}

impl Twist2 {
    /// Velocity of the point at offset `r` (m) from the reference point.
    #[inline]
    pub fn point_velocity(&self, r: Vec2) -> Vec2 {
        self.vel + cross_sv(self.omega, r)
    }
}

/// A force (N) and a moment (N m) about a body's centre of mass.
///
/// In the plane-strain convention of the Ballast subsystem, forces are per unit of out-of-plane
/// thickness when the bodies are prisms of thickness 1 m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Wrench2 {
    /// Force (N).
    pub force: Vec2,
    /// Moment about the centre of mass (N m).
    pub moment: f64,
}

impl Wrench2 {
    /// The zero wrench.
    pub const ZERO: Wrench2 = Wrench2 {
        force: Vec2::new(0.0, 0.0),
        moment: 0.0,
    };

    /// The wrench of force `f` applied at offset `r` from the centre of mass.
    #[inline]
    pub fn at(f: Vec2, r: Vec2) -> Self {
        Self {
            force: f,
            moment: cross(r, f),
        }
    }
}

impl std::ops::AddAssign for Wrench2 {
    fn add_assign(&mut self, o: Self) {
        self.force += o.force;
        self.moment += o.moment;
    }
}

impl std::ops::Neg for Wrench2 {
    type Output = Wrench2;
    fn neg(self) -> Self {
        Wrench2 {
            force: -self.force,
            moment: -self.moment,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn pose_inverse_undoes_transform() {
        let p = Pose2::new(Vec2::new(1.0, -2.0), 0.7);
        let x = Vec2::new(0.3, 0.4);
        let back = p.inverse_transform_point(p.transform_point(x));
        assert_relative_eq!(back, x, epsilon = 1e-14);
    }

    #[test]
    fn cross_sv_is_omega_cross_r() {
        let r = Vec2::new(2.0, 3.0);
        assert_eq!(cross_sv(2.0, r), Vec2::new(-6.0, 4.0));
        assert_eq!(perp(r), cross_sv(1.0, r));
    }

    #[test]
    fn wrench_at_offset_has_moment_r_cross_f() {
        let w = Wrench2::at(Vec2::new(0.0, 10.0), Vec2::new(2.0, 0.0));
        assert_eq!(w.moment, 20.0);
    }
}
