//! Why the parts of a model do not form a valid model.

use crate::drive::DriveError;
use crate::geometry::PolygonError;

/// Why the parts do not form a valid model. Each variant names the element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelBuildError {
    /// Two bodies, joints, drives or dofs share a name.
    #[error("duplicate {what} name \"{name}\"")]
    DuplicateName {
        /// "body", "joint", "drive" or "force element".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A body's mass or inertia is negative or not finite.
    #[error("body \"{body}\": {field} must be finite and non-negative, got {value}")]
    BadInertia {
        /// Body name.
        body: String,
        /// "mass" or "inertia".
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// A body's contact outline is invalid.
    #[error("body \"{body}\": contact polygon: {source}")]
    Outline {
        /// Body name.
        body: String,
        /// What is wrong.
        source: PolygonError,
    },
    /// A body has no joint, or more than one.
    #[error(
        "body \"{body}\" has {count} joints; every body needs exactly one (a single `tc` fixes it)"
    )]
    JointCount {
        /// Body name.
        body: String,
        /// Number of joints whose child it is.
        count: usize,
    },
    /// Joints form a cycle: the topology must be a tree rooted at the base.
    #[error("joint \"{joint}\" closes a loop; the joints must form a tree rooted at the base")]
    Cycle {
        /// A joint on the loop.
        joint: String,
    },
    /// An index points nowhere.
    #[error("{element}: {what} {index} does not exist")]
    BadReference {
        /// Which element refers.
        element: String,
        /// "body", "dof" or "drive".
        what: &'static str,
        /// The index.
        index: usize,
    },
    /// A drive is invalid.
    #[error("drive \"{drive}\": {source}")]
    Drive {
        /// Drive name.
        drive: String,
        /// What is wrong.
        source: DriveError,
    },
    /// A degree of freedom moves no mass: the mass matrix would be singular.
    #[error("degree of freedom \"{dof}\" moves no mass or inertia; the mass matrix is singular")]
    MasslessDof {
        /// Dof name.
        dof: String,
    },
    /// A dof's initial value or rate is not finite.
    #[error("degree of freedom \"{dof}\": initial value and rate must be finite")]
    BadInitial {
        /// Dof name.
        dof: String,
    },
    /// Gravity is not finite.
    #[error("gravity must be finite")]
    BadGravity,
    /// A force element got the wrong number of ports.
    #[error("force element \"{element}\" needs {expected} attachments, got {found}")]
    PortMismatch {
        /// Element name.
        element: String,
        /// Number it needs.
        expected: usize,
        /// Number given.
        found: usize,
    },
    /// An element of a model has no namesake in the model that should extend it
    /// ([`super::Model::extended_to`]).
    #[error("{what} \"{name}\" of the model is missing in the model that should extend it")]
    MissingInExtension {
        /// "body", "joint", "dof", "drive" or "force element".
        what: &'static str,
        /// Its name.
        name: String,
    },
    /// An element of a model differs from its namesake in the model that should extend it
    /// ([`super::Model::extended_to`]).
    #[error("{what} \"{name}\" differs in the model that should extend it: its {field}")]
    DiffersInExtension {
        /// "model", "body", "joint", "dof", "drive" or "force element".
        what: &'static str,
        /// Its name.
        name: String,
        /// What differs, e.g. "mass", "parent", "chain" or "ports".
        field: &'static str,
    },
    /// A port is of the wrong kind (a body where a dof is needed, or the reverse).
    #[error(
        "force element \"{element}\": attachment {port} is of the wrong kind (body vs degree of freedom)"
    )]
    PortKind {
        /// Element name.
        element: String,
        /// Index of the port.
        port: usize,
    },
}
