//! `[[stages]]`: the stages a run chains (a fill, then a compaction, then a sleeper placed on
//! the settled medium, ...), read generically. This crate knows no stage kind: it reads each
//! entry's `name`, `kind` and `bodies` and keeps every other key raw for the compiler of the
//! stage's kind ([`crate::RawStage`]).

use crate::error::ModelError;
use crate::source::{ElemPath, Source};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// One `[[stages]]` entry as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageDef {
    /// The stage's name: unique among the stages and safe for a directory name (ASCII
    /// letters, digits, `-` and `_`).
    pub name: String,
    /// The stage's kind, e.g. `fill`; the compiler of stage kinds checks it, not this crate.
    pub kind: String,
    /// The names of the `[[bodies]]` this stage adds to the main system (with their joints and
    /// the force elements that name them); empty for a stage that adds none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<String>,
    /// Every other key of the entry, for the compiler of the stage's kind.
    #[serde(flatten)]
    pub table: toml::Table,
}

/// What a missing key of a stage means.
fn hint(key: &str) -> String {
    match key {
        "name" => "the stage's name, also that of its output directory".into(),
        _ => "which kind of stage, e.g. `fill`".into(),
    }
}

// a stage name can name a directory on every system
fn directory_safe(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Reads the value of the file's `stages` key: an array of tables, each with a `name` and a
/// `kind` (strings), optional `bodies` (strings) and any other keys. Names are unique and
/// directory-safe. Every error is located at the entry or the key.
pub(crate) fn read_stages(src: &Source, value: toml::Value) -> Result<Vec<StageDef>, ModelError> {
    let root = ElemPath::root().key("stages");
    let toml::Value::Array(items) = value else {
        return Err(ModelError::Schema {
            at: src.locate(&root),
            message: "`stages` must be an array of tables: write each stage as `[[stages]]`".into(),
        });
    };
    let mut stages: Vec<StageDef> = Vec::with_capacity(items.len());
    let mut first: HashMap<String, usize> = HashMap::new();
    for (i, item) in items.into_iter().enumerate() {
        let p = root.clone().index(i);
        let toml::Value::Table(mut table) = item else {
            return Err(ModelError::Schema {
                at: src.locate(&p),
                message: "a stage must be a table with a `name` and a `kind`".into(),
            });
        };
        let mut string = |key: &str| match table.remove(key) {
            Some(toml::Value::String(s)) => Ok(s),
            Some(_) => Err(ModelError::Schema {
                at: src.locate(&p.clone().key(key)),
                message: format!("`{key}` must be a string"),
            }),
            None => Err(ModelError::MissingKey {
                at: src.locate(&p),
                key: key.to_string(),
                hint: hint(key),
            }),
        };
        let name = string("name")?;
        let kind = string("kind")?;
        let bodies = match table.remove("bodies") {
            None => Vec::new(),
            Some(toml::Value::Array(names)) => names
                .into_iter()
                .enumerate()
                .map(|(j, v)| match v {
                    toml::Value::String(s) => Ok(s),
                    _ => Err(ModelError::Schema {
                        at: src.locate(&p.clone().key("bodies").index(j)),
                        message: "a body of a stage is given by its name, a string".into(),
                    }),
                })
                .collect::<Result<_, _>>()?,
            Some(_) => {
                return Err(ModelError::Schema {
                    at: src.locate(&p.clone().key("bodies")),
                    message: "`bodies` must be an array of body names".into(),
                });
            }
        };
        let name_path = p.clone().key("name");
        if !directory_safe(&name) {
            return Err(ModelError::InvalidValue {
                at: src.locate(&name_path),
                message: format!(
                    "stage name \"{name}\" is not safe for a directory name: use ASCII letters, \
                     digits, `-` and `_`"
                ),
            });
        }
        if let Some(&j) = first.get(&name) {
            return Err(ModelError::DuplicateName {
                at: src.locate(&name_path),
                what: "stage",
                name,
                first_line: src.line_of(&root.clone().index(j).key("name")),
            });
        }
        first.insert(name.clone(), i);
        stages.push(StageDef {
            name,
            kind,
            bodies,
            table,
        });
    }
    Ok(stages)
}
