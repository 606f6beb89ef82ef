//! Polygon–polygon contacts by sensitivity areas (docs/physics.md §3.1).
//!
//! Reference: the UM Ballast manual, chapter 14.2, "method of sensitivity area (SA)" (its
//! Figure 14.5): two polygons are in contact when a vertex of one lies in a sensitivity area of
//! the other. The SA of edge `i` of body E is bounded by (1) the edge, (2) the parallel line at
//! depth `delta` inside E and (3) the outward corner bisectors `b_i`, `b_{i+1}` at the edge's end
//! vertices; the penetration is the distance `Delta` from the vertex to the edge line.
//!
//! ```text
//! collide(A, B):
//!   if |x_A - x_B| >= R_A + R_B: return                 // bounding circles
//!   for (V, E, delta_E) in [(A, B, delta_b), (B, A, delta_a)]:
//!     (R, t) = map from V's frame into E's frame         // once per direction
//!     for each vertex j of V:
//!       p = R rho_j + t
//!       if |p| >= R_E: next vertex                       // outside E's circle
//!       best = none, kernel = true
//!       for each edge i of E:
//!         Delta = (rho_i - p) . n_i                      // depth below the edge line
//!         if E is convex and Delta <= 0: next vertex     // outside E
//!         kernel &= Delta > 0
//!         if not 0 < Delta < min(delta_E, best.Delta): next edge
//!         if b_i x (p - rho_i) < 0: next edge            // start bisector
//!         if (p - rho_{i+1}) x b_{i+1} < 0: next edge    // end bisector
//!         best = (Delta, i)
//!       if best and (kernel or p inside E by even-odd crossing): emit (j, best)
//! ```
//!
//! # The exact inequalities
//!
//! With `p` the vertex and `d = p - rho_i`, both in the edge owner's frame, the vertex is in the
//! SA of edge `i` when the manual's four oriented distances pass these tests:
//!
//! * `Delta = -(d . n_i) > 0` (strictly below the edge line: zero depth is touching, no contact),
//! * `delta - Delta > 0` (strictly above the inner line),
//! * `sigma_0 = b_i x d >= 0` (on the edge's side of the bisector at vertex `i`, line included),
//! * `sigma_1 = (p - rho_{i+1}) x b_{i+1} >= 0` (the same at vertex `i+1`, line included).
//!
//! **(choice)** The bisector lines are closed so that the SAs of two adjacent edges cover their
//! common bisector without a gap: with strict inequalities a vertex exactly on a bisector (a corner
//! pushed diagonally into a square's corner) would be in no SA at all. A vertex may then lie in
//! several SAs (on a shared bisector, or where the SAs of non-adjacent edges overlap: short edges,
//! reflex corners, an oversized `delta`); it is counted **once per pair**, against the edge of
//! smallest `Delta`, and on equal `Delta` against the lower edge index. The choice only involves
//! the vertex and the edge owner's data, never which body is called A, so swapping A and B gives
//! the same contacts with the sides swapped, to the bit.
//!
//! **(choice)** A vertex in an SA is reported only if it is really inside the edge owner: either
//! every edge line sees it strictly inside (it lies in the polygon's kernel, which is inside any
//! simple polygon; the usual case, at no extra cost) or, only for a vertex in an SA but outside the
//! kernel, the even-odd crossing test says so (Shimrat 1962 / Franklin's `pnpoly`,
//! [`point_in_polygon`]). A convex owner is its own kernel: there the first edge line that does
//! not see the vertex strictly inside ends its tests, and the crossing test is never needed. This removes the false contacts the SA would give where a polygon is
//! thinner than `delta` (a thin wall given the particle's `delta`, narrow notches); for a vertex on
//! the owner's boundary the crossing test is unspecified.

use super::{ContactPoint, Frame, NO_FEATURE, Side};
use crate::shape::Shape;
use mbs_core::Vec2;
use mbs_core::geometry::point_in_polygon;

/// Appends the sensitivity-area contacts between polygons `a` at `pa` and `b` at `pb`.
///
/// The vertices of `a` are tested against the edges of `b` with sensitivity depth `delta_b`
/// (m), then the vertices of `b` against the edges of `a` with `delta_a`. Each contact has the
/// penetrating vertex as its point, the penetrated edge's outward normal (in the world) as its
/// normal and the distance of the vertex below that edge's line as its depth. Contacts come in
/// the order: `a`'s vertices in ascending index, then `b`'s. Both shapes must be polygons.
pub fn collide(
    a: &Shape,
    fa: &Frame,
    b: &Shape,
    fb: &Frame,
    delta_a: f64,
    delta_b: f64,
    out: &mut Vec<ContactPoint>,
) {
    // bounding circles about the frame origins (NaN poses fall out here too)
    let sep = fa.pos - fb.pos;
    let reach = a.radius + b.radius;
    if !(sep.norm_squared() < reach * reach) {
        return;
    }
    vertices_in_edges(a, fa, b, fb, delta_b, Side::A, out);
    vertices_in_edges(b, fb, a, fa, delta_a, Side::B, out);
}

/// Appends the contacts of the vertices of `v` (at `fv`, on side `side`) in the sensitivity
/// areas of the edges of `e` (at `fe`) of depth `delta` (m).
#[inline]
fn vertices_in_edges(
    v: &Shape,
    fv: &Frame,
    e: &Shape,
    fe: &Frame,
    delta: f64,
    side: Side,
    out: &mut Vec<ContactPoint>,
) {
    debug_assert!(v.vertices().len() < NO_FEATURE as usize);
    debug_assert!(e.vertices().len() < NO_FEATURE as usize);

    // map from v's frame into e's: p_e = R_e^T (R_v rho + x_v - x_e)
    let c = fv.cos * fe.cos + fv.sin * fe.sin;
    let s = fv.sin * fe.cos - fv.cos * fe.sin;
    let t = fe.local_point(fv.pos);

    let rho = e.vertices();
    let nrm = &e.normals()[..rho.len()];
    let bis = &e.bisectors()[..rho.len()];
    let ne = rho.len();
    let r2 = e.radius * e.radius;
    let convex = e.convex;

    'vertices: for (j, &q) in v.vertices().iter().enumerate() {
        let p = Vec2::new(c * q.x - s * q.y + t.x, s * q.x + c * q.y + t.y);

        // a vertex outside e's bounding circle cannot be inside e
        if !(p.norm_squared() < r2) {
            continue;
        }

        // shallowest SA that holds the vertex; the bound starts at delta
        let mut best_depth = delta;
        let mut best_edge = usize::MAX;
        let mut in_kernel = true;
        for i in 0..ne {
            let d = p - rho[i];
            let depth = -(d.x * nrm[i].x + d.y * nrm[i].y);
            // above an edge line of a convex outline: outside it, whatever the other edges say
            if convex && !(depth > 0.0) {
                continue 'vertices;
            }
            in_kernel &= depth > 0.0;

            // depth test first: strictly below the edge, strictly above the inner line,
            // and strictly shallower than the best so far (ties keep the lower edge)
            if !(depth > 0.0 && depth < best_depth) {
                continue;
            }

            // then the two bisectors, lines included
            let b0 = bis[i];
            if !(b0.x * d.y - b0.y * d.x >= 0.0) {
                continue;
            }
            let i1 = if i + 1 == ne { 0 } else { i + 1 };
            let d1 = p - rho[i1];
            let b1 = bis[i1];
            if !(d1.x * b1.y - d1.y * b1.x >= 0.0) {
                continue;
            }
            best_depth = depth;
            best_edge = i;
        }
        if best_edge == usize::MAX {
            continue;
        }

        // only a vertex really inside e counts: kernel, else even-odd crossing
        if !(in_kernel || point_in_polygon(rho, p)) {
            continue;
        }
        out.push(ContactPoint {
            vertex_side: side,
            vertex: j as u16,
            edge: best_edge as u16,
            point: fv.world_point(q),
            normal: fe.world_vector(nrm[best_edge]),
            depth: best_depth,
        });
    }
}
