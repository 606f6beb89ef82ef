//! Bodies and their contact outlines.

use crate::geometry::Polygon;
use crate::math::Vec2;
use serde::{Deserialize, Serialize};

/// What kind of surface a contact outline is, as the subsystems name it (the Ballast
/// subsystem knows `external`, `vertical_wall` and `horizontal_wall`). The core carries the
/// tag and never reads it: each subsystem maps the tags it knows to its own pair types, and
/// the model loader rejects a tag that no registered subsystem knows.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SurfaceTag(pub String);

impl SurfaceTag {
    /// A tag of this name.
    pub fn new(name: impl Into<String>) -> Self {
        SurfaceTag(name.into())
    }

    /// The tag's name.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for SurfaceTag {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// A contact outline attached to a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactSurface {
    /// Counter-clockwise outline in the body frame (m).
    pub outline: Polygon,
    /// What kind of surface it is, for the subsystems that touch it.
    pub tag: SurfaceTag,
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
