//! The generator over the histogram: a particle's fraction by ratio, its size cell by rate,
//! then its shape (steps 1-7 of the module docs of [`crate::generate`]).

use mbs_core::Rng;
use serde::{Deserialize, Serialize};

use super::draw::{draft, orient};
use crate::bst::{BstError, GeometryStats, ShapeParams};
use crate::shape::Shape;

/// Number of drafts of one polygon before falling back to the regular polygon of its cell.
pub const MAX_DRAFTS: usize = 64;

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
pub(super) struct Plan {
    pub(super) vertices: usize,
    circle: bool,
    density: f64,
    pub(super) params: ShapeParams,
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
