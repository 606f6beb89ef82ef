//! How a subsystem sees main-system bodies and hands reactions back to them.

use crate::geometry::Polygon;
use crate::math::{Pose2, Vec2, Vec3, Wrench2};
use crate::model::{BodyId, SurfaceTag};

/// A main-system body as another subsystem sees it.
#[derive(Clone, Debug)]
pub struct ContactBody {
    /// The body.
    pub body: BodyId,
    /// Its outline in the body frame (m), counter-clockwise.
    pub outline: Polygon,
    /// What kind of surface it is (the subsystem picks its contacts' constants by it).
    pub tag: SurfaceTag,
    /// Pose of the body frame in the world.
    pub frame: Pose2,
    /// Centre of mass in the world (m).
    pub com: Vec2,
    /// Velocity of the centre of mass (m/s).
    pub vel: Vec2,
    /// Angular velocity (rad/s).
    pub omega: f64,
    /// Mass of the body (kg).
    pub mass: f64,
    /// True when no degree of freedom moves the body (fixed or driven): its motion is
    /// prescribed, so it acts like a body of infinite mass.
    pub prescribed: bool,
    /// `(global dof, column)` pairs of the Jacobian of `(com, angle)`.
    pub columns: Vec<(usize, Vec3)>,
}

/// The read-only view of main-system bodies with contact outlines.
pub trait Contactable {
    /// The bodies that have a contact outline, at the current configuration.
    fn contact_bodies(&self) -> &[ContactBody];

    /// The name of a body, for messages (`None` when the view does not know it).
    fn body_name(&self, _body: BodyId) -> Option<&str> {
        None
    }
}

impl Contactable for () {
    fn contact_bodies(&self) -> &[ContactBody] {
        &[]
    }
}

/// Wrenches that subsystems apply to main-system bodies during one evaluation.
#[derive(Clone, Debug, Default)]
pub struct BodyLoads {
    /// One wrench per main-system body (about its centre of mass).
    pub wrenches: Vec<Wrench2>,
}

impl BodyLoads {
    /// Sets every wrench to zero, for `nbody` bodies.
    pub fn reset(&mut self, nbody: usize) {
        self.wrenches.clear();
        self.wrenches.resize(nbody, Wrench2::ZERO);
    }

    /// Adds a wrench on a body.
    #[inline]
    pub fn add(&mut self, body: BodyId, w: Wrench2) {
        self.wrenches[body.0] += w;
    }
}
