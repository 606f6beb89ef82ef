//! Named benchmark scenes, shared by the benchmark harness and the tests.
//!
//! `pile-pentagons-N` / `pile-disks-N`: regular pentagons (or disks) whose circumscribed
//! diameter is uniform in [1.2, 1.8] cm, density 2600 kg/m^3, friction 0.5, contact frequency
//! 996 Hz (`k_c` = 6260 rad/s), damping ratio 0.4, starting from a loose square lattice of
//! 2 cm spacing, 30 grains per row in a box 0.60 m wide (N = 1,000 and 10,000; lattice tops at
//! 0.67 m and 6.67 m) or 300 per row in a box 6 m wide (N = 100,000), at rest, under gravity.
//! Each grain is shifted sideways from its lattice site by a seeded random amount, uniform in
//! ±0.5 mm, so that the columns buckle as a real fill does: a perfectly aligned lattice of disks
//! carries only vertical forces and stacks into columns that never fall over (the `-aligned`
//! variant, kept for comparison). `pile-disks-N-rowW` lays `W` grains per row instead, in a box
//! `0.02 W` m wide (to separate the effect of the medium's width from that of its size).

use crate::ballast::{Ballast, NewParticle};
use crate::config::*;
use crate::hard_box::hard_box;
use crate::shape::Shape;
use mbs_core::{Model, ModelParts, Pose2, Rng, SimOptions, Simulation, Vec2};
use std::sync::Arc;

/// Grain shape of a pile scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grain {
    /// Regular pentagons.
    Pentagon,
    /// Disks.
    Disk,
}

/// A pile scene: `n` grains, `per_row` per lattice row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PileScene {
    /// Grain shape.
    pub grain: Grain,
    /// Number of grains.
    pub n: usize,
    /// Grains per lattice row.
    pub per_row: usize,
    /// Every grain on its lattice site (no sideways shift): the `-aligned` variant.
    pub aligned: bool,
}

/// The largest sideways shift of a grain from its lattice site (m).
pub const LATTICE_SHIFT: f64 = 5e-4;

impl PileScene {
    /// The scene of a benchmark name: `pile-pentagons-1000`, `pile-disks-10000`,
    /// `pile-disks-30000-row300`, `pile-disks-1000-aligned`, ...
    pub fn from_name(name: &str) -> Option<PileScene> {
        let (name, aligned) = match name.strip_suffix("-aligned") {
            Some(base) => (base, true),
            None => (name, false),
        };
        let rest = name.strip_prefix("pile-")?;
        let (grain, rest) = if let Some(rest) = rest.strip_prefix("pentagons-") {
            (Grain::Pentagon, rest)
        } else {
            (Grain::Disk, rest.strip_prefix("disks-")?)
        };
        let (n, per_row) = match rest.split_once("-row") {
            Some((n, w)) => (n.parse().ok()?, w.parse().ok()?),
            None => {
                let n: usize = rest.parse().ok()?;
                (n, Self::default_row(n))
            }
        };
        (n > 0 && per_row > 0).then_some(PileScene {
            grain,
            n,
            per_row,
            aligned,
        })
    }

    // the issue's rows: 30 grains up to 10,000, 300 from 100,000 on
    fn default_row(n: usize) -> usize {
        if n >= 100_000 { 300 } else { 30 }
    }

    /// The scene's name.
    pub fn name(&self) -> String {
        let g = match self.grain {
            Grain::Pentagon => "pentagons",
            Grain::Disk => "disks",
        };
        let base = if self.per_row == Self::default_row(self.n) {
            format!("pile-{g}-{}", self.n)
        } else {
            format!("pile-{g}-{}-row{}", self.n, self.per_row)
        };
        if self.aligned {
            format!("{base}-aligned")
        } else {
            base
        }
    }

    /// Ballast parameters of the scene (the lattice is placed by [`PileScene::simulation`]).
    pub fn params(&self) -> BallastParams {
        let width = 0.02 * self.per_row as f64;
        BallastParams {
            version: None,
            geometry_file: None,
            geometry: None,
            thickness: 1.0,
            seed: 2024,
            box_: Some(BoxConfig {
                width,
                height: 0.02 * (self.n / self.per_row + 2) as f64,
                wall_thickness: 0.05,
                shift: 0.0,
            }),
            container: None,
            infill: InfillConfig {
                method: InfillMethod::Rectangle,
                count: 0,
                width,
                bottom: 0.0,
                top: None,
                gap: 0.0,
                vertical_translation: 0.0,
                amplitude: 0.0,
                wavelength: None,
            },
            feeding: None,
            ground_layer: None,
            contact: ContactConfig {
                particle: PairConfig {
                    k_c: Some(6260.0),
                    damping_ratio: Some(0.4),
                    friction: 0.5,
                    ..Default::default()
                },
                vertical_wall: None,
                horizontal_wall: None,
                external: None,
            },
            compaction: CompactionConfig::default(),
            rest: RestConfig::default(),
            aabb_margin: 0.2,
        }
    }

    /// The grains on their lattice: centres 2 cm apart, the lowest row 1 cm above the bottom,
    /// each shifted sideways by up to [`LATTICE_SHIFT`] unless the scene is aligned. The
    /// shifts have a random stream of their own, so that the aligned variant has the same
    /// sizes and orientations.
    pub fn grains(&self) -> Vec<NewParticle> {
        let mut rng = Rng::new(0x5eed ^ self.n as u64);
        let mut shifts = Rng::new(0x5_41f7 ^ self.n as u64);
        let x0 = -0.01 * self.per_row as f64 + 0.01;
        (0..self.n)
            .map(|i| {
                let (row, col) = (i / self.per_row, i % self.per_row);
                let d = rng.range(0.012, 0.018);
                let angle = rng.range(0.0, std::f64::consts::TAU);
                let shift = if self.aligned {
                    0.0
                } else {
                    shifts.range(-LATTICE_SHIFT, LATTICE_SHIFT)
                };
                let shape = match self.grain {
                    Grain::Disk => Shape::disk(0.5 * d, 0.2),
                    Grain::Pentagon => {
                        let v = (0..5)
                            .map(|k| {
                                let a = std::f64::consts::TAU * k as f64 / 5.0;
                                Vec2::new(0.5 * d * a.cos(), 0.5 * d * a.sin())
                            })
                            .collect();
                        Shape::polygon(v, 0.2).expect("a regular pentagon")
                    }
                };
                NewParticle {
                    shape,
                    density: 2600.0,
                    fraction: 0,
                    pose: Pose2::new(
                        Vec2::new(x0 + 0.02 * col as f64 + shift, 0.01 + 0.02 * row as f64),
                        angle,
                    ),
                    vel: Vec2::zeros(),
                    omega: 0.0,
                }
            })
            .collect()
    }

    /// The scene as a simulation with the given integrator options.
    pub fn simulation(&self, options: SimOptions) -> Simulation {
        self.simulation_with(self.params(), options)
    }

    /// The scene with modified parameters.
    pub fn simulation_with(&self, params: BallastParams, options: SimOptions) -> Simulation {
        self.simulation_of(params, self.grains(), options)
    }

    /// The scene's box and model with other grains (for instance the scene's own, given
    /// velocities).
    pub fn simulation_of(
        &self,
        params: BallastParams,
        grains: Vec<NewParticle>,
        options: SimOptions,
    ) -> Simulation {
        let bx = hard_box(&params, &[], 0, 0);
        let parts = ModelParts {
            name: self.name(),
            gravity: Vec2::new(0.0, -9.81),
            bodies: bx.bodies,
            joints: bx.joints,
            drives: bx.drives,
            ..Default::default()
        };
        let model = Arc::new(Model::build(parts).expect("the scene's model is valid"));
        let mut b = Ballast::new(params).expect("the scene's parameters are valid");
        b.place_particles(grains);
        Simulation::new(model, options, vec![Box::new(b)]).expect("the scene's options are valid")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_names_give_the_issue_rows_unless_a_row_width_is_named() {
        let s = PileScene::from_name("pile-pentagons-10000").unwrap();
        assert_eq!((s.grain, s.n, s.per_row), (Grain::Pentagon, 10_000, 30));
        assert_eq!(
            PileScene::from_name("pile-disks-100000").unwrap().per_row,
            300
        );
        let s = PileScene::from_name("pile-disks-30000-row300").unwrap();
        assert_eq!((s.grain, s.n, s.per_row), (Grain::Disk, 30_000, 300));
        for name in [
            "pile-disks-10000",
            "pile-disks-30000-row300",
            "pile-pentagons-7-row7",
            "pile-disks-1000-aligned",
            "pile-pentagons-300-row20-aligned",
        ] {
            assert_eq!(PileScene::from_name(name).unwrap().name(), name);
        }
        for bad in [
            "pile-disks-",
            "pile-disks-0",
            "pile-disks-100-row0",
            "pile-cubes-10",
        ] {
            assert_eq!(PileScene::from_name(bad), None, "{bad}");
        }
    }

    #[test]
    fn the_grains_are_shifted_sideways_by_at_most_half_a_millimetre_without_touching() {
        let shifted = PileScene::from_name("pile-disks-1000").unwrap().grains();
        let aligned = PileScene::from_name("pile-disks-1000-aligned")
            .unwrap()
            .grains();
        let dx: Vec<f64> = shifted
            .iter()
            .zip(&aligned)
            .map(|(s, a)| {
                // the same grain at the same height and angle, only moved sideways
                assert_eq!(s.shape.radius, a.shape.radius);
                assert_eq!(s.pose.angle, a.pose.angle);
                assert_eq!(s.pose.pos.y, a.pose.pos.y);
                s.pose.pos.x - a.pose.pos.x
            })
            .collect();
        assert!(dx.iter().all(|d| d.abs() <= LATTICE_SHIFT));
        assert!(dx.iter().filter(|&&d| d > 0.5 * LATTICE_SHIFT).count() > 200);
        assert!(dx.iter().filter(|&&d| d < -0.5 * LATTICE_SHIFT).count() > 200);
        // neighbours in a row keep a gap of at least 2 cm - 1.8 cm - 2 x 0.5 mm
        for w in shifted.windows(2).step_by(1) {
            let gap =
                (w[1].pose.pos - w[0].pose.pos).norm() - w[0].shape.radius - w[1].shape.radius;
            assert!(gap > 0.9e-3, "gap {gap}");
        }
    }
}
