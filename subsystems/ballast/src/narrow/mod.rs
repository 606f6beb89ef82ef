//! Narrow phase: contact points between two placed shapes (PHYSICS.md §3.1).
//!
//! One file per pair kind behind one dispatch table; the sensitivity-area method is the
//! production path for polygons, exact distances for disks.

use mbs_core::Vec2;
use serde::{Deserialize, Serialize};

/// Which of the two bodies of a pair owns the penetrating vertex (or disk).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// The first body of the pair.
    A,
    /// The second body of the pair.
    B,
}

/// A feature index meaning "none" (a disk has no vertex or edge).
pub const NO_FEATURE: u16 = u16::MAX;

/// One contact point between two shapes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactPoint {
    /// The body whose vertex (or disk) penetrates the other.
    pub vertex_side: Side,
    /// Index of the penetrating vertex on that body ([`NO_FEATURE`] for a disk).
    pub vertex: u16,
    /// Index of the penetrated edge on the other body ([`NO_FEATURE`] when the other body is a
    /// disk, or when the normal comes from a vertex direction).
    pub edge: u16,
    /// The contact point in the world (m): the penetrating vertex, or for disks the middle of
    /// the overlap along the normal.
    pub point: Vec2,
    /// Unit normal in the world, pointing out of the penetrated body towards the penetrating one.
    pub normal: Vec2,
    /// Penetration depth `Delta > 0` (m).
    pub depth: f64,
}
