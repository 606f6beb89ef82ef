//! The error of the crate: every variant says where (file, line, column, element path) and what.

use mbs_core::drive::DriveError;
use mbs_core::geometry::PolygonError;
use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Where an error is: the model file, a 1-based line and column, and the element path.
///
/// It displays as `file:line:column: path`, for example
/// `models/library/arm.toml:12:5: joints[0] ("arm").chain[1]`; the path is left out when the
/// error concerns the file as a whole (a syntax error).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The model file, as it was given to the loader.
    pub file: Arc<Path>,
    /// Line, counted from 1.
    pub line: usize,
    /// Column in characters, counted from 1.
    pub column: usize,
    /// Element path such as `bodies[2] ("sleeper").outline`; empty for the whole file.
    pub path: String,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.column)?;
        if !self.path.is_empty() {
            write!(f, ": {}", self.path)?;
        }
        Ok(())
    }
}

/// Why a model file could not be loaded. Every variant carries its [`Location`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// The model file (or a file it includes) cannot be read.
    #[error("{at}: cannot read {}: {message}", .file.display())]
    Io {
        /// Where the file was named (line 1 for the model file itself).
        at: Location,
        /// The file that could not be read.
        file: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid TOML.
    #[error("{at}: TOML syntax error: {message}")]
    Syntax {
        /// Where the parser stopped.
        at: Location,
        /// The parser's message.
        message: String,
    },
    /// `version` is missing or not a version this program reads.
    #[error("{at}: {}", match .found {
        None => "the file must start with `version = 1`".to_string(),
        Some(v) => format!("unsupported model file version {v}; this program reads version 1"),
    })]
    Version {
        /// The `version` key, or the start of the file.
        at: Location,
        /// The version found, if any.
        found: Option<i64>,
    },
    /// A key that does not belong where it is written (usually a typo).
    #[error("{at}: unknown key `{key}`; expected {}", list_keys(.expected))]
    UnknownKey {
        /// The offending key.
        at: Location,
        /// The key as written.
        key: String,
        /// The keys allowed there.
        expected: Vec<String>,
    },
    /// A required key is missing.
    #[error("{at}: missing key `{key}`{}", if .hint.is_empty() { String::new() } else { format!(" ({})", .hint) })]
    MissingKey {
        /// The table that lacks it.
        at: Location,
        /// The missing key.
        key: String,
        /// What it means (with its unit), possibly empty.
        hint: String,
    },
    /// A value of the wrong type or shape, or a malformed element.
    #[error("{at}: {message}")]
    Schema {
        /// The value.
        at: Location,
        /// What is wrong, in serde's or our words.
        message: String,
    },
    /// A value out of its range (negative mass, non-positive step, NaN, ...).
    #[error("{at}: {message}")]
    InvalidValue {
        /// The value.
        at: Location,
        /// What is wrong and what is expected, with units.
        message: String,
    },
    /// A contact outline that is clockwise, degenerate or self-intersecting (its message in
    /// the display, not also as a source, so that a chain of causes does not print it twice).
    #[error("{at}: {error}")]
    Outline {
        /// The outline.
        at: Location,
        /// What is wrong with it.
        error: PolygonError,
    },
    /// A name that refers to nothing.
    #[error("{at}: unknown {what} \"{name}\"{}", known_names(.known))]
    UnknownReference {
        /// The reference.
        at: Location,
        /// "body", "parent body", "dof", "drive" or similar.
        what: &'static str,
        /// The name as written.
        name: String,
        /// The names that exist.
        known: Box<[String]>,
    },
    /// Two elements share a name.
    #[error("{at}: duplicate {what} name \"{name}\" (first defined at line {first_line})")]
    DuplicateName {
        /// The second definition.
        at: Location,
        /// "body", "joint", "dof", "drive" or "force".
        what: &'static str,
        /// The name.
        name: String,
        /// Line of the first definition.
        first_line: usize,
    },
    /// A body without a joint, or with more than one.
    #[error("{at}: {}", if *.count == 0 {
        format!("body \"{}\" has no joint; every body needs exactly one (a single `tc` fixes it)", .body)
    } else {
        format!("body \"{}\" already has a joint (line {}); every body needs exactly one", .body, .first_line)
    })]
    JointCount {
        /// The body (no joint) or the second joint.
        at: Location,
        /// The body's name.
        body: String,
        /// Joints found so far for it.
        count: usize,
        /// Line of its first joint (0 when it has none).
        first_line: usize,
    },
    /// Joints that form a loop.
    #[error("{at}: joint \"{joint}\" closes a loop ({}); the joints must form a tree rooted at the base", .cycle.join(" -> "))]
    Cycle {
        /// A joint on the loop.
        at: Location,
        /// Its name.
        joint: String,
        /// The bodies around the loop.
        cycle: Vec<String>,
    },
    /// A drive definition that is unusable (its message in the display only, as for
    /// [`ModelError::Outline`]).
    #[error("{at}: {error}")]
    Drive {
        /// The drive.
        at: Location,
        /// What is wrong.
        error: DriveError,
    },
    /// A degree of freedom that moves no mass: the mass matrix would be singular.
    #[error(
        "{at}: degree of freedom \"{dof}\" moves no mass or inertia (the mass matrix is singular); give the bodies it moves a mass or an inertia"
    )]
    MasslessDof {
        /// The chain element that declares it.
        at: Location,
        /// Its name.
        dof: String,
    },
    /// The core refused the model for another reason.
    #[error("{at}: {message}")]
    Build {
        /// The element the core named.
        at: Location,
        /// The core's message.
        message: String,
    },
    /// A URDF include failed (its message in the display, not also as a source, so that a
    /// chain of causes does not print it twice).
    #[error("{at}: {error}")]
    Urdf {
        /// The `[[urdf]]` entry.
        at: Location,
        /// What went wrong in the URDF.
        error: Box<crate::urdf::UrdfImportError>,
    },
    /// A plugin library or element could not be loaded or created.
    #[error("{at}: plugin library \"{library}\": {message}")]
    Plugin {
        /// The `[[forces]]` entry.
        at: Location,
        /// The library as written (path or bare name).
        library: String,
        /// The plugin host's message (it names the resolved path and the symbol).
        message: String,
    },
}

// the location of every variant, by reference or mutably
macro_rules! located {
    ($e:expr) => {
        match $e {
            ModelError::Io { at, .. }
            | ModelError::Syntax { at, .. }
            | ModelError::Version { at, .. }
            | ModelError::UnknownKey { at, .. }
            | ModelError::MissingKey { at, .. }
            | ModelError::Schema { at, .. }
            | ModelError::InvalidValue { at, .. }
            | ModelError::Outline { at, .. }
            | ModelError::UnknownReference { at, .. }
            | ModelError::DuplicateName { at, .. }
            | ModelError::JointCount { at, .. }
            | ModelError::Cycle { at, .. }
            | ModelError::Drive { at, .. }
            | ModelError::MasslessDof { at, .. }
            | ModelError::Build { at, .. }
            | ModelError::Urdf { at, .. }
            | ModelError::Plugin { at, .. } => at,
        }
    };
}

impl ModelError {
    /// Where the error is.
    pub fn location(&self) -> &Location {
        located!(self)
    }

    /// Where the error is, to move it (an error of a model file edited by overrides, read
    /// back to the file as written).
    pub(crate) fn location_mut(&mut self) -> &mut Location {
        located!(self)
    }
}

fn list_keys(keys: &[String]) -> String {
    match keys.len() {
        0 => "no keys here".to_string(),
        1 => format!("`{}`", keys[0]),
        _ => format!(
            "one of {}",
            keys.iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn known_names(known: &[String]) -> String {
    const SHOWN: usize = 12;
    if known.is_empty() {
        return " (none are defined)".to_string();
    }
    let mut s: Vec<String> = known
        .iter()
        .take(SHOWN)
        .map(|k| format!("\"{k}\""))
        .collect();
    if known.len() > SHOWN {
        s.push(format!("and {} more", known.len() - SHOWN));
    }
    format!(" (known: {})", s.join(", "))
}
