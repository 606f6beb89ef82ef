//! The feature data a contact keeps from detection and the contact frame it gives at any pair
//! of poses (the formulas of the module docs of [`crate::contact`]).

use super::body::Pose;
use crate::dual::{Scalar, V2};
use mbs_core::Vec2;
use serde::{Deserialize, Serialize};

/// Feature data of a contact, in the frames of its bodies (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Geometry {
    /// A polygon vertex `rho` (V frame) in the sensitivity area of edge `(q, n)` (E frame).
    VertexEdge {
        /// The vertex, V frame.
        rho: Vec2,
        /// Start of the edge, E frame.
        q: Vec2,
        /// Outward normal of the edge, E frame; the edge runs along `perp(n) = (-n_y, n_x)`
        /// (counter-clockwise outlines).
        n: Vec2,
    },
    /// A disk of radius `radius` against an edge.
    DiskEdge {
        /// Disk radius (m).
        radius: f64,
        /// Start of the edge, E frame.
        q: Vec2,
        /// Outward normal of the edge, E frame (the edge runs along `perp(n)`).
        n: Vec2,
    },
    /// A disk against a polygon vertex.
    DiskVertex {
        /// Disk radius (m).
        radius: f64,
        /// The vertex, E frame.
        vertex: Vec2,
    },
    /// Two disks.
    DiskDisk {
        /// Radius of V's disk (m).
        radius_v: f64,
        /// Radius of E's disk (m).
        radius_e: f64,
    },
}

/// Geometry of a contact at one configuration.
#[derive(Clone, Copy, Debug)]
pub struct Frame<S> {
    /// Penetration (m).
    pub delta: S,
    /// Unit normal out of E towards V.
    pub n: V2<S>,
    /// Unit tangent.
    pub t: V2<S>,
    /// Application point relative to V's centre of mass (m).
    pub r_v: V2<S>,
    /// Application point relative to E's centre of mass (m).
    pub r_e: V2<S>,
}

/// The contact frame of `g` for the poses of V and E.
#[inline]
pub fn frame<S: Scalar>(g: &Geometry, pv: &Pose<S>, pe: &Pose<S>) -> Frame<S> {
    match *g {
        Geometry::VertexEdge { rho, q, n } => {
            let rv = V2::rotated(rho, pv.c, pv.s);
            let p = pv.pos + rv;
            let qw = pe.pos + V2::rotated(q, pe.c, pe.s);
            let nw = V2::rotated(n, pe.c, pe.s);
            Frame {
                delta: -(p - qw).dot(nw),
                n: nw,
                // R perp(n) = perp(R n), to the bit
                t: nw.perp(),
                r_v: rv,
                r_e: p - pe.pos,
            }
        }
        Geometry::DiskEdge { radius, q, n } => {
            let qw = pe.pos + V2::rotated(q, pe.c, pe.s);
            let nw = V2::rotated(n, pe.c, pe.s);
            let rv = nw.scale(S::cst(-radius));
            Frame {
                delta: -(pv.pos - qw).dot(nw) + radius,
                n: nw,
                // R perp(n) = perp(R n), to the bit
                t: nw.perp(),
                r_v: rv,
                r_e: pv.pos + rv - pe.pos,
            }
        }
        Geometry::DiskVertex { radius, vertex } => {
            let re = V2::rotated(vertex, pe.c, pe.s);
            let d = pv.pos - pe.pos - re;
            let len = d.dot(d).sqrt();
            let nw = d.scale(S::cst(1.0) / len);
            Frame {
                delta: -len + radius,
                n: nw,
                t: nw.perp(),
                r_v: -d,
                r_e: re,
            }
        }
        Geometry::DiskDisk { radius_v, radius_e } => {
            let d = pv.pos - pe.pos;
            let len = d.dot(d).sqrt();
            let nw = d.scale(S::cst(1.0) / len);
            let delta = -len + (radius_v + radius_e);
            // the middle of the overlap along the centre line
            let a = -delta * 0.5 + radius_v;
            let rv = nw.scale(-a);
            Frame {
                delta,
                n: nw,
                t: nw.perp(),
                r_v: rv,
                r_e: d + rv,
            }
        }
    }
}
