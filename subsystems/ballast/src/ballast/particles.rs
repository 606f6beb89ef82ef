//! The particle records: shapes, masses and cold data (saved), the hot arrays derived from
//! them, and the edits of a running medium (adding, shifting and selecting particles).
//!
//! Particles placed before the medium is in a simulation wait in [`PendingCoords`] until the
//! simulation takes them as its initial coordinates ([`Subsystem::write_coordinates`]); a
//! running medium is edited through [`mbs_core::Simulation::edit`], with its coordinates in
//! hand.
//!
//! [`Subsystem::write_coordinates`]: mbs_core::Subsystem::write_coordinates

use super::Ballast;
use super::parallel::Parallelism;
use crate::broad_phase::Aabb;
use crate::error::BallastError;
use crate::shape::{Shape, ShapeKind};
use mbs_core::{Coords, EditCoords, Pose2, Vec2};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Cold data of one particle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticleInfo {
    /// Stable id (never reused).
    pub id: u64,
    /// Fraction index in the geometry statistics.
    pub fraction: u16,
    /// Time of creation (s).
    pub birth: f64,
    /// False while the particle is above the drop height and feels no gravity.
    pub fed: bool,
}

/// A particle to add: shape, density, pose and velocity.
#[derive(Clone, Debug)]
pub struct NewParticle {
    /// Shape, centred on its centroid.
    pub shape: Shape,
    /// Density (kg/m^3).
    pub density: f64,
    /// Fraction index.
    pub fraction: u16,
    /// Centre of mass (m) and angle (rad).
    pub pose: Pose2,
    /// Velocity (m/s) and angular velocity (rad/s).
    pub vel: Vec2,
    /// Angular velocity (rad/s).
    pub omega: f64,
}

/// What the per-step passes need of a particle: 16 bytes beside its shape's full record and
/// its cold data.
#[derive(Clone, Copy, Debug)]
pub(super) struct HotParticle {
    /// Bounding radius about the centre of mass (m).
    pub(super) radius: f64,
    /// True for a disk (its rotation never matters to the contact geometry).
    pub(super) disk: bool,
    /// True once the particle feels gravity (a copy of [`ParticleInfo::fed`]).
    pub(super) fed: bool,
}

impl HotParticle {
    fn of(s: &Shape, info: &ParticleInfo) -> Self {
        Self {
            radius: s.radius,
            disk: s.kind == ShapeKind::Disk,
            fed: info.fed,
        }
    }
}

/// The particles, one entry per particle in every array, in particle order.
///
/// `shapes`, `mass`, `inertia`, `info` and `next_id` are state (a checkpoint holds them);
/// `hot`, `inv_mass` and `inv_inertia` are derived from them and rebuilt on a restore.
#[derive(Default)]
pub(super) struct Particles {
    /// Shapes (one per particle), in their body frames.
    pub(super) shapes: Vec<Shape>,
    /// Each shape's bounding radius, whether it is a disk and whether the particle feels
    /// gravity, read by every pass over the particles and every pair test without touching
    /// the shapes and the cold records (`fed` mirrors `info`: every edit keeps the two in
    /// step).
    pub(super) hot: Vec<HotParticle>,
    /// Masses (kg, per thickness).
    pub(super) mass: Vec<f64>,
    /// Polar moments of inertia about the centre of mass (kg m^2, per thickness).
    pub(super) inertia: Vec<f64>,
    /// `1 / mass` (1/kg).
    pub(super) inv_mass: Vec<f64>,
    /// `1 / inertia` (1/(kg m^2)).
    pub(super) inv_inertia: Vec<f64>,
    /// Cold data.
    pub(super) info: Vec<ParticleInfo>,
    /// The id of the next particle added.
    pub(super) next_id: u64,
}

impl Particles {
    /// Particles from their saved records, with their derived arrays.
    pub(super) fn from_saved(
        shapes: Vec<Shape>,
        mass: Vec<f64>,
        inertia: Vec<f64>,
        info: Vec<ParticleInfo>,
        next_id: u64,
    ) -> Particles {
        Particles {
            hot: shapes
                .iter()
                .zip(info.iter())
                .map(|(shape, info)| HotParticle::of(shape, info))
                .collect(),
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            inv_inertia: inertia.iter().map(|j| 1.0 / j).collect(),
            shapes,
            mass,
            inertia,
            info,
            next_id,
        }
    }

    // room for k more particles
    fn reserve(&mut self, k: usize) {
        self.shapes.reserve(k);
        self.hot.reserve(k);
        self.mass.reserve(k);
        self.inertia.reserve(k);
        self.inv_mass.reserve(k);
        self.inv_inertia.reserve(k);
        self.info.reserve(k);
    }

    // appends one particle of mass m (kg) and inertia j (kg m^2) under the next id
    fn push(&mut self, shape: Shape, m: f64, j: f64, fraction: u16, birth: f64, fed: bool) {
        let info = ParticleInfo {
            id: self.next_id,
            fraction,
            birth,
            fed,
        };
        self.hot.push(HotParticle::of(&shape, &info));
        self.shapes.push(shape);
        self.mass.push(m);
        self.inertia.push(j);
        self.inv_mass.push(1.0 / m);
        self.inv_inertia.push(1.0 / j);
        self.info.push(info);
        self.next_id += 1;
    }

    /// Switches gravity on for the particles that are at or below `drop_height` (m) at `q`,
    /// and for those that a contact has turned upwards at the velocities `v` (a grain knocked
    /// up out of the feeding's column would otherwise drift without gravity for ever, and the
    /// medium would never be at rest).
    pub(super) fn feed_below(&mut self, q: &[f64], v: &[f64], drop_height: f64) {
        for i in 0..self.shapes.len() {
            if !self.info[i].fed && (q[3 * i + 1] <= drop_height || v[3 * i + 1] > 0.0) {
                self.info[i].fed = true;
                self.hot[i].fed = true;
            }
        }
    }

    /// `out = M a` (N, N m per thickness).
    pub(super) fn mass_times(&self, a: &[f64], out: &mut [f64]) {
        for i in 0..self.shapes.len() {
            out[3 * i] = self.mass[i] * a[3 * i];
            out[3 * i + 1] = self.mass[i] * a[3 * i + 1];
            out[3 * i + 2] = self.inertia[i] * a[3 * i + 2];
        }
    }

    /// `out = M^-1 f` (m/s², rad/s²), on all threads for large media.
    pub(super) fn apply_inverse_mass(&self, f: &[f64], out: &mut [f64], par: Parallelism) {
        let (im, ij) = (&self.inv_mass, &self.inv_inertia);
        let each = |(i, (o, f)): (usize, (&mut [f64], &[f64]))| {
            o[0] = f[0] * im[i];
            o[1] = f[1] * im[i];
            o[2] = f[2] * ij[i];
        };
        if par.parallel(self.shapes.len()) {
            out.par_chunks_mut(3)
                .zip(f.par_chunks(3))
                .enumerate()
                .with_min_len(par.min_chunk(4096))
                .for_each(each);
        } else {
            out.chunks_mut(3)
                .zip(f.chunks(3))
                .enumerate()
                .for_each(each);
        }
    }

    /// Kinetic energy at the velocities `v` (J, per thickness).
    pub(super) fn kinetic_energy(&self, v: &[f64]) -> f64 {
        (0..self.shapes.len())
            .map(|i| {
                let (vx, vy, w) = (v[3 * i], v[3 * i + 1], v[3 * i + 2]);
                0.5 * (self.mass[i] * (vx * vx + vy * vy) + self.inertia[i] * w * w)
            })
            .sum()
    }
}

/// The coordinates of the particles after an edit, until the simulation takes them.
#[derive(Default)]
pub(super) struct PendingCoords {
    /// Positions `(u, w, phi)` per particle (m, m, rad).
    pub(super) q: Vec<f64>,
    /// Velocities per particle (m/s, m/s, rad/s).
    pub(super) v: Vec<f64>,
}

impl Ballast {
    /// Places particles in a medium that is not in a simulation yet (at `t = 0`): their
    /// coordinates wait until the simulation takes them as its initial ones.
    pub fn place_particles(&mut self, new: Vec<NewParticle>) {
        let PendingCoords { mut q, mut v } = self.pending.take().unwrap_or_default();
        self.push_particles(new, 0.0, &mut q, &mut v);
        self.pending = Some(PendingCoords { q, v });
    }

    /// Adds particles to a running medium at time `t` (s), through
    /// [`mbs_core::Simulation::edit`]: their coordinates are appended to the medium's in
    /// place.
    pub fn add_particles(&mut self, coords: &mut EditCoords<'_>, new: Vec<NewParticle>, t: f64) {
        // the coordinates are the simulation's from here on
        self.pending = None;
        let (mut q, mut v) = (Vec::new(), Vec::new());
        self.push_particles(new, t, &mut q, &mut v);
        coords.append(&q, &v);
    }

    // appends the particles' records, boxes and coordinates; the topology changes
    fn push_particles(
        &mut self,
        new: Vec<NewParticle>,
        t: f64,
        q: &mut Vec<f64>,
        v: &mut Vec<f64>,
    ) {
        self.poses.invalidate();
        let thickness = self.model.params.thickness;
        let drop = self.model.params.drop_level();
        // a first batch takes exactly its size; later ones grow as usual
        let k = new.len();
        q.reserve(3 * k);
        v.reserve(3 * k);
        self.particles.reserve(k);
        let mut boxes = Vec::with_capacity(k);
        for p in new {
            let m = p.density * p.shape.area * thickness;
            let j = p.density * p.shape.polar_moment * thickness;
            q.extend_from_slice(&[p.pose.pos.x, p.pose.pos.y, p.pose.angle]);
            v.extend_from_slice(&[p.vel.x, p.vel.y, p.omega]);
            let fed = drop.is_none_or(|d| p.pose.pos.y <= d);
            let b = tight_box(&p.shape, p.pose.pos);
            let margin = self.model.params.aabb_margin * p.shape.radius;
            boxes.push(b.inflated(margin));
            self.particles.push(p.shape, m, j, p.fraction, t, fed);
        }
        self.state.broad.push_many(&boxes);
        self.state.version += 1;
        self.max_frequency = None;
    }

    /// Moves the particles with the given ids by `offset` (m) (the manual's "shift of
    /// selected particles"), through [`mbs_core::Simulation::edit`].
    pub fn shift_particles(
        &mut self,
        coords: &mut EditCoords<'_>,
        ids: &[u64],
        offset: Vec2,
    ) -> Result<(), BallastError> {
        let index: HashMap<u64, usize> = self
            .particles
            .info
            .iter()
            .enumerate()
            .map(|(i, p)| (p.id, i))
            .collect();
        // every id must exist before anything moves
        let chosen: Vec<usize> = ids
            .iter()
            .map(|id| {
                index
                    .get(id)
                    .copied()
                    .ok_or(BallastError::UnknownParticle(*id))
            })
            .collect::<Result<_, _>>()?;
        self.poses.invalidate();
        self.pending = None;
        let (q, _) = coords.q_v_mut();
        let shapes = &self.particles.shapes;
        for i in chosen {
            q[3 * i] += offset.x;
            q[3 * i + 1] += offset.y;
            let b = tight_box(&shapes[i], Vec2::new(q[3 * i], q[3 * i + 1]));
            self.state.broad.update(
                i,
                b.inflated(self.model.params.aabb_margin * shapes[i].radius),
            );
        }
        self.state.version += 1;
        Ok(())
    }

    /// Ids of the particles whose centre lies in the rectangle `[lo, hi]` (m).
    pub fn select_in_rectangle(&self, current: Coords<'_>, lo: Vec2, hi: Vec2) -> Vec<u64> {
        (0..self.len())
            .filter(|&i| {
                let (x, y) = (current.q[3 * i], current.q[3 * i + 1]);
                x >= lo.x && x <= hi.x && y >= lo.y && y <= hi.y
            })
            .map(|i| self.particles.info[i].id)
            .collect()
    }
}

// circle-bounded box: does not depend on the angle
#[inline]
fn tight_box(shape: &Shape, c: Vec2) -> Aabb {
    let r = Vec2::new(shape.radius, shape.radius);
    Aabb {
        min: c - r,
        max: c + r,
    }
}

/// The pose of particle `i` at the coordinates `q`.
pub(super) fn pose_of(q: &[f64], i: usize) -> Pose2 {
    Pose2::new(Vec2::new(q[3 * i], q[3 * i + 1]), q[3 * i + 2])
}
