//! Test oracle: exact, slow and obviously correct polygon queries in world coordinates.
//!
//! Nothing here is on the production path. The routines allocate, loop over every edge and use
//! no sensitivity areas: a vertex penetrates a polygon when it is inside it by the even-odd ray
//! crossing test ([`point_in_polygon`]), and its depth is its exact distance to the polygon's
//! boundary, the minimum over the edges of the distance to the segment (closest point on a
//! segment after Ericson, *Real-Time Collision Detection*, 2005, §5.1.2). Overlap areas of
//! convex polygons come from Sutherland–Hodgman clipping (Sutherland & Hodgman, "Reentrant
//! polygon clipping", CACM 17(1), 1974).
//!
//! Every routine takes polygons as counter-clockwise world vertex lists; [`placed_vertices`]
//! makes one from a [`Shape`] and its pose.

use super::Side;
use crate::shape::Shape;
use mbs_core::geometry::{point_in_polygon, segments_intersect, signed_area};
use mbs_core::math::cross;
use mbs_core::{Pose2, Vec2};

/// The world vertices of polygon `shape` placed at `pose` (m), counter-clockwise.
pub fn placed_vertices(shape: &Shape, pose: &Pose2) -> Vec<Vec2> {
    shape
        .vertices()
        .iter()
        .map(|&v| pose.transform_point(v))
        .collect()
}

/// The point of segment `[a, b]` closest to `p` and its parameter `t` in `[0, 1]`
/// (`a + t (b - a)`).
pub fn closest_point_on_segment(p: Vec2, a: Vec2, b: Vec2) -> (Vec2, f64) {
    let ab = b - a;
    let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
    (a + ab * t, t)
}

/// The outward unit normal of edge `i` (from vertex `i` to `i + 1`) of a counter-clockwise
/// polygon, computed from its world vertices.
pub fn edge_normal(poly: &[Vec2], i: usize) -> Vec2 {
    let d = poly[(i + 1) % poly.len()] - poly[i];
    Vec2::new(d.y, -d.x) / d.norm()
}

/// The signed distance (m) from `p` to the line of edge `i` of `poly`: positive inside
/// (below the edge), as the depth `Delta` of the sensitivity-area method.
pub fn depth_below_edge_line(poly: &[Vec2], i: usize, p: Vec2) -> f64 {
    -(p - poly[i]).dot(&edge_normal(poly, i))
}

/// The nearest point of a polygon's boundary to a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryDistance {
    /// Distance from the point to the boundary (m).
    pub distance: f64,
    /// Index of the nearest edge (the lowest index among equally near edges).
    pub edge: usize,
    /// The nearest boundary point (m).
    pub foot: Vec2,
    /// Parameter of the foot along the nearest edge, in `[0, 1]`; 0 or 1 means the nearest
    /// point is a vertex.
    pub parameter: f64,
    /// Distance to the second-nearest edge segment (m); infinite for fewer than two edges.
    pub second_distance: f64,
}

/// The nearest boundary point of polygon `poly` to `p`, over all edge segments.
pub fn distance_to_boundary(poly: &[Vec2], p: Vec2) -> BoundaryDistance {
    let n = poly.len();
    let mut best = BoundaryDistance {
        distance: f64::INFINITY,
        edge: 0,
        foot: p,
        parameter: 0.0,
        second_distance: f64::INFINITY,
    };
    for i in 0..n {
        let (foot, t) = closest_point_on_segment(p, poly[i], poly[(i + 1) % n]);
        let dist = (p - foot).norm();
        if dist < best.distance {
            best.second_distance = best.distance;
            best.distance = dist;
            best.edge = i;
            best.foot = foot;
            best.parameter = t;
        } else if dist < best.second_distance {
            best.second_distance = dist;
        }
    }
    best
}

/// One vertex of one polygon strictly inside the other, with its exact depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VertexPenetration {
    /// The polygon that owns the vertex.
    pub vertex_side: Side,
    /// Index of the vertex on its polygon.
    pub vertex: usize,
    /// The vertex in the world (m).
    pub point: Vec2,
    /// Index of the nearest edge of the other polygon.
    pub edge: usize,
    /// The nearest point of the other polygon's boundary (m).
    pub foot: Vec2,
    /// Parameter of the foot along that edge, in `[0, 1]`.
    pub parameter: f64,
    /// Exact distance from the vertex to the other polygon's boundary (m).
    pub depth: f64,
    /// Distance to the second-nearest edge of the other polygon (m).
    pub second_depth: f64,
    /// Outward unit normal of the nearest edge, from the world vertices.
    pub normal: Vec2,
}

/// Every vertex of `a` strictly inside `b` (even-odd crossing), then every vertex of `b`
/// inside `a`, each in ascending index, with its distance to the other's boundary.
///
/// Both polygons are counter-clockwise world vertex lists. A vertex on the other polygon's
/// boundary may or may not be reported (the crossing test is unspecified there); its depth
/// would be zero.
pub fn vertex_penetrations(a: &[Vec2], b: &[Vec2]) -> Vec<VertexPenetration> {
    let mut out = Vec::new();
    for (side, own, other) in [(Side::A, a, b), (Side::B, b, a)] {
        for (j, &p) in own.iter().enumerate() {
            if !point_in_polygon(other, p) {
                continue;
            }
            let near = distance_to_boundary(other, p);
            out.push(VertexPenetration {
                vertex_side: side,
                vertex: j,
                point: p,
                edge: near.edge,
                foot: near.foot,
                parameter: near.parameter,
                depth: near.distance,
                second_depth: near.second_distance,
                normal: edge_normal(other, near.edge),
            });
        }
    }
    out
}

/// True when two world polygons intersect: two edges cross or touch, or one polygon holds a
/// vertex of the other.
pub fn polygons_overlap(a: &[Vec2], b: &[Vec2]) -> bool {
    let (na, nb) = (a.len(), b.len());
    for i in 0..na {
        for j in 0..nb {
            if segments_intersect(a[i], a[(i + 1) % na], b[j], b[(j + 1) % nb], 0.0) {
                return true;
            }
        }
    }
    point_in_polygon(b, a[0]) || point_in_polygon(a, b[0])
}

/// The part of `subject` inside the convex counter-clockwise polygon `clip`
/// (Sutherland–Hodgman): clip against each edge's inner half-plane in turn.
///
/// For a convex `subject` the result is their exact intersection polygon, counter-clockwise
/// (possibly empty). A non-convex subject may come out with zero-width bridges; its area is
/// still right.
pub fn clip_convex(subject: &[Vec2], clip: &[Vec2]) -> Vec<Vec2> {
    let mut poly: Vec<Vec2> = subject.to_vec();
    let n = clip.len();
    for i in 0..n {
        if poly.is_empty() {
            break;
        }
        let (c0, c1) = (clip[i], clip[(i + 1) % n]);
        let edge = c1 - c0;
        // signed area of (c0, c1, p): >= 0 on the inner (left) side
        let side = |p: Vec2| cross(edge, p - c0);
        let input = std::mem::take(&mut poly);
        let m = input.len();
        for k in 0..m {
            let cur = input[k];
            let prev = input[(k + m - 1) % m];
            let (sc, sp) = (side(cur), side(prev));
            if sc >= 0.0 {
                if sp < 0.0 {
                    poly.push(prev + (cur - prev) * (sp / (sp - sc)));
                }
                poly.push(cur);
            } else if sp >= 0.0 {
                poly.push(prev + (cur - prev) * (sp / (sp - sc)));
            }
        }
    }
    poly
}

/// The exact overlap area (m^2) of two convex counter-clockwise world polygons.
pub fn convex_overlap_area(a: &[Vec2], b: &[Vec2]) -> f64 {
    let clipped = clip_convex(a, b);
    if clipped.len() < 3 {
        return 0.0;
    }
    signed_area(&clipped).max(0.0)
}
