//! What every evaluation reads: the step context and a subsystem's own coordinates.

use crate::assembly::JacobianPolicy;
use crate::math::Vec2;

/// Numbers every stage of one evaluation reads (Box2D's step context): made once per step
/// and evaluation point, with a new [`StepContext::point`] whenever the coordinates change.
#[derive(Clone, Copy, Debug)]
pub struct StepContext {
    /// Time at which forces are evaluated (s).
    pub t: f64,
    /// Time at the start of the step (s).
    pub t_start: f64,
    /// Step size (s).
    pub h: f64,
    /// Gravity `(u, w)` (m/s^2).
    pub gravity: Vec2,
    /// Jacobian policy of the run.
    pub policy: JacobianPolicy,
    /// Names the coordinates of the evaluation: every call that gets the same non-zero
    /// `point` sees the same `q` and `v`, bit for bit, so that a subsystem may keep what it
    /// derived from them (the simulation draws a new one from [`StepContext::new_point`]
    /// whenever the coordinates may have changed). 0 promises nothing.
    pub point: u64,
}

impl StepContext {
    /// A point number that no other evaluation in this process has had (never 0).
    pub fn new_point() -> u64 {
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    }
}

/// A subsystem's own slice of the global coordinates.
#[derive(Clone, Copy, Debug)]
pub struct Coords<'a> {
    /// Positions (m, rad), own range.
    pub q: &'a [f64],
    /// Velocities (m/s, rad/s), own range.
    pub v: &'a [f64],
}
