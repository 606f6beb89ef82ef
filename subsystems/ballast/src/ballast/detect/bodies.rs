//! Contacts of the particles with the main-system bodies (sleepers, tools, box walls): the
//! bodies' outlines, their placement at the step, and the narrow phase of the particles near
//! them.

use crate::ballast::Ballast;
use crate::ballast::contacts::{self, BodyRef, Contact, ContactKey, PairType, body_uid};
use crate::ballast::particles::pose_of;
use crate::broad_phase::Aabb;
use crate::buffers::push_with_room;
use crate::config::SurfaceRole;
use crate::narrow::{self, ContactPoint, Side};
use crate::shape::Shape;
use mbs_core::{Contactable, CoreError, Pose2, Vec2};

/// The outlines of the main-system bodies in their centre-of-mass frames, with their roles and
/// masses: built once from the view (workspace).
#[derive(Default)]
pub(in crate::ballast) struct BodyOutlines {
    /// Outline of each body relative to its centre of mass, in the body's orientation (m).
    shapes: Vec<Shape>,
    /// The role of each body, which selects its contacts' constants.
    roles: Vec<SurfaceRole>,
    /// The mass of each body (kg; None: a wall, of unknown mass).
    pub(in crate::ballast) mass: Vec<Option<f64>>,
}

/// A main-system body placed at the step.
pub(super) struct PlacedBody {
    /// Pose of its centre of mass (m, rad).
    pose: Pose2,
    /// The same pose with its rotation evaluated.
    frame: narrow::Frame,
    /// Bounding box of its outline (m).
    bbox: Aabb,
}

/// The main-system bodies placed at the step, and their boxes in one list for the pass over
/// the particles.
pub(super) struct PlacedBodies {
    placed: Vec<PlacedBody>,
    /// Bounding box of each body (m).
    pub(super) boxes: Vec<Aabb>,
}

impl BodyOutlines {
    /// Builds the outlines from the view the first time (and when the number of bodies
    /// changes).
    pub(super) fn ensure(&mut self, env: &dyn Contactable) -> Result<(), CoreError> {
        let bodies = env.contact_bodies();
        if self.shapes.len() == bodies.len() {
            return Ok(());
        }
        self.shapes.clear();
        self.roles.clear();
        self.mass.clear();
        for b in bodies {
            // outline relative to the centre of mass, in the body's orientation
            let com_local = b.frame.inverse_transform_point(b.com);
            let verts = b.outline.vertices().iter().map(|p| p - com_local).collect();
            let shape = Shape::polygon_in_frame(verts, 0.2).map_err(|e| CoreError::Subsystem {
                subsystem: "ballast".into(),
                message: format!("outline of main-system body {}: {e}", b.body.0),
            })?;
            let role = SurfaceRole::from_tag(&b.tag).ok_or_else(|| CoreError::Subsystem {
                subsystem: "ballast".into(),
                message: format!(
                    "main-system body {} has a \"{}\" surface, which the medium does not know (known: {})",
                    b.body.0,
                    b.tag,
                    SurfaceRole::TAGS.join(", ")
                ),
            })?;
            self.shapes.push(shape);
            self.roles.push(role);
            self.mass.push((!b.prescribed).then_some(b.mass));
        }
        Ok(())
    }

    /// The bodies' poses, frames and boxes in the view now.
    pub(super) fn placed(&self, env: &dyn Contactable) -> PlacedBodies {
        let placed: Vec<PlacedBody> = env
            .contact_bodies()
            .iter()
            .zip(&self.shapes)
            .map(|(cb, bshape)| {
                let bpose = Pose2::new(cb.com, cb.frame.angle);
                let world: Vec<Vec2> = bshape
                    .vertices()
                    .iter()
                    .map(|p| bpose.transform_point(*p))
                    .collect();
                let (lo, hi) = mbs_core::geometry::bounds(&world);
                PlacedBody {
                    pose: bpose,
                    frame: narrow::Frame::new(&bpose),
                    bbox: Aabb { min: lo, max: hi },
                }
            })
            .collect();
        let boxes = placed.iter().map(|b| b.bbox).collect();
        PlacedBodies { placed, boxes }
    }

    /// The outline of body `k`, if the view has it.
    pub(super) fn shape(&self, k: usize) -> Option<&Shape> {
        self.shapes.get(k)
    }

    /// The pair type of a contact between `v` and `e`.
    pub(super) fn pair_type(&self, v: BodyRef, e: BodyRef) -> PairType {
        match (v, e) {
            (BodyRef::Body(b), _) | (_, BodyRef::Body(b)) => PairType::Body(self.roles[b as usize]),
            _ => PairType::Particle,
        }
    }
}

impl Ballast {
    /// Appends to `out` the contacts of the particles near a main-system body (found with the
    /// moved boxes) with each body whose box their box overlaps, in particle order.
    pub(super) fn contacts_with_bodies(
        &self,
        q: &[f64],
        bodies: &PlacedBodies,
        parts: &mut Vec<Vec<Contact>>,
        out: &mut Vec<Contact>,
    ) {
        if bodies.placed.is_empty() {
            return;
        }
        let chunk_of_particles = |chunk: &[u32], out: &mut Vec<Contact>| {
            let mut points = Vec::new();
            for &i in chunk {
                let i = i as usize;
                let pbox = &self.state.broad.boxes()[i];
                for (bi, b) in bodies.placed.iter().enumerate() {
                    if !pbox.overlaps(&b.bbox) {
                        continue;
                    }
                    points.clear();
                    let (ps, bshape) = (&self.particles.shapes[i], &self.bodies.shapes[bi]);
                    // the body's edges get a sensitivity depth relative to the particle
                    let d_body = bshape.delta.min(ps.radius);
                    let fp = self.poses.frame(i);
                    narrow::collide_framed(
                        ps,
                        &fp,
                        bshape,
                        &b.frame,
                        ps.delta,
                        d_body,
                        &mut points,
                    );
                    for cp in &points {
                        push_with_room(out, self.body_contact(bi, b, i, cp, q));
                    }
                }
            }
        };
        let near = &self.work.near_bodies;
        self.parallel
            .chunked_contacts(near, 1024, parts, out, chunk_of_particles);
    }

    // the contact record of a narrow-phase point between particle i and main body bi
    fn body_contact(
        &self,
        bi: usize,
        body: &PlacedBody,
        i: usize,
        cp: &ContactPoint,
        q: &[f64],
    ) -> Contact {
        let (ps, bshape) = (&self.particles.shapes[i], &self.bodies.shapes[bi]);
        let pp = pose_of(q, i);
        let (fp, fb) = (self.poses.frame(i), body.frame);
        let (pid, bid) = (self.particles.info[i].id, body_uid(bi as u32));
        let (v, e, vs, es, vid, eid, e_pose, fv, fe) = match cp.vertex_side {
            Side::A => (
                BodyRef::Particle(i as u32),
                BodyRef::Body(bi as u32),
                ps,
                bshape,
                pid,
                bid,
                body.pose,
                fp,
                fb,
            ),
            Side::B => (
                BodyRef::Body(bi as u32),
                BodyRef::Particle(i as u32),
                bshape,
                ps,
                bid,
                pid,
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
        let slot = self.state.history.find(i, &key);
        cp.edge = self.choose_edge(slot, &cp, vs, &fv, es, &fe);
        Contact {
            v,
            e,
            geometry: contacts::geometry(vs, es, &cp, &e_pose),
            vertex: cp.vertex,
            edge: cp.edge,
            pair: PairType::Body(self.bodies.roles[bi]),
            history: self.committed(slot, cp.edge, es),
            slot,
        }
    }
}
