//! The file format, version 1: what users write, as serde types.
//!
//! These types are the parsed file, before names are resolved and values checked (that is
//! [`crate::compile`]'s job). They serialize back to TOML with [`ModelFile::to_toml_string`].
//! Every table rejects unknown keys. Lengths are in m, angles in rad (keys ending in `_deg`
//! take degrees), masses in kg, times in s; points and vectors are `[u, w]` pairs in the model
//! plane.
//!
//! One file per section: `file.rs` (the file and `[model]`), `body.rs`, `joint.rs` (joints and
//! chain elements), `drive.rs`, `force.rs`, `options.rs` (`[integrator]`, `[output]`),
//! `urdf.rs` and `stage.rs` (`[[stages]]`, read generically: a stage's kind is compiled
//! elsewhere). A force element's keys depend on its `kind`: each kind is a struct of its own,
//! listed once in [`ForceKind`]; `kinds.rs` declares such enums of kinds, and `force_read.rs`
//! reads an element by its kind and words its errors.

mod body;
mod drive;
mod file;
mod force;
mod force_read;
mod help;
mod joint;
mod kinds;
mod options;
mod pair;
mod stage;
mod urdf;

pub use body::BodyDef;
pub use drive::DriveDef;
pub use file::{ModelFile, ModelSection};
pub use force::{
    Attach, BodyDampingDef, BodyForceDef, ForceDef, ForceKind, JointSpringDamperDef, PluginDef,
    PointSpringDamperDef,
};
pub(crate) use force_read::located_error as located_force_error;
pub(crate) use help::{expected_keys, key_hint};
pub use joint::{Axis, ChainElement, JointDef};
pub use options::{AdaptiveSection, IntegratorSection, OutputSection};
pub use stage::StageDef;
pub(crate) use stage::read_stages;
pub use urdf::UrdfInclude;

// the default parent of joints and URDF includes: the fixed base
fn base() -> String {
    "base".to_string()
}

// the default parent is not written back
fn is_base(s: &String) -> bool {
    s == "base"
}
