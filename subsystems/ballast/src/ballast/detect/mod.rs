//! Detection `(q at the predictor) => frozen contact list`, in phases:
//!
//! 1. [`refresh`]: one pass over the particles makes their poses, refreshes the fat boxes that
//!    no longer hold their particle, and finds the particles near a main-system body; the
//!    sweep-and-prune then updates its pair set.
//! 2. [`pairs`]: the narrow phase over the particle pairs, in ascending pair order.
//! 3. [`bodies`]: the narrow phase of the particles near a main-system body against it.
//! 4. [`tracking`]: contacts that carried force and that the sensitivity areas lost are kept
//!    while their vertex is inside the other body; each contact found looks up its committed
//!    history.
//!
//! Then the contacts of each particle are indexed for the force sums.

mod bodies;
mod pairs;
mod refresh;
mod tracking;

pub(super) use bodies::BodyOutlines;

use super::Ballast;
use super::contacts::Contact;
use crate::broad_phase::{Aabb, PairScratch};
use crate::buffers::clear_with_room;
use mbs_core::{Contactable, Coords, CoreError, StepContext};
use std::time::Instant;

/// The detection's lists, kept from step to step so that a settled medium allocates nothing
/// (workspace: never saved).
#[derive(Default)]
pub(super) struct DetectWorkspace {
    /// Whether each history entry was found again in this detection.
    claimed: Vec<bool>,
    /// The fat boxes to refresh: (particle, new box in m).
    moved: Vec<(usize, Aabb)>,
    /// The moved boxes found by each chunk of particles, when they are checked in parallel.
    moved_parts: Vec<Vec<(usize, Aabb)>>,
    /// The particles whose box overlaps a main-system body's, found by the same pass as the
    /// moved boxes.
    near_bodies: Vec<u32>,
    /// Each chunk's share of `near_bodies`.
    near_parts: Vec<Vec<u32>>,
    /// The broad phase's pairs in ascending order.
    ordered_pairs: Vec<(u32, u32)>,
    /// The broad phase's change count the pairs were sorted at (None after a restore).
    ordered_at: Option<u64>,
    /// The scratch of the ordered pairs.
    pair_scratch: PairScratch,
    /// The contact lists of the chunks that the narrow phase works on in parallel.
    chunk_contacts: Vec<Vec<Contact>>,
}

impl DetectWorkspace {
    /// Forgets the order of the pairs (the broad phase was rebuilt).
    pub(super) fn forget_pairs(&mut self) {
        self.ordered_at = None;
    }
}

impl Ballast {
    /// Freezes the contact set of the step at the coordinates `x` (see the module
    /// documentation), against the main-system bodies of `env`.
    pub(super) fn detect_contacts(
        &mut self,
        ctx: &StepContext,
        x: Coords<'_>,
        env: &dyn Contactable,
    ) -> Result<(), CoreError> {
        let started = Instant::now();
        self.bodies.ensure(env)?;
        let placed = self.bodies.placed(env);
        self.refresh_boxes(ctx, x, &placed);
        let sorted = Instant::now();
        self.phase_times.broad_phase += (sorted - started).as_secs_f64();
        // the list of the step before is the buffer: no allocation per step once the medium
        // has settled
        let mut contacts = std::mem::take(&mut self.frozen.contacts);
        let before = contacts.len();
        clear_with_room(&mut contacts, before);
        let mut parts = std::mem::take(&mut self.work.chunk_contacts);
        self.pair_contacts(x.q, &mut parts, &mut contacts);
        self.contacts_with_bodies(x.q, &placed, &mut parts, &mut contacts);
        self.work.chunk_contacts = parts;
        self.track_lost(x.q, env, &mut contacts);
        self.frozen.contacts = contacts;
        self.frozen.index(self.len());
        self.phase_times.narrow_phase += sorted.elapsed().as_secs_f64();
        Ok(())
    }
}
