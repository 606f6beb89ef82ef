//! The edits of the manual's tools on a running medium: grains added in a region of the box
//! ([`Addition`]) and selected grains shifted ([`Shift`]), each checked before anything
//! changes (see [`super`]).

use crate::ballast::Ballast;
use crate::config::{InfillConfig, InfillMethod};
use crate::error::BallastError;
use crate::generate::ParticleGenerator;
use crate::metrics::{Window, box_frame};
use mbs_core::{Handle, Pose2, Rng, Simulation, Vec2};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeSet, HashMap};

/// A rectangle in box coordinates: `u` (m) from the box's centre line, `w` (m) above its
/// bottom.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Left edge (m from the box's centre line).
    pub xb: f64,
    /// Right edge (m from the box's centre line), greater than `xb`.
    pub xe: f64,
    /// Lower edge (m above the box's bottom).
    pub yb: f64,
    /// Upper edge (m above the box's bottom), greater than `yb`.
    pub ye: f64,
}

impl Region {
    /// Checks that the edges are finite and the rectangle has positive width and height.
    pub fn validate(&self) -> Result<(), String> {
        let w = Window {
            name: String::new(),
            xb: self.xb,
            xe: self.xe,
            yb: self.yb,
            ye: self.ye,
        };
        w.validate()
    }

    /// Checks that the rectangle lies inside the interior of a box `width` (m) wide whose
    /// walls stand `height` (m) above its bottom.
    pub fn check_inside(&self, width: f64, height: f64) -> Result<(), String> {
        let half = 0.5 * width;
        if self.xb < -half || self.xe > half || self.yb < 0.0 || self.ye > height {
            return Err(format!(
                "the region u from {} m to {} m, w from {} m to {} m is not inside the box (u from {} m to {} m, w from 0 m to {} m)",
                self.xb, self.xe, self.yb, self.ye, -half, half, height
            ));
        }
        Ok(())
    }

    // the corners in the world (m) for the box where `sim` has it now
    fn world(&self, sim: &Simulation, ballast: Handle<Ballast>) -> (Vec2, Vec2) {
        let f = box_frame(sim, ballast);
        (
            f.to_world(Vec2::new(self.xb, self.yb)),
            f.to_world(Vec2::new(self.xe, self.ye)),
        )
    }
}

impl std::fmt::Display for Region {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "u from {} m to {} m, w from {} m to {} m",
            self.xb, self.xe, self.yb, self.ye
        )
    }
}

/// Why a tool's edit could not be made; nothing was changed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ToolError {
    /// The region holds fewer grains than asked for.
    #[error(
        "only {fitted} of the {requested} grains fit into the region ({region}) with a gap of {gap} m: enlarge the region or lower `count`"
    )]
    NoRoom {
        /// Grains asked for.
        requested: usize,
        /// Grains that fit.
        fitted: usize,
        /// The region.
        region: Region,
        /// The gap between neighbours (m).
        gap: f64,
    },
    /// A new grain would overlap a grain of the medium.
    #[error(
        "new grain {grain} (at u = {u:.4} m, w = {w:.4} m in the world) would overlap particle {id} of the medium: move the region away from the grains"
    )]
    Overlap {
        /// Position of the new grain among those added (0 first).
        grain: usize,
        /// The id of the grain it overlaps.
        id: u64,
        /// The new grain's centre (m, world u).
        u: f64,
        /// The new grain's centre (m, world w).
        w: f64,
    },
    /// A selection names particles that do not exist.
    #[error("no particle has the id{} {}", if .0.len() == 1 { "" } else { "s" }, list(.0))]
    UnknownParticles(Vec<u64>),
    /// A rectangle selects no particle.
    #[error("the rectangle ({0}) selects no particle")]
    NothingSelected(Region),
    /// The medium refused the edit.
    #[error(transparent)]
    Ballast(#[from] BallastError),
    /// The simulation refused the edit.
    #[error("the edit failed: {0}")]
    Edit(String),
}

fn list(ids: &[u64]) -> String {
    ids.iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// New grains drawn from geometry statistics and placed in a region of the box.
#[derive(Clone, Debug)]
pub struct Addition {
    /// Number of grains.
    pub count: usize,
    /// Where they are placed, row by row from its bottom (box coordinates).
    pub region: Region,
    /// Space between neighbouring bounding boxes (m).
    pub gap: f64,
    /// Seed of the generator that draws them.
    pub seed: u64,
    /// The generator of their shapes.
    pub generator: ParticleGenerator,
}

impl Addition {
    /// Draws the grains, places them in the region where the box is now, checks them against
    /// the medium's grains and adds them to `ballast` in `sim` at the current time; returns
    /// their ids. On an error nothing is added.
    pub fn apply(
        &self,
        sim: &mut Simulation,
        ballast: Handle<Ballast>,
    ) -> Result<Vec<u64>, ToolError> {
        let r = self.region;
        let mut params = sim.get(ballast).params().clone();
        params.infill = InfillConfig {
            method: InfillMethod::Rectangle,
            count: self.count,
            width: r.xe - r.xb,
            bottom: r.yb,
            top: Some(r.ye),
            gap: self.gap,
            vertical_translation: 0.0,
            amplitude: 0.0,
            wavelength: None,
        };
        let drawn = self
            .generator
            .generate_many(self.count, &mut Rng::new(self.seed));
        let mut placed = crate::infill::place(&params, drawn).map_err(|e| match e {
            BallastError::InfillTooSmall { fitted, .. } => ToolError::NoRoom {
                requested: self.count,
                fitted,
                region: r,
                gap: self.gap,
            },
            other => ToolError::Ballast(other),
        })?;
        // the infill's coordinates are box coordinates about the region's centre line
        let frame = box_frame(sim, ballast);
        let centre = 0.5 * (r.xb + r.xe);
        for p in &mut placed {
            p.pose.pos = frame.to_world(Vec2::new(p.pose.pos.x + centre, p.pose.pos.y));
        }
        crate::infill::check_no_overlap(&placed)?;
        let (b, x) = sim.with_coords(ballast);
        for (k, p) in placed.iter().enumerate() {
            for (i, s) in b.shapes().iter().enumerate() {
                let c = Vec2::new(x.q[3 * i], x.q[3 * i + 1]);
                if (c - p.pose.pos).norm() >= s.radius + p.shape.radius {
                    continue;
                }
                let pose = Pose2::new(c, x.q[3 * i + 2]);
                if crate::infill::shapes_overlap(&p.shape, &p.pose, s, &pose) {
                    return Err(ToolError::Overlap {
                        grain: k,
                        id: b.info()[i].id,
                        u: p.pose.pos.x,
                        w: p.pose.pos.y,
                    });
                }
            }
        }
        let before = b.len();
        let t = sim.time();
        sim.edit(ballast, |b, c| b.add_particles(c, placed, t))
            .map_err(|e| ToolError::Edit(e.to_string()))?;
        Ok(sim.get(ballast).info()[before..]
            .iter()
            .map(|p| p.id)
            .collect())
    }
}

/// Which grains a shift moves.
#[derive(Clone, Debug, PartialEq)]
pub enum Selection {
    /// These ids.
    Ids(Vec<u64>),
    /// The grains whose centre lies in this rectangle (box coordinates) at the shift.
    Rectangle(Region),
}

/// Which way a shift moves the grains (along the box's axes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShiftDirection {
    /// Along +w.
    Up,
    /// Along -w.
    Down,
    /// Along -u.
    Left,
    /// Along +u.
    Right,
}

impl ShiftDirection {
    /// The direction named `up`, `down`, `left` or `right`.
    pub fn parse(name: &str) -> Option<ShiftDirection> {
        match name {
            "up" => Some(ShiftDirection::Up),
            "down" => Some(ShiftDirection::Down),
            "left" => Some(ShiftDirection::Left),
            "right" => Some(ShiftDirection::Right),
            _ => None,
        }
    }

    /// The unit vector of the direction (world axes, which are the box's).
    pub fn unit(self) -> Vec2 {
        match self {
            ShiftDirection::Up => Vec2::new(0.0, 1.0),
            ShiftDirection::Down => Vec2::new(0.0, -1.0),
            ShiftDirection::Left => Vec2::new(-1.0, 0.0),
            ShiftDirection::Right => Vec2::new(1.0, 0.0),
        }
    }
}

/// Selected grains moved by an offset.
#[derive(Clone, Debug, PartialEq)]
pub struct Shift {
    /// The grains moved.
    pub select: Selection,
    /// How far they move (m, world).
    pub offset: Vec2,
}

impl Shift {
    /// Moves the selected grains of `ballast` in `sim` by the offset and zeroes their
    /// velocities; returns their ids. On an error nothing moves.
    pub fn apply(
        &self,
        sim: &mut Simulation,
        ballast: Handle<Ballast>,
    ) -> Result<Vec<u64>, ToolError> {
        let ids = match &self.select {
            Selection::Ids(ids) => {
                let known: BTreeSet<u64> = sim.get(ballast).info().iter().map(|p| p.id).collect();
                let missing: Vec<u64> =
                    ids.iter().copied().filter(|i| !known.contains(i)).collect();
                if !missing.is_empty() {
                    return Err(ToolError::UnknownParticles(missing));
                }
                ids.clone()
            }
            Selection::Rectangle(r) => {
                let (lo, hi) = r.world(sim, ballast);
                let (b, x) = sim.with_coords(ballast);
                let ids = b.select_in_rectangle(x, lo, hi);
                if ids.is_empty() {
                    return Err(ToolError::NothingSelected(*r));
                }
                ids
            }
        };
        let offset = self.offset;
        sim.edit(ballast, |b, c| {
            b.shift_particles(c, &ids, offset)?;
            let index: HashMap<u64, usize> = b
                .info()
                .iter()
                .enumerate()
                .map(|(i, p)| (p.id, i))
                .collect();
            let (_, v) = c.q_v_mut();
            for id in &ids {
                if let Some(&i) = index.get(id) {
                    v[3 * i..3 * i + 3].fill(0.0);
                }
            }
            Ok::<_, BallastError>(())
        })
        .map_err(|e| ToolError::Edit(e.to_string()))??;
        Ok(ids)
    }
}
