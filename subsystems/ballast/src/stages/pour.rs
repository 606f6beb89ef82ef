//! The pouring stage: grains fed from a point or a short line source at a rate, so that a heap
//! forms (against a wall when the source is near one), and how the poured grains sorted by size.
//!
//! ```toml
//! [[stages]]
//! name = "pour"
//! kind = "pour"
//! source = { u = -0.011, w = 0.045, width = 0.0 }  # m, box coordinates; width 0: a point
//! rate = 400.0        # grains per second
//! count = 300         # grains in all
//! speed = 0.2         # m/s, downward at release (default 0)
//! seed = 12           # the grains' generator (default: [ballast].seed + 1)
//! rest = { max_speed = 0.005, hold_time = 0.02 }  # optional: end at rest after the last grain
//! bins = 10           # bins of the segregation profiles (default 10)
//! duration = 1.2      # s, required
//! ```
//!
//! * **Grains** are drawn from the model's geometry statistics with the stage's own seeded
//!   generator (the medium's generator is left alone), one after the other.
//! * **Timing.** Grain `k` (from 0) is due at `t0 + k / rate`, `t0` the stage's start. The
//!   stage asks the runner for an edit at each due time ([`Stage::next_edit`]); the edit adds
//!   every grain due that fits, in order, through [`Simulation::edit`] and
//!   [`Ballast::add_particles`], with the velocity `(0, -speed)`.
//! * **Placement.** The source is in box coordinates (`u` from the box's centre line, `w` above
//!   its bottom, where the box is now): a grain goes to the source point, or for a line to a
//!   point drawn uniformly along it (up to 8 draws), its centre kept 1.2 bounding radii from
//!   the side walls. It fits when its bounding circle, widened by 10 % of its radius, meets no
//!   particle's bounding circle and no main-system outline. A grain that does not fit waits,
//!   with every grain after it: the edit is tried again a quarter of `1 / rate` later, with the
//!   same grain at the same places (its draws are taken back), and the summary counts the
//!   waits.
//! * **Checks** before anything runs: the source with the largest grain of the statistics
//!   (half the diagonal of its size cell) lies inside the box; the grains can all be due within
//!   the duration; a source above the feeding's drop height has a positive `speed` (grains
//!   there feel no gravity).
//! * **Record.** The grains poured, the next edit's time, the generator's state, the first
//!   poured particle, the waits, the rest timer and the medium's start values: a resumed pour
//!   adds the grains an uninterrupted one adds, at the same steps.
//! * **Series**: the medium's columns ([`MediumStage`]) and `poured`.
//! * **Results** (over the poured grains; the medium they fell on is in the top surface that
//!   depths are measured from): `poured`, `waits`, `first_grain_s`, `last_grain_s`, the top
//!   level and porosity, the heap's angle, and for each axis of [`Along`] the segregation index
//!   and the bins' range (m), grain counts and share of small grains ([`segregation_among`]).
//!   The heap's angle `heap_angle_deg` is that of the least-squares line through the top
//!   surface between one largest grain from each wall, over the columns where the surface
//!   stands above its level at the stage's start; it is left out when fewer than 8 columns do.
//! * **Files**: `fractions.png`, the medium coloured by geometry fraction.

use super::medium::MediumStage;
use super::placement::{clear_of, world_outlines};
use crate::ballast::{Ballast, NewParticle};
use crate::bst::GeometryStats;
use crate::config::RestConfig;
use crate::generate::ParticleGenerator;
use crate::metrics::{self, Along, BoxFrame, Small, Window, segregation_among};
use mbs_core::{Flow, Handle, Pose2, Rng, Simulation, StepStats, Stop, Vec2};
use mbs_stages::{Stage, StageError};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// Where grains are poured from, in box coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PourSource {
    /// Centre of the source from the box's centre line (m).
    pub u: f64,
    /// Height of the source above the box's bottom (m).
    pub w: f64,
    /// Length of the source along `u` (m): 0 for a point, else a short horizontal line.
    #[serde(default)]
    pub width: f64,
}

/// What a pour does: the keys of a `pour` stage but `windows` and `duration`.
#[derive(Clone, Debug, PartialEq)]
pub struct Pour {
    /// The source.
    pub source: PourSource,
    /// Grains per second (1/s).
    pub rate: f64,
    /// Grains in all.
    pub count: usize,
    /// Downward speed of a grain at its release (m/s).
    pub speed: f64,
    /// Seed of the grains' generator.
    pub seed: u64,
    /// Ends the stage at rest once every grain is poured.
    pub rest: Option<RestConfig>,
    /// Bins of the segregation profiles.
    pub bins: usize,
}

// the fraction of a grain's bounding radius kept clear around it at its release
const CLEARANCE: f64 = 0.1;
// draws of a place along a line source per grain and edit
const LINE_DRAWS: usize = 8;

/// The largest bounding radius a grain of `stats` can have (m): half the diagonal of the
/// largest size cell of positive rate (a disk's radius for a circle fraction).
pub fn largest_grain_radius(stats: &GeometryStats) -> f64 {
    let mut r: f64 = 0.0;
    for f in stats.fractions.iter().filter(|f| f.ratio > 0.0) {
        for (i, row) in f.rates.iter().enumerate() {
            for (j, &rate) in row.iter().enumerate() {
                if rate > 0.0 {
                    let (h, v) = (f.horizontal_sizes[j], f.vertical_sizes[i]);
                    r = r.max(if f.circle { 0.5 * h } else { 0.5 * h.hypot(v) });
                }
            }
        }
    }
    r
}

/// What a pour keeps in its checkpoint: its progress (see the module's text).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PourRecord {
    /// Model time of the stage's start (s).
    pub start: f64,
    /// Grains poured so far.
    pub poured: usize,
    /// Model time of the next edit (s); `None` once every grain is poured.
    pub next_edit: Option<f64>,
    /// The grains' generator, before the next grain's draws.
    pub rng: Rng,
    /// The index of the first poured particle in the medium (the particles before it were
    /// there at the start).
    pub first: usize,
    /// Edits at which a grain did not fit and waited.
    pub waits: u64,
    /// Model time of the first and the last grain's release (s).
    pub released: Option<(f64, f64)>,
    /// Time since which the rest criterion has held (s).
    pub rest_since: Option<f64>,
}

/// The pouring stage of a medium; see the module's text.
pub struct PourStage {
    medium: MediumStage,
    ballast: Handle<Ballast>,
    generator: ParticleGenerator,
    pour: Pour,
    record: PourRecord,
}

impl PourStage {
    /// A pour of `pour` into the medium `ballast` of `sim` from now, its grains drawn from
    /// `stats`, recording the porosity of `windows`.
    pub fn new(
        sim: &Simulation,
        ballast: Handle<Ballast>,
        stats: &GeometryStats,
        pour: Pour,
        windows: Vec<Window>,
    ) -> Result<PourStage, StageError> {
        let generator = ParticleGenerator::new(stats)
            .map_err(|e| StageError::Config(format!("the pour's geometry statistics: {e}")))?;
        let t = sim.time();
        Ok(PourStage {
            medium: MediumStage::new("pour", sim, ballast, windows),
            ballast,
            generator,
            record: PourRecord {
                start: t,
                poured: 0,
                next_edit: Some(t),
                rng: Rng::new(pour.seed),
                first: sim.get(ballast).len(),
                waits: 0,
                released: None,
                rest_since: None,
            },
            pour,
        })
    }

    /// The progress so far.
    pub fn record(&self) -> &PourRecord {
        &self.record
    }

    // the grains due by time t (s): those k with t0 + k / rate <= t, up to the count
    fn due(&self, t: f64) -> usize {
        let k = ((t - self.record.start) * self.pour.rate + 1e-6).floor();
        if k < 0.0 {
            0
        } else {
            (k as usize + 1).min(self.pour.count)
        }
    }

    // the next grain placed where it fits among the particles at `q` (and the grains of this
    // edit, `new`), with the generator after its draws; None when it does not fit
    fn place(
        &self,
        sim: &Simulation,
        frame: &BoxFrame,
        outlines: &[Vec<Vec2>],
        new: &[NewParticle],
    ) -> Option<(NewParticle, Rng)> {
        let mut rng = self.record.rng.clone();
        let g = self.generator.generate(&mut rng);
        let r = g.shape.radius;
        let s = self.pour.source;
        let (b, x) = sim.with_coords(self.ballast);
        let (shapes, q) = (b.shapes(), x.q);
        let draws = if s.width > 0.0 { LINE_DRAWS } else { 1 };
        for _ in 0..draws {
            let along = if s.width > 0.0 {
                rng.range(-0.5, 0.5) * s.width
            } else {
                0.0
            };
            let mut c = frame.to_world(Vec2::new(s.u + along, s.w));
            // beyond the reach below, so that a grain moved off a wall is clear of it
            let margin = (1.0 + 2.0 * CLEARANCE) * r;
            if frame.u_hi - frame.u_lo > 2.0 * margin {
                c.x = c.x.clamp(frame.u_lo + margin, frame.u_hi - margin);
            }
            let reach = r * (1.0 + CLEARANCE);
            let meets = |p: Vec2, rp: f64| (p - c).norm() < reach + rp;
            let blocked = (0..shapes.len())
                .any(|j| meets(Vec2::new(q[3 * j], q[3 * j + 1]), shapes[j].radius))
                || new.iter().any(|p| meets(p.pose.pos, p.shape.radius))
                || outlines.iter().any(|o| !clear_of(o, c, reach));
            if !blocked {
                let p = NewParticle {
                    density: g.density,
                    fraction: g.fraction as u16,
                    pose: Pose2::new(c, 0.0),
                    vel: Vec2::new(0.0, -self.pour.speed),
                    omega: 0.0,
                    shape: g.shape,
                };
                return Some((p, rng));
            }
        }
        None
    }

    // the grains poured, one flag per particle of the medium
    fn poured_flags(&self, b: &Ballast) -> Vec<bool> {
        (0..b.len()).map(|i| i >= self.record.first).collect()
    }
}

impl Stage for PourStage {
    fn kind(&self) -> &'static str {
        "pour"
    }

    fn columns(&self, sim: &Simulation) -> Vec<String> {
        let mut h = self.medium.columns(sim);
        h.push("poured".into());
        h
    }

    fn row(&self, sim: &Simulation, out: &mut Vec<f64>) {
        self.medium.row(sim, out);
        out.push(self.record.poured as f64);
    }

    fn next_edit(&self, _sim: &Simulation) -> Option<f64> {
        self.record.next_edit
    }

    fn edit(&mut self, sim: &mut Simulation) -> Result<(), StageError> {
        let t = sim.time();
        let due = self.due(t);
        let frame = metrics::box_frame(sim, self.ballast);
        let outlines = world_outlines(sim);
        let mut new = Vec::new();
        while self.record.poured + new.len() < due {
            let Some((p, rng)) = self.place(sim, &frame, &outlines, &new) else {
                break;
            };
            new.push(p);
            self.record.rng = rng;
        }
        let placed = new.len();
        if placed > 0 {
            sim.edit(self.ballast, |b, c| b.add_particles(c, new, t))
                .map_err(|e| StageError::Config(format!("pouring grains at t = {t} s: {e}")))?;
            self.record.poured += placed;
            let first = self.record.released.map_or(t, |(f, _)| f);
            self.record.released = Some((first, t));
        }
        let rate = self.pour.rate;
        self.record.next_edit = if self.record.poured < due {
            self.record.waits += 1;
            Some(t + 0.25 / rate)
        } else if self.record.poured < self.pour.count {
            let next = self.record.start + self.record.poured as f64 / rate;
            Some(next.max(t + 1e-3 / rate))
        } else {
            None
        };
        Ok(())
    }

    // at rest once every grain is poured, when the stage has a rest criterion
    fn after_step(&mut self, sim: &Simulation, _: &StepStats) -> Flow {
        let Some(rest) = &self.pour.rest else {
            return ControlFlow::Continue(());
        };
        if self.record.poured < self.pour.count {
            return ControlFlow::Continue(());
        }
        let t = sim.time();
        let (b, x) = sim.with_coords(self.ballast);
        let max_speed = metrics::kinematics(b, x.v).max_speed;
        self.record.rest_since = match (max_speed < rest.max_speed, self.record.rest_since) {
            (false, _) => None,
            (true, None) => Some(t),
            (true, s) => s,
        };
        match self.record.rest_since {
            Some(s) if t - s >= rest.hold_time => ControlFlow::Break(Stop::Done(format!(
                "every grain poured, at rest since t = {s:.6} s (largest speed {max_speed:.3e} m/s)"
            ))),
            _ => ControlFlow::Continue(()),
        }
    }

    fn save(&self) -> Vec<u8> {
        postcard::to_stdvec(&(&self.record, self.medium.save())).expect("numbers serialize")
    }

    fn restore(&mut self, payload: &[u8]) -> Result<(), StageError> {
        let (record, medium): (PourRecord, Vec<u8>) =
            postcard::from_bytes(payload).map_err(|e| StageError::Record {
                kind: "pour".into(),
                message: e.to_string(),
            })?;
        self.medium.restore(&medium)?;
        self.record = record;
        Ok(())
    }

    fn results(&self, sim: &Simulation) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        let r = &self.record;
        m.insert("poured".into(), r.poured.into());
        m.insert("waits".into(), r.waits.into());
        if let Some((first, last)) = r.released {
            m.insert("first_grain_s".into(), first.into());
            m.insert("last_grain_s".into(), last.into());
        }
        let medium = self.medium.results(sim);
        for key in ["top_level_end_m", "porosity_end"] {
            if let Some(v) = medium.get(key) {
                m.insert(key.into(), v.clone());
            }
        }
        let (b, x) = sim.with_coords(self.ballast);
        let frame = metrics::box_frame(sim, self.ballast);
        let margin = 2.0 * largest_grain_radius(self.generator.stats());
        let h0 = self.medium.start().h0;
        if let Some(angle) = metrics::heap_angle(b, x.q, &frame, margin, h0) {
            m.insert("heap_angle_deg".into(), angle.into());
        }
        let among = self.poured_flags(b);
        for (name, along) in [("position", Along::Position), ("depth", Along::Depth)] {
            let s = match segregation_among(
                b,
                x.q,
                along,
                self.pour.bins,
                Small::SmallestFraction,
                &among,
            ) {
                Ok(s) => s,
                Err(e) => {
                    m.insert(format!("segregation_{name}_error"), e.to_string().into());
                    continue;
                }
            };
            let from = s.bins.first().map_or(0.0, |b| b.from);
            let to = s.bins.last().map_or(0.0, |b| b.to);
            m.insert(format!("segregation_{name}_index"), s.index.into());
            m.insert(
                format!("segregation_{name}_range_m"),
                serde_json::json!([from, to]),
            );
            m.insert(
                format!("segregation_{name}_particles"),
                s.bins.iter().map(|b| b.particles).collect(),
            );
            m.insert(
                format!("segregation_{name}_small_fraction"),
                s.bins.iter().map(|b| b.small_fraction).collect(),
            );
        }
        serde_json::Value::Object(m)
    }

    fn write_files(&self, sim: &Simulation, dir: &Path) -> Result<Vec<PathBuf>, StageError> {
        let png = crate::picture::fraction_picture(sim, self.ballast, 1200)?;
        let p = dir.join("fractions.png");
        mbs_io::write_atomic(&p, &png).map_err(|e| mbs_io::IoError::file("writing", &p, e))?;
        Ok(vec![p])
    }
}
