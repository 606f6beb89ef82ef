//! Which contact is which from step to step: the committed history a new contact finds (and
//! its re-projection when the vertex moved to another edge), the choice of the penetrated
//! edge near a corner, the contacts kept after the sensitivity areas lost them, and the
//! commit of the histories when a step is accepted.

use crate::ballast::Ballast;
use crate::ballast::contacts::{BodyRef, Committed, Contact, ContactKey};
use crate::ballast::particles::pose_of;
use crate::buffers::clear_with_room;
use crate::contact::{self, Geometry, Pose};
use crate::history::{Entry, NO_SLOT};
use crate::narrow::{self, ContactPoint, NO_FEATURE};
use crate::shape::{Shape, ShapeKind};
use mbs_core::{ContactBody, Contactable, Pose2, Vec2};

impl Ballast {
    /// The committed history in `slot` ([`NO_SLOT`]: a new contact, none), re-projected on
    /// `edge` of the edge body's shape `es` when it was measured along another edge (m).
    pub(super) fn committed(&self, slot: u32, edge: u16, es: &Shape) -> f64 {
        if slot == NO_SLOT {
            return 0.0;
        }
        let c = self.state.history.get(slot);
        if c.edge == edge || c.edge == NO_FEATURE || edge == NO_FEATURE {
            c.s
        } else {
            // the vertex moved to another edge: re-project on the new tangent
            c.s * es
                .edge_dir(c.edge as usize)
                .dot(&es.edge_dir(edge as usize))
        }
    }

    /// The edge of a vertex contact. The sensitivity areas give the edge of smallest depth;
    /// near a corner of the edge body that choice is ambiguous and can be wrong: a corner of
    /// an equal square pressed face to face lies closer to the side edge than to the face it
    /// came through, and the side edge's tiny depth pushes along the face, so the bodies sink
    /// into each other. So, among that edge and its two neighbours (when the vertex is under
    /// them), an edge that faces one of the vertex's own adjacent edges clearly better (by 0.2
    /// in the cosine) wins; failing that, the edge of the last step is kept while the vertex
    /// is under it (hysteresis); failing that, the sensitivity areas decide.
    pub(super) fn choose_edge(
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
            if facing(k) > best_facing + 0.2 && under_edge(es, k, local) {
                best = k;
                best_facing = facing(k);
            }
        }
        if best != k0 {
            return best as u16;
        }
        if slot != NO_SLOT {
            let c = self.state.history.get(slot);
            let k = c.edge as usize;
            if c.edge != cp.edge
                && k < n
                && facing(k) + 0.2 >= facing(k0)
                && under_edge(es, k, local)
            {
                return c.edge;
            }
        }
        cp.edge
    }

    /// Appends to `contacts` those that carried force in the last step and that the
    /// sensitivity areas lost (a vertex deeper than delta), while the vertex is still inside
    /// the other body, in key order, so that the list does not depend on the history's
    /// layout.
    pub(super) fn track_lost(
        &mut self,
        q: &[f64],
        env: &dyn Contactable,
        contacts: &mut Vec<Contact>,
    ) {
        let history = &self.state.history;
        let mut claimed = std::mem::take(&mut self.work.claimed);
        clear_with_room(&mut claimed, history.len());
        claimed.resize(history.len(), false);
        for c in contacts.iter() {
            if c.slot != NO_SLOT {
                claimed[c.slot as usize] = true;
            }
        }
        // the lost contacts are those of the last accepted step that carried force (the
        // history's entries) and were not found again; they are rebuilt from the shapes
        let env_bodies = env.contact_bodies();
        let mut lost: Vec<(ContactKey, Contact)> = Vec::new();
        for (slot, entry) in history.entries().iter().enumerate() {
            let (k, c) = (&entry.key, &entry.committed);
            if claimed[slot] || k.vertex == NO_FEATURE || c.edge == NO_FEATURE {
                continue;
            }
            if let Some(contact) = self.lost_contact(slot, entry, q, env_bodies) {
                claimed[slot] = true;
                lost.push((*k, contact));
            }
        }
        lost.sort_by_key(|l| l.0);
        self.tracked += lost.len() as u64;
        contacts.extend(lost.into_iter().map(|l| l.1));
        self.work.claimed = claimed;
    }

    // the contact of a history entry rebuilt from the shapes at q, while its vertex is still
    // inside the other body (by less than its inscribed radius)
    fn lost_contact(
        &self,
        slot: usize,
        entry: &Entry,
        q: &[f64],
        env_bodies: &[ContactBody],
    ) -> Option<Contact> {
        let (k, c) = (&entry.key, &entry.committed);
        let (v, e) = entry.bodies;
        let pose_shape = |b: BodyRef| match b {
            BodyRef::Particle(i) => self
                .particles
                .shapes
                .get(i as usize)
                .map(|s| (pose_of(q, i as usize), s)),
            BodyRef::Body(j) => env_bodies.get(j as usize).and_then(|cb| {
                self.bodies
                    .shape(j as usize)
                    .map(|s| (Pose2::new(cb.com, cb.frame.angle), s))
            }),
        };
        let ((vpose, vshape), (epose, eshape)) = (pose_shape(v)?, pose_shape(e)?);
        let (i, j) = (k.vertex as usize, c.edge as usize);
        if vshape.kind != ShapeKind::Polygon
            || eshape.kind != ShapeKind::Polygon
            || i >= vshape.len()
            || j >= eshape.len()
        {
            return None;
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
        let inside = depth > 0.0
            && depth < eshape.inscribed_radius
            && mbs_core::geometry::point_in_polygon(eshape.vertices(), local);
        inside.then(|| Contact {
            v,
            e,
            geometry,
            vertex: k.vertex,
            edge: c.edge,
            pair: self.bodies.pair_type(v, e),
            history: c.s,
            slot: slot as u32,
        })
    }

    /// Commits the histories of the contacts that carry force at the last evaluation, stamped
    /// with the new accepted step; the others die with the stamp of the previous step.
    pub(in crate::ballast) fn commit_histories(&mut self) {
        self.state.stamp += 1;
        let stamp = self.state.stamp;
        let mut history = std::mem::take(&mut self.state.history);
        let this = &*self;
        let (contacts, results) = (&self.frozen.contacts, &self.frozen.results);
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
            // the cheap group first; the identity only for the entries it places
            history.rebuild(
                self.len(),
                contacts.len(),
                |k| committed(k).map(|(c, _)| group(c) as u32),
                |k| {
                    let (c, entry) = committed(k).expect("rebuild asks only for a counted item");
                    Entry {
                        group: group(c) as u32,
                        key: this.contact_key(c),
                        bodies: (c.v, c.e),
                        committed: entry,
                    }
                },
            );
        }
        debug_assert!(
            history.all_committed_at(stamp),
            "every history entry was committed by this step"
        );
        self.state.history = history;
    }
}

// True when the point `local` (edge body's frame) is under edge k: inside the body, below the
// edge's line by less than the inscribed radius, within the edge's extent widened by the
// sensitivity depth.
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

// the history group of a contact: its lowest particle index
fn group(c: &Contact) -> usize {
    match (c.v, c.e) {
        (BodyRef::Particle(a), BodyRef::Particle(b)) => a.min(b) as usize,
        (BodyRef::Particle(a), _) | (_, BodyRef::Particle(a)) => a as usize,
        _ => usize::MAX,
    }
}
