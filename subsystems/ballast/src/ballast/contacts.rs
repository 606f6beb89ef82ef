//! The contact records of the frozen set of a step: who touches whom, the feature data, the
//! pair constants, and the index of each particle's contacts.

use super::Ballast;
use crate::buffers::clear_with_room;
use crate::config::SurfaceRole;
use crate::contact::{ContactForces, Geometry};
use crate::law::PairConstants;
use crate::narrow::{ContactPoint, NO_FEATURE};
use crate::shape::{Shape, ShapeKind};
use mbs_core::Pose2;
use serde::{Deserialize, Serialize};

/// What a contact's second body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BodyRef {
    /// A particle, by index.
    Particle(u32),
    /// A main-system body, by index in the [`Contactable`](mbs_core::Contactable) list.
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
    /// Slot of its history entry ([`NO_SLOT`](crate::history::NO_SLOT) for a new contact).
    pub slot: u32,
}

/// The stable id of main-system body `index` in contact keys.
#[inline]
pub(super) fn body_uid(index: u32) -> u64 {
    u64::MAX - index as u64
}

/// The frozen contacts of a step, their forces at the last evaluation and, per particle, the
/// contacts it takes part in (workspace: rebuilt by every detection, never saved).
#[derive(Default)]
pub(super) struct ContactSet {
    /// The contacts, in the detection's order.
    pub(super) contacts: Vec<Contact>,
    /// Their forces at the last evaluation, in the same order (N, N m, per thickness).
    pub(super) results: Vec<ContactForces>,
    /// Where each particle's run of `incidence` starts (one more entry than particles).
    pub(super) incidence_start: Vec<u32>,
    /// The contacts of each particle, in contact order: (contact, on its vertex side).
    pub(super) incidence: Vec<(u32, bool)>,
    /// The contacts that touch a main-system body.
    pub(super) body_contacts: Vec<u32>,
}

impl ContactSet {
    /// Indexes the contacts of each of the `n` particles in contact order (a counting sort),
    /// and lists those that touch a main-system body.
    pub(super) fn index(&mut self, n: usize) {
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

    /// Forgets the contacts and their forces.
    pub(super) fn clear(&mut self) {
        self.contacts.clear();
        self.results.clear();
    }
}

impl Ballast {
    // the constants of a pair type for bodies of masses m_v and m_e (kg; None: a main-system
    // body of unknown mass)
    #[inline]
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
        self.model.params.pair(role).constants(m_eff)
    }

    // the stable id of a body of a contact
    #[inline]
    fn uid(&self, b: BodyRef) -> u64 {
        match b {
            BodyRef::Particle(i) => self.particles.info[i as usize].id,
            BodyRef::Body(k) => body_uid(k),
        }
    }

    // the mass of a body of a contact (None: a main-system body of unknown mass)
    #[inline]
    fn mass_of(&self, b: BodyRef) -> Option<f64> {
        match b {
            BodyRef::Particle(i) => Some(self.particles.mass[i as usize]),
            BodyRef::Body(k) => self.bodies.mass[k as usize],
        }
    }

    /// The persistent identity of a contact of this medium (its history's key).
    #[inline]
    pub fn contact_key(&self, c: &Contact) -> ContactKey {
        ContactKey {
            vertex_body: self.uid(c.v),
            vertex: c.vertex,
            edge_body: self.uid(c.e),
        }
    }

    /// The partial frequency of a contact, `sqrt(c / m_eff)` (rad/s): its normal stiffness
    /// over the effective mass of its two bodies (a particle's own mass against a main-system
    /// body). It is the pair type's `k_c` for automatic constants.
    pub fn partial_frequency(&self, c: &Contact) -> f64 {
        let m_eff = match (self.mass_of(c.v), self.mass_of(c.e)) {
            (Some(a), Some(b)) => a * b / (a + b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => return 0.0,
        };
        (self.contact_constants(c).stiffness / m_eff).sqrt()
    }

    /// The constants of a contact of this medium: its pair type's, for the effective mass of
    /// its two bodies when they are automatic.
    #[inline]
    pub fn contact_constants(&self, c: &Contact) -> PairConstants {
        self.constants(c.pair, self.mass_of(c.v), self.mass_of(c.e))
    }
}

/// The feature data of a narrow-phase point between the vertex body of shape `vs` and the
/// edge body of shape `es` (at `e_pose`), in the two bodies' frames.
#[inline]
pub(super) fn geometry(vs: &Shape, es: &Shape, cp: &ContactPoint, e_pose: &Pose2) -> Geometry {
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
