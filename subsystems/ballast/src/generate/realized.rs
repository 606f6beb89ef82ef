//! Requested versus realized statistics of a set of generated particles: counts, shares, areas
//! and masses per fraction and size cell, and the report that prints them.

use std::fmt;

use super::corners::interior_angles;
use super::generator::GeneratedParticle;
use crate::bst::{Fraction, GeometryStats};
use crate::shape::ShapeKind;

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
        let mut tally = Tally::new(stats);
        for p in particles {
            tally.add(p, thickness_m);
        }
        let fractions = stats
            .fractions
            .iter()
            .enumerate()
            .map(|(k, f)| tally.fraction(k, f, shares[k], particles.len()))
            .collect();
        let any_polygon = tally.min_angle.is_finite();
        RealizedStats {
            count: particles.len(),
            thickness: thickness_m,
            fractions,
            unmatched: tally.unmatched,
            total_area: tally.total_area,
            total_mass: tally.total_mass,
            min_angle_deg: any_polygon.then_some(tally.min_angle),
            max_angle_deg: any_polygon.then_some(tally.max_angle),
            corners_cut: tally.corners_cut,
            redraws: tally.redraws,
        }
    }
}

// what one pass over the particles adds up, per fraction and over all of them
struct Tally {
    // per fraction: count, area (m^2), mass (kg), and counts per cell [vertical][horizontal]
    counts: Vec<usize>,
    areas: Vec<f64>,
    masses: Vec<f64>,
    cell_counts: Vec<Vec<Vec<usize>>>,
    // over all particles: area (m^2), mass (kg), and those of no fraction or cell
    total_area: f64,
    total_mass: f64,
    unmatched: usize,
    // corners cut and drafts rejected
    corners_cut: usize,
    redraws: usize,
    // smallest and largest interior angle of the polygons (degrees)
    min_angle: f64,
    max_angle: f64,
}

impl Tally {
    // nothing counted yet, with a cell count for every cell of every fraction
    fn new(stats: &GeometryStats) -> Tally {
        Tally {
            counts: vec![0usize; stats.fractions.len()],
            areas: vec![0.0; stats.fractions.len()],
            masses: vec![0.0; stats.fractions.len()],
            cell_counts: stats
                .fractions
                .iter()
                .map(|f| vec![vec![0; f.horizontal_sizes.len()]; f.vertical_sizes.len()])
                .collect(),
            total_area: 0.0,
            total_mass: 0.0,
            unmatched: 0,
            corners_cut: 0,
            redraws: 0,
            min_angle: f64::INFINITY,
            max_angle: f64::NEG_INFINITY,
        }
    }

    // counts one particle; its mass is per `thickness_m` (m) of out-of-plane thickness
    fn add(&mut self, p: &GeneratedParticle, thickness_m: f64) {
        let area = p.shape.area;
        let mass = p.density * area * thickness_m;
        self.total_area += area;
        self.total_mass += mass;
        self.corners_cut += p.corners_cut;
        self.redraws += p.redraws;
        if p.shape.kind == ShapeKind::Polygon {
            for a in interior_angles(p.shape.vertices()) {
                self.min_angle = self.min_angle.min(a.to_degrees());
                self.max_angle = self.max_angle.max(a.to_degrees());
            }
        }
        let slot = self
            .cell_counts
            .get_mut(p.fraction)
            .and_then(|rows| rows.get_mut(p.cell.0))
            .and_then(|row| row.get_mut(p.cell.1));
        match slot {
            Some(c) => {
                *c += 1;
                self.counts[p.fraction] += 1;
                self.areas[p.fraction] += area;
                self.masses[p.fraction] += mass;
            }
            None => self.unmatched += 1,
        }
    }

    // the report of fraction `k`, whose requested share is `requested`, among `total` particles
    fn fraction(&self, k: usize, f: &Fraction, requested: f64, total: usize) -> FractionRealized {
        let cell_shares = f.cell_shares();
        let mut cells = Vec::new();
        for (i, row) in f.rates.iter().enumerate() {
            for (j, &rate) in row.iter().enumerate() {
                let count = self.cell_counts[k][i][j];
                if rate > 0.0 || count > 0 {
                    cells.push(CellRealized {
                        cell: (i, j),
                        width: f.horizontal_sizes[j],
                        height: f.vertical_sizes[i],
                        requested_share: cell_shares[i][j],
                        count,
                        realized_share: share(count, self.counts[k]),
                    });
                }
            }
        }
        FractionRealized {
            vertices: f.vertices,
            circle: f.circle,
            density: f.density,
            requested_share: requested,
            count: self.counts[k],
            realized_share: share(self.counts[k], total),
            area: self.areas[k],
            mean_area: (self.counts[k] > 0).then(|| self.areas[k] / self.counts[k] as f64),
            mass: self.masses[k],
            cells,
        }
    }
}

// a count as a share of a whole (0 of an empty whole)
fn share(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 / whole as f64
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
