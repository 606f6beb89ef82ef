//! Contacts between particles: the broad phase's pairs in ascending order, and the narrow
//! phase over them in chunks (in parallel for large media), concatenated in pair order, so
//! that the list is the same on any number of threads.

use crate::ballast::Ballast;
use crate::ballast::contacts::{self, BodyRef, Contact, ContactKey, PairType};
use crate::ballast::particles::pose_of;
use crate::buffers::push_with_room;
use crate::narrow::{self, ContactPoint, Side};

impl Ballast {
    /// Appends to `out` the contacts of the particle pairs of the broad phase, in ascending
    /// pair order; `parts` holds the chunks' lists.
    pub(super) fn pair_contacts(
        &mut self,
        q: &[f64],
        parts: &mut Vec<Vec<Contact>>,
        out: &mut Vec<Contact>,
    ) {
        self.order_pairs();
        let this = &*self;
        let pairs = this.work.ordered_pairs.as_slice();
        let chunk_of_pairs = |chunk: &[(u32, u32)], out: &mut Vec<Contact>| {
            let mut points = Vec::new();
            for &(a, b) in chunk {
                points.clear();
                let (a, b) = (a as usize, b as usize);
                // bounding circles first, from the hot arrays: most fat-box pairs end here
                let (fa, fb) = (this.poses.frame(a), this.poses.frame(b));
                let hot = &this.particles.hot;
                let reach = hot[a].radius + hot[b].radius;
                if (fa.pos - fb.pos).norm_squared() > reach * reach {
                    continue;
                }
                let (sa, sb) = (&this.particles.shapes[a], &this.particles.shapes[b]);
                narrow::collide_framed(sa, &fa, sb, &fb, sa.delta, sb.delta, &mut points);
                for cp in &points {
                    push_with_room(out, this.particle_contact(a, b, cp, q));
                }
            }
        };
        this.parallel
            .chunked_contacts(pairs, 512, parts, out, chunk_of_pairs);
        self.narrow_calls = self.work.ordered_pairs.len();
    }

    // the pairs in ascending order: the shapes and poses of a chunk are then read nearly in
    // memory order (the broad phase keeps its pairs in the order they appeared, which scatters
    // the reads over the whole medium: 15 % slower at 10,000 particles), and the contact list
    // no longer depends on the broad phase's history; sorted again only when the pair set has
    // changed
    fn order_pairs(&mut self) {
        let (broad, work) = (&self.state.broad, &mut self.work);
        if work.ordered_at != Some(broad.pair_changes()) {
            broad.ordered_pairs_into(&mut work.ordered_pairs, &mut work.pair_scratch);
            work.ordered_at = Some(broad.pair_changes());
        }
    }

    // the contact record of a narrow-phase point between particles a and b (inlined: built
    // out of line, the record was written to the stack in pieces and read back whole, a
    // store-forwarding stall per contact that cost a tenth of the detection)
    #[inline(always)]
    fn particle_contact(&self, a: usize, b: usize, cp: &ContactPoint, q: &[f64]) -> Contact {
        let (vi, ei) = match cp.vertex_side {
            Side::A => (a, b),
            Side::B => (b, a),
        };
        let (vs, es) = (&self.particles.shapes[vi], &self.particles.shapes[ei]);
        let key = ContactKey {
            vertex_body: self.particles.info[vi].id,
            vertex: cp.vertex,
            edge_body: self.particles.info[ei].id,
        };
        let e_pose = pose_of(q, ei);
        let mut cp = *cp;
        let slot = self.state.history.find(a.min(b), &key);
        let (fv, fe) = (self.poses.frame(vi), self.poses.frame(ei));
        cp.edge = self.choose_edge(slot, &cp, vs, &fv, es, &fe);
        Contact {
            v: BodyRef::Particle(vi as u32),
            e: BodyRef::Particle(ei as u32),
            geometry: contacts::geometry(vs, es, &cp, &e_pose),
            vertex: cp.vertex,
            edge: cp.edge,
            pair: PairType::Particle,
            history: self.committed(slot, cp.edge, es),
            slot,
        }
    }
}
