//! Why geometry statistics cannot be read or used: each error names the offending element by
//! its path in the file, and, when the text is at hand, its line and column.

use std::fmt;
use std::path::PathBuf;

/// Why geometry statistics cannot be read or used. Each variant names the offending element
/// by its path in the file (`fractions[1].rates[0][2]`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BstError {
    /// The text is not TOML, a key is unknown, or a value has the wrong type.
    #[error("{}{}{message}", Location(*.line, *.column), Element(.element.as_deref()))]
    Toml {
        /// Line of the error (1-based), when the parser gave a position.
        line: Option<usize>,
        /// Column of the error in characters (1-based), when the parser gave a position.
        column: Option<usize>,
        /// Path of the element at that position, when it could be found.
        element: Option<String>,
        /// The parser's message.
        message: String,
    },
    /// A validation error, located in the text it was read from.
    #[error("line {line}, column {column}: {error}")]
    At {
        /// Line of the offending value (1-based).
        line: usize,
        /// Column of the offending value in characters (1-based).
        column: usize,
        /// The validation error.
        error: Box<BstError>,
    },
    /// An error in a named file.
    #[error("{}: {error}", path.display())]
    File {
        /// The `.bst` file.
        path: PathBuf,
        /// The error in it.
        error: Box<BstError>,
    },
    /// The file cannot be read.
    #[error("{}: cannot read: {message}", path.display())]
    Io {
        /// The `.bst` file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// The statistics cannot be written as TOML.
    #[error("cannot write the statistics as TOML: {message}")]
    Write {
        /// The serializer's message.
        message: String,
    },
    /// The `version` key is not one this program reads.
    #[error("version: this program reads version {expected}, found {found}")]
    Version {
        /// The version in the file.
        found: u32,
        /// The version this program reads.
        expected: u32,
    },
    /// There is no fraction.
    #[error("fractions: at least one fraction is needed")]
    NoFractions,
    /// A number that must be positive is not.
    #[error("{element}: must be positive, found {}", crate::limits::shown(*value))]
    NotPositive {
        /// Path of the element.
        element: String,
        /// The value found.
        value: f64,
    },
    /// A number that must be non-negative is negative (or NaN).
    #[error("{element}: must be non-negative, found {}", crate::limits::shown(*value))]
    Negative {
        /// Path of the element.
        element: String,
        /// The value found.
        value: f64,
    },
    /// A number is infinite.
    #[error("{element}: must be finite, found {value}")]
    NotFinite {
        /// Path of the element.
        element: String,
        /// The value found.
        value: f64,
    },
    /// A number lies outside its range.
    #[error(
        "{element}: must lie in [{}, {}], found {}",
        crate::limits::shown(*min),
        crate::limits::shown(*max),
        crate::limits::shown(*value)
    )]
    OutOfRange {
        /// Path of the element.
        element: String,
        /// The value found.
        value: f64,
        /// Smallest accepted value.
        min: f64,
        /// Largest accepted value.
        max: f64,
    },
    /// A vertex count outside `3..=256`.
    #[error("{element}: a polygon needs between 3 and {max} vertices, found {found}")]
    VertexCount {
        /// Path of the element.
        element: String,
        /// The count found.
        found: u32,
        /// The largest accepted count.
        max: u32,
    },
    /// A size list is empty.
    #[error("{element}: at least one size is needed")]
    NoSizes {
        /// Path of the element.
        element: String,
    },
    /// The rate matrix has the wrong number of rows.
    #[error("{element}: expected {expected} rows (one per vertical size), found {found}")]
    RateRows {
        /// Path of the element.
        element: String,
        /// Number of vertical sizes.
        expected: usize,
        /// Number of rows found.
        found: usize,
    },
    /// A row of the rate matrix has the wrong number of columns.
    #[error("{element}: expected {expected} columns (one per horizontal size), found {found}")]
    RateColumns {
        /// Path of the element.
        element: String,
        /// Number of horizontal sizes.
        expected: usize,
        /// Number of columns found.
        found: usize,
    },
    /// Every rate of a fraction is zero.
    #[error("{element}: all rates are zero; at least one must be positive")]
    ZeroRates {
        /// Path of the element.
        element: String,
    },
    /// A circle fraction has a cell of positive rate whose width and height differ.
    #[error(
        "{element}: a circle needs equal horizontal and vertical sizes (its bounding box is \
         square), found width {width} m and height {height} m"
    )]
    NonRoundCircle {
        /// Path of the rate of the cell.
        element: String,
        /// The cell's horizontal size (m).
        width: f64,
        /// The cell's vertical size (m).
        height: f64,
    },
    /// A cell of positive rate is too elongated for a particle.
    #[error(
        "{element}: a particle of {width} m x {height} m is more than {max} times longer than \
         wide"
    )]
    Elongated {
        /// Path of the rate of the cell.
        element: String,
        /// The cell's horizontal size (m).
        width: f64,
        /// The cell's vertical size (m).
        height: f64,
        /// The largest accepted aspect ratio.
        max: f64,
    },
}

// display helpers for the optional parts of a toml error
struct Location(Option<usize>, Option<usize>);
impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.0, self.1) {
            (Some(l), Some(c)) => write!(f, "line {l}, column {c}: "),
            (Some(l), None) => write!(f, "line {l}: "),
            _ => Ok(()),
        }
    }
}
struct Element<'a>(Option<&'a str>);
impl fmt::Display for Element<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(e) if !e.is_empty() => write!(f, "{e}: "),
            _ => Ok(()),
        }
    }
}

impl BstError {
    /// The error itself, without the file and position wrappers ([`BstError::File`],
    /// [`BstError::At`]).
    pub fn kind(&self) -> &BstError {
        match self {
            BstError::File { error, .. } | BstError::At { error, .. } => error.kind(),
            other => other,
        }
    }

    /// The line and column (1-based) of the error in its text, when known.
    pub fn position(&self) -> Option<(usize, usize)> {
        match self {
            BstError::File { error, .. } => error.position(),
            BstError::At { line, column, .. } => Some((*line, *column)),
            BstError::Toml {
                line: Some(l),
                column: Some(c),
                ..
            } => Some((*l, *c)),
            _ => None,
        }
    }

    /// The path of the offending element (`fractions[0].density`), when the error names one.
    pub fn element(&self) -> Option<&str> {
        match self.kind() {
            BstError::Toml { element, .. } => element.as_deref(),
            BstError::Version { .. } => Some("version"),
            BstError::NoFractions => Some("fractions"),
            BstError::NotPositive { element, .. }
            | BstError::Negative { element, .. }
            | BstError::NotFinite { element, .. }
            | BstError::OutOfRange { element, .. }
            | BstError::VertexCount { element, .. }
            | BstError::NoSizes { element }
            | BstError::RateRows { element, .. }
            | BstError::RateColumns { element, .. }
            | BstError::ZeroRates { element }
            | BstError::NonRoundCircle { element, .. }
            | BstError::Elongated { element, .. } => Some(element),
            _ => None,
        }
    }
}
