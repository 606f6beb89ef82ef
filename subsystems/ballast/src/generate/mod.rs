//! Particles drawn from geometry statistics, and the report of what was realized
//! (docs/physics.md §2.1).
//!
//! # What the statistics mean
//!
//! * A particle's **fraction** is drawn with probability `ratio / sum(ratio)`, then its **size
//!   cell** `(i, j)` (vertical index, horizontal index) with probability
//!   `rates[i][j] / sum(rates)` of that fraction.
//! * The **size** of a cell is the axis-aligned bounding box of the particle *before* its random
//!   rotation: width `horizontal_sizes[j]` (m) and height `vertical_sizes[i]` (m), exactly, up to
//!   the corner cuts, which can only shave the box.
//! * A **circle** fraction gives true disks ([`ShapeKind::Disk`](crate::ShapeKind)) of diameter
//!   = the cell's horizontal size. Validation rejects a circle cell of positive rate whose
//!   horizontal and vertical sizes differ (a disk's bounding box is square), so the diameter is
//!   never a silent compromise.
//!
//! # How one polygon is drawn (the **(choice)** of docs/physics.md §2.1, refined)
//!
//! 1. **Star polygon.** With `n` vertices, strength `s = irregularity / (1 + irregularity)`
//!    (so `s` is in `[0, 1)` for any irregularity `>= 0`; irregularity 1 gives `s = 1/2`) and
//!    independent uniform draws `u_k, v_k` in `[-1, 1)`, vertex `k` sits at angle
//!    `theta_k = pi/4 + (2 pi / n) (k + s h u_k)` and radius `r_k = 1 + s v_k / 2`, with
//!    `h = 0.2` for triangles and `0.35` otherwise. The angles increase strictly and every
//!    angular gap stays below `pi`, so the polygon is star-shaped about the origin and hence
//!    simple and counter-clockwise. The offset `pi/4` puts a vertex on the diagonal, a mirror
//!    axis of the regular polygon, so that a regular polygon has a square bounding box: with
//!    irregularity 0 and a square cell the particle is exactly regular (a square stays
//!    axis-aligned).
//! 2. **Scale** each axis separately so the bounding box is exactly `width x height`, centred on
//!    the origin.
//! 3. If `convex`, take the **convex hull** (it keeps the bounding box; it may drop vertices).
//! 4. **Cut acute corners** ([`cut_acute_corners`]): every convex corner whose interior angle is
//!    below `min_corner_angle_deg` is replaced by two vertices at `corner_cut x` (shorter adjacent
//!    edge) from it along each edge; a cut raises the angle `theta` to two angles of
//!    `90 + theta / 2` degrees, and passes repeat until no corner is left (at most 3 passes for
//!    the accepted limit of 150 degrees).
//! 5. The draft must be a valid simple CCW polygon ([`mbs_core::Polygon::new`]) with no corner
//!    left below the limit; otherwise it is **redrawn** from the next random numbers (this is
//!    deterministic, and only possible for non-convex drafts). After 64 failed drafts the regular
//!    polygon of the cell is used; the report counts redraws.
//! 6. If `random_orientation`, **rotate** by an angle uniform in `[0, 2 pi)`.
//! 7. [`Shape::polygon`](crate::Shape::polygon) recentres on the centroid and computes the exact
//!    area, centroid, polar moment and contact data, with the sensitivity depth
//!    `sa_depth_ratio x` inscribed radius.
//!
//! The vertex count of a particle is therefore `n` minus the points the hull drops plus one per
//! cut. The area is reported; the caller computes `m = density x area x thickness`.
//!
//! # Determinism
//!
//! Only the project's [`Rng`](mbs_core::Rng) is used, and only IEEE-exact operations
//! (`+ - * /`, `sqrt`) and a portable sine/cosine written here touch the shapes, so the same
//! statistics and seed give the same shapes, bit for bit, on every machine. The draws per
//! particle are: fraction, cell, then (polygons only, if `irregularity > 0`) `u_k, v_k` for each
//! vertex, then the rotation angle.
//!
//! # Files
//!
//! `generator.rs` holds the generator over the histogram, `draw.rs` the drawing of one outline,
//! `corners.rs` the corner cut and the interior angles, `trig.rs` the portable sine and cosine,
//! and `realized.rs` the requested versus realized statistics.

mod corners;
mod draw;
mod generator;
mod realized;
mod trig;

pub use corners::{CornerCut, MAX_CUT_PASSES, cut_acute_corners, interior_angles};
pub use generator::{GeneratedParticle, MAX_DRAFTS, ParticleGenerator};
pub use realized::{CellRealized, FractionRealized, RealizedStats};
