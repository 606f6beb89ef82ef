//! The saved form of the medium: its particle records and its state (generator, topology
//! version, the broad phase's fat boxes, the committed histories), written
//! from borrowed arrays and read back as owned ones. Everything else is rebuilt.

use super::Ballast;
use super::contacts::{BodyRef, Committed, ContactKey};
use super::particles::{ParticleInfo, Particles};
use crate::broad_phase::Aabb;
use crate::history::CommittedHistory;
use crate::shape::Shape;
use mbs_core::{CoreError, Rng, SnapshotStream, SubsystemSnapshot};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::HashMap;

/// The layout of [`Snapshot`]: 2 since the shapes no longer store their edge directions, 3
/// since the broad phase is saved as its boxes alone, 4 since the shapes say whether they are
/// convex, 5 since they no longer store their edge lengths, 6 since they keep their vertices,
/// normals and bisectors in one array, 7 since the fill's rest timer lives in the fill stage's
/// record instead.
pub(super) const SNAPSHOT_VERSION: u32 = 7;

/// The saved medium (postcard, field by field in this order).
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
}

impl Ballast {
    // the saved form of the medium, borrowing its arrays
    fn snapshot<'a>(&'a self, history: &'a [(ContactKey, Committed)]) -> Snapshot<'a> {
        let p = &self.particles;
        Snapshot {
            shapes: Cow::Borrowed(&p.shapes),
            mass: Cow::Borrowed(&p.mass),
            inertia: Cow::Borrowed(&p.inertia),
            info: Cow::Borrowed(&p.info),
            next_id: p.next_id,
            rng: self.state.rng.clone(),
            version: self.state.version,
            broad_boxes: Cow::Borrowed(self.state.broad.boxes()),
            history: Cow::Borrowed(history),
            stamp: self.state.stamp,
        }
    }

    // the saved form of the history: in key order, whatever the particle order
    fn live_history(&self) -> Vec<(ContactKey, Committed)> {
        self.state.history.sorted_by_key()
    }

    /// Replaces the committed histories by saved ones, whose keys name the particles by id.
    pub(super) fn set_history(&mut self, live: Vec<(ContactKey, Committed)>) {
        let index_of: HashMap<u64, u32> = self
            .particles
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
        self.state.history = CommittedHistory::from_saved(&live, body_of, self.len());
    }

    /// The medium saved as a subsystem snapshot.
    pub(super) fn to_snapshot(&self) -> SubsystemSnapshot {
        let history = self.live_history();
        SubsystemSnapshot {
            kind: "ballast".into(),
            version: SNAPSHOT_VERSION,
            payload: postcard::to_stdvec(&self.snapshot(&history))
                .expect("ballast snapshots serialize"),
        }
    }

    /// The medium saved into a snapshot stream, without a copy of its arrays.
    pub(super) fn stream_to(&self, out: &mut SnapshotStream<'_>) -> std::io::Result<()> {
        let history = self.live_history();
        let snap = self.snapshot(&history);
        out.write("ballast", SNAPSHOT_VERSION, &|w| {
            mbs_core::state::write_postcard(&snap, w)
        })
    }

    /// Restores the medium from a snapshot of this layout; the workspace is rebuilt at the
    /// next step.
    pub(super) fn restore_from(&mut self, snapshot: &SubsystemSnapshot) -> Result<(), CoreError> {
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
        self.particles = Particles::from_saved(
            s.shapes.into_owned(),
            s.mass.into_owned(),
            s.inertia.into_owned(),
            s.info.into_owned(),
            s.next_id,
        );
        self.max_frequency = None;
        self.state.rng = s.rng;
        self.state.version = s.version;
        self.state.broad.rebuild(&s.broad_boxes);
        self.work.forget_pairs();
        // the cached poses may belong to other shapes
        self.poses.forget();
        self.state.stamp = s.stamp;
        self.set_history(s.history.into_owned());
        self.pending = None;
        self.frozen.clear();
        Ok(())
    }
}
