//! Values of a model file replaced by element path before the file is compiled: what a sweep
//! does to each of its jobs.
//!
//! An [`Override`] names a value by its element path (`ballast.seed`,
//! `stages.vertical.frequency`; the forms are in [`key`]) and gives the new value. The model
//! file's text is edited where the value is written (or the key is added to the table that
//! should hold it), so that the edited file is the model file with that one value changed and
//! is compiled as any other, by every check the loader and the stage kinds make. An error of
//! the edited file is read back ([`Overridden::explain`]): one at an overridden value is the
//! override's, located where the override was asked for (a sweep file's line) and naming the
//! model's key, the value and the model's message; any other is the model file's own, moved
//! back to its place in the file as written.

mod key;

use crate::error::{Location, ModelError};
use crate::loaded::{LoadOptions, LoadedModel};
use crate::source::{ElemPath, Source};
use key::{InsertForm, Target};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// One value of a model file replaced: the key's element path, the new value and where the
/// change was asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The element path as written, e.g. `stages.vertical.frequency`.
    pub key: String,
    /// The new value.
    pub value: toml::Value,
    /// Where the key was written (a sweep file's axis), for errors of the key.
    pub key_at: Location,
    /// Where the value was written, for errors of the value.
    pub value_at: Location,
}

impl Override {
    /// The value as TOML, e.g. `25.0` or `"vertical"`.
    pub fn literal(&self) -> String {
        self.value.to_string()
    }
}

/// Why a model file with overrides cannot be loaded.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OverrideError {
    /// The model file itself cannot be read, parsed or compiled.
    #[error(transparent)]
    Model(Box<ModelError>),
    /// The key is not a path, or names nothing the model file can hold.
    #[error("{at}: `{key}`: {message}")]
    Key {
        /// Where the key was written.
        at: Location,
        /// The key as written.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The model refuses an overridden value (or the key it is written under).
    #[error("{0}")]
    Refused(Box<Refusal>),
    /// An error elsewhere in the model file under the overrides (one value that does not fit
    /// another, say), located in the model file as written.
    #[error("{error} (with {})", .overrides.join(", "))]
    Elsewhere {
        /// The model file's error.
        error: Box<ModelError>,
        /// The overrides in force, `key = value (where it was asked for)`.
        overrides: Vec<String>,
    },
}

/// An overridden value (or key) that the model refuses: where the override was asked for, the
/// model's key and the value, and the model's own message.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    /// Where the value (or, for an unknown key, the key) was written.
    pub at: Location,
    /// The key as written.
    pub key: String,
    /// The value as TOML.
    pub value: String,
    /// The model file.
    pub model: PathBuf,
    /// The element the model's check named, e.g. `stages[2] ("vertical").frequency`.
    pub element: String,
    /// The model's message.
    pub message: String,
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {} = {} is refused by {}: {}: {}",
            self.at,
            self.key,
            self.value,
            self.model.display(),
            self.element,
            self.message
        )
    }
}

// one edit of the text: the bytes `original` of the file as written became `text`, which
// starts at byte `start` of the edited file
#[derive(Clone, Debug)]
struct Edit {
    index: usize,
    original: Range<usize>,
    text: String,
    start: usize,
}

/// A model file's text with overrides applied, and how its errors read back.
#[derive(Clone, Debug)]
pub struct Overridden {
    path: PathBuf,
    text: String,
    original: Source,
    overrides: Vec<Override>,
    edits: Vec<Edit>,
}

/// Applies `overrides` to the text of the model file `path`. A key that is not a path, that
/// names nothing (an element that does not exist, a key under a value) or a table with a
/// header of its own, and an element set twice, are refused, located at the key.
pub fn apply_overrides(
    text: &str,
    path: &Path,
    overrides: &[Override],
) -> Result<Overridden, OverrideError> {
    let original = Source::parse(text, path).map_err(|e| OverrideError::Model(Box::new(e)))?;
    let mut edits = Vec::with_capacity(overrides.len());
    let mut paths: Vec<(usize, ElemPath)> = Vec::with_capacity(overrides.len());
    for (index, o) in overrides.iter().enumerate() {
        let refused = |message: String| OverrideError::Key {
            at: o.key_at.clone(),
            key: o.key.clone(),
            message,
        };
        let segs = key::parse_key(&o.key).map_err(refused)?;
        let (target, elem) = key::resolve(&original, &segs).map_err(refused)?;
        if let Some((j, _)) = paths
            .iter()
            .find(|(_, p)| p.0.starts_with(&elem.0) || elem.0.starts_with(&p.0))
        {
            return Err(refused(format!(
                "sets `{}`, which `{}` ({}) sets too",
                original.display_path(&elem),
                overrides[*j].key,
                overrides[*j].key_at
            )));
        }
        paths.push((index, elem));
        let value = o.literal();
        let (range, text) = match target {
            Target::Replace { span } => (span, value),
            Target::Insert { at, form, keys } => {
                let dotted = keys.iter().map(|k| bare_or_quoted(k)).collect::<Vec<_>>();
                let entry = format!("{} = {value}", dotted.join("."));
                let text = match form {
                    InsertForm::AfterHeader => format!("\n{entry}"),
                    InsertForm::Inline { empty: true } => format!(" {entry}"),
                    InsertForm::Inline { empty: false } => format!(" {entry},"),
                    InsertForm::Top => format!("{entry}\n"),
                };
                (at..at, text)
            }
        };
        edits.push(Edit {
            index,
            original: range,
            text,
            start: 0,
        });
    }
    // in the order of the text (insertions at one place in the order of the overrides)
    edits.sort_by_key(|e| (e.original.start, e.index));
    let mut edited = String::with_capacity(text.len() + 64 * edits.len());
    let mut from = 0;
    for e in &mut edits {
        edited.push_str(&text[from..e.original.start]);
        e.start = edited.len();
        edited.push_str(&e.text);
        from = e.original.end;
    }
    edited.push_str(&text[from..]);
    Ok(Overridden {
        path: path.to_path_buf(),
        text: edited,
        original,
        overrides: overrides.to_vec(),
        edits,
    })
}

/// Reads the model file `path` and loads it with `overrides` applied; errors as
/// [`Overridden::explain`] reads them.
pub fn load_overridden(
    path: &Path,
    options: &LoadOptions,
    overrides: &[Override],
) -> Result<(LoadedModel, Overridden), OverrideError> {
    let text = crate::read_text(path).map_err(|e| OverrideError::Model(Box::new(e)))?;
    let o = apply_overrides(&text, path, overrides)?;
    let loaded = crate::load_str(&o.text, path, options).map_err(|e| o.explain(e))?;
    Ok((loaded, o))
}

/// The element paths of every value that the model file's text writes under the key `name`
/// (every `seed`, say), in the order written, in the form an [`Override`] names them.
pub fn written_keys(text: &str, path: &Path, name: &str) -> Result<Vec<String>, ModelError> {
    let src = Source::parse(text, path)?;
    Ok(key::written_keys_named(&src, name))
}

// where an error of the edited text lies
enum Place {
    // in the text of the edit of this override
    Edit(usize),
    // at this byte of the file as written
    Original(usize),
}

impl Overridden {
    /// The edited text of the model file.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The overrides applied.
    pub fn overrides(&self) -> &[Override] {
        &self.overrides
    }

    /// An error of the edited file read back: at an overridden value (or at a key the
    /// override added) it is the override's, [`OverrideError::Refused`]; elsewhere in the model
    /// file it is the file's own, moved to its line and column in the file as written, with the
    /// overrides in force ([`OverrideError::Elsewhere`]); an error of another file (a `.blt`
    /// or `.bst` file the model names) is left where it is.
    pub fn explain(&self, error: ModelError) -> OverrideError {
        let at = error.location().clone();
        let place = match *at.file == *self.path {
            true => self.place(at.line, at.column),
            false => None,
        };
        // an error at the element an override names, wherever the check located it
        let by_path = || {
            self.edits
                .iter()
                .find(|e| {
                    let o = &self.overrides[e.index];
                    key::parse_key(&o.key)
                        .ok()
                        .and_then(|segs| key::resolve(&self.original, &segs).ok())
                        .is_some_and(|(_, p)| self.original.display_path(&p) == at.path)
                })
                .map(|e| e.index)
        };
        let refused_by = match place {
            Some(Place::Edit(i)) => Some(i),
            _ if *at.file == *self.path => by_path(),
            _ => None,
        };
        if let Some(i) = refused_by {
            let o = &self.overrides[i];
            let text = error.to_string();
            let message = text
                .strip_prefix(&format!("{at}: "))
                .unwrap_or(&text)
                .to_string();
            return OverrideError::Refused(Box::new(Refusal {
                at: match error {
                    ModelError::UnknownKey { .. } => o.key_at.clone(),
                    _ => o.value_at.clone(),
                },
                key: o.key.clone(),
                value: o.literal(),
                model: self.path.clone(),
                element: at.path.clone(),
                message,
            }));
        }
        let mut error = error;
        if let Some(Place::Original(offset)) = place {
            let (line, column) = self.original.line_col(offset);
            let l = error.location_mut();
            l.line = line;
            l.column = column;
            if let ModelError::DuplicateName { first_line, .. } = &mut error
                && let Some(Place::Original(o)) = self.place(*first_line, 1)
            {
                *first_line = self.original.line_col(o).0;
            }
        }
        OverrideError::Elsewhere {
            error: Box::new(error),
            overrides: self
                .overrides
                .iter()
                .map(|o| format!("{} = {} ({})", o.key, o.literal(), o.value_at))
                .collect(),
        }
    }

    // where the edited text's 1-based line and column lie: in an edit, or at a byte of the
    // file as written
    fn place(&self, line: usize, column: usize) -> Option<Place> {
        let start = if line <= 1 {
            0
        } else {
            self.text.match_indices('\n').nth(line - 2)?.0 + 1
        };
        let offset = self.text[start..]
            .char_indices()
            .nth(column.saturating_sub(1))
            .map_or(self.text.len(), |(i, _)| start + i);
        let mut shift: isize = 0;
        for e in &self.edits {
            if offset < e.start {
                break;
            }
            if offset < e.start + e.text.len() {
                return Some(Place::Edit(e.index));
            }
            shift += e.text.len() as isize - e.original.len() as isize;
        }
        Some(Place::Original((offset as isize - shift).max(0) as usize))
    }
}

// a key as TOML writes it: bare when it can be, else quoted
fn bare_or_quoted(k: &str) -> String {
    let bare = !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    match bare {
        true => k.to_string(),
        false => toml::Value::String(k.to_string()).to_string(),
    }
}
