//! The error of a URDF import: every variant names the URDF element at fault.

use mbs_core::Plane;
use std::path::PathBuf;

/// Why a URDF cannot be imported into the plane. Every variant names the URDF element.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfImportError {
    /// The URDF (or a mesh) file cannot be read.
    #[error("cannot read {}: {message}", .file.display())]
    Read {
        /// The file.
        file: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The URDF is not valid XML or not a valid URDF.
    #[error("{}{}: invalid URDF: {message}", .file.display(), line_suffix(*.line))]
    Parse {
        /// The file.
        file: PathBuf,
        /// The line the fault is on (1-based), when it is known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A joint's axis does not fit the plane: a revolute or continuous axis must be parallel to
    /// the plane normal, a prismatic axis must lie in the plane.
    #[error(
        "joint \"{joint}\" ({joint_type}): axis ({:.6}, {:.6}, {:.6}) {requirement} (normal of plane {plane}: ({:.0}, {:.0}, {:.0}))",
        .axis[0], .axis[1], .axis[2], .normal[0], .normal[1], .normal[2]
    )]
    NonPlanarJoint {
        /// The joint's name.
        joint: String,
        /// "revolute", "continuous" or "prismatic".
        joint_type: String,
        /// The axis, in the world at q = 0.
        axis: [f64; 3],
        /// What the axis must be.
        requirement: &'static str,
        /// The plane.
        plane: Plane,
        /// The plane normal `u x w`.
        normal: [f64; 3],
    },
    /// A joint type that has no planar counterpart here.
    #[error(
        "joint \"{joint}\": type {joint_type} cannot be imported into a plane (only revolute, continuous, prismatic and fixed)"
    )]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its type.
        joint_type: String,
    },
    /// A joint origin whose rotation is not about the plane normal.
    #[error(
        "joint \"{joint}\": origin rpy ({:.6}, {:.6}, {:.6}) is not a rotation about the normal of plane {plane}; the link frames must stay in the plane",
        .rpy[0], .rpy[1], .rpy[2]
    )]
    OffPlaneOrigin {
        /// The joint's name.
        joint: String,
        /// Its origin's roll, pitch and yaw (rad).
        rpy: [f64; 3],
        /// The plane.
        plane: Plane,
    },
    /// The links and joints do not form a tree.
    #[error("the links and joints do not form a tree: {message}")]
    NotATree {
        /// What is wrong, naming links and joints.
        message: String,
        /// The link or joint at fault, when one is.
        element: Option<UrdfElement>,
    },
    /// A joint's value that cannot be used (an origin too far away).
    #[error("joint \"{joint}\": {message}")]
    BadJoint {
        /// The joint's name.
        joint: String,
        /// What is wrong.
        message: String,
    },
    /// A link's inertial data are unusable.
    #[error("link \"{link}\": {message}")]
    BadInertial {
        /// The link's name.
        link: String,
        /// What is wrong.
        message: String,
    },
    /// A link's projected collision geometry has no area.
    #[error(
        "link \"{link}\": its collision geometry projects onto plane {plane} with no area; remove the collision or give it extent in the plane"
    )]
    DegenerateOutline {
        /// The link's name.
        link: String,
        /// The plane.
        plane: Plane,
    },
    /// A mesh that cannot be used.
    #[error("link \"{link}\": mesh \"{filename}\": {message}")]
    Mesh {
        /// The link's name.
        link: String,
        /// The mesh file name as written.
        filename: String,
        /// What is wrong.
        message: String,
    },
    /// An error of the element on `line` of the URDF file `file`.
    #[error("{}:{line}: {error}", .file.display())]
    At {
        /// The URDF file.
        file: PathBuf,
        /// The line of the element's start tag (1-based).
        line: usize,
        /// The error.
        error: Box<UrdfImportError>,
    },
    /// A `package://` URI whose package is unknown.
    #[error(
        "cannot resolve \"{uri}\": add `package_paths = {{ {package} = \"dir\" }}` to the [[urdf]] entry (tried {})",
        .tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    Package {
        /// The URI.
        uri: String,
        /// The package name.
        package: String,
        /// Paths tried.
        tried: Vec<PathBuf>,
    },
}

/// A link or joint of a URDF file, by its name: the `nth` (from 0) element of that kind with
/// that name (a link defined twice is at fault in its second definition).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UrdfElement {
    /// `"link"`, `"joint"` or `"robot"`.
    pub kind: &'static str,
    /// Its `name` attribute.
    pub name: String,
    /// Which of the elements of that kind and name.
    pub nth: usize,
}

impl UrdfElement {
    /// The first link called `name`.
    pub fn link(name: &str) -> Self {
        Self {
            kind: "link",
            name: name.into(),
            nth: 0,
        }
    }

    /// The first joint called `name`.
    pub fn joint(name: &str) -> Self {
        Self {
            kind: "joint",
            name: name.into(),
            nth: 0,
        }
    }
}

impl UrdfImportError {
    /// The link or joint the error is about, when it is about one.
    pub fn element(&self) -> Option<UrdfElement> {
        use UrdfImportError::*;
        match self {
            NonPlanarJoint { joint, .. }
            | UnsupportedJoint { joint, .. }
            | OffPlaneOrigin { joint, .. }
            | BadJoint { joint, .. } => Some(UrdfElement::joint(joint)),
            BadInertial { link, .. } | DegenerateOutline { link, .. } | Mesh { link, .. } => {
                Some(UrdfElement::link(link))
            }
            NotATree { element, .. } => element.clone(),
            _ => None,
        }
    }
}

fn line_suffix(line: Option<usize>) -> String {
    line.map(|l| format!(":{l}")).unwrap_or_default()
}
