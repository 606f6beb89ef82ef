//! A body as a contact reads it: its pose (centre of mass and the cosine and sine of its angle)
//! and its twist.

use crate::dual::{Dual6, V2};
use mbs_core::Vec2;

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
