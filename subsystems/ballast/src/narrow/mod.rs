//! Narrow phase: contact points between two placed shapes (docs/physics.md §3.1).
//!
//! One file per pair kind behind one dispatch table; the sensitivity-area method is the
//! production path for polygons, exact distances for disks.
//!
//! | a \ b   | polygon                              | disk                          |
//! |---------|--------------------------------------|-------------------------------|
//! | polygon | [`polygon_polygon::collide`]         | [`polygon_disk::collide`]     |
//! | disk    | [`polygon_disk::collide_disk_polygon`] | [`disk_disk::collide`]      |
//!
//! # Conventions shared by every pair kind
//!
//! * A [`ContactPoint`] describes one penetrating feature (a polygon vertex or a disk) of the
//!   body `vertex_side` inside the other body. Its `normal` is a unit vector in the world that
//!   points out of the penetrated body towards the penetrating one, so the normal force `N n`
//!   acts on the `vertex_side` body and `-N n` on the other (docs/physics.md §3.2).
//! * `depth > 0` always; touching with zero depth is no contact.
//! * [`collide`] appends to `out` and never clears it; it allocates nothing but the growth of
//!   `out`.
//! * The output order is a function of the inputs only: for two polygons, the contacts of A's
//!   vertices in ascending vertex index, then those of B's vertices in ascending index; for a
//!   polygon and a disk, the polygon's features in boundary order (see [`polygon_disk`]); a
//!   disk pair gives at most one contact.
//! * Swapping the two bodies gives the mirror contacts: the same points, depths and features
//!   and the same force on each body. For polygon pairs and polygon–disk pairs `vertex_side`
//!   flips and the normal is the same vector; for a disk pair, where disk A is always the
//!   penetrating side, `vertex_side` stays A and the normal is negated. The mirror is exact to
//!   the bit, because the same arithmetic runs in both orders (the one exception, coincident
//!   disk centres, is documented in [`disk_disk`]).
//! * Geometric tolerances, where there are any, are relative to the shapes' sizes.

use crate::shape::{Shape, ShapeKind};
use mbs_core::{Pose2, Vec2};
use serde::{Deserialize, Serialize};

pub mod disk_disk;
pub mod oracle;
pub mod polygon_disk;
pub mod polygon_polygon;

/// Which of the two bodies of a pair owns the penetrating vertex (or disk).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// The first body of the pair.
    A,
    /// The second body of the pair.
    B,
}

impl Side {
    /// The other side.
    #[inline]
    pub fn other(self) -> Side {
        match self {
            Side::A => Side::B,
            Side::B => Side::A,
        }
    }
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

/// The signature shared by every pair-kind routine of the dispatch table.
///
/// Arguments are `(a, pose_a, b, pose_b, delta_a, delta_b, out)` as for [`collide`].
pub type CollideFn = fn(&Shape, &Frame, &Shape, &Frame, f64, f64, &mut Vec<ContactPoint>);

/// Row and column of a shape kind in [`COLLIDE_TABLE`].
#[inline]
fn slot(kind: ShapeKind) -> usize {
    match kind {
        ShapeKind::Polygon => 0,
        ShapeKind::Disk => 1,
    }
}

/// The dispatch table: `COLLIDE_TABLE[kind of a][kind of b]`, with polygon = 0 and disk = 1.
pub const COLLIDE_TABLE: [[CollideFn; 2]; 2] = [
    [polygon_polygon::collide, polygon_disk::collide],
    [polygon_disk::collide_disk_polygon, disk_disk::collide],
];

/// Appends to `out` the contact points between shape `a` placed at `pa` and shape `b` placed
/// at `pb` (both poses map the shape frame to the world).
///
/// `delta_b` is the sensitivity depth (m) of b's edges, used when a's vertices are tested
/// against b, and `delta_a` that of a's edges; callers normally pass each shape's own
/// [`Shape::delta`], and for walls and external bodies something relative to the particle.
/// The sensitivity depths only matter for polygon–polygon pairs: disk pairs use exact
/// distances and ignore them. See the module documentation for the conventions and the
/// output order, and [`polygon_polygon`] for the exact sensitivity-area inequalities.
#[inline]
pub fn collide(
    a: &Shape,
    pa: &Pose2,
    b: &Shape,
    pb: &Pose2,
    delta_a: f64,
    delta_b: f64,
    out: &mut Vec<ContactPoint>,
) {
    collide_framed(
        a,
        &Frame::new(pa),
        b,
        &Frame::new(pb),
        delta_a,
        delta_b,
        out,
    );
}

/// [`collide`] for placements whose rotations are already evaluated (one sine and cosine per
/// body per step instead of per pair).
#[inline]
pub fn collide_framed(
    a: &Shape,
    fa: &Frame,
    b: &Shape,
    fb: &Frame,
    delta_a: f64,
    delta_b: f64,
    out: &mut Vec<ContactPoint>,
) {
    // two disks, the commonest pair of a disk medium, are called directly so that the few
    // lines are inlined into the pair loop; the others through the table
    if a.kind == ShapeKind::Disk && b.kind == ShapeKind::Disk {
        disk_disk::collide(a, fa, b, fb, delta_a, delta_b, out);
    } else {
        COLLIDE_TABLE[slot(a.kind)][slot(b.kind)](a, fa, b, fb, delta_a, delta_b, out);
    }
}

/// A pose with its rotation's sine and cosine evaluated once.
///
/// The arithmetic is that of [`Pose2::transform_point`], so world points computed through it
/// are bit-identical to the pose's own.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// Origin of the frame in the world (m).
    pub pos: Vec2,
    /// Sine of the frame's rotation.
    pub sin: f64,
    /// Cosine of the frame's rotation.
    pub cos: f64,
}

impl Frame {
    /// Evaluates the rotation of `pose` once.
    #[inline]
    pub fn new(pose: &Pose2) -> Frame {
        let (sin, cos) = pose.angle.sin_cos();
        Frame {
            pos: pose.pos,
            sin,
            cos,
        }
    }

    /// Maps a direction from this frame to the world.
    #[inline]
    pub fn world_vector(&self, d: Vec2) -> Vec2 {
        mbs_core::math::rotate_sc(d, self.sin, self.cos)
    }

    /// Maps a point from this frame to the world.
    #[inline]
    pub fn world_point(&self, p: Vec2) -> Vec2 {
        self.pos + self.world_vector(p)
    }

    /// Maps a world point into this frame: `R^T (p - pos)`.
    #[inline]
    pub fn local_point(&self, p: Vec2) -> Vec2 {
        let d = p - self.pos;
        Vec2::new(
            self.cos * d.x + self.sin * d.y,
            -self.sin * d.x + self.cos * d.y,
        )
    }
}
