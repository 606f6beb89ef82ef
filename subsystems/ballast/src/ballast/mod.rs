//! The Ballast subsystem: particles as free bodies, their contacts with each other and with
//! main-system bodies, gravity, feeding and the ground layer.
//!
//! Data per particle is split as in Box2D: a 16-byte hot record read by every pass (bounding
//! radius, whether it is a disk, whether it feels gravity) beside the shapes, masses and
//! inertias, and cold data (stable id, fraction, birth time). The particle coordinates
//! `(u, w, phi)` live in the global state vector, 3 per particle, in particle order.
//!
//! The [`Ballast`] is built from parts grouped by lifetime, as MuJoCo keeps `mjModel` apart
//! from `mjData`: the model (parameters and contact law, from the model file), the particle
//! records and the medium's state (what a checkpoint holds), and caches and scratch rebuilt
//! from those (poses, the frozen contact set, the detection's lists). Its files:
//!
//! | file | what it holds |
//! |------|---------------|
//! | `mod.rs` | the struct, its constructor and accessors, [`medium`] |
//! | `particles.rs` | hot and cold particle records; adding, shifting, selecting particles |
//! | `poses.rs` | the pose cache, made once per evaluation point |
//! | `contacts.rs` | [`Contact`], [`ContactKey`], [`Committed`], pair constants and geometry |
//! | `detect/` | the detection's phases: `refresh`, `pairs`, `bodies`, `tracking` |
//! | `loads.rs` | the force sums, accelerations, body reactions and contact measures |
//! | `energy.rs` | the potential energy: the particles' weight and the contacts' springs |
//! | `jacobian.rs` | the blocks of the loads' Jacobian |
//! | `stable_step.rs` | the explicit methods' stable frequencies |
//! | `sanity.rs` | the physical checks of every step: depths, speeds, leaving the container |
//! | `snapshot.rs` | save, stream and restore |
//! | `parallel.rs` | [`PARALLEL_MIN`] and the chunked loops |
//! | `subsystem.rs` | the [`Subsystem`](mbs_core::Subsystem) implementation, which delegates |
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

mod contacts;
mod detect;
mod energy;
mod jacobian;
mod loads;
mod observation;
mod parallel;
mod particles;
mod poses;
mod sanity;
mod snapshot;
mod stable_step;
mod subsystem;
#[cfg(test)]
mod tests;

pub use contacts::{BodyRef, Committed, Contact, ContactKey, PairType};
pub use parallel::PARALLEL_MIN;
pub use particles::{NewParticle, ParticleInfo};
pub use sanity::{DEPTH_LIMIT, SPEED_FACTOR};

use crate::broad_phase::StripedSweepAndPrune;
use crate::config::BallastParams;
use crate::contact::ContactForces;
use crate::error::BallastError;
use crate::history::CommittedHistory;
use crate::law::{ContactLaw, LinearViscoelasticCoulomb};
use crate::shape::Shape;
use contacts::ContactSet;
use detect::{BodyOutlines, DetectWorkspace};
use mbs_core::Rng;
use parallel::Parallelism;
use particles::{Particles, PendingCoords};
use poses::PoseCache;

/// What the medium is made of beyond its particles: compiled from the model file and never
/// changed by a run (not saved: a restore takes it from the model).
struct MediumModel {
    /// The parameters of the `[ballast]` section.
    params: BallastParams,
    /// The contact law (detection never knows it).
    law: Box<dyn ContactLaw>,
}

/// What a checkpoint holds beside the particle records (see `snapshot.rs`).
#[derive(Clone)]
struct MediumState {
    /// The subsystem's seeded generator.
    rng: Rng,
    /// The topology version: it changes whenever particles are added or moved by hand.
    version: u64,
    /// The broad phase: its fat boxes are state (they decide when a box is refreshed), its
    /// lists and pairs are rebuilt from them.
    broad: StripedSweepAndPrune,
    /// The committed tangential histories of the last accepted step.
    history: CommittedHistory,
    /// The number of accepted steps, which stamps each committed history.
    stamp: u64,
}

/// The Ballast subsystem.
pub struct Ballast {
    // model: from the model file, never changed by a run
    model: MediumModel,
    // state: what a checkpoint holds
    particles: Particles,
    state: MediumState,
    // the coordinates of particles placed before the medium is in a simulation, until the
    // simulation takes them
    pending: Option<PendingCoords>,
    // caches and workspace: rebuilt from the model, the state and the coordinates, never saved
    bodies: BodyOutlines,
    poses: PoseCache,
    frozen: ContactSet,
    work: DetectWorkspace,
    // the explicit methods' stable frequencies (rad/s), computed when the particles change
    max_frequency: Option<stable_step::StableFrequencies>,
    // from how many items the loops run on all threads (results never depend on it)
    parallel: Parallelism,
    // diagnostics: never saved, never read by the computation
    /// Particle pairs of the broad phase handed to the narrow phase in the last detection.
    pub narrow_calls: usize,
    /// Contacts kept beyond their sensitivity depth so far (a sign of soft contacts or fast
    /// impacts: penetrations should stay well below the particle size).
    pub tracked: u64,
    /// The closest the steps so far came to failing each physical check: the largest ratio
    /// of the contact depth, the speed and the distance outside the interior to its limit.
    pub worst_check: [f64; 3],
    /// Wall time spent in each phase so far (workspace, not state: never saved or hashed).
    pub phase_times: PhaseTimes,
    // what an observation of the state keeps, to put back after it (observation.rs)
    observing: Option<observation::Kept>,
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
            .field("particles", &self.len())
            .field("contacts", &self.frozen.contacts.len())
            .finish()
    }
}

impl Ballast {
    /// An empty medium with the given parameters and the linear viscoelastic Coulomb law.
    pub fn new(params: BallastParams) -> Result<Ballast, BallastError> {
        params.validate()?;
        let rng = Rng::new(params.seed);
        Ok(Ballast {
            model: MediumModel {
                params,
                law: Box::new(LinearViscoelasticCoulomb),
            },
            particles: Particles::default(),
            state: MediumState {
                rng,
                version: 1,
                broad: StripedSweepAndPrune::new(),
                history: CommittedHistory::default(),
                stamp: 0,
            },
            pending: Some(PendingCoords::default()),
            bodies: BodyOutlines::default(),
            poses: PoseCache::default(),
            frozen: ContactSet::default(),
            work: DetectWorkspace::default(),
            max_frequency: None,
            parallel: Parallelism::default(),
            narrow_calls: 0,
            tracked: 0,
            worst_check: [0.0; 3],
            phase_times: PhaseTimes::default(),
            observing: None,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &BallastParams {
        &self.model.params
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.particles.shapes.len()
    }

    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.particles.shapes.is_empty()
    }

    /// Particle shapes (body frame, centroid at the origin).
    pub fn shapes(&self) -> &[Shape] {
        &self.particles.shapes
    }

    /// Particle masses (kg, per thickness).
    pub fn masses(&self) -> &[f64] {
        &self.particles.mass
    }

    /// Cold data of the particles.
    pub fn info(&self) -> &[ParticleInfo] {
        &self.particles.info
    }

    /// The frozen contacts of the last step.
    pub fn contacts(&self) -> &[Contact] {
        &self.frozen.contacts
    }

    /// The forces of those contacts at the last evaluation.
    pub fn contact_forces(&self) -> &[ContactForces] {
        &self.frozen.results
    }

    /// The broad phase.
    pub fn broad_phase(&self) -> &StripedSweepAndPrune {
        &self.state.broad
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
    let count = b.model.params.infill.count;
    let drawn = generator.generate_many(count, &mut b.state.rng);
    let placed = crate::infill::place(&b.model.params, drawn)?;
    crate::infill::check_no_overlap(&placed)?;
    b.place_particles(placed);
    Ok(b)
}
