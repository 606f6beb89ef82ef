//! `[[urdf]]`: URDF files included in a model.

use super::{base, is_base};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `[[urdf]]`: a URDF file whose links and joints become bodies and joints of the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UrdfInclude {
    /// The URDF file, relative to the model file, or `package://NAME/...`.
    pub file: String,
    /// Directories of ROS packages, `{ NAME = "dir" }`, relative to the model file; used for
    /// `package://NAME/...` in `file` and in mesh file names.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub package_paths: BTreeMap<String, String>,
    /// The body the URDF's root link is fixed to, or `"base"` (the default).
    #[serde(default = "base", skip_serializing_if = "is_base")]
    pub parent: String,
    /// Prefix added to every link, joint and dof name (default none).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub prefix: String,
    /// Position `[u, w]` of the root link's frame in the parent's frame (m); default `[0, 0]`.
    #[serde(
        default,
        skip_serializing_if = "is_zero2",
        deserialize_with = "super::pair::one"
    )]
    pub offset: [f64; 2],
    /// Rotation of the root link's frame relative to the parent's (rad); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
    /// The same rotation in degrees.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
}

fn is_zero2(v: &[f64; 2]) -> bool {
    v[0] == 0.0 && v[1] == 0.0
}
