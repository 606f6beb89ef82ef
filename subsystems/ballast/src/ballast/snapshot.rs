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
        check_saved(&s).map_err(err)?;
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

// The values of a snapshot the medium relies on without checking them again: shapes that
// are what their vertices make, positive finite masses, distinct ids below the next one,
// ordered broad-phase boxes and finite histories (a checkpoint's checksum catches damage;
// this catches a damaged file given a fresh checksum, or a writer's bug).
fn check_saved(s: &Snapshot<'_>) -> Result<(), String> {
    for (i, shape) in s.shapes.iter().enumerate() {
        shape
            .check_saved()
            .map_err(|e| format!("particle {i}'s shape: {e}"))?;
    }
    for (i, (&m, &j)) in s.mass.iter().zip(s.inertia.iter()).enumerate() {
        if !(m.is_finite() && m > 0.0 && j.is_finite() && j > 0.0) {
            return Err(format!(
                "particle {i} has mass {m} kg and inertia {j} kg m^2, not positive and finite"
            ));
        }
    }
    let mut seen = std::collections::HashSet::with_capacity(s.info.len());
    for (i, p) in s.info.iter().enumerate() {
        if p.id >= s.next_id || !seen.insert(p.id) {
            return Err(format!(
                "particle {i} has the id {}, repeated or not below the next id {}",
                p.id, s.next_id
            ));
        }
        if !p.birth.is_finite() {
            return Err(format!("particle {i} was born at t = {} s", p.birth));
        }
    }
    for (i, b) in s.broad_boxes.iter().enumerate() {
        let numbers = [b.min.x, b.min.y, b.max.x, b.max.y];
        if numbers.iter().any(|x| x.is_nan()) || !b.is_ordered() {
            return Err(format!(
                "particle {i}'s broad-phase box {numbers:?} is not an ordered box"
            ));
        }
    }
    if let Some((k, _)) = s.history.iter().find(|(_, c)| !c.s.is_finite()) {
        return Err(format!(
            "the tangential displacement of the contact of bodies {} and {} is not finite",
            k.vertex_body, k.edge_body
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Snapshot, check_saved};
    use crate::ballast::{Ballast, NewParticle};
    use crate::shape::Shape;
    use mbs_core::{Pose2, Subsystem, SubsystemSnapshot, Vec2};

    // a medium of a square and a disk, saved
    fn saved() -> (Ballast, SubsystemSnapshot) {
        let params = crate::scenes::PileScene::from_name("pile-disks-1000")
            .expect("a benchmark scene")
            .params();
        let mut b = Ballast::new(params).expect("valid parameters");
        let square = vec![
            Vec2::new(-0.01, -0.01),
            Vec2::new(0.01, -0.01),
            Vec2::new(0.01, 0.01),
            Vec2::new(-0.01, 0.01),
        ];
        let new = |shape, x| NewParticle {
            shape,
            density: 2000.0,
            fraction: 0,
            pose: Pose2::new(Vec2::new(x, 0.1), 0.3),
            vel: Vec2::zeros(),
            omega: 0.0,
        };
        b.place_particles(vec![
            new(Shape::polygon(square, 0.2).expect("a square"), 0.3),
            new(Shape::disk(0.01, 0.2), 0.5),
        ]);
        let snap = b.save();
        (b, snap)
    }

    // U1 of the corpus: a damaged medium under a fresh checksum panicked in the broad phase
    #[test]
    fn a_resealed_damaged_medium_is_refused_naming_what_is_wrong_instead_of_panicking() {
        let (mut b, snap) = saved();
        assert!(b.restore(&snap).is_ok(), "the intact snapshot restores");
        type Damage = fn(&mut Snapshot<'static>);
        let damages: [(Damage, &str); 7] = [
            (
                |s| {
                    let b = &mut s.broad_boxes.to_mut()[1];
                    std::mem::swap(&mut b.min, &mut b.max);
                },
                "particle 1's broad-phase box",
            ),
            (
                |s| s.broad_boxes.to_mut()[0].min.x = f64::NAN,
                "particle 0's broad-phase box",
            ),
            (|s| s.mass.to_mut()[0] = 0.0, "particle 0 has mass 0 kg"),
            (|s| s.inertia.to_mut()[1] = f64::INFINITY, "inertia inf"),
            (
                |s| s.info.to_mut()[1].id = s.info[0].id,
                "repeated or not below the next id",
            ),
            (
                |s| {
                    let mut v = s.shapes[0].vertices().to_vec();
                    v[2].x = f64::NAN;
                    let delta = s.shapes[0].delta / s.shapes[0].inscribed_radius;
                    let shape = &mut s.shapes.to_mut()[0];
                    *shape = Shape::polygon(v.clone(), delta).unwrap_or(shape.clone());
                    shape.area *= 2.0;
                },
                "particle 0's shape",
            ),
            (
                |s| s.shapes.to_mut()[1].radius = -1.0,
                "particle 1's shape: a disk of radius -1 m",
            ),
        ];
        for (damage, says) in damages {
            let mut s: Snapshot<'static> = postcard::from_bytes::<Snapshot>(&snap.payload)
                .map(|s| Snapshot {
                    shapes: s.shapes.into_owned().into(),
                    mass: s.mass.into_owned().into(),
                    inertia: s.inertia.into_owned().into(),
                    info: s.info.into_owned().into(),
                    broad_boxes: s.broad_boxes.into_owned().into(),
                    history: s.history.into_owned().into(),
                    ..s
                })
                .expect("the payload decodes");
            assert!(check_saved(&s).is_ok());
            damage(&mut s);
            let damaged = SubsystemSnapshot {
                payload: postcard::to_stdvec(&s).expect("serializes"),
                ..snap.clone()
            };
            let e = b.restore(&damaged).expect_err(says).to_string();
            assert!(e.contains(says), "{e}");
        }
    }
}
