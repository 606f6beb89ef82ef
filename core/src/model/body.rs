//! Bodies and their contact outlines.

use crate::geometry::Polygon;
use crate::math::Vec2;
use serde::{Deserialize, Serialize};

/// How a subsystem should treat contacts with a body's outline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceRole {
    /// An external object such as a sleeper or a tamping tine.
    #[default]
    External,
    /// A vertical wall (side of a box).
    VerticalWall,
    /// A horizontal wall (bottom of a box, base).
    HorizontalWall,
}

/// A contact outline attached to a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactSurface {
    /// Counter-clockwise outline in the body frame (m).
    pub outline: Polygon,
    /// Pair type of contacts with this outline.
    pub role: SurfaceRole,
}

/// A rigid body of the main system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Unique name.
    pub name: String,
    /// Mass (kg); zero for a massless (fictive) body.
    pub mass: f64,
    /// Moment of inertia about the centre of mass, about the plane normal (kg m^2).
    pub inertia: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vec2,
    /// Optional contact outline.
    pub surface: Option<ContactSurface>,
}
