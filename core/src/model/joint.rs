//! Generalized joints: chains of elementary transformations, their degrees of freedom and
//! drives.

use super::{BodyId, DofId, DriveId};
use crate::drive::Drive;
use serde::{Deserialize, Serialize};

/// The axis of an elementary transformation, in the frame reached so far along the chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ElementaryAxis {
    /// Translation along the local horizontal axis `u`.
    TranslateU,
    /// Translation along the local vertical axis `w`.
    TranslateW,
    /// Rotation about the plane normal.
    Rotate,
}

/// What sets the value of an elementary transformation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Motion {
    /// A constant (m or rad): `tc` / `rc`.
    Constant(f64),
    /// A degree of freedom: `tv` / `rv`.
    Dof(DofId),
    /// A prescribed function of time: `tt` / `rt`.
    Driven(DriveId),
}

/// One elementary transformation of a generalized joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Elementary {
    /// Its axis.
    pub axis: ElementaryAxis,
    /// Its value.
    pub motion: Motion,
}

impl Elementary {
    /// The chain of a body moving freely in the plane (or driven in all three directions):
    /// translation along u, then along w, then rotation about the normal.
    pub fn planar(u: Motion, w: Motion, rotation: Motion) -> Vec<Elementary> {
        vec![
            Elementary {
                axis: ElementaryAxis::TranslateU,
                motion: u,
            },
            Elementary {
                axis: ElementaryAxis::TranslateW,
                motion: w,
            },
            Elementary {
                axis: ElementaryAxis::Rotate,
                motion: rotation,
            },
        ]
    }
}

/// A generalized joint: the child body's frame is the parent's frame (or the base) followed by
/// the chain of elementary transformations, in order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// Unique name.
    pub name: String,
    /// The parent body, or `None` for the base.
    pub parent: Option<BodyId>,
    /// The child body.
    pub child: BodyId,
    /// The chain, applied left to right.
    pub chain: Vec<Elementary>,
}

/// Whether a degree of freedom is a length or an angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum DofKind {
    /// A translation (m).
    Translation,
    /// A rotation (rad).
    Rotation,
}

/// A joint coordinate of the main system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dof {
    /// Name, `joint[index]` unless the model gave one.
    pub name: String,
    /// The joint it belongs to (index into [`Model::joints`]).
    pub joint: usize,
    /// Length or angle.
    pub kind: DofKind,
    /// Initial value (m or rad).
    pub initial_value: f64,
    /// Initial rate (m/s or rad/s).
    pub initial_rate: f64,
}

/// A named drive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedDrive {
    /// Unique name.
    pub name: String,
    /// The function of time.
    pub drive: Drive,
}
