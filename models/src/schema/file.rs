//! The model file as a whole and its `[model]` section.

use super::{
    BodyDef, DriveDef, ForceDef, IntegratorSection, JointDef, OutputSection, StageDef, UrdfInclude,
};
use mbs_core::Plane;
use serde::{Deserialize, Serialize};

/// A whole model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Format version; must be 1.
    pub version: u32,
    /// Name, plane and gravity.
    pub model: ModelSection,
    /// Rigid bodies of the main system.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodyDef>,
    /// Generalized joints, one per body.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joints: Vec<JointDef>,
    /// Named functions of time used by `tt` / `rt` elements and by body forces.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub drives: Vec<DriveDef>,
    /// Force elements (gravity is added automatically and is not listed).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub forces: Vec<ForceDef>,
    /// Integrator options; omitted keys take the core's defaults.
    #[serde(default, skip_serializing_if = "IntegratorSection::is_empty")]
    pub integrator: IntegratorSection,
    /// What to record.
    #[serde(default, skip_serializing_if = "OutputSection::is_empty")]
    pub output: OutputSection,
    /// URDF files whose links and joints become bodies and joints of this model.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub urdf: Vec<UrdfInclude>,
    /// The stages a run chains, in order: each names its kind, the bodies it adds to the main
    /// system and the keys of its kind (compiled elsewhere, see [`crate::RawStage`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<StageDef>,
    /// The sections that subsystems own (`[ballast]`), by key, kept raw: each is compiled by
    /// its subsystem's registered [`crate::SectionCompiler`], not here. Read from the file
    /// for the keys the load's registry knows, written back after the other sections.
    #[serde(skip)]
    pub sections: std::collections::BTreeMap<String, toml::Table>,
}

/// `[model]`: name, plane and gravity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// Name of the model (free text).
    pub name: String,
    /// Plane of 3-D space the model lives in: `"YZ"` (default), `"XZ"` or `"XY"`. Only input
    /// (URDF import) and 3-D output depend on it.
    #[serde(default)]
    pub plane: Plane,
    /// Gravitational acceleration `[u, w]` (m/s^2); default `[0, -9.81]`.
    #[serde(default = "default_gravity", deserialize_with = "super::pair::one")]
    pub gravity: [f64; 2],
    /// Optional description (free text).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

fn default_gravity() -> [f64; 2] {
    [0.0, -9.81]
}

impl ModelFile {
    /// Writes the model back out as TOML (it loads again to the same model).
    ///
    /// Comments and the original key order are not kept: keys come in a fixed, natural order,
    /// chain elements one per line; angles are written in rad and defaults explicitly.
    pub fn to_toml_string(&self) -> Result<String, toml::ser::Error> {
        crate::writer::to_toml(self)
    }
}
