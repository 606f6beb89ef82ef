//! Polygon–disk contacts by exact distance from the disk centre to the polygon boundary
//! (docs/physics.md §3.1, "Disks").
//!
//! Closest points on segments after Ericson, *Real-Time Collision Detection* (2005), §5.1.2;
//! inside/outside from the nearest feature's outward normal (for a vertex, its bisector: the 2-D
//! case of the angle-weighted pseudonormal of Bærentzen & Aanæs, IEEE TVCG 11(3), 2005).
//!
//! ```text
//! contacts(P, disk (c, r)):
//!   if |c - x_P| >= R_P + r: return                          // bounding circles
//!   c = c in P's frame
//!   for each edge i: t_i = (c - rho_i) . e_i, s_i = (c - rho_i) . n_i
//!   nearest = argmin over features of the distance           // vertex if t <= 0 or t >= l_i
//!   if c inside (nearest edge: s < 0; nearest vertex k: (c - rho_k) . b_k < 0) or on the boundary:
//!     one contact: depth = r + dist, normal = out through the nearest feature
//!   else if dist < r:
//!     for i in 0..n:
//!       vertex i if t_i <= 0 and t_{i-1} >= l_{i-1}      // beyond both neighbouring edges
//!                and (c - rho_i) . b_i >= 0 and |c - rho_i| < r
//!       edge i   if 0 < t_i < l_i and 0 < s_i < r
//!     if none (round-off on a region boundary): the nearest feature
//! ```
//!
//! # Contacts
//!
//! The disk is the penetrating side (`vertex = NO_FEATURE`), the polygon the penetrated one.
//! The normal points out of the polygon towards the disk; the point is the middle of the
//! overlap along the normal, `c - n (r - depth / 2)`.
//!
//! * **Centre outside**: one contact per boundary feature in whose outer Voronoi region the
//!   centre lies, closer than `r`: an edge (outward normal `n_i`, depth `r - s_i`, `edge = i`)
//!   or a convex vertex (normal along vertex-to-centre, depth `r - |c - rho_k|`,
//!   `edge = NO_FEATURE`). For a convex polygon these regions do not overlap, so there is
//!   exactly one contact, the nearest feature. **(choice)** For a non-convex polygon each local
//!   minimum of the distance along the boundary gives its own contact (a disk in a notch touches
//!   both flanks). Order: for `i = 0, 1, ...`, vertex `i` then edge `i`. Region boundaries are
//!   half-open (`t_i <= 0` belongs to the vertex), so a centre on one counts once.
//! * **Centre inside** (deep penetration) or exactly on the boundary: one contact from the
//!   nearest boundary feature, depth `r + dist`; the normal is the nearest edge's outward normal,
//!   or, when the nearest point is a vertex, the direction from the centre to that vertex
//!   (`edge = NO_FEATURE`; the vertex's bisector if the centre is exactly on it). Ties between
//!   equally near features go to the first one met along the edges in index order. **(choice)**
//!   A non-convex polygon also gets this single contact: a disk whose centre is inside one arm
//!   is pushed out through that arm's nearest edge only.

use super::{ContactPoint, Frame, NO_FEATURE, Side};
use crate::shape::Shape;
use mbs_core::Vec2;

/// Appends the contacts of disk `b` at `pb` penetrating polygon `a` at `pa`.
///
/// The disk is the penetrating side (`vertex_side = B`); the sensitivity depths are not used.
/// See the module documentation for the contacts produced.
pub fn collide(
    a: &Shape,
    pa: &Frame,
    b: &Shape,
    pb: &Frame,
    _delta_a: f64,
    _delta_b: f64,
    out: &mut Vec<ContactPoint>,
) {
    polygon_vs_disk(a, pa, b, pb, Side::B, out);
}

/// Appends the contacts of disk `a` at `pa` penetrating polygon `b` at `pb`.
///
/// The mirror of [`collide`]: the same contacts (bit for bit) with `vertex_side = A`.
pub fn collide_disk_polygon(
    a: &Shape,
    pa: &Frame,
    b: &Shape,
    pb: &Frame,
    _delta_a: f64,
    _delta_b: f64,
    out: &mut Vec<ContactPoint>,
) {
    polygon_vs_disk(b, pb, a, pa, Side::A, out);
}

/// The nearest feature of the polygon boundary.
#[derive(Clone, Copy)]
enum Feature {
    Vertex(usize),
    Edge(usize),
}

/// The boundary feature of `poly` nearest to the point `c` (polygon frame); the first
/// strictly nearer one wins. None when no distance is finite.
#[inline]
fn nearest_feature(poly: &Shape, c: Vec2) -> Option<Feature> {
    let rho = poly.vertices();
    let nv = rho.len();
    let nrm = &poly.normals()[..nv];
    let next = |i: usize| if i + 1 == nv { 0 } else { i + 1 };
    let mut best_d2 = f64::INFINITY;
    let mut nearest = Feature::Edge(0);
    for i in 0..nv {
        let d = c - rho[i];
        let t = d.dot(&poly.edge_dir(i));
        let (d2, f) = if t <= 0.0 {
            (d.norm_squared(), Feature::Vertex(i))
        } else if t >= poly.edge_length(i) {
            let k = next(i);
            ((c - rho[k]).norm_squared(), Feature::Vertex(k))
        } else {
            let s = d.dot(&nrm[i]);
            (s * s, Feature::Edge(i))
        };
        if d2 < best_d2 {
            best_d2 = d2;
            nearest = f;
        }
    }
    best_d2.is_finite().then_some(nearest)
}

/// The signed distance (m; negative inside) of the point `c` (polygon frame) from the
/// boundary of `poly` at its `nearest` feature, the outward direction there, and the edge
/// ([`NO_FEATURE`] at a vertex).
#[inline]
fn signed_distance(poly: &Shape, c: Vec2, nearest: Feature) -> (f64, Vec2, u16) {
    let rho = poly.vertices();
    let nv = rho.len();
    let (nrm, bis) = (&poly.normals()[..nv], &poly.bisectors()[..nv]);
    match nearest {
        Feature::Edge(i) => ((c - rho[i]).dot(&nrm[i]), nrm[i], i as u16),
        Feature::Vertex(k) => {
            let d = c - rho[k];
            let dist = d.norm();
            if dist > 0.0 {
                let outside = d.dot(&bis[k]) >= 0.0;
                if outside {
                    (dist, d / dist, NO_FEATURE)
                } else {
                    (-dist, -d / dist, NO_FEATURE)
                }
            } else {
                (0.0, bis[k], NO_FEATURE)
            }
        }
    }
}

/// Appends the contacts of `disk` at `pd` (on side `disk_side`) penetrating `poly` at `pp`.
fn polygon_vs_disk(
    poly: &Shape,
    pp: &Frame,
    disk: &Shape,
    pd: &Frame,
    disk_side: Side,
    out: &mut Vec<ContactPoint>,
) {
    debug_assert!(poly.vertices().len() < NO_FEATURE as usize);
    let r = disk.radius;
    let centre = pd.pos;

    // bounding circles
    let sep = centre - pp.pos;
    let reach = poly.radius + r;
    if !(sep.norm_squared() < reach * reach) {
        return;
    }

    // the centre in the polygon's frame
    let fp = pp;
    let c = fp.local_point(centre);
    let rho = poly.vertices();
    let nv = rho.len();
    let (nrm, bis) = (&poly.normals()[..nv], &poly.bisectors()[..nv]);

    // signed distance and outward direction at the nearest feature
    let Some(nearest) = nearest_feature(poly, c) else {
        return;
    };
    let (signed, out_dir, edge) = signed_distance(poly, c, nearest);

    let mut push = |n_local: Vec2, depth: f64, edge: u16| {
        let normal = fp.world_vector(n_local);
        out.push(ContactPoint {
            vertex_side: disk_side,
            vertex: NO_FEATURE,
            edge,
            point: centre - normal * (r - 0.5 * depth),
            normal,
            depth,
        });
    };

    // centre inside or on the boundary: one deep contact through the nearest feature
    if signed <= 0.0 {
        push(out_dir, r - signed, edge);
        return;
    }
    if !(signed < r) {
        return;
    }

    // centre outside: every outer Voronoi region that holds it, closer than r
    let mut emitted = 0usize;
    let last = nv - 1;
    let mut t_prev = (c - rho[last]).dot(&poly.edge_dir(last));
    let mut l_prev = poly.edge_length(last);
    for i in 0..nv {
        let d = c - rho[i];
        let t = d.dot(&poly.edge_dir(i));
        let l = poly.edge_length(i);

        // vertex i: beyond the end of edge i-1 and before the start of edge i, outside
        if t <= 0.0 && t_prev >= l_prev && d.dot(&bis[i]) >= 0.0 {
            let dist = d.norm();
            if dist > 0.0 && dist < r {
                push(d / dist, r - dist, NO_FEATURE);
                emitted += 1;
            }
        }

        // edge i: over the edge's interior, on its outer side
        if t > 0.0 && t < l {
            let s = d.dot(&nrm[i]);
            if s > 0.0 && s < r {
                push(nrm[i], r - s, i as u16);
                emitted += 1;
            }
        }
        t_prev = t;
        l_prev = l;
    }

    // round-off on a region boundary can leave the nearest feature in no region: keep it
    if emitted == 0 {
        push(out_dir, r - signed, edge);
    }
}
