//! Geometry statistics of particles: the `.bst` file (PHYSICS.md §2.1; the manual's "Geometry of
//! particles" dialog, §14.3.2.2.1).
//!
//! A `.bst` file is a TOML document. It lists **fractions** by vertex count, each with a relative
//! count (`ratio`), a density, and a histogram of characteristic sizes: a list of horizontal
//! sizes, a list of vertical sizes and a matrix of rates whose rows are the vertical sizes and
//! whose columns are the horizontal sizes. A particle drawn from cell `(i, j)` has, before its
//! random rotation, an axis-aligned bounding box of width `horizontal_sizes[j]` and height
//! `vertical_sizes[i]` (corner cuts may shave a little off it). Global keys set the shape of the
//! polygons: `convex`, `irregularity`, `random_orientation`, the acute-corner cut
//! (`min_corner_angle_deg`, `corner_cut`) and the sensitivity depth of the contact method
//! (`sa_depth_ratio`); a fraction may override any of them.
//!
//! ```toml
//! version = 1
//! convex = true
//! irregularity = 0.0
//!
//! [[fractions]]
//! vertices = 5
//! ratio = 1.0
//! density = 1800.0          # kg/m^3
//! horizontal_sizes = [0.05, 0.10]   # m
//! vertical_sizes = [0.05, 0.10]     # m
//! rates = [[6.0, 0.0], [0.0, 2.0]]  # rows: vertical size, columns: horizontal size
//! ```
//!
//! Integers are accepted wherever a number is expected (`density = 1800`).
//! [`GeometryStats::from_toml_str`] parses and validates; every error names the element
//! (`fractions[1].rates: expected 2 rows (one per vertical size), found 3`) and, when the text
//! is at hand, the line and column.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The `.bst` format version this program reads and writes.
pub const BST_VERSION: u32 = 1;

/// The largest vertex count of a polygon fraction (the corner cut may multiply it by up to 8).
pub const MAX_VERTICES: u32 = 256;

/// The largest ratio of the longer to the shorter side of a size cell with a positive rate.
pub const MAX_ASPECT_RATIO: f64 = 1000.0;

/// The largest accepted `min_corner_angle_deg` (degrees): each cut raises an angle `theta` to
/// `90 + theta / 2`, so three passes always reach 150 degrees.
pub const MAX_MIN_CORNER_ANGLE_DEG: f64 = 150.0;

/// Bounds of `corner_cut` (fraction of the shorter adjacent edge): below the lower one the new
/// edges approach the polygon tolerance, above the upper one two cuts could meet on one edge.
pub const CORNER_CUT_RANGE: (f64, f64) = (1e-3, 0.45);

/// Default of [`GeometryStats::random_orientation`].
pub const DEFAULT_RANDOM_ORIENTATION: bool = true;
/// Default of [`GeometryStats::min_corner_angle_deg`] (degrees).
pub const DEFAULT_MIN_CORNER_ANGLE_DEG: f64 = 60.0;
/// Default of [`GeometryStats::corner_cut`] (fraction of the shorter adjacent edge).
pub const DEFAULT_CORNER_CUT: f64 = 0.05;
/// Default of [`GeometryStats::sa_depth_ratio`] (fraction of the inscribed radius).
pub const DEFAULT_SA_DEPTH_RATIO: f64 = 0.2;

fn default_random_orientation() -> bool {
    DEFAULT_RANDOM_ORIENTATION
}
fn default_min_corner_angle_deg() -> f64 {
    DEFAULT_MIN_CORNER_ANGLE_DEG
}
fn default_corner_cut() -> f64 {
    DEFAULT_CORNER_CUT
}
fn default_sa_depth_ratio() -> f64 {
    DEFAULT_SA_DEPTH_RATIO
}

/// Geometry statistics of the particles of a granular medium (the content of a `.bst` file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryStats {
    /// Format version; must be [`BST_VERSION`].
    pub version: u32,
    /// When true, every polygon is the convex hull of its drawn vertices.
    pub convex: bool,
    /// Irregularity of the vertex angles and radii (dimensionless, `>= 0`; 0 gives regular
    /// polygons). See [`crate::generate`] for the exact meaning.
    pub irregularity: f64,
    /// When true (default), each particle is rotated by a uniform random angle.
    #[serde(default = "default_random_orientation")]
    pub random_orientation: bool,
    /// Corners whose interior angle is below this are cut (degrees, in `[0, 150]`; default 60;
    /// 0 disables the cut).
    #[serde(default = "default_min_corner_angle_deg")]
    pub min_corner_angle_deg: f64,
    /// Distance of the two new vertices of a cut corner from the old corner, as a fraction of
    /// the shorter adjacent edge (dimensionless, in `[0.001, 0.45]`; default 0.05).
    #[serde(default = "default_corner_cut")]
    pub corner_cut: f64,
    /// Sensitivity depth of the contact method as a fraction of the particle's inscribed radius
    /// (dimensionless, in `(0, 1]`; default 0.2).
    #[serde(default = "default_sa_depth_ratio")]
    pub sa_depth_ratio: f64,
    /// The fractions, at least one (TOML: `[[fractions]]` tables).
    pub fractions: Vec<Fraction>,
}

/// One fraction: particles with the same vertex count, density and size histogram.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fraction {
    /// Vertex count of the drawn polygon (in `3..=256`). For a circle fraction it only names the
    /// fraction (the manual's "heptagons (interpolated circles)").
    pub vertices: u32,
    /// Relative count of this fraction (dimensionless, `> 0`); shares are `ratio / sum(ratio)`.
    pub ratio: f64,
    /// Density of the particles (kg/m^3, `> 0`).
    pub density: f64,
    /// When true, the particles are true disks of diameter = the cell's size (which must then
    /// be equal horizontally and vertically).
    #[serde(default)]
    pub circle: bool,
    /// Horizontal characteristic sizes: bounding-box widths (m, each `> 0`; at least one).
    pub horizontal_sizes: Vec<f64>,
    /// Vertical characteristic sizes: bounding-box heights (m, each `> 0`; at least one).
    pub vertical_sizes: Vec<f64>,
    /// Rates of the size cells (dimensionless, `>= 0`, not all zero), shape
    /// `vertical_sizes.len()` rows x `horizontal_sizes.len()` columns.
    pub rates: Vec<Vec<f64>>,
    /// Overrides [`GeometryStats::convex`] for this fraction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub convex: Option<bool>,
    /// Overrides [`GeometryStats::irregularity`] for this fraction (dimensionless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub irregularity: Option<f64>,
    /// Overrides [`GeometryStats::random_orientation`] for this fraction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random_orientation: Option<bool>,
    /// Overrides [`GeometryStats::min_corner_angle_deg`] for this fraction (degrees).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_corner_angle_deg: Option<f64>,
    /// Overrides [`GeometryStats::corner_cut`] for this fraction (dimensionless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_cut: Option<f64>,
    /// Overrides [`GeometryStats::sa_depth_ratio`] for this fraction (dimensionless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sa_depth_ratio: Option<f64>,
}

/// The shape parameters in force for one fraction: the global ones with its overrides applied.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeParams {
    /// Convex hull of the drawn vertices.
    pub convex: bool,
    /// Irregularity (dimensionless, `>= 0`).
    pub irregularity: f64,
    /// Random rotation of each particle.
    pub random_orientation: bool,
    /// Corners below this interior angle are cut (degrees).
    pub min_corner_angle_deg: f64,
    /// Cut distance as a fraction of the shorter adjacent edge (dimensionless).
    pub corner_cut: f64,
    /// Sensitivity depth as a fraction of the inscribed radius (dimensionless).
    pub sa_depth_ratio: f64,
}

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
    #[error("{element}: must be positive, found {value}")]
    NotPositive {
        /// Path of the element.
        element: String,
        /// The value found.
        value: f64,
    },
    /// A number that must be non-negative is negative (or NaN).
    #[error("{element}: must be non-negative, found {value}")]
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
    #[error("{element}: must lie in [{min}, {max}], found {value}")]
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

// number checks: NaN fails every one of them
fn positive(element: impl FnOnce() -> String, value: f64) -> Result<(), BstError> {
    if value.is_nan() || value <= 0.0 {
        return Err(BstError::NotPositive {
            element: element(),
            value,
        });
    }
    if value.is_infinite() {
        return Err(BstError::NotFinite {
            element: element(),
            value,
        });
    }
    Ok(())
}

fn non_negative(element: impl FnOnce() -> String, value: f64) -> Result<(), BstError> {
    if value.is_nan() || value < 0.0 {
        return Err(BstError::Negative {
            element: element(),
            value,
        });
    }
    if value.is_infinite() {
        return Err(BstError::NotFinite {
            element: element(),
            value,
        });
    }
    Ok(())
}

fn in_range(
    element: impl FnOnce() -> String,
    value: f64,
    min: f64,
    max: f64,
) -> Result<(), BstError> {
    if value.is_nan() || value < min || value > max {
        return Err(BstError::OutOfRange {
            element: element(),
            value,
            min,
            max,
        });
    }
    Ok(())
}

// the shape keys shared by the top level and the per-fraction overrides
fn validate_shape_keys(
    prefix: &str,
    irregularity: Option<f64>,
    min_corner_angle_deg: Option<f64>,
    corner_cut: Option<f64>,
    sa_depth_ratio: Option<f64>,
) -> Result<(), BstError> {
    let name = |key: &str| format!("{prefix}{key}");
    if let Some(v) = irregularity {
        non_negative(|| name("irregularity"), v)?;
    }
    if let Some(v) = min_corner_angle_deg {
        in_range(
            || name("min_corner_angle_deg"),
            v,
            0.0,
            MAX_MIN_CORNER_ANGLE_DEG,
        )?;
    }
    if let Some(v) = corner_cut {
        in_range(
            || name("corner_cut"),
            v,
            CORNER_CUT_RANGE.0,
            CORNER_CUT_RANGE.1,
        )?;
    }
    if let Some(v) = sa_depth_ratio {
        positive(|| name("sa_depth_ratio"), v)?;
        in_range(|| name("sa_depth_ratio"), v, 0.0, 1.0)?;
    }
    Ok(())
}

impl Fraction {
    /// The share of each size cell within this fraction, `rates[i][j] / sum(rates)`, indexed
    /// `[vertical][horizontal]` like `rates` (valid statistics only).
    pub fn cell_shares(&self) -> Vec<Vec<f64>> {
        let total: f64 = self.rates.iter().flatten().sum();
        self.rates
            .iter()
            .map(|row| row.iter().map(|r| r / total).collect())
            .collect()
    }

    fn validate(&self, i: usize) -> Result<(), BstError> {
        let name = |key: &str| format!("fractions[{i}].{key}");
        if !(3..=MAX_VERTICES).contains(&self.vertices) {
            return Err(BstError::VertexCount {
                element: name("vertices"),
                found: self.vertices,
                max: MAX_VERTICES,
            });
        }
        positive(|| name("ratio"), self.ratio)?;
        positive(|| name("density"), self.density)?;
        for (key, sizes) in [
            ("horizontal_sizes", &self.horizontal_sizes),
            ("vertical_sizes", &self.vertical_sizes),
        ] {
            if sizes.is_empty() {
                return Err(BstError::NoSizes { element: name(key) });
            }
            for (k, &s) in sizes.iter().enumerate() {
                positive(|| format!("fractions[{i}].{key}[{k}]"), s)?;
            }
        }
        let (nv, nh) = (self.vertical_sizes.len(), self.horizontal_sizes.len());
        if self.rates.len() != nv {
            return Err(BstError::RateRows {
                element: name("rates"),
                expected: nv,
                found: self.rates.len(),
            });
        }
        let mut any_positive = false;
        for (r, row) in self.rates.iter().enumerate() {
            if row.len() != nh {
                return Err(BstError::RateColumns {
                    element: format!("fractions[{i}].rates[{r}]"),
                    expected: nh,
                    found: row.len(),
                });
            }
            for (c, &rate) in row.iter().enumerate() {
                let cell = || format!("fractions[{i}].rates[{r}][{c}]");
                non_negative(cell, rate)?;
                if rate == 0.0 {
                    continue;
                }
                any_positive = true;
                let (w, h) = (self.horizontal_sizes[c], self.vertical_sizes[r]);
                // sizes are equal for a disk up to round-off in the file's decimal digits
                if self.circle && (w - h).abs() > 1e-9 * w.max(h) {
                    return Err(BstError::NonRoundCircle {
                        element: cell(),
                        width: w,
                        height: h,
                    });
                }
                if w.max(h) > MAX_ASPECT_RATIO * w.min(h) {
                    return Err(BstError::Elongated {
                        element: cell(),
                        width: w,
                        height: h,
                        max: MAX_ASPECT_RATIO,
                    });
                }
            }
        }
        if !any_positive {
            return Err(BstError::ZeroRates {
                element: name("rates"),
            });
        }
        validate_shape_keys(
            &format!("fractions[{i}]."),
            self.irregularity,
            self.min_corner_angle_deg,
            self.corner_cut,
            self.sa_depth_ratio,
        )
    }
}

impl GeometryStats {
    /// Parses and validates a `.bst` document.
    ///
    /// TOML syntax errors, unknown keys and wrongly typed values give [`BstError::Toml`] with the
    /// line, the column and, where it can be found, the element's path; validation errors are
    /// wrapped in [`BstError::At`] with the position of the offending value.
    pub fn from_toml_str(text: &str) -> Result<GeometryStats, BstError> {
        let stats: GeometryStats = toml::from_str(text).map_err(|e| {
            let span = e.span();
            let (line, column) = match &span {
                Some(s) => {
                    let (l, c) = line_column(text, s.start);
                    (Some(l), Some(c))
                }
                None => (None, None),
            };
            BstError::Toml {
                line,
                column,
                element: span.and_then(|s| element_at(text, s.start)),
                message: e.message().trim().to_string(),
            }
        })?;
        stats.validate().map_err(|error| {
            match error.element().and_then(|path| locate(text, path)) {
                Some(offset) => {
                    let (line, column) = line_column(text, offset);
                    BstError::At {
                        line,
                        column,
                        error: Box::new(error),
                    }
                }
                None => error,
            }
        })?;
        Ok(stats)
    }

    /// Reads, parses and validates a `.bst` file; errors are wrapped in [`BstError::File`].
    pub fn from_path(path: impl AsRef<Path>) -> Result<GeometryStats, BstError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| BstError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        GeometryStats::from_toml_str(&text).map_err(|error| BstError::File {
            path: path.to_path_buf(),
            error: Box::new(error),
        })
    }

    /// Writes the statistics as a `.bst` document that [`GeometryStats::from_toml_str`] reads
    /// back to an equal value (floats are written with round-trip precision).
    pub fn to_toml_string(&self) -> Result<String, BstError> {
        let body = toml::to_string(self).map_err(|e| BstError::Write {
            message: e.to_string(),
        })?;
        Ok(format!(
            "# geometry statistics of particles (.bst), format version {BST_VERSION}\n\
             # sizes in m, densities in kg/m^3, angles in degrees; rates: rows = vertical \
             sizes, columns = horizontal sizes\n\n{body}"
        ))
    }

    /// Checks every value; the error names the first offending element.
    pub fn validate(&self) -> Result<(), BstError> {
        if self.version != BST_VERSION {
            return Err(BstError::Version {
                found: self.version,
                expected: BST_VERSION,
            });
        }
        validate_shape_keys(
            "",
            Some(self.irregularity),
            Some(self.min_corner_angle_deg),
            Some(self.corner_cut),
            Some(self.sa_depth_ratio),
        )?;
        if self.fractions.is_empty() {
            return Err(BstError::NoFractions);
        }
        for (i, f) in self.fractions.iter().enumerate() {
            f.validate(i)?;
        }
        Ok(())
    }

    /// The shape parameters in force for fraction `index`: the global keys with the
    /// fraction's overrides applied. Returns `None` when there is no such fraction.
    pub fn params(&self, index: usize) -> Option<ShapeParams> {
        let f = self.fractions.get(index)?;
        Some(ShapeParams {
            convex: f.convex.unwrap_or(self.convex),
            irregularity: f.irregularity.unwrap_or(self.irregularity),
            random_orientation: f.random_orientation.unwrap_or(self.random_orientation),
            min_corner_angle_deg: f.min_corner_angle_deg.unwrap_or(self.min_corner_angle_deg),
            corner_cut: f.corner_cut.unwrap_or(self.corner_cut),
            sa_depth_ratio: f.sa_depth_ratio.unwrap_or(self.sa_depth_ratio),
        })
    }

    /// The requested share of each fraction in the particle count, `ratio / sum(ratio)`
    /// (valid statistics only).
    pub fn fraction_shares(&self) -> Vec<f64> {
        let total: f64 = self.fractions.iter().map(|f| f.ratio).sum();
        self.fractions.iter().map(|f| f.ratio / total).collect()
    }
}

// 1-based line and column (in characters) of a byte offset
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, column)
}

// one step of an element path: a key or an array index
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

// "fractions[1].rates[0]" -> [Key(fractions), Index(1), Key(rates), Index(0)]
fn parse_path(path: &str) -> Option<Vec<Step<'_>>> {
    let mut steps = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        steps.push(Step::Key(key));
        while let Some(stripped) = rest.strip_prefix('[') {
            let close = stripped.find(']')?;
            steps.push(Step::Index(stripped[..close].parse().ok()?));
            rest = &stripped[close + 1..];
        }
    }
    Some(steps)
}

// byte offset of the value at `path`, or of its deepest ancestor present in the text
fn locate(text: &str, path: &str) -> Option<usize> {
    let root = toml::de::DeValue::Table(toml::de::DeTable::parse(text).ok()?.into_inner());
    let mut offset = None;
    let mut value = &root;
    for step in parse_path(path)? {
        let next = match step {
            Step::Key(k) => value.get(k),
            Step::Index(i) => value.get(i),
        };
        match next {
            Some(v) => {
                offset = Some(v.span().start);
                value = v.get_ref();
            }
            None => break,
        }
    }
    offset
}

// path of the deepest element whose key or value covers `offset`; every child is searched,
// since the span of a `[[table]]` array element does not cover its body
fn element_at(text: &str, offset: usize) -> Option<String> {
    fn walk(value: &toml::de::DeValue<'_>, offset: usize, path: &str) -> Option<String> {
        let children: Vec<(String, bool, &toml::de::DeValue<'_>)> = match value {
            toml::de::DeValue::Table(t) => t
                .iter()
                .map(|(k, v)| {
                    let name = if path.is_empty() {
                        k.get_ref().to_string()
                    } else {
                        format!("{path}.{}", k.get_ref())
                    };
                    let hit = k.span().contains(&offset) || v.span().contains(&offset);
                    (name, hit, v.get_ref())
                })
                .collect(),
            toml::de::DeValue::Array(a) => a
                .iter()
                .enumerate()
                .map(|(i, v)| {
                    (
                        format!("{path}[{i}]"),
                        v.span().contains(&offset),
                        v.get_ref(),
                    )
                })
                .collect(),
            _ => Vec::new(),
        };
        for (name, hit, child) in children {
            if let Some(deeper) = walk(child, offset, &name) {
                return Some(deeper);
            }
            if hit {
                return Some(name);
            }
        }
        None
    }
    let (doc, _) = toml::de::DeTable::parse_recoverable(text);
    walk(&toml::de::DeValue::Table(doc.into_inner()), offset, "")
}
