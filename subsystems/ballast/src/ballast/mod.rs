//! The Ballast subsystem: particles as free bodies, their contacts with each other and with
//! main-system bodies, gravity, feeding and the ground layer.
//!
//! Data per particle is split as in Box2D: hot arrays read by every evaluation (shape index,
//! mass, inertia), and cold data (stable id, fraction, birth time). The particle coordinates
//! `(u, w, phi)` live in the global state vector, 3 per particle, in particle order.
//!
//! Per step (see `mbs_core::simulation`):
//! * `detect` `(q at the predictor) => frozen contact list`: circle-bounded boxes fattened by a
//!   margin relative to each particle's radius, sweep-and-prune for particle pairs, a box test
//!   against each main-system outline, then the narrow phase. Each contact copies its feature
//!   data and looks up its committed tangential history (re-projected if the penetrated edge
//!   changed).
//! * `load_forces` `(q, v) => f`: contact forces (in parallel, then summed in contact order, so
//!   the result does not depend on the number of threads), gravity for fed particles, the
//!   ground layer; reactions on main-system bodies go to the body loads.
//! * `load_jacobian`: `c_m M` plus, per contact, the exact 6x6 blocks `c_k K + c_r R`
//!   (block-diagonal keeps the 3x3 diagonal blocks; `full` keeps the couplings).
//! * `end_step`: commit the tangential histories of the contacts that carry force, drop the
//!   others, switch gravity on for particles that fell below the drop height.

use crate::broad_phase::{Aabb, PairScratch, StripedSweepAndPrune};
use crate::buffers::{clear_with_room, push_with_room, reserve_with_room};
use crate::config::BallastParams;
use crate::contact::{self, ContactForces, Geometry, Pose, Twist};
use crate::error::BallastError;
use crate::history::{CommittedHistory, Entry, NO_SLOT};
use crate::law::{ContactLaw, LinearViscoelasticCoulomb, PairConstants};
use crate::narrow::{self, ContactPoint, NO_FEATURE, Side};
use crate::shape::{Shape, ShapeKind};
use mbs_core::assembly::DofMap;
use mbs_core::{
    BodyLoads, Contactable, Coords, CoreError, JacobianSink, KrmCoeffs, Mat3, Pose2, Rng,
    SnapshotStream, StepContext, Subsystem, SubsystemSnapshot, SurfaceRole, Vec2, Wrench2,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::any::Any;
use std::borrow::Cow;
use std::collections::HashMap;
use std::time::Instant;

/// Below this many items a per-step loop runs on the calling thread: waking another thread for
/// a job of less than a few hundred microseconds costs more than it saves (measured on the
/// benchmark scenes: two threads were slower than one at 10,000 particles with a threshold of
/// 4,096). Results do not depend on the choice (every item is computed by the same pure
/// function and collected in order).
pub const PARALLEL_MIN: usize = 32_768;

/// What a contact's second body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BodyRef {
    /// A particle, by index.
    Particle(u32),
    /// A main-system body, by index in the [`Contactable`] list.
    Body(u32),
}

/// The persistent identity of a contact: (vertex body, vertex, edge body), with stable ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct ContactKey {
    /// Stable id of the vertex body (particles: their id; main bodies: `u64::MAX - index`).
    pub vertex_body: u64,
    /// Vertex index on it ([`NO_FEATURE`] for a disk).
    pub vertex: u16,
    /// Stable id of the edge body.
    pub edge_body: u64,
}

/// A committed tangential displacement.
///
/// Only the last accepted step's entries are kept (see [`crate::history`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Committed {
    /// Tangential displacement `s` (m).
    pub s: f64,
    /// The edge it was measured along ([`NO_FEATURE`] without one).
    pub edge: u16,
    /// The accepted step that committed it.
    pub stamp: u64,
}

/// The pair type of a contact, which selects its constants.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PairType {
    /// Particle–particle.
    Particle,
    /// Particle–main-system body, with the body's role.
    Body(SurfaceRole),
}

/// One contact of the frozen set of a step (96 bytes: two or three records per particle in a
/// dense pile, so its size is most of the medium's memory). Its identity and its constants are
/// derived from the bodies when needed: [`Ballast::contact_key`], [`Ballast::contact_constants`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// The body whose vertex (or disk) penetrates.
    pub v: BodyRef,
    /// The penetrated body.
    pub e: BodyRef,
    /// Feature data.
    pub geometry: Geometry,
    /// Penetrating vertex of V ([`NO_FEATURE`] for a disk).
    pub vertex: u16,
    /// Penetrated edge ([`NO_FEATURE`] without one).
    pub edge: u16,
    /// Pair type.
    pub pair: PairType,
    /// Committed tangential displacement at the start of the step (m).
    pub history: f64,
    /// Slot of its history entry ([`NO_SLOT`] for a new contact).
    pub slot: u32,
}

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

/// The layout of [`Snapshot`]: 2 since the shapes no longer store their edge directions, 3
/// since the broad phase is saved as its boxes alone, 4 since the shapes say whether they are
/// convex, 5 since they no longer store their edge lengths, 6 since they keep their vertices,
/// normals and bisectors in one array.
const SNAPSHOT_VERSION: u32 = 6;

// Saved from borrowed arrays (no copy of the medium beside its bytes), read back as owned.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Snapshot<'a> {
    shapes: Cow<'a, [Shape]>,
    mass: Cow<'a, [f64]>,
    inertia: Cow<'a, [f64]>,
    info: Cow<'a, [ParticleInfo]>,
    next_id: u64,
    rng: Rng,
    version: u64,
    // the broad phase's fat boxes, one per particle (its lists and pairs follow from them)
    broad_boxes: Cow<'a, [Aabb]>,
    history: Cow<'a, [(ContactKey, Committed)]>,
    stamp: u64,
    rest_since: Option<f64>,
}

/// What the per-step passes need of a particle: 16 bytes beside its shape's full record and
/// its cold data.
#[derive(Clone, Copy, Debug)]
struct HotParticle {
    /// Bounding radius about the centre of mass (m).
    radius: f64,
    /// True for a disk (its rotation never matters to the contact geometry).
    disk: bool,
    /// True once the particle feels gravity (a copy of [`ParticleInfo::fed`]).
    fed: bool,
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

// the pose of a particle at its coordinates `now` (u, w, phi); `phi` is the angle its pose
// was made from, and the sine and cosine are computed only when the angle has changed
#[inline]
fn update_pose(hot: &HotParticle, now: &[f64], phi: &mut f64, p: &mut Pose<f64>) {
    let (x, y, angle) = (now[0], now[1], now[2]);
    if hot.disk {
        // a disk's contact geometry never uses its rotation
        *p = Pose {
            pos: crate::dual::V2::new(x, y),
            c: 1.0,
            s: 0.0,
        };
    } else if phi.to_bits() == angle.to_bits() {
        p.pos = crate::dual::V2::new(x, y);
    } else {
        *p = Pose::new(x, y, angle);
    }
    *phi = angle;
}

/// What each particle's sum of loads becomes.
#[derive(Clone, Copy)]
enum Sums {
    /// Added to the force vector (N, N m), as `Subsystem::load_forces` does.
    AddedToForces,
    /// Scaled by the inverse mass and inertia and written (m/s², rad/s²).
    Accelerations,
}

/// The Ballast subsystem.
pub struct Ballast {
    params: BallastParams,
    law: Box<dyn ContactLaw>,
    /// particle shapes (one per particle)
    shapes: Vec<Shape>,
    // each shape's bounding radius (m), whether it is a disk and whether the particle feels
    // gravity, read by every pass over the particles and every pair test without touching the
    // shapes and the cold records (workspace, derived from the shapes and from `info`, whose
    // `fed` it mirrors: add_particles, end_step and restore keep the two in step)
    hot: Vec<HotParticle>,
    mass: Vec<f64>,
    inertia: Vec<f64>,
    info: Vec<ParticleInfo>,
    next_id: u64,
    rng: Rng,
    version: u64,
    pending: Option<(Vec<f64>, Vec<f64>)>,
    broad: StripedSweepAndPrune,
    // the committed tangential histories of the last accepted step
    history: CommittedHistory,
    stamp: u64,
    // the frozen contacts of the step and the last evaluation's forces
    contacts: Vec<Contact>,
    results: Vec<ContactForces>,
    // shapes of the main-system bodies in their centre-of-mass frames
    body_shapes: Vec<Shape>,
    body_roles: Vec<SurfaceRole>,
    body_mass: Vec<Option<f64>>,
    poses: Vec<Pose<f64>>,
    // the angle each pose was made from (rad; NaN: none), so that the sine and cosine are
    // computed only when it changes
    poses_phi: Vec<f64>,
    // the evaluation point the poses were made at (`StepContext::point`; 0: none)
    poses_point: u64,
    claimed: Vec<bool>,
    moved: Vec<(usize, Aabb)>,
    // the moved boxes found by each chunk of particles, when they are checked in parallel
    // (workspace kept from step to step)
    moved_parts: Vec<Vec<(usize, Aabb)>>,
    // the particles whose box overlaps a main-system body's, found by the same pass as the
    // moved boxes, and each chunk's share of them (workspace)
    near_bodies: Vec<u32>,
    near_parts: Vec<Vec<u32>>,
    // the contacts of each particle, in contact order: (contact, on its vertex side)
    incidence_start: Vec<u32>,
    incidence: Vec<(u32, bool)>,
    // the contacts that touch a main-system body
    body_contacts: Vec<u32>,
    // 1/m and 1/J of each particle
    inv_mass: Vec<f64>,
    inv_inertia: Vec<f64>,
    // the explicit stable frequency, computed when the particles change
    max_frequency: Option<Option<f64>>,
    /// Narrow-phase calls in the last detection (particle pairs and body tests).
    pub narrow_calls: usize,
    // the broad phase's pairs in ascending order, and the broad phase's change count they
    // were sorted at (workspace; None after a restore)
    ordered_pairs: Vec<(u32, u32)>,
    ordered_at: Option<u64>,
    // the scratch of the ordered pairs (workspace)
    pair_scratch: PairScratch,
    // the contact lists of the chunks that the narrow phase works on in parallel, kept from
    // step to step (workspace)
    chunk_contacts: Vec<Vec<Contact>>,
    /// Contacts kept beyond their sensitivity depth so far (a sign of soft contacts or fast
    /// impacts: penetrations should stay well below the particle size).
    pub tracked: u64,
    /// Time since which the medium has been at rest by the fill criterion (saved, so that a
    /// resumed fill stops at the same step).
    pub rest_since: Option<f64>,
    /// Wall time spent in each phase so far (workspace, not state: never saved or hashed).
    pub phase_times: PhaseTimes,
    // the loops run on all threads from this many items (PARALLEL_MIN but in tests)
    parallel_min: usize,
}

/// Wall time spent in the phases of the contact computation, accumulated over a run (s).
///
/// Three clock reads per phase call, so the cost is nothing beside the phase itself. The
/// benchmark divides them by particle-steps to show how each phase scales with N.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// Refreshing fat boxes and the sweep-and-prune pair set (s).
    pub broad_phase: f64,
    /// Narrow phase and contact records, particle pairs and main-system bodies (s).
    pub narrow_phase: f64,
    /// Contact forces and their per-particle sums (s), over every force evaluation.
    pub forces: f64,
    /// Force evaluations (one per explicit step, one or more per Newton iteration).
    pub force_evaluations: u64,
}

impl std::fmt::Debug for Ballast {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ballast")
            .field("particles", &self.shapes.len())
            .field("contacts", &self.contacts.len())
            .finish()
    }
}

fn body_uid(index: u32) -> u64 {
    u64::MAX - index as u64
}

impl Ballast {
    /// An empty medium with the given parameters and the linear viscoelastic Coulomb law.
    pub fn new(params: BallastParams) -> Result<Ballast, BallastError> {
        params.validate()?;
        let rng = Rng::new(params.seed);
        Ok(Ballast {
            params,
            law: Box::new(LinearViscoelasticCoulomb),
            shapes: Vec::new(),
            hot: Vec::new(),
            mass: Vec::new(),
            inertia: Vec::new(),
            info: Vec::new(),
            next_id: 0,
            rng,
            version: 1,
            pending: Some((Vec::new(), Vec::new())),
            broad: StripedSweepAndPrune::new(),
            history: CommittedHistory::default(),
            stamp: 0,
            contacts: Vec::new(),
            results: Vec::new(),
            body_shapes: Vec::new(),
            body_roles: Vec::new(),
            body_mass: Vec::new(),
            poses: Vec::new(),
            poses_phi: Vec::new(),
            poses_point: 0,
            claimed: Vec::new(),
            moved: Vec::new(),
            moved_parts: Vec::new(),
            near_bodies: Vec::new(),
            near_parts: Vec::new(),
            incidence_start: Vec::new(),
            incidence: Vec::new(),
            body_contacts: Vec::new(),
            inv_mass: Vec::new(),
            inv_inertia: Vec::new(),
            max_frequency: None,
            narrow_calls: 0,
            ordered_pairs: Vec::new(),
            ordered_at: None,
            pair_scratch: PairScratch::default(),
            chunk_contacts: Vec::new(),
            tracked: 0,
            rest_since: None,
            phase_times: PhaseTimes::default(),
            parallel_min: PARALLEL_MIN,
        })
    }

    /// Runs the loops over particles, pairs and contacts on all threads from `items` on,
    /// rather than from [`PARALLEL_MIN`], with their chunks shrunk in proportion, and the
    /// broad phase likewise: for tests that check that the parallel paths give the bits of
    /// the serial ones on a medium small enough to simulate quickly. Results never depend on
    /// it.
    pub fn set_parallel_threshold(&mut self, items: usize) {
        let items = items.max(1);
        self.parallel_min = items;
        let broad = std::mem::take(&mut self.broad);
        self.broad = broad.with_parallel_from(items);
    }

    // the contacts `each` finds in `items`, appended to `out`: in chunks on all threads for
    // many items (at least `least` at the production threshold per chunk, each chunk's list
    // kept in `parts` from step to step), concatenated in item order, so that the list is the
    // same on any number of threads
    fn chunked_contacts<T: Sync>(
        &self,
        items: &[T],
        least: usize,
        parts: &mut Vec<Vec<Contact>>,
        out: &mut Vec<Contact>,
        each: impl Fn(&[T], &mut Vec<Contact>) + Sync,
    ) {
        if !self.parallel(items.len()) {
            each(items, out);
            return;
        }
        let size = (items.len() / (4 * rayon::current_num_threads())).max(self.min_chunk(least));
        parts.resize_with(items.len().div_ceil(size), Vec::new);
        items
            .par_chunks(size)
            .zip(parts.par_iter_mut())
            .for_each(|(chunk, part)| {
                part.clear();
                each(chunk, part);
            });
        reserve_with_room(out, parts.iter().map(Vec::len).sum());
        for p in parts.iter() {
            out.extend_from_slice(p);
        }
    }

    // whether a loop over `n` items runs on all threads
    fn parallel(&self, n: usize) -> bool {
        n >= self.parallel_min && rayon::current_num_threads() > 1
    }

    // the least chunk of a parallel loop, `c` items at the production threshold
    fn min_chunk(&self, c: usize) -> usize {
        if self.parallel_min >= PARALLEL_MIN {
            c
        } else {
            (c * self.parallel_min / PARALLEL_MIN).max(1)
        }
    }

    /// The parameters.
    pub fn params(&self) -> &BallastParams {
        &self.params
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Particle shapes (body frame, centroid at the origin).
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// Particle masses (kg, per thickness).
    pub fn masses(&self) -> &[f64] {
        &self.mass
    }

    /// Cold data of the particles.
    pub fn info(&self) -> &[ParticleInfo] {
        &self.info
    }

    /// The frozen contacts of the last step.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The forces of those contacts at the last evaluation.
    pub fn contact_forces(&self) -> &[ContactForces] {
        &self.results
    }

    /// The broad phase.
    pub fn broad_phase(&self) -> &StripedSweepAndPrune {
        &self.broad
    }

    /// Adds particles; `current` are the subsystem's coordinates now (from the simulation).
    /// The topology changes: the simulation picks the new coordinates up at its next step.
    pub fn add_particles(&mut self, current: Coords<'_>, new: Vec<NewParticle>, t: f64) {
        self.poses_point = 0;
        let (mut q, mut v) = match self.pending.take() {
            Some(p) => p,
            None => (current.q.to_vec(), current.v.to_vec()),
        };
        let thickness = self.params.thickness;
        let drop = self.params.feeding.as_ref().map(|f| f.drop_height);
        // a first batch takes exactly its size; later ones grow as usual
        let k = new.len();
        q.reserve(3 * k);
        v.reserve(3 * k);
        self.shapes.reserve(k);
        self.hot.reserve(k);
        self.mass.reserve(k);
        self.inertia.reserve(k);
        self.inv_mass.reserve(k);
        self.inv_inertia.reserve(k);
        self.info.reserve(k);
        let mut boxes = Vec::with_capacity(k);
        for p in new {
            let m = p.density * p.shape.area * thickness;
            let j = p.density * p.shape.polar_moment * thickness;
            q.extend_from_slice(&[p.pose.pos.x, p.pose.pos.y, p.pose.angle]);
            v.extend_from_slice(&[p.vel.x, p.vel.y, p.omega]);
            let fed = drop.is_none_or(|d| p.pose.pos.y <= d);
            let b = self.tight_box(&p.shape, p.pose.pos);
            let margin = self.params.aabb_margin * p.shape.radius;
            boxes.push(b.inflated(margin));
            let info = ParticleInfo {
                id: self.next_id,
                fraction: p.fraction,
                birth: t,
                fed,
            };
            self.hot.push(HotParticle::of(&p.shape, &info));
            self.shapes.push(p.shape);
            self.mass.push(m);
            self.inertia.push(j);
            self.inv_mass.push(1.0 / m);
            self.inv_inertia.push(1.0 / j);
            self.info.push(info);
            self.next_id += 1;
        }
        self.broad.push_many(&boxes);
        self.pending = Some((q, v));
        self.version += 1;
        self.max_frequency = None;
    }

    /// Moves the particles with the given ids by `offset` (m) (the manual's "shift of
    /// selected particles"); `current` are the coordinates now.
    pub fn shift_particles(
        &mut self,
        current: Coords<'_>,
        ids: &[u64],
        offset: Vec2,
    ) -> Result<(), BallastError> {
        self.poses_point = 0;
        let index: HashMap<u64, usize> = self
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
        let (mut q, v) = match self.pending.take() {
            Some(p) => p,
            None => (current.q.to_vec(), current.v.to_vec()),
        };
        for i in chosen {
            q[3 * i] += offset.x;
            q[3 * i + 1] += offset.y;
            let b = self.tight_box(&self.shapes[i], Vec2::new(q[3 * i], q[3 * i + 1]));
            self.broad.update(
                i,
                b.inflated(self.params.aabb_margin * self.shapes[i].radius),
            );
        }
        self.pending = Some((q, v));
        self.version += 1;
        Ok(())
    }

    /// Ids of the particles whose centre lies in the rectangle `[lo, hi]` (m).
    pub fn select_in_rectangle(&self, current: Coords<'_>, lo: Vec2, hi: Vec2) -> Vec<u64> {
        (0..self.len())
            .filter(|&i| {
                let (x, y) = (current.q[3 * i], current.q[3 * i + 1]);
                x >= lo.x && x <= hi.x && y >= lo.y && y <= hi.y
            })
            .map(|i| self.info[i].id)
            .collect()
    }

    // circle-bounded box: does not depend on the angle
    #[inline]
    fn tight_box(&self, shape: &Shape, c: Vec2) -> Aabb {
        let r = Vec2::new(shape.radius, shape.radius);
        Aabb {
            min: c - r,
            max: c + r,
        }
    }

    fn pose_of(q: &[f64], i: usize) -> Pose2 {
        Pose2::new(Vec2::new(q[3 * i], q[3 * i + 1]), q[3 * i + 2])
    }

    // shapes of the main-system bodies, built once from the view
    fn ensure_body_shapes(&mut self, env: &dyn Contactable) -> Result<(), CoreError> {
        let bodies = env.contact_bodies();
        if self.body_shapes.len() == bodies.len() {
            return Ok(());
        }
        self.body_shapes.clear();
        self.body_roles.clear();
        self.body_mass.clear();
        for b in bodies {
            // outline relative to the centre of mass, in the body's orientation
            let com_local = b.frame.inverse_transform_point(b.com);
            let verts = b.outline.vertices().iter().map(|p| p - com_local).collect();
            let shape = Shape::polygon_in_frame(verts, 0.2).map_err(|e| CoreError::Subsystem {
                subsystem: "ballast".into(),
                message: format!("outline of main-system body {}: {e}", b.body.0),
            })?;
            self.body_shapes.push(shape);
            self.body_roles.push(b.role);
            self.body_mass.push(b.mass);
        }
        Ok(())
    }

    fn constants(&self, pair: PairType, m_v: Option<f64>, m_e: Option<f64>) -> PairConstants {
        let m_eff = match (m_v, m_e) {
            (Some(a), Some(b)) => a * b / (a + b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => 0.0,
        };
        let role = match pair {
            PairType::Particle => None,
            PairType::Body(r) => Some(r),
        };
        self.params.pair(role).constants(m_eff)
    }

    // feature data of a narrow-phase point, in the two bodies' frames
    fn geometry(vs: &Shape, es: &Shape, cp: &ContactPoint, e_pose: &Pose2) -> Geometry {
        match (vs.kind, es.kind) {
            (ShapeKind::Polygon, ShapeKind::Polygon) => {
                let (i, k) = (cp.vertex as usize, cp.edge as usize);
                Geometry::VertexEdge {
                    rho: vs.vertices()[i],
                    q: es.vertices()[k],
                    n: es.normals()[k],
                }
            }
            (ShapeKind::Disk, ShapeKind::Polygon) => {
                if cp.edge != NO_FEATURE {
                    let k = cp.edge as usize;
                    Geometry::DiskEdge {
                        radius: vs.radius,
                        q: es.vertices()[k],
                        n: es.normals()[k],
                    }
                } else {
                    // the polygon vertex nearest to the contact point
                    let local = e_pose.inverse_transform_point(cp.point);
                    let k = (0..es.len())
                        .min_by(|&a, &b| {
                            (es.vertices()[a] - local)
                                .norm_squared()
                                .total_cmp(&(es.vertices()[b] - local).norm_squared())
                        })
                        .unwrap_or(0);
                    Geometry::DiskVertex {
                        radius: vs.radius,
                        vertex: es.vertices()[k],
                    }
                }
            }
            (ShapeKind::Disk, ShapeKind::Disk) => Geometry::DiskDisk {
                radius_v: vs.radius,
                radius_e: es.radius,
            },
            // a polygon vertex is never reported inside a disk: the disk is the penetrating side
            (ShapeKind::Polygon, ShapeKind::Disk) => Geometry::DiskDisk {
                radius_v: 0.0,
                radius_e: es.radius,
            },
        }
    }

    // the contacts of each particle in contact order (a counting sort), and those that touch a
    // main-system body
    fn index_contacts(&mut self) {
        let n = self.len();
        let start = &mut self.incidence_start;
        start.clear();
        start.resize(n + 1, 0);
        self.body_contacts.clear();
        for (k, c) in self.contacts.iter().enumerate() {
            let mut body = false;
            for b in [c.v, c.e] {
                match b {
                    BodyRef::Particle(i) => start[i as usize + 1] += 1,
                    BodyRef::Body(_) => body = true,
                }
            }
            if body {
                self.body_contacts.push(k as u32);
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        clear_with_room(&mut self.incidence, start[n] as usize);
        self.incidence.resize(start[n] as usize, (0, false));
        // start[i] runs from the start of i's run to its end while the run is filled, and is
        // then where i + 1's run starts: shifted by one, the runs' starts again
        for (k, c) in self.contacts.iter().enumerate() {
            for (b, on_v) in [(c.v, true), (c.e, false)] {
                if let BodyRef::Particle(i) = b {
                    let at = &mut start[i as usize];
                    self.incidence[*at as usize] = (k as u32, on_v);
                    *at += 1;
                }
            }
        }
        start.copy_within(0..n, 1);
        start[0] = 0;
    }

    // the placement of particle i for the narrow phase (its cached rotation)
    #[inline]
    fn frame(&self, i: usize) -> narrow::Frame {
        let p = &self.poses[i];
        narrow::Frame {
            pos: Vec2::new(p.pos.x, p.pos.y),
            sin: p.s,
            cos: p.c,
        }
    }

    // the contact record of a narrow-phase point between particles a and b
    fn particle_contact(&self, a: usize, b: usize, cp: &ContactPoint, q: &[f64]) -> Contact {
        let (vi, ei) = match cp.vertex_side {
            Side::A => (a, b),
            Side::B => (b, a),
        };
        let (vs, es) = (&self.shapes[vi], &self.shapes[ei]);
        let key = ContactKey {
            vertex_body: self.info[vi].id,
            vertex: cp.vertex,
            edge_body: self.info[ei].id,
        };
        let e_pose = Self::pose_of(q, ei);
        let mut cp = *cp;
        let slot = self.history.find(a.min(b), &key);
        cp.edge = self.choose_edge(slot, &cp, vs, &self.frame(vi), es, &self.frame(ei));
        Contact {
            v: BodyRef::Particle(vi as u32),
            e: BodyRef::Particle(ei as u32),
            geometry: Self::geometry(vs, es, &cp, &e_pose),
            vertex: cp.vertex,
            edge: cp.edge,
            pair: PairType::Particle,
            history: self.committed(slot, cp.edge, es),
            slot,
        }
    }

    // the contact record of a narrow-phase point between particle i and main body bi
    fn body_contact(
        &self,
        bi: usize,
        bpose: &Pose2,
        bframe: &narrow::Frame,
        i: usize,
        cp: &ContactPoint,
        q: &[f64],
    ) -> Contact {
        let (ps, bshape) = (&self.shapes[i], &self.body_shapes[bi]);
        let pp = Self::pose_of(q, i);
        let (fp, fb) = (self.frame(i), *bframe);
        let (v, e, vs, es, vid, eid, e_pose, fv, fe) = match cp.vertex_side {
            Side::A => (
                BodyRef::Particle(i as u32),
                BodyRef::Body(bi as u32),
                ps,
                bshape,
                self.info[i].id,
                body_uid(bi as u32),
                *bpose,
                fp,
                fb,
            ),
            Side::B => (
                BodyRef::Body(bi as u32),
                BodyRef::Particle(i as u32),
                bshape,
                ps,
                body_uid(bi as u32),
                self.info[i].id,
                pp,
                fb,
                fp,
            ),
        };
        let key = ContactKey {
            vertex_body: vid,
            vertex: cp.vertex,
            edge_body: eid,
        };
        let mut cp = *cp;
        let slot = self.history.find(i, &key);
        cp.edge = self.choose_edge(slot, &cp, vs, &fv, es, &fe);
        let pair = PairType::Body(self.body_roles[bi]);
        Contact {
            v,
            e,
            geometry: Self::geometry(vs, es, &cp, &e_pose),
            vertex: cp.vertex,
            edge: cp.edge,
            pair,
            history: self.committed(slot, cp.edge, es),
            slot,
        }
    }

    // the stable id of a body of a contact
    fn uid(&self, b: BodyRef) -> u64 {
        match b {
            BodyRef::Particle(i) => self.info[i as usize].id,
            BodyRef::Body(k) => body_uid(k),
        }
    }

    // the mass of a body of a contact (None: a main-system body of unknown mass)
    fn mass_of(&self, b: BodyRef) -> Option<f64> {
        match b {
            BodyRef::Particle(i) => Some(self.mass[i as usize]),
            BodyRef::Body(k) => self.body_mass[k as usize],
        }
    }

    /// The persistent identity of a contact of this medium (its history's key).
    pub fn contact_key(&self, c: &Contact) -> ContactKey {
        ContactKey {
            vertex_body: self.uid(c.v),
            vertex: c.vertex,
            edge_body: self.uid(c.e),
        }
    }

    /// The constants of a contact of this medium: its pair type's, for the effective mass of
    /// its two bodies when they are automatic.
    #[inline]
    pub fn contact_constants(&self, c: &Contact) -> PairConstants {
        self.constants(c.pair, self.mass_of(c.v), self.mass_of(c.e))
    }

    // the history group of a contact: its lowest particle index
    fn group(c: &Contact) -> usize {
        match (c.v, c.e) {
            (BodyRef::Particle(a), BodyRef::Particle(b)) => a.min(b) as usize,
            (BodyRef::Particle(a), _) | (_, BodyRef::Particle(a)) => a as usize,
            _ => usize::MAX,
        }
    }

    // the committed history in a slot ([`NO_SLOT`]: a new contact, none)
    fn committed(&self, slot: u32, edge: u16, es: &Shape) -> f64 {
        if slot == NO_SLOT {
            return 0.0;
        }
        let c = self.history.get(slot);
        if c.edge == edge || c.edge == NO_FEATURE || edge == NO_FEATURE {
            c.s
        } else {
            // the vertex moved to another edge: re-project on the new tangent
            c.s * es
                .edge_dir(c.edge as usize)
                .dot(&es.edge_dir(edge as usize))
        }
    }

    // True when the point `local` (edge body's frame) is under edge k: inside the body, below
    // the edge's line by less than the inscribed radius, within the edge's extent widened by
    // the sensitivity depth.
    fn under_edge(es: &Shape, k: usize, local: Vec2) -> bool {
        let d = local - es.vertices()[k];
        let depth = -d.dot(&es.normals()[k]);
        let along = d.dot(&es.edge_dir(k));
        depth > 0.0
            && depth < es.inscribed_radius
            && along >= -es.delta
            && along <= es.edge_length(k) + es.delta
            && mbs_core::geometry::point_in_polygon(es.vertices(), local)
    }

    // The edge of a vertex contact. The sensitivity areas give the edge of smallest depth;
    // near a corner of the edge body that choice is ambiguous and can be wrong: a corner of
    // an equal square pressed face to face lies closer to the side edge than to the face it
    // came through, and the side edge's tiny depth pushes along the face, so the bodies sink
    // into each other. So, among that edge and its two neighbours (when the vertex is under
    // them), an edge that faces one of the vertex's own adjacent edges clearly better (by 0.2
    // in the cosine) wins; failing that, the edge of the last step is kept while the vertex is
    // under it (hysteresis); failing that, the sensitivity areas decide.
    fn choose_edge(
        &self,
        slot: u32,
        cp: &ContactPoint,
        vs: &Shape,
        fv: &narrow::Frame,
        es: &Shape,
        fe: &narrow::Frame,
    ) -> u16 {
        if vs.kind != ShapeKind::Polygon || es.kind != ShapeKind::Polygon || cp.edge == NO_FEATURE {
            return cp.edge;
        }
        // the rotations are the step's evaluated ones: no sine or cosine per contact
        let local = fe.local_point(cp.point);
        let n = es.len();
        let nv = vs.len();
        let v = cp.vertex as usize;
        // the vertex's adjacent edge normals, in the edge body's frame: R_e^T R_v
        let c = fv.cos * fe.cos + fv.sin * fe.sin;
        let s = fv.sin * fe.cos - fv.cos * fe.sin;
        let own = [
            mbs_core::math::rotate_sc(vs.normals()[(v + nv - 1) % nv], s, c),
            mbs_core::math::rotate_sc(vs.normals()[v], s, c),
        ];
        let facing = |k: usize| {
            own.iter()
                .map(|a| -a.dot(&es.normals()[k]))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        // the cheap facing test before the point-in-polygon one
        let k0 = cp.edge as usize;
        let mut best = k0;
        let mut best_facing = facing(k0);
        for k in [(k0 + n - 1) % n, (k0 + 1) % n] {
            if facing(k) > best_facing + 0.2 && Self::under_edge(es, k, local) {
                best = k;
                best_facing = facing(k);
            }
        }
        if best != k0 {
            return best as u16;
        }
        if slot != NO_SLOT {
            let c = self.history.get(slot);
            let k = c.edge as usize;
            if c.edge != cp.edge
                && k < n
                && facing(k) + 0.2 >= facing(k0)
                && Self::under_edge(es, k, local)
            {
                return c.edge;
            }
        }
        cp.edge
    }

    // the saved form of the medium, borrowing its arrays
    fn snapshot<'a>(&'a self, history: &'a [(ContactKey, Committed)]) -> Snapshot<'a> {
        Snapshot {
            shapes: Cow::Borrowed(&self.shapes),
            mass: Cow::Borrowed(&self.mass),
            inertia: Cow::Borrowed(&self.inertia),
            info: Cow::Borrowed(&self.info),
            next_id: self.next_id,
            rng: self.rng.clone(),
            version: self.version,
            broad_boxes: Cow::Borrowed(self.broad.boxes()),
            history: Cow::Borrowed(history),
            stamp: self.stamp,
            rest_since: self.rest_since,
        }
    }

    // the saved form of the history: in key order, whatever the particle order
    fn live_history(&self) -> Vec<(ContactKey, Committed)> {
        self.history.sorted_by_key()
    }

    fn set_history(&mut self, live: Vec<(ContactKey, Committed)>) {
        let index_of: HashMap<u64, u32> = self
            .info
            .iter()
            .enumerate()
            .map(|(i, p)| (p.id, i as u32))
            .collect();
        let body_of = |id: u64| match index_of.get(&id) {
            Some(&i) => Some(BodyRef::Particle(i)),
            // main-system bodies have the ids u64::MAX - index (their shapes are not known
            // yet after a restore: the tracking pass checks that they exist)
            None if u64::MAX - id <= u32::MAX as u64 => Some(BodyRef::Body((u64::MAX - id) as u32)),
            None => None,
        };
        self.history = CommittedHistory::from_saved(&live, body_of, self.len());
    }

    fn twist(v: &[f64], i: usize) -> Twist {
        Twist {
            vel: Vec2::new(v[3 * i], v[3 * i + 1]),
            omega: v[3 * i + 2],
        }
    }

    fn body_pose(env: &dyn Contactable, b: u32) -> (Pose<f64>, Twist) {
        let cb = &env.contact_bodies()[b as usize];
        (
            Pose::new(cb.com.x, cb.com.y, cb.frame.angle),
            Twist {
                vel: cb.vel,
                omega: cb.omega,
            },
        )
    }

    // sizes the pose cache for the particles; a new entry matches no coordinates (NaN angle)
    fn fit_poses(&mut self) {
        let n = self.len();
        if self.poses.len() != n || self.poses_phi.len() != n {
            self.poses.clear();
            self.poses.resize(n, Pose::new(f64::NAN, f64::NAN, 0.0));
            self.poses_phi.clear();
            self.poses_phi.resize(n, f64::NAN);
        }
    }

    // the poses at q: one sine and cosine per particle per evaluation point (the detection,
    // which makes them in its pass over the boxes, and the force evaluation of an explicit
    // step share them), and none for a particle whose angle has not changed
    fn update_poses(&mut self, q: &[f64], point: u64) {
        let n = self.len();
        // a second call at the same point (the forces after the detection) finds the poses
        // made; without a point, it compares the coordinates with those of the poses, bit for
        // bit (0.0 and -0.0 give other sines)
        if point != 0 && point == self.poses_point && self.poses.len() == n {
            return;
        }
        self.poses_point = point;
        self.fit_poses();
        let (poses, phis) = (&self.poses, &self.poses_phi);
        let same = |i: usize| {
            let p = &poses[i];
            p.pos.x.to_bits() == q[3 * i].to_bits()
                && p.pos.y.to_bits() == q[3 * i + 1].to_bits()
                && phis[i].to_bits() == q[3 * i + 2].to_bits()
        };
        if point == 0
            && if self.parallel(n) {
                (0..n)
                    .into_par_iter()
                    .with_min_len(self.min_chunk(8192))
                    .all(same)
            } else {
                (0..n).all(same)
            }
        {
            return;
        }
        // one pass (on all threads for large media)
        let (par, chunk) = (self.parallel(n), self.min_chunk(2048));
        let hot = &self.hot;
        let update = |(i, (p, phi)): (usize, (&mut Pose<f64>, &mut f64))| {
            update_pose(&hot[i], &q[3 * i..3 * i + 3], phi, p);
        };
        if par {
            self.poses
                .par_iter_mut()
                .zip(self.poses_phi.par_iter_mut())
                .enumerate()
                .with_min_len(chunk)
                .for_each(update);
        } else {
            self.poses
                .iter_mut()
                .zip(self.poses_phi.iter_mut())
                .enumerate()
                .for_each(update);
        }
    }

    // the contact forces at x, each particle's sum of them with gravity and the ground layer
    // into `out` (as `sums` says), and the reactions on the main-system bodies into `loads`
    fn sum_loads(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        out: &mut [f64],
        loads: &mut BodyLoads,
        sums: Sums,
    ) {
        let started = Instant::now();
        self.update_poses(x.q, ctx.point);
        let bodies = env.contact_bodies();
        let body_state: Vec<(Pose<f64>, Twist)> = (0..bodies.len() as u32)
            .map(|b| Self::body_pose(env, b))
            .collect();
        let law = &*self.law;
        let h = ctx.h;
        let poses = &self.poses;
        let state = |r: BodyRef| match r {
            BodyRef::Particle(i) => (poses[i as usize], Self::twist(x.v, i as usize)),
            BodyRef::Body(b) => body_state[b as usize],
        };
        let mut results = std::mem::take(&mut self.results);
        let this = &*self;
        let evaluate = |c: &Contact| {
            let (pv, tv) = state(c.v);
            let (pe, te) = state(c.e);
            contact::forces(
                law,
                &this.contact_constants(c),
                &c.geometry,
                &pv,
                &pe,
                &tv,
                &te,
                c.history,
                h,
            )
        };
        clear_with_room(&mut results, self.contacts.len());
        if self.parallel(self.contacts.len()) {
            self.contacts
                .par_iter()
                .with_min_len(self.min_chunk(512))
                .map(evaluate)
                .collect_into_vec(&mut results);
        } else {
            results.extend(self.contacts.iter().map(evaluate));
        }
        // each particle sums its own contacts in contact order, then gravity and the ground
        // layer: the same bits on any number of threads
        self.results = results;
        let g = ctx.gravity;
        let layer = self.params.ground_layer.clone();
        let (start, incidence, results) = (&self.incidence_start, &self.incidence, &self.results);
        let (hot, mass) = (&self.hot, &self.mass);
        let (im, ij) = (&self.inv_mass, &self.inv_inertia);
        let per_particle = |(i, out): (usize, &mut [f64])| {
            // the same additions in the same order either way: a sum that starts at +0.0 is
            // the force that `f +=` makes of a cleared vector
            let mut fi = match sums {
                Sums::AddedToForces => [out[0], out[1], out[2]],
                Sums::Accelerations => [0.0; 3],
            };
            for &(k, on_v) in &incidence[start[i] as usize..start[i + 1] as usize] {
                let r = &results[k as usize];
                let w = if on_v { r.on_v } else { r.on_e() };
                fi[0] += w[0];
                fi[1] += w[1];
                fi[2] += w[2];
            }
            if hot[i].fed {
                fi[0] += mass[i] * g.x;
                fi[1] += mass[i] * g.y;
            }
            if let Some(l) = &layer
                && x.q[3 * i + 1] < l.height
            {
                fi[0] -= l.damping * x.v[3 * i];
                fi[1] -= l.damping * x.v[3 * i + 1];
                fi[2] -= l.angular_damping * x.v[3 * i + 2];
            }
            match sums {
                Sums::AddedToForces => out.copy_from_slice(&fi),
                Sums::Accelerations => {
                    out[0] = fi[0] * im[i];
                    out[1] = fi[1] * im[i];
                    out[2] = fi[2] * ij[i];
                }
            }
        };
        let n = self.len();
        if self.parallel(n) {
            out.par_chunks_mut(3)
                .enumerate()
                .with_min_len(self.min_chunk(1024))
                .for_each(per_particle);
        } else {
            out.chunks_mut(3).enumerate().for_each(per_particle);
        }
        // reactions on main-system bodies
        for &k in &self.body_contacts {
            let (c, r) = (&self.contacts[k as usize], &self.results[k as usize]);
            for (b, w) in [(c.v, r.on_v), (c.e, r.on_e())] {
                if let BodyRef::Body(j) = b {
                    loads.add(
                        bodies[j as usize].body,
                        Wrench2 {
                            force: Vec2::new(w[0], w[1]),
                            moment: w[2],
                        },
                    );
                }
            }
        }
        self.phase_times.forces += started.elapsed().as_secs_f64();
        self.phase_times.force_evaluations += 1;
    }

    /// Sum of contact force magnitudes on each particle at the last evaluation (N): the
    /// "force factor" of the colour channels.
    pub fn force_factor(&self) -> Vec<f64> {
        let mut ff = vec![0.0; self.len()];
        for (c, r) in self.contacts.iter().zip(&self.results) {
            let mag = (r.law.normal * r.law.normal + r.law.tangential * r.law.tangential).sqrt();
            for b in [c.v, c.e] {
                if let BodyRef::Particle(i) = b {
                    ff[i as usize] += mag;
                }
            }
        }
        ff
    }

    /// Resultant contact wrench of the particles on each main-system body of the view, in the
    /// order of [`Contactable::contact_bodies`], at the last evaluation (N, N m, per thickness).
    pub fn body_reactions(&self, nbodies: usize) -> Vec<Wrench2> {
        let mut w = vec![Wrench2::ZERO; nbodies];
        for (c, r) in self.contacts.iter().zip(&self.results) {
            for (b, g) in [(c.v, r.on_v), (c.e, r.on_e())] {
                if let BodyRef::Body(k) = b
                    && (k as usize) < nbodies
                {
                    w[k as usize] += Wrench2 {
                        force: Vec2::new(g[0], g[1]),
                        moment: g[2],
                    };
                }
            }
        }
        w
    }

    /// Number of particle–particle pairs in contact (with at least one loaded point), and the
    /// mean coordination number `2 pairs / particles`.
    pub fn coordination(&self) -> (usize, f64) {
        let mut pairs: Vec<(u32, u32)> = self
            .contacts
            .iter()
            .zip(&self.results)
            .filter(|(_, r)| r.law.normal > 0.0)
            .filter_map(|(c, _)| match (c.v, c.e) {
                (BodyRef::Particle(a), BodyRef::Particle(b)) => Some((a.min(b), a.max(b))),
                _ => None,
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let n = self.len().max(1);
        (pairs.len(), 2.0 * pairs.len() as f64 / n as f64)
    }

    /// Number of contact points carrying force at the last evaluation.
    pub fn loaded_contacts(&self) -> usize {
        self.results.iter().filter(|r| r.law.normal > 0.0).count()
    }
}

impl Ballast {
    /// The frequency (rad/s) that sets the explicit stable step; see below.
    fn stable_frequency(&self) -> Option<f64> {
        // A contact at distance R from the centre of mass moves the contact point with
        // effective mass 1 / (1/m + R^2/J): with the UM parametrization its frequency is
        // k_c sqrt(1 + m R^2 / J). Up to Z = 6 stiff contacts (a dense 2-D packing) act in
        // parallel: omega_max = k_c sqrt(Z (1 + m R^2 / J)).
        //
        // Explicit stability of a damped mode (symplectic Euler, velocity Verlet): with
        // x = h omega, |trace| < 1 + det gives x^2 + 4 beta x - 4 < 0, i.e.
        // x < 2 (sqrt(1 + beta^2) - beta), for the normal spring-dashpot; the sticking spring
        // advanced by h v_t adds a damping c_t h, so 3 x^2 + 4 beta_t x - 4 < 0, i.e.
        // x < (sqrt(16 beta_t^2 + 48) - 4 beta_t) / 6. The simulation takes
        // h = safety * 2 / omega, so the reported omega is omega_max * 2 / x_crit.
        const Z: f64 = 6.0;
        let mut rot: f64 = 1.0;
        let mut m_min = f64::INFINITY;
        let mut damping_rate: f64 = 0.0;
        let layer = self.params.ground_layer.as_ref();
        for i in 0..self.len() {
            let r = self.shapes[i].radius;
            rot = rot.max(1.0 + self.mass[i] * r * r / self.inertia[i]);
            m_min = m_min.min(self.mass[i]);
            if let Some(l) = layer {
                damping_rate = damping_rate
                    .max(l.damping / self.mass[i])
                    .max(l.angular_damping / self.inertia[i]);
            }
        }
        if !m_min.is_finite() {
            return None;
        }
        let p = &self.params;
        let mut omega: f64 = 0.0;
        for pair in [
            p.pair(None),
            p.pair(Some(SurfaceRole::VerticalWall)),
            p.pair(Some(SurfaceRole::HorizontalWall)),
            p.pair(Some(SurfaceRole::External)),
        ] {
            let k = pair.constants(m_min);
            if k.stiffness <= 0.0 {
                continue;
            }
            let w = (k.stiffness / m_min).sqrt() * (Z * rot).sqrt();
            let beta = k.damping / (2.0 * (k.stiffness * m_min).sqrt());
            let mut x_crit = 2.0 * ((1.0 + beta * beta).sqrt() - beta);
            if k.stick_stiffness > 0.0 && k.friction > 0.0 {
                let bt = k.stick_damping / (2.0 * (k.stick_stiffness * m_min).sqrt());
                let wt = (k.stick_stiffness / m_min).sqrt() * (Z * rot).sqrt();
                let xt = ((16.0 * bt * bt + 48.0).sqrt() - 4.0 * bt) / 6.0;
                // the tangential mode's limit expressed on the normal frequency
                x_crit = x_crit.min(xt * w / wt);
            }
            omega = omega.max(2.0 * w / x_crit);
        }
        // an explicit step of 2 / lambda also bounds a viscous rate lambda
        Some(omega.max(damping_rate))
    }
}

impl Subsystem for Ballast {
    fn name(&self) -> &str {
        "ballast"
    }

    fn ndof(&self) -> usize {
        3 * self.shapes.len()
    }

    fn topology_version(&self) -> u64 {
        self.version
    }

    fn write_coordinates(&self, q: &mut [f64], v: &mut [f64]) {
        // a topology change always leaves the new coordinates pending
        debug_assert!(
            self.pending.is_some() || q.is_empty(),
            "the ballast topology changed without new coordinates"
        );
        if let Some((pq, pv)) = &self.pending {
            q.copy_from_slice(pq);
            v.copy_from_slice(pv);
        }
    }

    fn dof_scales(&self, scales: &mut [f64]) {
        for (i, s) in self.shapes.iter().enumerate() {
            scales[3 * i] = s.radius;
            scales[3 * i + 1] = s.radius;
            scales[3 * i + 2] = 1.0;
        }
    }

    fn diagonal_blocks(&self, sizes: &mut Vec<usize>) {
        sizes.extend(std::iter::repeat_n(3, self.shapes.len()));
    }

    fn dof_name(&self, i: usize) -> String {
        let p = i / 3;
        let what = ["u", "w", "angle"][i % 3];
        match self.info.get(p) {
            Some(info) => format!("particle {p} (id {}) {what}", info.id),
            None => format!("particle {p} {what}"),
        }
    }

    fn prepare(&mut self, _ctx: &StepContext, _x: Coords<'_>) -> Result<(), CoreError> {
        // the coordinates are in the simulation's vectors now
        self.pending = None;
        if self.max_frequency.is_none() {
            self.max_frequency = Some(self.stable_frequency());
        }
        Ok(())
    }

    fn detect(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        let started = Instant::now();
        self.ensure_body_shapes(env)?;
        let n = self.len();
        // refresh the fat boxes that no longer contain their particle: the box is the tight one
        // grown by the margin and stretched along the velocity by the travel of a few steps,
        // so that fast particles are re-sorted less often
        let margin = self.params.aabb_margin;
        const STEPS_AHEAD: f64 = 8.0;
        // the main-system bodies' poses, frames and boxes, tested against the particles below
        let bodies: Vec<(Pose2, narrow::Frame, Aabb)> = env
            .contact_bodies()
            .iter()
            .zip(&self.body_shapes)
            .map(|(cb, bshape)| {
                let bpose = Pose2::new(cb.com, cb.frame.angle);
                let world: Vec<Vec2> = bshape
                    .vertices()
                    .iter()
                    .map(|p| bpose.transform_point(*p))
                    .collect();
                let (lo, hi) = mbs_core::geometry::bounds(&world);
                (bpose, narrow::Frame::new(&bpose), Aabb { min: lo, max: hi })
            })
            .collect();
        let body_boxes: Vec<Aabb> = bodies.iter().map(|b| b.2).collect();
        self.fit_poses();
        let mut poses = std::mem::take(&mut self.poses);
        let mut phis = std::mem::take(&mut self.poses_phi);
        let boxes = self.broad.boxes();
        let hot = &self.hot;
        // one pass over the particles (from `start` on, as many as `poses` holds) makes their
        // poses and finds the boxes to refresh and the particles whose box (as it will be
        // after the refresh) overlaps a body's
        let check = |start: usize,
                     poses: &mut [Pose<f64>],
                     phis: &mut [f64],
                     out: &mut Vec<(usize, Aabb)>,
                     near: &mut Vec<u32>| {
            for (k, (p, phi)) in poses.iter_mut().zip(phis).enumerate() {
                let i = start + k;
                update_pose(&hot[i], &x.q[3 * i..3 * i + 3], phi, p);
                let c = Vec2::new(x.q[3 * i], x.q[3 * i + 1]);
                let r = Vec2::new(hot[i].radius, hot[i].radius);
                let tight = Aabb {
                    min: c - r,
                    max: c + r,
                };
                let mut now = boxes[i];
                // a position that is not finite keeps its box (the step is refused when
                // it ends, and the sweep-and-prune never sorts a NaN)
                if !now.contains(&tight) && c.x.is_finite() && c.y.is_finite() {
                    let mut fat = tight.inflated(margin * hot[i].radius);
                    let travel = Vec2::new(x.v[3 * i], x.v[3 * i + 1]) * (STEPS_AHEAD * ctx.h);
                    if travel.x.is_finite() && travel.y.is_finite() {
                        fat.min += travel.inf(&Vec2::zeros());
                        fat.max += travel.sup(&Vec2::zeros());
                    }
                    out.push((i, fat));
                    now = fat;
                }
                if body_boxes.iter().any(|b| now.overlaps(b)) {
                    near.push(i as u32);
                }
            }
        };
        let mut moved = std::mem::take(&mut self.moved);
        moved.clear();
        let mut near = std::mem::take(&mut self.near_bodies);
        near.clear();
        if self.parallel(n) {
            let size = (n / (4 * rayon::current_num_threads())).max(self.min_chunk(4096));
            let mut parts = std::mem::take(&mut self.moved_parts);
            let mut near_parts = std::mem::take(&mut self.near_parts);
            parts.resize_with(n.div_ceil(size), Vec::new);
            near_parts.resize_with(n.div_ceil(size), Vec::new);
            poses
                .par_chunks_mut(size)
                .zip(phis.par_chunks_mut(size))
                .zip(parts.par_iter_mut())
                .zip(near_parts.par_iter_mut())
                .enumerate()
                .for_each(|(k, (((poses, phis), out), near))| {
                    out.clear();
                    near.clear();
                    check(k * size, poses, phis, out, near);
                });
            for (p, b) in parts.iter().zip(&near_parts) {
                moved.extend_from_slice(p);
                near.extend_from_slice(b);
            }
            self.moved_parts = parts;
            self.near_parts = near_parts;
        } else {
            check(0, &mut poses, &mut phis, &mut moved, &mut near);
        }
        self.poses = poses;
        self.poses_phi = phis;
        self.poses_point = ctx.point;
        self.broad.update_many(&moved);
        self.moved = moved;
        let sorted = Instant::now();
        self.phase_times.broad_phase += (sorted - started).as_secs_f64();
        // narrow phase and contact records of the particle pairs, in chunks (in parallel for
        // large media), concatenated in pair order: the same list on any number of threads
        let q = x.q;
        // the pairs in ascending order: the shapes and poses of a chunk are then read nearly
        // in memory order (the broad phase keeps its pairs in the order they appeared, which
        // scatters the reads over the whole medium: 15 % slower at 10,000 particles), and the
        // contact list no longer depends on the broad phase's history; sorted again only when
        // the pair set has changed
        let mut ordered = std::mem::take(&mut self.ordered_pairs);
        if self.ordered_at != Some(self.broad.pair_changes()) {
            self.broad
                .ordered_pairs_into(&mut ordered, &mut self.pair_scratch);
            self.ordered_at = Some(self.broad.pair_changes());
        }
        let pairs = ordered.as_slice();
        // the list of the step before is the buffer: no allocation per step once the medium
        // has settled
        let mut contacts = std::mem::take(&mut self.contacts);
        let before = contacts.len();
        clear_with_room(&mut contacts, before);
        let mut parts = std::mem::take(&mut self.chunk_contacts);
        let this = &*self;
        let chunk_of_pairs = |chunk: &[(u32, u32)], out: &mut Vec<Contact>| {
            let mut points = Vec::new();
            for &(a, b) in chunk {
                points.clear();
                let (a, b) = (a as usize, b as usize);
                // bounding circles first, from the hot arrays: most fat-box pairs end here
                let (fa, fb) = (this.frame(a), this.frame(b));
                let reach = this.hot[a].radius + this.hot[b].radius;
                if (fa.pos - fb.pos).norm_squared() > reach * reach {
                    continue;
                }
                let (sa, sb) = (&this.shapes[a], &this.shapes[b]);
                narrow::collide_framed(sa, &fa, sb, &fb, sa.delta, sb.delta, &mut points);
                for cp in &points {
                    push_with_room(out, this.particle_contact(a, b, cp, q));
                }
            }
        };
        self.chunked_contacts(pairs, 512, &mut parts, &mut contacts, chunk_of_pairs);
        self.narrow_calls = pairs.len();
        self.ordered_pairs = ordered;
        // particles against main-system bodies: the particles near one were found with the
        // moved boxes, and each of them tests every body
        if !bodies.is_empty() {
            let this = &*self;
            let bodies = &bodies;
            let chunk_of_particles = |chunk: &[u32], out: &mut Vec<Contact>| {
                let mut points = Vec::new();
                for &i in chunk {
                    let i = i as usize;
                    let pbox = &this.broad.boxes()[i];
                    for (bi, (bpose, bframe, bbox)) in bodies.iter().enumerate() {
                        if !pbox.overlaps(bbox) {
                            continue;
                        }
                        points.clear();
                        let (ps, bshape) = (&this.shapes[i], &this.body_shapes[bi]);
                        // the body's edges get a sensitivity depth relative to the particle
                        let d_body = bshape.delta.min(ps.radius);
                        let fp = this.frame(i);
                        narrow::collide_framed(
                            ps,
                            &fp,
                            bshape,
                            bframe,
                            ps.delta,
                            d_body,
                            &mut points,
                        );
                        for cp in &points {
                            push_with_room(out, this.body_contact(bi, bpose, bframe, i, cp, q));
                        }
                    }
                }
            };
            self.chunked_contacts(&near, 1024, &mut parts, &mut contacts, chunk_of_particles);
        }
        self.near_bodies = near;
        self.chunk_contacts = parts;
        // contacts that carried force in the last step and that the sensitivity areas lost
        // (a vertex deeper than delta) stay tracked while the vertex is inside the other body
        let mut claimed = std::mem::take(&mut self.claimed);
        clear_with_room(&mut claimed, self.history.len());
        claimed.resize(self.history.len(), false);
        for c in &contacts {
            if c.slot != NO_SLOT {
                claimed[c.slot as usize] = true;
            }
        }
        // the lost contacts are those of the last accepted step that carried force (the
        // history's entries) and were not found again; they are rebuilt from the shapes and
        // appended in key order, so that the list does not depend on the history's layout
        let env_bodies = env.contact_bodies();
        let mut lost: Vec<(ContactKey, Contact)> = Vec::new();
        for (slot, entry) in self.history.entries().iter().enumerate() {
            let (k, c) = (&entry.key, &entry.committed);
            if claimed[slot] || k.vertex == NO_FEATURE || c.edge == NO_FEATURE {
                continue;
            }
            let (v, e) = entry.bodies;
            let pose_shape = |b: BodyRef| match b {
                BodyRef::Particle(i) => self
                    .shapes
                    .get(i as usize)
                    .map(|s| (Self::pose_of(q, i as usize), s)),
                BodyRef::Body(j) => env_bodies.get(j as usize).and_then(|cb| {
                    self.body_shapes
                        .get(j as usize)
                        .map(|s| (Pose2::new(cb.com, cb.frame.angle), s))
                }),
            };
            let (Some((vpose, vshape)), Some((epose, eshape))) = (pose_shape(v), pose_shape(e))
            else {
                continue;
            };
            let (i, j) = (k.vertex as usize, c.edge as usize);
            if vshape.kind != ShapeKind::Polygon
                || eshape.kind != ShapeKind::Polygon
                || i >= vshape.len()
                || j >= eshape.len()
            {
                continue;
            }
            let geometry = Geometry::VertexEdge {
                rho: vshape.vertices()[i],
                q: eshape.vertices()[j],
                n: eshape.normals()[j],
            };
            let p = vpose.transform_point(vshape.vertices()[i]);
            let local = epose.inverse_transform_point(p);
            let pv = Pose::new(vpose.pos.x, vpose.pos.y, vpose.angle);
            let pe = Pose::new(epose.pos.x, epose.pos.y, epose.angle);
            let depth = contact::frame(&geometry, &pv, &pe).delta;
            if depth > 0.0
                && depth < eshape.inscribed_radius
                && mbs_core::geometry::point_in_polygon(eshape.vertices(), local)
            {
                let pair = match (v, e) {
                    (BodyRef::Body(b), _) | (_, BodyRef::Body(b)) => {
                        PairType::Body(self.body_roles[b as usize])
                    }
                    _ => PairType::Particle,
                };
                claimed[slot] = true;
                lost.push((
                    *k,
                    Contact {
                        v,
                        e,
                        geometry,
                        vertex: k.vertex,
                        edge: c.edge,
                        pair,
                        history: c.s,
                        slot: slot as u32,
                    },
                ));
            }
        }
        lost.sort_by_key(|l| l.0);
        self.tracked += lost.len() as u64;
        contacts.extend(lost.into_iter().map(|l| l.1));
        self.contacts = contacts;
        self.claimed = claimed;
        self.index_contacts();
        self.phase_times.narrow_phase += sorted.elapsed().as_secs_f64();
        Ok(())
    }

    fn load_forces(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        f: &mut [f64],
        loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        self.sum_loads(ctx, x, env, f, loads, Sums::AddedToForces);
        Ok(())
    }

    fn accelerations(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        _f: &mut [f64],
        a: &mut [f64],
        loads: &mut BodyLoads,
    ) -> Result<(), CoreError> {
        // each particle's sum is scaled where it is made: the force vector is neither cleared
        // nor written nor read again
        self.sum_loads(ctx, x, env, a, loads, Sums::Accelerations);
        Ok(())
    }

    fn load_jacobian(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
        c: KrmCoeffs,
        offset: usize,
        sink: &mut JacobianSink,
    ) -> Result<(), CoreError> {
        let n = self.len();
        // mass and ground layer: diagonal
        let layer = self.params.ground_layer.clone();
        for i in 0..n {
            let mut d = [
                c.cm * self.mass[i],
                c.cm * self.mass[i],
                c.cm * self.inertia[i],
            ];
            if let Some(l) = &layer
                && x.q[3 * i + 1] < l.height
            {
                d[0] += c.cr * l.damping;
                d[1] += c.cr * l.damping;
                d[2] += c.cr * l.angular_damping;
            }
            for k in 0..3 {
                sink.add(offset + 3 * i + k, offset + 3 * i + k, d[k]);
            }
        }
        if c.ck == 0.0 && c.cr == 0.0 {
            return Ok(());
        }
        self.update_poses(x.q, ctx.point);
        let bodies = env.contact_bodies();
        let body_state: Vec<(Pose<f64>, Twist)> = (0..bodies.len() as u32)
            .map(|b| Self::body_pose(env, b))
            .collect();
        let law = &*self.law;
        let h = ctx.h;
        let full = sink.is_full();
        let poses = &self.poses;
        let state = |r: BodyRef| match r {
            BodyRef::Particle(i) => (poses[i as usize], Self::twist(x.v, i as usize)),
            BodyRef::Body(b) => body_state[b as usize],
        };
        let blocks_of = |ct: &Contact| {
            let (pv, tv) = state(ct.v);
            let (pe, te) = state(ct.e);
            let (mut k, mut r) = ([0.0; 36], [0.0; 36]);
            contact::jacobian(
                law,
                &self.contact_constants(ct),
                &ct.geometry,
                &pv,
                &pe,
                &tv,
                &te,
                ct.history,
                h,
                &mut k,
                &mut r,
            );
            let blk = |r0: usize, c0: usize| {
                Mat3::from_fn(|i, j| {
                    c.ck * k[(r0 + i) * 6 + c0 + j] + c.cr * r[(r0 + i) * 6 + c0 + j]
                })
            };
            [blk(0, 0), blk(0, 3), blk(3, 0), blk(3, 3)]
        };
        let blocks: Vec<[Mat3; 4]> = if self.parallel(self.contacts.len()) {
            self.contacts
                .par_iter()
                .with_min_len(self.min_chunk(512))
                .map(blocks_of)
                .collect()
        } else {
            self.contacts.iter().map(blocks_of).collect()
        };
        let map = |b: BodyRef| match b {
            BodyRef::Particle(i) => DofMap::Dofs(offset + 3 * i as usize),
            BodyRef::Body(k) => DofMap::Columns(&bodies[k as usize].columns),
        };
        for (ct, bl) in self.contacts.iter().zip(&blocks) {
            let (mv, me) = (map(ct.v), map(ct.e));
            sink.add_mapped(mv, mv, &bl[0]);
            sink.add_mapped(me, me, &bl[3]);
            if full {
                sink.add_mapped(mv, me, &bl[1]);
                sink.add_mapped(me, mv, &bl[2]);
            }
        }
        Ok(())
    }

    fn mass_times(&self, _x: Coords<'_>, a: &[f64], out: &mut [f64]) {
        for i in 0..self.len() {
            out[3 * i] = self.mass[i] * a[3 * i];
            out[3 * i + 1] = self.mass[i] * a[3 * i + 1];
            out[3 * i + 2] = self.inertia[i] * a[3 * i + 2];
        }
    }

    fn apply_inverse_mass(
        &self,
        _x: Coords<'_>,
        f: &[f64],
        out: &mut [f64],
    ) -> Result<(), CoreError> {
        let (im, ij) = (&self.inv_mass, &self.inv_inertia);
        let each = |(i, (o, f)): (usize, (&mut [f64], &[f64]))| {
            o[0] = f[0] * im[i];
            o[1] = f[1] * im[i];
            o[2] = f[2] * ij[i];
        };
        if self.parallel(self.len()) {
            out.par_chunks_mut(3)
                .zip(f.par_chunks(3))
                .enumerate()
                .with_min_len(self.min_chunk(4096))
                .for_each(each);
        } else {
            out.chunks_mut(3)
                .zip(f.chunks(3))
                .enumerate()
                .for_each(each);
        }
        Ok(())
    }

    fn end_step(
        &mut self,
        _ctx: &StepContext,
        x: Coords<'_>,
        _env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        // commit the histories of the contacts that carry force; the others die with the
        // stamp of the previous step
        self.stamp += 1;
        let stamp = self.stamp;
        let mut history = std::mem::take(&mut self.history);
        let this = &*self;
        let (contacts, results) = (&self.contacts, &self.results);
        let committed = |k: usize| {
            let (c, r) = (&contacts[k], &results[k]);
            let entry = Committed {
                s: r.law.history,
                edge: c.edge,
                stamp,
            };
            (r.law.normal > 0.0).then_some((c, entry))
        };
        // in place while no contact opens or closes; else regrouped
        let same_contacts = history.overwrite(contacts.len(), |k| {
            committed(k).map(|(c, entry)| (c.slot, entry))
        });
        if !same_contacts {
            history.rebuild(self.len(), contacts.len(), |k| {
                committed(k).map(|(c, entry)| Entry {
                    group: Self::group(c) as u32,
                    key: this.contact_key(c),
                    bodies: (c.v, c.e),
                    committed: entry,
                })
            });
        }
        debug_assert!(
            history.all_committed_at(stamp),
            "every history entry was committed by this step"
        );
        self.history = history;
        if let Some(feed) = &self.params.feeding {
            for i in 0..self.len() {
                if !self.info[i].fed && x.q[3 * i + 1] <= feed.drop_height {
                    self.info[i].fed = true;
                    self.hot[i].fed = true;
                }
            }
        }
        Ok(())
    }

    fn max_frequency(&self) -> Option<f64> {
        match self.max_frequency {
            Some(w) => w,
            None => self.stable_frequency(),
        }
    }

    fn kinetic_energy(&self, x: Coords<'_>) -> f64 {
        (0..self.len())
            .map(|i| {
                let (vx, vy, w) = (x.v[3 * i], x.v[3 * i + 1], x.v[3 * i + 2]);
                0.5 * (self.mass[i] * (vx * vx + vy * vy) + self.inertia[i] * w * w)
            })
            .sum()
    }
    fn save(&self) -> SubsystemSnapshot {
        let history = self.live_history();
        SubsystemSnapshot {
            kind: "ballast".into(),
            version: SNAPSHOT_VERSION,
            payload: postcard::to_stdvec(&self.snapshot(&history))
                .expect("ballast snapshots serialize"),
        }
    }

    fn stream_snapshot(&self, out: &mut SnapshotStream<'_>) -> std::io::Result<()> {
        let history = self.live_history();
        let snap = self.snapshot(&history);
        out.write("ballast", SNAPSHOT_VERSION, &|w| {
            mbs_core::state::write_postcard(&snap, w)
        })
    }

    fn restore(&mut self, snapshot: &SubsystemSnapshot) -> Result<(), CoreError> {
        let err = |m: String| CoreError::Restore(format!("ballast: {m}"));
        if snapshot.kind != "ballast" || snapshot.version != SNAPSHOT_VERSION {
            return Err(err(format!(
                "expected a ballast snapshot v{SNAPSHOT_VERSION}, found \"{}\" v{}{}",
                snapshot.kind,
                snapshot.version,
                if snapshot.kind == "ballast" && snapshot.version < SNAPSHOT_VERSION {
                    " (written by an earlier version of this program: run the stage again)"
                } else {
                    ""
                }
            )));
        }
        let s: Snapshot =
            postcard::from_bytes(&snapshot.payload).map_err(|e| err(e.to_string()))?;
        let n = s.shapes.len();
        if [
            s.mass.len(),
            s.inertia.len(),
            s.info.len(),
            s.broad_boxes.len(),
        ] != [n; 4]
        {
            return Err(err(format!(
                "the snapshot's particle lists differ in length ({n} shapes, {} masses, {} inertias, {} records, {} boxes)",
                s.mass.len(),
                s.inertia.len(),
                s.info.len(),
                s.broad_boxes.len()
            )));
        }
        self.shapes = s.shapes.into_owned();
        self.hot = self
            .shapes
            .iter()
            .zip(s.info.iter())
            .map(|(shape, info)| HotParticle::of(shape, info))
            .collect();
        self.inv_mass = s.mass.iter().map(|m| 1.0 / m).collect();
        self.inv_inertia = s.inertia.iter().map(|j| 1.0 / j).collect();
        self.mass = s.mass.into_owned();
        self.inertia = s.inertia.into_owned();
        self.max_frequency = None;
        self.info = s.info.into_owned();
        self.next_id = s.next_id;
        self.rng = s.rng;
        self.version = s.version;
        self.broad.rebuild(&s.broad_boxes);
        self.ordered_at = None;
        // the cached poses may belong to other shapes
        self.poses_phi.clear();
        self.poses_point = 0;
        self.stamp = s.stamp;
        self.set_history(s.history.into_owned());
        self.rest_since = s.rest_since;
        self.pending = None;
        self.contacts.clear();
        self.results.clear();
        Ok(())
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// A medium drawn from geometry statistics and placed by the infill parameters: the particles
/// are generated with the subsystem's seeded generator, placed, and checked for overlaps.
pub fn medium(
    params: BallastParams,
    stats: &crate::bst::GeometryStats,
) -> Result<Ballast, BallastError> {
    let mut b = Ballast::new(params)?;
    let generator = crate::generate::ParticleGenerator::new(stats)
        .map_err(|e| BallastError::Geometry(e.to_string()))?;
    let count = b.params.infill.count;
    let drawn = generator.generate_many(count, &mut b.rng);
    let placed = crate::infill::place(&b.params, drawn)?;
    crate::infill::check_no_overlap(&placed)?;
    b.add_particles(Coords { q: &[], v: &[] }, placed, 0.0);
    Ok(b)
}

#[cfg(test)]
mod tests;
