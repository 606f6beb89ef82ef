//! The stages of a model file as its loader hands them on: each `[[stages]]` entry with its
//! keys and their locations, for the compiler of stage kinds (which lives outside this crate:
//! this crate knows no stage kind). A stage's kind reads its own keys with
//! [`RawStage::deserialize`] and locates its semantic errors with [`RawStage::locate`].
//!
//! A stage may add main-system bodies (`bodies = ["sleeper"]`): such a body is held out of the
//! base model together with its joint and every force element that names it (an element
//! enters with the latest stage among the bodies it names); drives and the parts of the
//! subsystems' sections are in every model. [`crate::LoadedModel::model_at`] is the model in
//! force during a stage, each stage's model extending the one before it
//! ([`mbs_core::Model::extends`]).

use crate::error::{Location, ModelError};
use crate::schema::StageDef;
use crate::source::{ElemPath, Source};
use std::sync::Arc;

/// One `[[stages]]` entry of a loaded model: its name, kind and the bodies it adds, its other
/// keys raw, and the document to locate them in.
#[derive(Clone, Debug)]
pub struct RawStage {
    /// The entry's index in `[[stages]]` (the stages run in this order).
    pub index: usize,
    /// The stage's name (unique, directory-safe).
    pub name: String,
    /// The stage's kind, for the compiler of stage kinds.
    pub kind: String,
    /// The main-system bodies this stage adds, by name.
    pub bodies: Vec<String>,
    /// Every other key of the entry.
    pub table: toml::Table,
    source: Arc<Source>,
}

impl RawStage {
    /// The stage `def`, entry `index` of the model file `source`.
    pub(crate) fn new(index: usize, def: &StageDef, source: Arc<Source>) -> Self {
        RawStage {
            index,
            name: def.name.clone(),
            kind: def.kind.clone(),
            bodies: def.bodies.clone(),
            table: def.table.clone(),
            source,
        }
    }

    /// The model file's document, to locate errors in it.
    pub fn source(&self) -> &Arc<Source> {
        &self.source
    }

    /// The path of the entry in the model file, `stages[index]`.
    pub fn root(&self) -> ElemPath {
        ElemPath::root().key("stages").index(self.index)
    }

    /// The location of a key of the entry, `stages[index].key` (a path inside it may be written
    /// like `rest.max_speed` or `points[2]`), or of the entry itself for `""`; for the semantic
    /// errors of the stage's kind.
    pub fn locate(&self, key: &str) -> Location {
        self.source.locate(&self.root().relative(key))
    }

    /// Deserializes the entry's other keys ([`RawStage::table`], without `name`, `kind` and
    /// `bodies`) into `T`, whose types should `deny_unknown_fields`, with errors located at the
    /// offending key in the model file: `model.toml:40:1: stages[1] ("settle").duration: ...`.
    pub fn deserialize<T: serde::de::DeserializeOwned>(&self) -> Result<T, ModelError> {
        let value = toml::Value::Table(self.table.clone());
        serde_path_to_error::deserialize(value)
            .map_err(|e| self.source.serde_error(e.path(), e.inner(), &self.root()))
    }
}
