//! Property tests of the narrow phase against the exact oracle (`narrow::oracle`).
//!
//! Random convex polygons (5-8 vertices on an ellipse) and random simple star polygons, 1 cm to
//! 20 cm across, are placed with random poses so that they overlap slightly: the first body is
//! moved along a random direction to the touching distance (bisection on the oracle's overlap
//! test) and then pushed in by a random fraction of the smaller sensitivity depth. Tolerances
//! are relative to the size of the penetrated polygon.

use mbs_ballast::Shape;
use mbs_ballast::narrow::oracle::{
    self, VertexPenetration, depth_below_edge_line, distance_to_boundary, edge_normal,
    placed_vertices, polygons_overlap,
};
use mbs_ballast::narrow::{ContactPoint, NO_FEATURE, Side, collide};
use mbs_core::geometry::point_in_polygon;
use mbs_core::{Pose2, Vec2};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError};
use std::f64::consts::TAU;

/// Relative size of every length tolerance.
const REL: f64 = 1e-9;
/// Tolerance on unit normals.
const NORMAL_TOL: f64 = 1e-12;

/// How to build one random polygon.
#[derive(Clone, Debug)]
struct PolyParams {
    /// Star polygon (2 `points` vertices) instead of convex (`points` vertices on an ellipse).
    star: bool,
    points: usize,
    /// Width across (m).
    size: f64,
    /// Ratio of the ellipse's axes (convex polygons).
    aspect: f64,
    /// Angular jitter per vertex, as a fraction of the spacing.
    jitter: Vec<f64>,
    /// Radius factors per vertex (star polygons).
    radii: Vec<f64>,
}

/// The random polygon, in its centroid frame, with the default depth ratio 0.2.
fn build(p: &PolyParams) -> Shape {
    let half = 0.5 * p.size;
    let v: Vec<Vec2> = if p.star {
        let n = 2 * p.points;
        (0..n)
            .map(|k| {
                let th = TAU * (k as f64 + 0.3 * p.jitter[k]) / n as f64;
                let r = if k % 2 == 0 {
                    0.75 + 0.25 * p.radii[k]
                } else {
                    0.35 + 0.35 * p.radii[k]
                };
                Vec2::new(half * r * th.cos(), half * r * th.sin())
            })
            .collect()
    } else {
        let n = p.points;
        (0..n)
            .map(|k| {
                let th = TAU * (k as f64 + 0.35 * p.jitter[k]) / n as f64;
                Vec2::new(half * th.cos(), half * p.aspect * th.sin())
            })
            .collect()
    };
    Shape::polygon(v, 0.2).expect("generated polygon is simple and counter-clockwise")
}

fn poly_params(star: bool) -> impl Strategy<Value = PolyParams> {
    let points = if star { 3usize..=5 } else { 5usize..=8 };
    (
        points,
        0.01f64..0.2,
        0.5f64..1.0,
        prop::collection::vec(-1.0f64..1.0, 10),
        prop::collection::vec(0.0f64..1.0, 10),
    )
        .prop_map(move |(points, size, aspect, jitter, radii)| PolyParams {
            star,
            points,
            size,
            aspect,
            jitter,
            radii,
        })
}

fn any_poly_params() -> impl Strategy<Value = PolyParams> {
    prop_oneof![poly_params(false), poly_params(true)]
}

/// How to place the pair.
#[derive(Clone, Debug)]
struct Placement {
    angle_a: f64,
    angle_b: f64,
    /// Direction from B to A (rad).
    dir: f64,
    /// Push past touching, as a fraction of the smaller sensitivity depth.
    push: f64,
    /// Position of B in the world (m).
    offset: (f64, f64),
}

fn placement() -> impl Strategy<Value = Placement> {
    (
        0.0..TAU,
        0.0..TAU,
        0.0..TAU,
        0.02f64..1.3,
        (-0.1f64..0.1, -0.1f64..0.1),
    )
        .prop_map(|(angle_a, angle_b, dir, push, offset)| Placement {
            angle_a,
            angle_b,
            dir,
            push,
            offset,
        })
}

/// Poses for `a` and `b` overlapping slightly, or `None` if the frame origins do not overlap.
fn place(a: &Shape, b: &Shape, pl: &Placement) -> Option<(Pose2, Pose2)> {
    let u = Vec2::new(pl.dir.cos(), pl.dir.sin());
    let wb = placed_vertices(b, &Pose2::new(Vec2::zeros(), pl.angle_b));
    let overlap = |s: f64| {
        let wa = placed_vertices(a, &Pose2::new(u * s, pl.angle_a));
        polygons_overlap(&wa, &wb)
    };
    let (mut lo, mut hi) = (0.0, a.radius + b.radius);
    if !overlap(lo) || overlap(hi) {
        return None;
    }
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if overlap(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s = hi - pl.push * a.delta.min(b.delta);
    let ob = Vec2::new(pl.offset.0, pl.offset.1);
    Some((
        Pose2::new(ob + u * s, pl.angle_a),
        Pose2::new(ob, pl.angle_b),
    ))
}

/// The pair's contacts with each shape's own sensitivity depth.
fn contacts(a: &Shape, pa: &Pose2, b: &Shape, pb: &Pose2) -> Vec<ContactPoint> {
    contacts_scaled(a, pa, b, pb, 1.0)
}

/// The pair's contacts with each shape's sensitivity depth times `factor`.
fn contacts_scaled(a: &Shape, pa: &Pose2, b: &Shape, pb: &Pose2, factor: f64) -> Vec<ContactPoint> {
    let mut out = Vec::new();
    collide(a, pa, b, pb, factor * a.delta, factor * b.delta, &mut out);
    out
}

/// True when the oracle's penetration is one the SA method must find exactly: depth inside
/// `(0, delta)`, foot inside the edge, and no other edge line that sees the vertex inside
/// within `depth + tol` (which excludes ties with the second-nearest edge, the bisector
/// boundaries, and the zones beyond reflex corners where an edge line is nearer than any edge).
fn unambiguous(pen: &VertexPenetration, edge_owner: &[Vec2], delta: f64, tol: f64) -> bool {
    let n = edge_owner.len();
    let l = (edge_owner[(pen.edge + 1) % n] - edge_owner[pen.edge]).norm();
    if !(pen.depth > tol && pen.depth < delta - tol) {
        return false;
    }
    if !(pen.parameter * l > tol && (1.0 - pen.parameter) * l > tol) {
        return false;
    }
    if !(pen.second_depth - pen.depth > tol) {
        return false;
    }
    (0..n).filter(|&k| k != pen.edge).all(|k| {
        let lambda = depth_below_edge_line(edge_owner, k, pen.point);
        !(lambda > -tol && lambda < pen.depth + tol)
    })
}

/// Every unambiguous oracle penetration is reported with the same edge, normal, depth and
/// point; returns how many were checked.
fn check_finds_oracle_penetrations(
    a: &Shape,
    pa: &Pose2,
    b: &Shape,
    pb: &Pose2,
) -> Result<usize, TestCaseError> {
    let got = contacts(a, pa, b, pb);
    let (wa, wb) = (placed_vertices(a, pa), placed_vertices(b, pb));
    let mut checked = 0;
    for pen in oracle::vertex_penetrations(&wa, &wb) {
        let (owner, shape) = match pen.vertex_side {
            Side::A => (&wb, b),
            Side::B => (&wa, a),
        };
        let tol = REL * shape.radius;
        if !unambiguous(&pen, owner, shape.delta, tol) {
            continue;
        }
        checked += 1;
        let c = got
            .iter()
            .find(|c| c.vertex_side == pen.vertex_side && c.vertex as usize == pen.vertex);
        let Some(c) = c else {
            return Err(TestCaseError::fail(format!(
                "missed penetration {pen:?}; got {got:?}"
            )));
        };
        prop_assert_eq!(c.edge as usize, pen.edge, "edge of {:?}", pen);
        prop_assert!(
            (c.normal - pen.normal).norm() <= NORMAL_TOL,
            "normal {:?}",
            c
        );
        prop_assert!(
            (c.depth - pen.depth).abs() <= tol,
            "depth {:?} vs {:?}",
            c,
            pen
        );
        prop_assert!((c.point - pen.point).norm() <= tol, "point {:?}", c);
    }
    Ok(checked)
}

/// Every reported contact is a vertex inside the other polygon (unless within `tol` of its
/// boundary), with `0 < depth < delta` equal to its depth below the reported edge's line, that
/// edge's outward normal, and the vertex as its point.
fn check_reports_only_inside_vertices(
    a: &Shape,
    pa: &Pose2,
    b: &Shape,
    pb: &Pose2,
    factor: f64,
) -> Result<(), TestCaseError> {
    let (wa, wb) = (placed_vertices(a, pa), placed_vertices(b, pb));
    for c in contacts_scaled(a, pa, b, pb, factor) {
        let (own, other, other_shape) = match c.vertex_side {
            Side::A => (&wa, &wb, b),
            Side::B => (&wb, &wa, a),
        };
        let tol = REL * other_shape.radius;
        let p = own[c.vertex as usize];
        let near = distance_to_boundary(other, p);
        prop_assert!(
            point_in_polygon(other, p) || near.distance <= tol,
            "vertex outside the other polygon: {:?}",
            c
        );
        prop_assert!(
            c.depth > 0.0 && c.depth < factor * other_shape.delta,
            "{:?}",
            c
        );
        let line = depth_below_edge_line(other, c.edge as usize, p);
        prop_assert!((c.depth - line).abs() <= tol, "{:?} vs line {}", c, line);
        prop_assert!((c.normal - edge_normal(other, c.edge as usize)).norm() <= NORMAL_TOL);
        prop_assert!((c.point - p).norm() <= tol);
    }
    Ok(())
}

fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    }
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn sa_finds_every_unambiguous_oracle_penetration_of_convex_polygons(
        pa in poly_params(false), pb in poly_params(false), pl in placement(),
    ) {
        let (a, b) = (build(&pa), build(&pb));
        if let Some((posa, posb)) = place(&a, &b, &pl) {
            check_finds_oracle_penetrations(&a, &posa, &b, &posb)?;
        }
    }

    #[test]
    fn sa_finds_every_unambiguous_oracle_penetration_of_star_polygons(
        pa in poly_params(true), pb in any_poly_params(), pl in placement(),
    ) {
        let (a, b) = (build(&pa), build(&pb));
        if let Some((posa, posb)) = place(&a, &b, &pl) {
            check_finds_oracle_penetrations(&a, &posa, &b, &posb)?;
        }
    }

    #[test]
    fn every_reported_vertex_lies_inside_the_other_polygon(
        pa in any_poly_params(), pb in any_poly_params(), pl in placement(),
    ) {
        let (a, b) = (build(&pa), build(&pb));
        if let Some((posa, posb)) = place(&a, &b, &pl) {
            check_reports_only_inside_vertices(&a, &posa, &b, &posb, 1.0)?;
        }
    }

    #[test]
    fn every_reported_vertex_lies_inside_the_other_polygon_even_with_an_oversized_delta(
        pa in any_poly_params(), pb in any_poly_params(), pl in placement(),
        factor in 1.0f64..20.0,
    ) {
        // a caller may pass a depth relative to the other body: up to 20 times the shape's
        // own, the SA then reaches outside thin parts of the polygon, and such vertices
        // must still be dropped
        let (a, b) = (build(&pa), build(&pb));
        let pl = Placement { push: pl.push * factor, ..pl };
        if let Some((posa, posb)) = place(&a, &b, &pl) {
            check_reports_only_inside_vertices(&a, &posa, &b, &posb, factor)?;
        }
    }

    #[test]
    fn swapping_the_polygons_gives_the_mirror_contacts_bit_for_bit(
        pa in any_poly_params(), pb in any_poly_params(), pl in placement(),
    ) {
        let (a, b) = (build(&pa), build(&pb));
        if let Some((posa, posb)) = place(&a, &b, &pl) {
            let ab = contacts(&a, &posa, &b, &posb);
            let ba = contacts(&b, &posb, &a, &posa);
            // a's vertices come first in ab and last in ba
            let flip = |c: &ContactPoint| ContactPoint { vertex_side: c.vertex_side.other(), ..*c };
            let mut expect: Vec<ContactPoint> =
                ab.iter().filter(|c| c.vertex_side == Side::B).map(flip).collect();
            expect.extend(ab.iter().filter(|c| c.vertex_side == Side::A).map(flip));
            prop_assert_eq!(ba, expect);
        }
    }

    #[test]
    fn contacts_come_a_first_then_b_in_ascending_vertex_order_once_each(
        pa in any_poly_params(), pb in any_poly_params(), pl in placement(),
    ) {
        let (a, b) = (build(&pa), build(&pb));
        if let Some((posa, posb)) = place(&a, &b, &pl) {
            let got = contacts(&a, &posa, &b, &posb);
            let key = |c: &ContactPoint| (c.vertex_side == Side::B, c.vertex);
            for w in got.windows(2) {
                prop_assert!(key(&w[0]) < key(&w[1]), "order {:?}", got);
            }
        }
    }
}

/// A disk of radius `r` (m) or a random polygon.
#[derive(Clone, Debug)]
enum Body {
    Disk(f64),
    Poly(PolyParams),
}

fn body() -> impl Strategy<Value = Body> {
    prop_oneof![
        (0.005f64..0.1).prop_map(Body::Disk),
        any_poly_params().prop_map(Body::Poly),
    ]
}

fn build_body(b: &Body) -> Shape {
    match b {
        Body::Disk(r) => Shape::disk(*r, 0.2),
        Body::Poly(p) => build(p),
    }
}

/// The force direction a contact exerts on body A (`normal` acts on the vertex side).
fn push_on_a(c: &ContactPoint) -> Vec2 {
    match c.vertex_side {
        Side::A => c.normal,
        Side::B => -c.normal,
    }
}

proptest! {
    #![proptest_config(config(384))]

    #[test]
    fn swapping_any_pair_kind_keeps_points_depths_and_the_push_on_each_body(
        ka in body(), kb in body(), angle_a in 0.0..TAU, angle_b in 0.0..TAU,
        dir in 0.0..TAU, reach in 0.0f64..1.0,
    ) {
        // coincident disk centres are the one documented non-mirrored case
        prop_assume!(reach > 1e-6);
        let (a, b) = (build_body(&ka), build_body(&kb));
        let u = Vec2::new(dir.cos(), dir.sin());
        let pa = Pose2::new(u * (reach * (a.radius + b.radius)), angle_a);
        let pb = Pose2::new(Vec2::zeros(), angle_b);
        let ab = contacts(&a, &pa, &b, &pb);
        let ba = contacts(&b, &pb, &a, &pa);
        prop_assert_eq!(ab.len(), ba.len());
        for c in &ab {
            // the mirror contact has the same feature, point and depth (for polygons the
            // other side owns it; a disk pair keeps side A and flips the normal)
            let m = ba.iter().find(|m| {
                m.vertex == c.vertex && m.edge == c.edge && m.point == c.point
                    && m.depth == c.depth
            });
            let Some(m) = m else {
                return Err(TestCaseError::fail(format!("no mirror of {c:?} in {ba:?}")));
            };
            // the push on the body called a in the first call, which is b in the second
            prop_assert_eq!(push_on_a(c), -push_on_a(m));
        }
    }

    #[test]
    fn polygon_disk_matches_the_exact_distance_for_convex_polygons(
        pp in poly_params(false), radius in 0.2f64..1.0, angle in 0.0..TAU,
        dir in 0.0..TAU, reach in 0.0f64..1.0,
    ) {
        let poly = build(&pp);
        let r = radius * poly.radius;
        let disk = Shape::disk(r, 0.2);
        let u = Vec2::new(dir.cos(), dir.sin());
        let centre = u * (reach * (poly.radius + r));
        let ppose = Pose2::new(Vec2::new(0.03, -0.02), angle);
        let dpose = Pose2::new(ppose.pos + centre, 0.0);
        let got = contacts(&poly, &ppose, &disk, &dpose);

        // oracle: distance to the boundary, inside by crossing
        let w = placed_vertices(&poly, &ppose);
        let c = dpose.pos;
        let near = distance_to_boundary(&w, c);
        let inside = point_in_polygon(&w, c);
        let tol = REL * poly.radius;
        let ambiguous = near.distance < 1e-6 * poly.radius
            || (near.distance - r).abs() < tol
            || (inside && near.second_distance - near.distance < tol);
        prop_assume!(!ambiguous);
        let (depth, normal) = if inside {
            (r + near.distance, (near.foot - c) / near.distance)
        } else {
            (r - near.distance, (c - near.foot) / near.distance)
        };
        if depth <= 0.0 {
            prop_assert!(got.is_empty(), "{:?}", got);
            return Ok(());
        }
        prop_assert_eq!(got.len(), 1, "{:?}", got);
        let k = got[0];
        prop_assert_eq!(k.vertex_side, Side::B);
        prop_assert_eq!(k.vertex, NO_FEATURE);
        prop_assert!((k.depth - depth).abs() <= tol, "{:?} vs {}", k, depth);
        let ntol = 1e-12 + 1e-13 * poly.radius / near.distance;
        prop_assert!((k.normal - normal).norm() <= ntol, "{:?} vs {:?}", k, normal);
        prop_assert!((k.point - (c - normal * (r - 0.5 * depth))).norm() <= tol);
        let interior = near.parameter > 1e-6 && near.parameter < 1.0 - 1e-6;
        if interior {
            prop_assert_eq!(k.edge as usize, near.edge);
        } else if near.parameter == 0.0 || near.parameter == 1.0 {
            prop_assert_eq!(k.edge, NO_FEATURE);
        }
    }
}

/// A tiny deterministic generator for the coverage check below.
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn params(&mut self, star: bool) -> PolyParams {
        let points = if star {
            3 + (self.unit() * 3.0) as usize
        } else {
            5 + (self.unit() * 4.0) as usize
        };
        PolyParams {
            star,
            points,
            size: self.range(0.01, 0.2),
            aspect: self.range(0.5, 1.0),
            jitter: (0..10).map(|_| self.range(-1.0, 1.0)).collect(),
            radii: (0..10).map(|_| self.unit()).collect(),
        }
    }
}

#[test]
fn the_generators_give_many_unambiguous_penetrations_to_check() {
    // a property that never meets a checkable penetration would pass vacuously
    let mut rng = Lcg(7);
    for star in [false, true] {
        let (mut cases, mut with_checks, mut total) = (0, 0, 0);
        for _ in 0..200 {
            let (a, b) = (build(&rng.params(star)), build(&rng.params(star)));
            let pl = Placement {
                angle_a: rng.range(0.0, TAU),
                angle_b: rng.range(0.0, TAU),
                dir: rng.range(0.0, TAU),
                push: rng.range(0.02, 1.3),
                offset: (rng.range(-0.1, 0.1), rng.range(-0.1, 0.1)),
            };
            let Some((pa, pb)) = place(&a, &b, &pl) else {
                continue;
            };
            cases += 1;
            let n = check_finds_oracle_penetrations(&a, &pa, &b, &pb).unwrap();
            total += n;
            with_checks += usize::from(n > 0);
        }
        eprintln!("star {star}: {cases} placements, {with_checks} with checks, {total} checked");
        assert!(cases >= 150, "star {star}: only {cases} placements");
        assert!(
            with_checks * 2 >= cases,
            "star {star}: {with_checks} of {cases} cases had a checkable penetration ({total})"
        );
    }
}
