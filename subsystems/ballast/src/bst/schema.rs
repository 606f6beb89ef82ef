//! The `.bst` document: the geometry statistics, their fractions, the defaults of the optional
//! keys, and the shape parameters in force for a fraction.

use serde::{Deserialize, Serialize};

/// The `.bst` format version this program reads and writes.
pub const BST_VERSION: u32 = 1;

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
}

impl GeometryStats {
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
