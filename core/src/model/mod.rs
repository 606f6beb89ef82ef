//! The compiled model: bodies, generalized joints, drives and force elements.
//!
//! A [`Model`] is immutable once built. It is what the model file compiles to; everything that
//! changes during a run lives in [`crate::State`], and the options of a run apart, in
//! [`crate::SimOptions`].

mod body;
mod build;
mod error;
mod joint;
mod rebase;

pub use body::{Body, ContactSurface, SurfaceTag};
pub use build::ModelParts;
pub use error::ModelBuildError;
pub use joint::{Dof, DofKind, Elementary, ElementaryAxis, Joint, Motion, NamedDrive};

use crate::force::ForceSlot;
use crate::math::Vec2;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Index of a main-system body in [`Model::bodies`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct BodyId(pub usize);

/// Index of a joint coordinate (degree of freedom) of the main system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct DofId(pub usize);

/// Index of a drive in [`Model::drives`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct DriveId(pub usize);

/// The plane of 3-D space the model lives in, named by its (horizontal, vertical) axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Plane {
    /// `u = Y`, `w = Z` (the default).
    #[default]
    YZ,
    /// `u = X`, `w = Z`.
    XZ,
    /// `u = X`, `w = Y`.
    XY,
}

impl Plane {
    /// Indices of the 3-D axes that are `u`, `w` and the plane normal.
    pub fn axes(self) -> [usize; 3] {
        match self {
            Plane::YZ => [1, 2, 0],
            Plane::XZ => [0, 2, 1],
            Plane::XY => [0, 1, 2],
        }
    }
}

impl fmt::Display for Plane {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Plane::YZ => "YZ",
            Plane::XZ => "XZ",
            Plane::XY => "XY",
        })
    }
}

/// The compiled, immutable model of the main system.
pub struct Model {
    /// Model name.
    pub name: String,
    /// The plane of the model.
    pub plane: Plane,
    /// Gravitational acceleration `(u, w)` (m/s^2); usually `(0, -9.81)`.
    pub gravity: Vec2,
    /// Bodies, ordered so that a parent comes before its children (nbody).
    pub bodies: Vec<Body>,
    /// Joints; `joints[i].child == BodyId(i)` (nbody).
    pub joints: Vec<Joint>,
    /// Degrees of freedom of the main system, in joint order (nq).
    pub dofs: Vec<Dof>,
    /// Drives (ndrive).
    pub drives: Vec<NamedDrive>,
    /// Force elements acting on the main system, gravity first when it is non-zero (nforce).
    pub forces: Vec<ForceSlot>,
}

impl Model {
    /// Number of main-system degrees of freedom.
    pub fn nq(&self) -> usize {
        self.dofs.len()
    }

    /// Looks a body up by name.
    pub fn body_id(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(BodyId)
    }

    /// Looks a dof up by name.
    pub fn dof_id(&self, name: &str) -> Option<DofId> {
        self.dofs.iter().position(|d| d.name == name).map(DofId)
    }

    /// Looks a drive up by name.
    pub fn drive_id(&self, name: &str) -> Option<DriveId> {
        self.drives.iter().position(|d| d.name == name).map(DriveId)
    }

    /// Looks a force element up by name: its index in [`Model::forces`].
    pub fn force_index(&self, name: &str) -> Option<usize> {
        self.forces.iter().position(|f| f.name == name)
    }

    /// True when the body's motion has no degree of freedom (fixed or fully driven).
    pub fn is_prescribed(&self, body: BodyId) -> bool {
        let mut b = Some(body);
        while let Some(id) = b {
            let j = &self.joints[id.0];
            if j.chain.iter().any(|e| matches!(e.motion, Motion::Dof(_))) {
                return false;
            }
            b = j.parent;
        }
        true
    }
}

impl fmt::Debug for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Model")
            .field("name", &self.name)
            .field("bodies", &self.bodies.len())
            .field("dofs", &self.dofs.len())
            .field("forces", &self.forces.len())
            .finish()
    }
}
