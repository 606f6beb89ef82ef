//! Particles drawn from geometry statistics, and the report of what was realized
//! (PHYSICS.md §2.1).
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
//! # How one polygon is drawn (the **(choice)** of PHYSICS.md §2.1, refined)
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
//! 7. [`Shape::polygon`] recentres on the centroid and computes the exact area, centroid, polar
//!    moment and contact data, with the sensitivity depth `sa_depth_ratio x` inscribed radius.
//!
//! The vertex count of a particle is therefore `n` minus the points the hull drops plus one per
//! cut. The area is reported; the caller computes `m = density x area x thickness`.
//!
//! # Determinism
//!
//! Only the project's [`Rng`] is used, and only IEEE-exact operations (`+ - * /`, `sqrt`) and a
//! portable sine/cosine written here touch the shapes, so the same statistics and seed give the
//! same shapes, bit for bit, on every machine. The draws per particle are: fraction, cell, then
//! (polygons only, if `irregularity > 0`) `u_k, v_k` for each vertex, then the rotation angle.

use std::fmt;

use mbs_core::geometry::{bounds, convex_hull};
use mbs_core::math::cross;
use mbs_core::{Rng, Vec2};
use serde::{Deserialize, Serialize};

use crate::bst::{BstError, GeometryStats, ShapeParams};
use crate::shape::{Shape, ShapeKind};

/// Number of drafts of one polygon before falling back to the regular polygon of its cell.
pub const MAX_DRAFTS: usize = 64;

/// Largest number of corner-cutting passes over one polygon.
pub const MAX_CUT_PASSES: usize = 8;

// relative slack on the corner limit, so a corner exactly at the limit (a regular triangle at
// 60 degrees) is not cut because of round-off
const ANGLE_SLACK: f64 = 1e-9;

/// One generated particle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeneratedParticle {
    /// The shape, centred on its centroid, counter-clockwise.
    pub shape: Shape,
    /// Index of the fraction in [`GeometryStats::fractions`].
    pub fraction: usize,
    /// Size cell `(vertical, horizontal)`: indices into `vertical_sizes` and `horizontal_sizes`.
    pub cell: (usize, usize),
    /// Density of the fraction (kg/m^3).
    pub density: f64,
    /// Number of corners cut on this particle (0 for a disk).
    pub corners_cut: usize,
    /// Number of drafts rejected before this one was accepted (0 for a disk).
    pub redraws: usize,
}

// what the generator needs of one fraction, resolved once
#[derive(Clone, Debug)]
struct Plan {
    vertices: usize,
    circle: bool,
    density: f64,
    params: ShapeParams,
    // strength s = irregularity / (1 + irregularity)
    strength: f64,
    cells: Vec<(usize, usize)>,
    weights: Vec<f64>,
}

/// Draws particles from validated geometry statistics.
#[derive(Clone, Debug)]
pub struct ParticleGenerator {
    stats: GeometryStats,
    fraction_weights: Vec<f64>,
    plans: Vec<Plan>,
}

impl ParticleGenerator {
    /// A generator for `stats`, which are validated first.
    pub fn new(stats: &GeometryStats) -> Result<ParticleGenerator, BstError> {
        stats.validate()?;
        let mut plans = Vec::with_capacity(stats.fractions.len());
        for (index, f) in stats.fractions.iter().enumerate() {
            let params = stats.params(index).ok_or(BstError::NoFractions)?;
            // only cells of positive rate can be drawn
            let mut cells = Vec::new();
            let mut weights = Vec::new();
            for (i, row) in f.rates.iter().enumerate() {
                for (j, &rate) in row.iter().enumerate() {
                    if rate > 0.0 {
                        cells.push((i, j));
                        weights.push(rate);
                    }
                }
            }
            plans.push(Plan {
                vertices: f.vertices as usize,
                circle: f.circle,
                density: f.density,
                params,
                strength: params.irregularity / (1.0 + params.irregularity),
                cells,
                weights,
            });
        }
        Ok(ParticleGenerator {
            fraction_weights: stats.fractions.iter().map(|f| f.ratio).collect(),
            stats: stats.clone(),
            plans,
        })
    }

    /// The statistics this generator draws from.
    pub fn stats(&self) -> &GeometryStats {
        &self.stats
    }

    /// Draws one particle: its fraction by ratio, its size cell by rate, then its shape.
    pub fn generate(&self, rng: &mut Rng) -> GeneratedParticle {
        let fraction = rng.weighted(&self.fraction_weights);
        let plan = &self.plans[fraction];
        let cell = plan.cells[rng.weighted(&plan.weights)];
        self.build(fraction, cell, rng)
    }

    /// Draws `n` particles in sequence from `rng`.
    pub fn generate_many(&self, n: usize, rng: &mut Rng) -> Vec<GeneratedParticle> {
        (0..n).map(|_| self.generate(rng)).collect()
    }

    /// Draws the shape of one particle of a given fraction and size cell `(vertical,
    /// horizontal)` (for sample sheets). Returns `None` when the fraction or the cell does not
    /// exist or the cell's rate is zero.
    pub fn generate_in(
        &self,
        fraction: usize,
        cell: (usize, usize),
        rng: &mut Rng,
    ) -> Option<GeneratedParticle> {
        let plan = self.plans.get(fraction)?;
        plan.cells
            .contains(&cell)
            .then(|| self.build(fraction, cell, rng))
    }

    fn build(&self, fraction: usize, cell: (usize, usize), rng: &mut Rng) -> GeneratedParticle {
        let plan = &self.plans[fraction];
        let f = &self.stats.fractions[fraction];
        let width = f.horizontal_sizes[cell.1];
        let height = f.vertical_sizes[cell.0];
        let sa = plan.params.sa_depth_ratio;
        let particle = |shape, corners_cut, redraws| GeneratedParticle {
            shape,
            fraction,
            cell,
            density: plan.density,
            corners_cut,
            redraws,
        };
        if plan.circle {
            // validation made width == height for every drawable circle cell
            return particle(Shape::disk(0.5 * width, sa), 0, 0);
        }
        for redraws in 0..MAX_DRAFTS {
            let Some((outline, cuts)) = draft(plan, plan.strength, width, height, rng) else {
                continue;
            };
            if let Ok(shape) = Shape::polygon(orient(plan, outline, rng), sa) {
                return particle(shape, cuts, redraws);
            }
        }
        // the regular polygon of a validated cell is convex and always valid
        let (outline, cuts) = draft(plan, 0.0, width, height, rng)
            .expect("the regular polygon of a validated cell is a valid draft");
        let shape = Shape::polygon(orient(plan, outline, rng), sa)
            .expect("a rotated regular polygon is a valid shape");
        particle(shape, cuts, MAX_DRAFTS)
    }
}

// steps 1-5 of the module docs: a CCW simple outline of bounding box width x height, or None
fn draft(
    plan: &Plan,
    strength: f64,
    width: f64,
    height: f64,
    rng: &mut Rng,
) -> Option<(Vec<Vec2>, usize)> {
    let n = plan.vertices;
    let step = 2.0 * std::f64::consts::PI / n as f64;
    let h = if n == 3 { 0.2 } else { 0.35 };
    // star polygon about the origin: angles increase strictly, every gap is below pi
    let star: Vec<Vec2> = (0..n)
        .map(|k| {
            let (du, dr) = if strength > 0.0 {
                let u = 2.0 * rng.uniform() - 1.0;
                let v = 2.0 * rng.uniform() - 1.0;
                (strength * h * u, 0.5 * strength * v)
            } else {
                (0.0, 0.0)
            };
            let (s, c) = sin_cos(std::f64::consts::FRAC_PI_4 + step * (k as f64 + du));
            Vec2::new(c, s) * (1.0 + dr)
        })
        .collect();
    // scale each axis so the bounding box is exactly width x height about the origin
    let (lo, hi) = bounds(&star);
    let scaled: Vec<Vec2> = star
        .iter()
        .map(|p| {
            Vec2::new(
                (p.x - lo.x) / (hi.x - lo.x) * width - 0.5 * width,
                (p.y - lo.y) / (hi.y - lo.y) * height - 0.5 * height,
            )
        })
        .collect();
    let outline = if plan.params.convex {
        convex_hull(&scaled)
    } else {
        scaled
    };
    let cut = cut_acute_corners(
        &outline,
        plan.params.min_corner_angle_deg,
        plan.params.corner_cut,
    );
    if !cut.converged || mbs_core::Polygon::new(cut.vertices.clone()).is_err() {
        return None;
    }
    Some((cut.vertices, cut.corners_cut))
}

// step 6: the random rotation about the origin
fn orient(plan: &Plan, outline: Vec<Vec2>, rng: &mut Rng) -> Vec<Vec2> {
    if !plan.params.random_orientation {
        return outline;
    }
    let (s, c) = sin_cos(2.0 * std::f64::consts::PI * rng.uniform());
    outline
        .into_iter()
        .map(|p| Vec2::new(c * p.x - s * p.y, s * p.x + c * p.y))
        .collect()
}

/// The result of [`cut_acute_corners`].
#[derive(Clone, Debug, PartialEq)]
pub struct CornerCut {
    /// The new outline, counter-clockwise (m).
    pub vertices: Vec<Vec2>,
    /// Number of corners cut, over all passes.
    pub corners_cut: usize,
    /// True when the last pass found no corner to cut (false only if [`MAX_CUT_PASSES`] ran
    /// out, which cannot happen for a limit of at most 150 degrees).
    pub converged: bool,
}

/// Cuts every convex corner of a counter-clockwise outline whose interior angle is below
/// `min_corner_angle_deg` (degrees; 0 disables the cut), repeating until none is left or
/// [`MAX_CUT_PASSES`] passes have run.
///
/// A corner `v` between edges of lengths `l_prev` and `l_next` is replaced by the two points at
/// `d = corner_cut * min(l_prev, l_next)` from `v` along each edge (`corner_cut` in
/// `(0, 0.5)`); all corners of one pass are cut at once, from the lengths before the pass.
///
/// ```text
///        prev                       prev
///          \                          \
///           \                          p        |v - p| = |v - q| = d
///            v ------ next    ->        \
///                                        q ---- next
/// ```
///
/// The cut triangle `(p, v, q)` is isosceles, so the two new interior angles are both
/// `90 + theta / 2` degrees, above `theta`; the other corners keep their angles because the
/// edges keep their lines (a chamfer, the first step of Chaikin's corner cutting: G. Chaikin,
/// "An algorithm for high-speed curve generation", CGIP 3, 1974). Since `2 d < l` on every edge,
/// consecutive cuts never meet. A corner is cut when `cos(theta) > cos(limit (1 - 1e-9))`,
/// computed without transcendental functions of the outline, so the decision is portable.
/// A convex outline stays convex; a non-convex one should be checked by the caller.
pub fn cut_acute_corners(
    vertices: &[Vec2],
    min_corner_angle_deg: f64,
    corner_cut: f64,
) -> CornerCut {
    let mut v = vertices.to_vec();
    let mut corners_cut = 0;
    if !(min_corner_angle_deg > 0.0) || v.len() < 3 {
        return CornerCut {
            vertices: v,
            corners_cut,
            converged: true,
        };
    }
    let limit = min_corner_angle_deg.to_radians() * (1.0 - ANGLE_SLACK);
    let cos_limit = sin_cos(limit).1;
    for _ in 0..MAX_CUT_PASSES {
        let n = v.len();
        let mut next_v = Vec::with_capacity(2 * n);
        let mut cut_now = 0;
        for i in 0..n {
            let (prev, here, next) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
            let (a, b) = (prev - here, next - here);
            let (la, lb) = (a.norm(), b.norm());
            // a left turn is a convex corner; its interior angle theta has cos = a.b / |a||b|
            let convex = cross(here - prev, next - here) > 0.0;
            if convex && a.dot(&b) > cos_limit * la * lb {
                let d = corner_cut * la.min(lb);
                next_v.push(here + a * (d / la));
                next_v.push(here + b * (d / lb));
                cut_now += 1;
            } else {
                next_v.push(here);
            }
        }
        if cut_now == 0 {
            return CornerCut {
                vertices: v,
                corners_cut,
                converged: true,
            };
        }
        corners_cut += cut_now;
        v = next_v;
    }
    CornerCut {
        vertices: v,
        corners_cut,
        converged: false,
    }
}

/// Interior angles of a counter-clockwise outline (rad, in `(0, 2 pi)`), one per vertex.
///
/// For reports and checks only: it uses `atan2`, whose last bit may differ between platforms.
pub fn interior_angles(vertices: &[Vec2]) -> Vec<f64> {
    let n = vertices.len();
    (0..n)
        .map(|i| {
            let e0 = vertices[i] - vertices[(i + n - 1) % n];
            let e1 = vertices[(i + 1) % n] - vertices[i];
            // the turning angle at a vertex is pi minus its interior angle
            std::f64::consts::PI - cross(e0, e1).atan2(e0.dot(&e1))
        })
        .collect()
}

// sine and cosine from + - * only, so the bits are the same on every machine: argument
// reduction by pi/2 in two parts (Cody & Waite) and the fdlibm minimax kernels on [-pi/4, pi/4]
// (Sun Microsystems, fdlibm k_sin.c / k_cos.c, 1993); accurate to about 1 ulp for |x| < 1e5
#[allow(clippy::excessive_precision)] // the constants as published, rounded by the compiler
fn sin_cos(x: f64) -> (f64, f64) {
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    // first 33 bits of pi/2 and the rest
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let k = (x * FRAC_2_PI).round();
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let z = r * r;
    let s = r + z * r * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// What was realized for one size cell of a fraction.
#[derive(Clone, Debug, PartialEq)]
pub struct CellRealized {
    /// The cell `(vertical, horizontal)`.
    pub cell: (usize, usize),
    /// Horizontal size of the cell (m).
    pub width: f64,
    /// Vertical size of the cell (m).
    pub height: f64,
    /// Requested share of the fraction's count, `rate / sum(rates)` (dimensionless).
    pub requested_share: f64,
    /// Number of particles of the fraction in this cell.
    pub count: usize,
    /// Realized share of the fraction's count (dimensionless; 0 when the fraction is empty).
    pub realized_share: f64,
}

/// What was realized for one fraction.
#[derive(Clone, Debug, PartialEq)]
pub struct FractionRealized {
    /// Vertex count of the fraction.
    pub vertices: u32,
    /// True for a circle fraction.
    pub circle: bool,
    /// Density (kg/m^3).
    pub density: f64,
    /// Requested share of the total count, `ratio / sum(ratio)` (dimensionless).
    pub requested_share: f64,
    /// Number of particles of the fraction.
    pub count: usize,
    /// Realized share of the total count (dimensionless; 0 when there is no particle).
    pub realized_share: f64,
    /// Sum of the particle areas (m^2).
    pub area: f64,
    /// Mean particle area (m^2); `None` when the fraction is empty.
    pub mean_area: Option<f64>,
    /// Sum of the particle masses `density x area x thickness` (kg).
    pub mass: f64,
    /// The cells of positive rate, and any other cell that received particles, in row-major
    /// order.
    pub cells: Vec<CellRealized>,
}

/// Requested versus realized geometry statistics of a set of generated particles.
#[derive(Clone, Debug, PartialEq)]
pub struct RealizedStats {
    /// Number of particles.
    pub count: usize,
    /// Out-of-plane thickness used for the masses (m).
    pub thickness: f64,
    /// One entry per fraction of the statistics.
    pub fractions: Vec<FractionRealized>,
    /// Particles whose fraction or cell does not exist in the statistics (counted in the
    /// totals only).
    pub unmatched: usize,
    /// Sum of all particle areas (m^2).
    pub total_area: f64,
    /// Sum of all particle masses `density x area x thickness` (kg).
    pub total_mass: f64,
    /// Smallest interior angle over all polygons (degrees); `None` without polygons.
    pub min_angle_deg: Option<f64>,
    /// Largest interior angle over all polygons (degrees); `None` without polygons.
    pub max_angle_deg: Option<f64>,
    /// Number of corners cut, over all particles.
    pub corners_cut: usize,
    /// Number of rejected drafts, over all particles.
    pub redraws: usize,
}

impl RealizedStats {
    /// Counts, areas and masses of `particles` against the statistics they were drawn from;
    /// masses are per `thickness_m` (m) of out-of-plane thickness.
    pub fn from_particles(
        stats: &GeometryStats,
        particles: &[GeneratedParticle],
        thickness_m: f64,
    ) -> RealizedStats {
        let shares = stats.fraction_shares();
        // per fraction: count, area, mass, and counts per cell [vertical][horizontal]
        let mut counts = vec![0usize; stats.fractions.len()];
        let mut areas = vec![0.0; stats.fractions.len()];
        let mut masses = vec![0.0; stats.fractions.len()];
        let mut cell_counts: Vec<Vec<Vec<usize>>> = stats
            .fractions
            .iter()
            .map(|f| vec![vec![0; f.horizontal_sizes.len()]; f.vertical_sizes.len()])
            .collect();
        let (mut total_area, mut total_mass, mut unmatched) = (0.0, 0.0, 0);
        let (mut corners_cut, mut redraws) = (0, 0);
        let (mut min_angle, mut max_angle) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in particles {
            let area = p.shape.area;
            let mass = p.density * area * thickness_m;
            total_area += area;
            total_mass += mass;
            corners_cut += p.corners_cut;
            redraws += p.redraws;
            if p.shape.kind == ShapeKind::Polygon {
                for a in interior_angles(p.shape.vertices()) {
                    min_angle = min_angle.min(a.to_degrees());
                    max_angle = max_angle.max(a.to_degrees());
                }
            }
            let slot = cell_counts
                .get_mut(p.fraction)
                .and_then(|rows| rows.get_mut(p.cell.0))
                .and_then(|row| row.get_mut(p.cell.1));
            match slot {
                Some(c) => {
                    *c += 1;
                    counts[p.fraction] += 1;
                    areas[p.fraction] += area;
                    masses[p.fraction] += mass;
                }
                None => unmatched += 1,
            }
        }
        let share = |part: usize, whole: usize| {
            if whole == 0 {
                0.0
            } else {
                part as f64 / whole as f64
            }
        };
        let fractions = stats
            .fractions
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let cell_shares = f.cell_shares();
                let mut cells = Vec::new();
                for (i, row) in f.rates.iter().enumerate() {
                    for (j, &rate) in row.iter().enumerate() {
                        let count = cell_counts[k][i][j];
                        if rate > 0.0 || count > 0 {
                            cells.push(CellRealized {
                                cell: (i, j),
                                width: f.horizontal_sizes[j],
                                height: f.vertical_sizes[i],
                                requested_share: cell_shares[i][j],
                                count,
                                realized_share: share(count, counts[k]),
                            });
                        }
                    }
                }
                FractionRealized {
                    vertices: f.vertices,
                    circle: f.circle,
                    density: f.density,
                    requested_share: shares[k],
                    count: counts[k],
                    realized_share: share(counts[k], particles.len()),
                    area: areas[k],
                    mean_area: (counts[k] > 0).then(|| areas[k] / counts[k] as f64),
                    mass: masses[k],
                    cells,
                }
            })
            .collect();
        let any_polygon = min_angle.is_finite();
        RealizedStats {
            count: particles.len(),
            thickness: thickness_m,
            fractions,
            unmatched,
            total_area,
            total_mass,
            min_angle_deg: any_polygon.then_some(min_angle),
            max_angle_deg: any_polygon.then_some(max_angle),
            corners_cut,
            redraws,
        }
    }
}

// deviation of a multinomial count from its expectation, in standard deviations
fn sigmas(count: usize, n: usize, p: f64) -> f64 {
    let var = n as f64 * p * (1.0 - p);
    let dev = count as f64 - n as f64 * p;
    if var > 0.0 { dev / var.sqrt() } else { 0.0 }
}

impl fmt::Display for RealizedStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "geometry statistics, requested vs realized: {} particles; masses per {} m of \
             thickness",
            self.count, self.thickness
        )?;
        writeln!(
            f,
            "{:>8}  {:>8}  {:>7}  {:>9}  {:>9}  {:>9}  {:>7}  {:>7}  {:>13}  {:>12}",
            "fraction",
            "vertices",
            "kind",
            "kg/m^3",
            "requested",
            "realized",
            "count",
            "dev/sd",
            "mean area m^2",
            "mass kg"
        )?;
        for (k, fr) in self.fractions.iter().enumerate() {
            let mean = fr
                .mean_area
                .map_or_else(|| "-".to_string(), |a| format!("{a:.4e}"));
            writeln!(
                f,
                "{:>8}  {:>8}  {:>7}  {:>9.1}  {:>8.2}%  {:>8.2}%  {:>7}  {:>+7.2}  {:>13}  {:>12.4e}",
                k,
                fr.vertices,
                if fr.circle { "disk" } else { "polygon" },
                fr.density,
                100.0 * fr.requested_share,
                100.0 * fr.realized_share,
                fr.count,
                sigmas(fr.count, self.count, fr.requested_share),
                mean,
                fr.mass
            )?;
        }
        writeln!(f, "size cells (share of their fraction's count):")?;
        writeln!(
            f,
            "{:>8}  {:>11}  {:>10}  {:>10}  {:>9}  {:>9}  {:>7}  {:>7}",
            "fraction",
            "(vert, hor)",
            "width m",
            "height m",
            "requested",
            "realized",
            "count",
            "dev/sd"
        )?;
        for (k, fr) in self.fractions.iter().enumerate() {
            for c in &fr.cells {
                writeln!(
                    f,
                    "{:>8}  {:>11}  {:>10.4e}  {:>10.4e}  {:>8.2}%  {:>8.2}%  {:>7}  {:>+7.2}",
                    k,
                    format!("({}, {})", c.cell.0, c.cell.1),
                    c.width,
                    c.height,
                    100.0 * c.requested_share,
                    100.0 * c.realized_share,
                    c.count,
                    sigmas(c.count, fr.count, c.requested_share)
                )?;
            }
        }
        writeln!(
            f,
            "total area {:.6e} m^2, total mass {:.6e} kg (per {} m of thickness)",
            self.total_area, self.total_mass, self.thickness
        )?;
        match (self.min_angle_deg, self.max_angle_deg) {
            (Some(lo), Some(hi)) => write!(
                f,
                "interior angles of the polygons: min {lo:.2} deg, max {hi:.2} deg; "
            )?,
            _ => write!(f, "no polygons; ")?,
        }
        write!(
            f,
            "corners cut: {}; redrawn drafts: {}",
            self.corners_cut, self.redraws
        )?;
        write!(
            f,
            "\ndev/sd: count minus its expectation, in standard deviations of the multinomial"
        )?;
        if self.unmatched > 0 {
            write!(
                f,
                "\n{} particles do not belong to these statistics (totals only)",
                self.unmatched
            )?;
        }
        writeln!(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn portable_sin_cos_matches_the_platform_to_an_ulp_or_two() {
        let mut rng = Rng::new(3);
        for _ in 0..100_000 {
            let x = rng.range(-20.0, 20.0);
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() <= 4.0 * f64::EPSILON, "sin({x})");
            assert!((c - x.cos()).abs() <= 4.0 * f64::EPSILON, "cos({x})");
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn one_cut_turns_a_right_angle_into_two_of_135_degrees() {
        let square = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let cut = cut_acute_corners(&square, 100.0, 0.1);
        assert_eq!(cut.corners_cut, 4);
        assert_eq!(cut.vertices.len(), 8);
        for a in interior_angles(&cut.vertices) {
            assert!((a.to_degrees() - 135.0).abs() < 1e-9);
        }
        // nothing to cut below 90 degrees
        assert_eq!(cut_acute_corners(&square, 90.0, 0.1).corners_cut, 0);
    }
}
