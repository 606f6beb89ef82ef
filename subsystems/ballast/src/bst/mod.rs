//! Geometry statistics of particles: the `.bst` file (docs/physics.md §2.1; the manual's "Geometry of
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
//!
//! The files: `schema.rs` holds the document's types and defaults, `error.rs` the errors,
//! `validate.rs` the accepted ranges and the checks, `locate.rs` the positions of elements in
//! the text, and `io.rs` the parsing, reading and writing.

mod error;
mod io;
mod locate;
mod schema;
mod validate;

pub use error::BstError;
pub use schema::{
    BST_VERSION, DEFAULT_CORNER_CUT, DEFAULT_MIN_CORNER_ANGLE_DEG, DEFAULT_RANDOM_ORIENTATION,
    DEFAULT_SA_DEPTH_RATIO, Fraction, GeometryStats, ShapeParams,
};
pub use validate::{
    CORNER_CUT_RANGE, DENSITY_RANGE, MAX_ASPECT_RATIO, MAX_MIN_CORNER_ANGLE_DEG, MAX_RATE,
    MAX_VERTICES,
};
