//! Narrow phase: closed forms, the regressions of docs/physics.md §8.8, boundary rules, output
//! order and dispatch. Each test pins one claim; lengths are compared relative to the size of
//! the shapes involved.

use approx::assert_relative_eq;
use mbs_ballast::Shape;
use mbs_ballast::narrow::oracle::{depth_below_edge_line, placed_vertices};
use mbs_ballast::narrow::{
    COLLIDE_TABLE, CollideFn, ContactPoint, Frame, NO_FEATURE, Side, collide, disk_disk,
    polygon_disk, polygon_polygon,
};
use mbs_core::math::rotate;
use mbs_core::{Pose2, Vec2};
use std::f64::consts::{FRAC_1_SQRT_2, PI, TAU};

/// A polygon with its vertices kept exactly as given (frame = the coordinates below).
fn poly(v: &[(f64, f64)], ratio: f64) -> Shape {
    Shape::polygon_in_frame(v.iter().map(|&(x, y)| Vec2::new(x, y)).collect(), ratio).unwrap()
}

/// An axis-aligned rectangle `[-hw, hw] x [-hh, hh]`; edges 0 bottom, 1 right, 2 top, 3 left.
fn rect(hw: f64, hh: f64, ratio: f64) -> Shape {
    poly(&[(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)], ratio)
}

/// The unit square (inscribed radius 0.5, sensitivity depth 0.1).
fn unit_square() -> Shape {
    rect(0.5, 0.5, 0.2)
}

/// A thin triangle with its tip at the frame origin, pointing down (-w).
fn tip_down(width: f64, height: f64) -> Shape {
    poly(
        &[(0.0, 0.0), (0.5 * width, height), (-0.5 * width, height)],
        0.2,
    )
}

/// A regular polygon of `n` vertices and circumradius `r`, vertex 0 at angle `phase`.
fn regular(n: usize, r: f64, phase: f64) -> Shape {
    let v = (0..n)
        .map(|k| {
            let th = phase + TAU * k as f64 / n as f64;
            Vec2::new(r * th.cos(), r * th.sin())
        })
        .collect();
    Shape::polygon(v, 0.2).unwrap()
}

fn at(x: f64, y: f64) -> Pose2 {
    Pose2::new(Vec2::new(x, y), 0.0)
}

/// Contacts with each shape's own sensitivity depth.
fn run(a: &Shape, pa: &Pose2, b: &Shape, pb: &Pose2) -> Vec<ContactPoint> {
    let mut out = Vec::new();
    collide(a, pa, b, pb, a.delta, b.delta, &mut out);
    out
}

/// Contacts with explicit sensitivity depths.
fn run_with(
    a: &Shape,
    pa: &Pose2,
    b: &Shape,
    pb: &Pose2,
    delta_a: f64,
    delta_b: f64,
) -> Vec<ContactPoint> {
    let mut out = Vec::new();
    collide(a, pa, b, pb, delta_a, delta_b, &mut out);
    out
}

/// The contact of vertex `vertex` of side `side`, which must exist.
fn of_vertex(contacts: &[ContactPoint], side: Side, vertex: u16) -> ContactPoint {
    *contacts
        .iter()
        .find(|c| c.vertex_side == side && c.vertex == vertex)
        .unwrap_or_else(|| panic!("no contact of {side:?} vertex {vertex} in {contacts:?}"))
}

// ---------------------------------------------------------------------------------------------
// regressions of docs/physics.md §8.8

#[test]
fn deep_penetration_near_delta_chooses_the_penetrated_edge_not_the_opposite_one() {
    // a tip at 0.95 delta below the top of a 4 x 1 slab (delta = 0.1)
    let slab = rect(2.0, 0.5, 0.2);
    let tip = tip_down(0.2, 0.3);
    let depth = 0.95 * slab.delta;
    let got = run(&tip, &at(0.3, 0.5 - depth), &slab, &Pose2::IDENTITY);
    assert_eq!(got.len(), 1, "{got:?}");
    let c = got[0];
    assert_eq!((c.vertex_side, c.vertex, c.edge), (Side::A, 0, 2));
    assert_eq!(c.normal, Vec2::new(0.0, 1.0));
    assert_relative_eq!(c.depth, depth, max_relative = 1e-12);
    assert_relative_eq!(c.point, Vec2::new(0.3, 0.5 - depth), epsilon = 1e-12);
}

#[test]
fn overlapping_sas_of_opposite_faces_give_the_nearer_face() {
    // delta 0.9 > half the slab's thickness: the top and bottom SAs overlap
    let slab = rect(2.0, 0.5, 0.2);
    let tip = tip_down(0.2, 0.3);
    let near_top = run_with(&tip, &at(0.3, 0.2), &slab, &Pose2::IDENTITY, tip.delta, 0.9);
    let c = of_vertex(&near_top, Side::A, 0);
    assert_eq!(c.edge, 2);
    assert_eq!(c.normal, Vec2::new(0.0, 1.0));
    assert_relative_eq!(c.depth, 0.3, max_relative = 1e-12);

    let near_bottom = run_with(
        &tip,
        &at(0.3, -0.2),
        &slab,
        &Pose2::IDENTITY,
        tip.delta,
        0.9,
    );
    let c = of_vertex(&near_bottom, Side::A, 0);
    assert_eq!(c.edge, 0);
    assert_eq!(c.normal, Vec2::new(0.0, -1.0));
    assert_relative_eq!(c.depth, 0.3, max_relative = 1e-12);
}

#[test]
fn identical_squares_face_to_face_give_one_contact_per_penetrating_vertex_symmetrically() {
    // faces parallel, A half a side to the right and 1/16 into B
    let sq = unit_square();
    let (pa, pb) = (at(0.5, 0.9375), Pose2::IDENTITY);
    let got = run(&sq, &pa, &sq, &pb);
    let expect = vec![
        ContactPoint {
            vertex_side: Side::A,
            vertex: 0,
            edge: 2,
            point: Vec2::new(0.0, 0.4375),
            normal: Vec2::new(0.0, 1.0),
            depth: 0.0625,
        },
        ContactPoint {
            vertex_side: Side::B,
            vertex: 2,
            edge: 0,
            point: Vec2::new(0.5, 0.5),
            normal: Vec2::new(0.0, -1.0),
            depth: 0.0625,
        },
    ];
    assert_eq!(got, expect);

    // swapped: the same two contacts, sides swapped, b's vertex first
    let swapped = run(&sq, &pb, &sq, &pa);
    let mirror: Vec<ContactPoint> = [expect[1], expect[0]]
        .iter()
        .map(|c| ContactPoint {
            vertex_side: c.vertex_side.other(),
            ..*c
        })
        .collect();
    assert_eq!(swapped, mirror);
}

#[test]
fn coextensive_squares_have_their_corners_on_side_lines_so_no_vertex_penetrates() {
    // a known limit of vertex methods, pinned so it stays documented: each corner lies exactly
    // on the other square's side line (depth 0 there, outside the top face's SA), so a perfectly
    // aligned stack of equal squares gets no vertex contact; corner cuts avoid it
    let sq = unit_square();
    let got = run(&sq, &at(0.0, 0.9375), &sq, &Pose2::IDENTITY);
    assert!(got.is_empty(), "{got:?}");

    // a lateral offset below the overlap makes the side faces the nearest ones
    let got = run(&sq, &at(0.03125, 0.9375), &sq, &Pose2::IDENTITY);
    assert_eq!(got.len(), 2, "{got:?}");
    assert!(got.iter().all(|c| c.normal.y == 0.0), "{got:?}");
    assert!(got.iter().all(|c| c.depth == 0.03125), "{got:?}");
}

#[test]
fn vertex_on_a_shared_bisector_is_counted_once_against_the_lower_edge() {
    let sq = unit_square();
    let t = 0.03125;

    // at the top-left corner (vertex 3): equal depths below the top (2) and left (3) edges
    let x = Vec2::new(-0.5 + t, 0.5 - t);
    let from_above = poly(
        &[(x.x, x.y), (x.x + 0.1, x.y + 0.3), (x.x - 0.1, x.y + 0.3)],
        0.2,
    );
    let got = run(&from_above, &Pose2::IDENTITY, &sq, &Pose2::IDENTITY);
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(
        (got[0].vertex_side, got[0].vertex, got[0].edge),
        (Side::A, 0, 2)
    );
    assert_eq!(got[0].depth, t);

    // at the bottom-left corner (vertex 0), across the wrap from edge 3 to edge 0
    let x = Vec2::new(-0.5 + t, -0.5 + t);
    let from_below = poly(
        &[(x.x, x.y), (x.x - 0.1, x.y - 0.3), (x.x + 0.1, x.y - 0.3)],
        0.2,
    );
    let got = run(&from_below, &Pose2::IDENTITY, &sq, &Pose2::IDENTITY);
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!((got[0].vertex, got[0].edge), (0, 0));
    assert_eq!(got[0].normal, Vec2::new(0.0, -1.0));

    // the tie does not depend on which body is called a
    let swapped = run(&sq, &Pose2::IDENTITY, &from_below, &Pose2::IDENTITY);
    assert_eq!(swapped.len(), 1);
    assert_eq!((swapped[0].vertex_side, swapped[0].edge), (Side::B, 0));
}

#[test]
fn vertex_on_the_inner_bisector_of_a_reflex_corner_is_counted_once() {
    // an L whose reflex corner (vertex 3) is at the origin, the notch at x > 0, y > 0
    let l_shape = poly(
        &[
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 0.0),
            (0.0, 0.0),
            (0.0, 1.0),
            (-1.0, 1.0),
        ],
        0.2,
    );
    // a tip coming out of the notch to (-t, -t): in the SAs of edges 2 and 3, equal depths
    let t = 0.0625;
    let wedge = poly(&[(-t, -t), (0.6, 0.3), (0.3, 0.6)], 0.2);
    let got = run_with(
        &wedge,
        &Pose2::IDENTITY,
        &l_shape,
        &Pose2::IDENTITY,
        0.1,
        0.2,
    );
    let mine: Vec<_> = got.iter().filter(|c| c.vertex_side == Side::A).collect();
    assert_eq!(mine.len(), 1, "{got:?}");
    assert_eq!((mine[0].vertex, mine[0].edge), (0, 2));
    assert_eq!(mine[0].depth, t);
    assert_eq!(mine[0].normal, Vec2::new(0.0, 1.0));
}

#[test]
fn thin_wall_gives_the_normal_of_the_face_it_is_pressed_into() {
    // a 2 m x 1 cm wall: its own delta is 0.2 x 5 mm, so the faces' SAs cannot overlap
    let wall = rect(1.0, 0.005, 0.2);
    assert_relative_eq!(wall.delta, 0.001, max_relative = 1e-12);
    let pentagon = regular(5, 0.05, -0.5 * PI);
    let low = pentagon
        .vertices()
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.y.total_cmp(&b.1.y))
        .unwrap();
    let (k, v) = (low.0 as u16, *low.1);
    let depth = 0.0006;

    // pressed into the top face
    let pp = at(0.1 - v.x, 0.005 - depth - v.y);
    let got = run(&pentagon, &pp, &wall, &Pose2::IDENTITY);
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!((got[0].vertex, got[0].edge), (k, 2));
    assert_eq!(got[0].normal, Vec2::new(0.0, 1.0));
    assert_relative_eq!(got[0].depth, depth, max_relative = 1e-9);

    // the same particle turned upside down, pressed into the bottom face
    let pp = Pose2::new(Vec2::new(0.1 + v.x, -0.005 + depth + v.y), PI);
    let got = run(&pentagon, &pp, &wall, &Pose2::IDENTITY);
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!((got[0].vertex, got[0].edge), (k, 0));
    assert_eq!(got[0].normal, Vec2::new(0.0, -1.0));
    assert_relative_eq!(got[0].depth, depth, max_relative = 1e-9);
}

#[test]
fn thin_wall_given_a_delta_beyond_half_its_thickness_still_gives_the_near_face() {
    // the caller passes 8 mm for a 1 cm wall: both faces' SAs hold the vertex
    let wall = rect(1.0, 0.005, 0.2);
    let tip = tip_down(0.02, 0.05);
    let got = run_with(
        &tip,
        &at(0.2, 0.002),
        &wall,
        &Pose2::IDENTITY,
        tip.delta,
        0.008,
    );
    let c = of_vertex(&got, Side::A, 0);
    assert_eq!(c.edge, 2);
    assert_eq!(c.normal, Vec2::new(0.0, 1.0));
    assert_relative_eq!(c.depth, 0.003, max_relative = 1e-12);
}

#[test]
fn vertex_just_below_a_thin_wall_is_not_pulled_back_through_it() {
    // an SA of the top face 3 cm deep reaches 2 cm below a 1 cm wall; the vertex 4 mm under the
    // wall is outside it and must not get the top face's upward normal
    let wall = rect(1.0, 0.005, 0.2);
    let tip = tip_down(0.02, 0.05);
    let got = run_with(
        &tip,
        &at(0.2, -0.009),
        &wall,
        &Pose2::IDENTITY,
        tip.delta,
        0.03,
    );
    assert!(got.is_empty(), "{got:?}");
}

#[test]
fn small_particle_vertex_penetrating_a_large_particle_is_found() {
    // a 1 cm triangle into the right face (edge 1) of a 20 cm square turned by 0.4 rad
    let big = rect(0.1, 0.1, 0.2);
    let small = tip_down(0.01, 0.01);
    let pb = Pose2::new(Vec2::new(0.2, -0.1), 0.4);
    let n = rotate(Vec2::new(1.0, 0.0), 0.4);
    let depth = 0.0004;
    let tip = pb.transform_point(Vec2::new(0.1, 0.03)) - n * depth;
    // the triangle points down in its frame; turn it to point along -n
    let pa = Pose2::new(tip, 0.4 - 0.5 * PI);
    let got = run(&small, &pa, &big, &pb);
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(
        (got[0].vertex_side, got[0].vertex, got[0].edge),
        (Side::A, 0, 1)
    );
    assert_relative_eq!(got[0].normal, n, epsilon = 1e-12);
    assert!((got[0].depth - depth).abs() <= 1e-9 * big.radius);
    assert!((got[0].point - tip).norm() <= 1e-9 * big.radius);
}

#[test]
fn separated_shapes_give_no_contact() {
    let sq = unit_square();
    let disk = Shape::disk(0.3, 0.2);
    // bounding circles overlap (1.2 < 2 x 0.707) but the squares are apart
    assert!(run(&sq, &at(1.2, 0.0), &sq, &Pose2::IDENTITY).is_empty());
    assert!(
        run(
            &sq,
            &Pose2::new(Vec2::new(1.3, 0.4), 0.3),
            &sq,
            &Pose2::IDENTITY
        )
        .is_empty()
    );
    // a disk 0.3 off the right face, within the bounding circles' reach
    assert!(run(&sq, &Pose2::IDENTITY, &disk, &at(0.8, 0.3)).is_empty());
    assert!(run(&disk, &at(0.8, 0.3), &sq, &Pose2::IDENTITY).is_empty());
    assert!(run(&disk, &at(0.0, 0.61), &disk, &Pose2::IDENTITY).is_empty());
}

#[test]
fn touching_with_zero_depth_gives_no_contact() {
    let sq = unit_square();
    // face on face, offset half a side: vertices exactly on the other's edge line
    assert!(run(&sq, &at(0.5, 1.0), &sq, &Pose2::IDENTITY).is_empty());
    // disks at exactly r_a + r_b (exact in binary)
    let (da, db) = (Shape::disk(0.25, 0.2), Shape::disk(0.5, 0.2));
    assert!(run(&da, &at(0.75, 0.0), &db, &Pose2::IDENTITY).is_empty());
    // a disk on the top face and one on the corner, both at exactly r
    assert!(run(&sq, &Pose2::IDENTITY, &da, &at(0.1, 0.75)).is_empty());
    let dc = Shape::disk(0.625, 0.2);
    assert!(run(&sq, &Pose2::IDENTITY, &dc, &at(0.875, 1.0)).is_empty());
}

#[test]
fn vertex_at_exactly_delta_below_an_edge_is_not_a_contact() {
    // delta = 0.25 x 0.5 = 0.125; the SA is open at its inner line
    let sq = rect(0.5, 0.5, 0.25);
    assert_eq!(sq.delta, 0.125);
    let tip = tip_down(0.2, 0.3);
    assert!(run(&tip, &at(0.1, 0.375), &sq, &Pose2::IDENTITY).is_empty());
    let eps = 2f64.powi(-20);
    let got = run(&tip, &at(0.1, 0.375 + eps), &sq, &Pose2::IDENTITY);
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].depth, 0.125 - eps);
}

#[test]
fn polygon_polygon_normal_points_out_of_the_penetrated_body_towards_the_penetrating_one() {
    let b = unit_square();
    let pb = Pose2::new(Vec2::new(1.0, 2.0), 0.7);
    let n = rotate(Vec2::new(1.0, 0.0), 0.7);
    let tip = tip_down(0.2, 0.3);
    let x = pb.transform_point(Vec2::new(0.5, 0.1)) - n * 0.05;
    let pa = Pose2::new(x, 0.7 - 0.5 * PI);
    let got = run(&tip, &pa, &b, &pb);
    let c = of_vertex(&got, Side::A, 0);
    assert_eq!(c.edge, 1);
    assert_relative_eq!(c.normal, n, epsilon = 1e-12);
    assert!(c.normal.dot(&(pa.pos - pb.pos)) > 0.0);
    // moving the vertex by depth along the normal brings it onto the edge line
    let wb = placed_vertices(&b, &pb);
    let back = depth_below_edge_line(&wb, 1, c.point + c.normal * c.depth);
    assert!(back.abs() <= 1e-12, "{back}");
}

// ---------------------------------------------------------------------------------------------
// disks: closed forms

#[test]
fn disk_disk_matches_the_closed_form() {
    let (a, b) = (Shape::disk(0.3, 0.2), Shape::disk(0.5, 0.2));
    let th: f64 = 0.7;
    let u = Vec2::new(th.cos(), th.sin());
    let cb = Vec2::new(0.1, 0.2);
    let got = run(
        &a,
        &Pose2::new(cb + u * 0.6, 1.0),
        &b,
        &Pose2::new(cb, -2.0),
    );
    assert_eq!(got.len(), 1);
    let c = got[0];
    assert_eq!(
        (c.vertex_side, c.vertex, c.edge),
        (Side::A, NO_FEATURE, NO_FEATURE)
    );
    assert_relative_eq!(c.depth, 0.2, max_relative = 1e-12);
    assert_relative_eq!(c.normal, u, epsilon = 1e-15);
    // the middle of the overlap: 0.4 from b's centre along the normal
    assert_relative_eq!(c.point, cb + u * 0.4, epsilon = 1e-15);
}

#[test]
fn coincident_disk_centres_use_the_plus_u_normal_in_either_order() {
    let (a, b) = (Shape::disk(0.3, 0.2), Shape::disk(0.5, 0.2));
    let p = at(0.4, -0.1);
    for got in [run(&a, &p, &b, &p), run(&b, &p, &a, &p)] {
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].normal, Vec2::new(1.0, 0.0));
        assert_relative_eq!(got[0].depth, 0.8, max_relative = 1e-15);
    }
}

#[test]
fn polygon_disk_edge_region_matches_the_closed_form() {
    // a disk of r = 0.25 whose centre is 0.15 outside the right edge of a turned square
    let sq = unit_square();
    let pp = Pose2::new(Vec2::new(0.3, -0.2), 0.9);
    let disk = Shape::disk(0.25, 0.2);
    let centre = pp.transform_point(Vec2::new(0.65, 0.1));
    let n = pp.transform_vector(Vec2::new(1.0, 0.0));
    let got = run(&sq, &pp, &disk, &at(centre.x, centre.y));
    assert_eq!(got.len(), 1);
    let c = got[0];
    assert_eq!((c.vertex_side, c.vertex, c.edge), (Side::B, NO_FEATURE, 1));
    assert_relative_eq!(c.depth, 0.1, max_relative = 1e-12);
    assert_relative_eq!(c.normal, n, epsilon = 1e-15);
    assert_relative_eq!(c.point, centre - n * 0.2, epsilon = 1e-14);
}

#[test]
fn polygon_disk_vertex_region_uses_the_vertex_to_centre_direction() {
    let sq = unit_square();
    let u = Vec2::new((PI / 6.0).cos(), (PI / 6.0).sin());
    let centre = Vec2::new(0.5, 0.5) + u * 0.3;
    let disk = Shape::disk(0.4, 0.2);
    let got = run(&sq, &Pose2::IDENTITY, &disk, &at(centre.x, centre.y));
    assert_eq!(got.len(), 1);
    let c = got[0];
    assert_eq!(c.edge, NO_FEATURE);
    assert_relative_eq!(c.depth, 0.1, max_relative = 1e-12);
    assert_relative_eq!(c.normal, u, epsilon = 1e-15);
}

#[test]
fn polygon_disk_with_the_centre_inside_uses_the_nearest_edge() {
    let sq = unit_square();
    let disk = Shape::disk(0.25, 0.2);
    let got = run(&sq, &Pose2::IDENTITY, &disk, &at(0.1, 0.3));
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].edge, 2);
    assert_eq!(got[0].normal, Vec2::new(0.0, 1.0));
    assert_relative_eq!(got[0].depth, 0.25 + 0.2, max_relative = 1e-12);

    let got = run(&sq, &Pose2::IDENTITY, &disk, &at(0.1, -0.35));
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].edge, 0);
    assert_eq!(got[0].normal, Vec2::new(0.0, -1.0));
    assert_relative_eq!(got[0].depth, 0.25 + 0.15, max_relative = 1e-12);
}

#[test]
fn polygon_disk_normal_points_out_of_the_polygon_towards_the_disk_in_both_orders() {
    let sq = unit_square();
    let disk = Shape::disk(0.2, 0.2);
    for (centre, n) in [
        (Vec2::new(0.2, 0.6), Vec2::new(0.0, 1.0)),
        (Vec2::new(-0.6, 0.1), Vec2::new(-1.0, 0.0)),
    ] {
        let pd = at(centre.x, centre.y);
        let ab = run(&sq, &Pose2::IDENTITY, &disk, &pd);
        let ba = run(&disk, &pd, &sq, &Pose2::IDENTITY);
        assert_eq!(ab.len(), 1);
        assert_eq!(ba.len(), 1);
        assert_eq!((ab[0].vertex_side, ba[0].vertex_side), (Side::B, Side::A));
        assert_eq!(ab[0].normal, n);
        assert_eq!(ba[0].normal, n);
        // the point is halfway between the face and the disk's deepest point
        assert_relative_eq!(ab[0].point, centre - n * 0.15, epsilon = 1e-15);
    }
}

#[test]
fn disk_in_a_concave_notch_touches_both_flanks() {
    // a square with a V notch from (1, 1) down to (0, 0) and up to (-1, 1)
    let notched = poly(
        &[
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (0.0, 0.0),
            (-1.0, 1.0),
        ],
        0.2,
    );
    let disk = Shape::disk(0.4, 0.2);
    let got = run(&notched, &Pose2::IDENTITY, &disk, &at(0.0, 0.5));
    assert_eq!(got.len(), 2, "{got:?}");
    let depth = 0.4 - 0.5 * FRAC_1_SQRT_2;
    for (c, edge, n) in [
        (got[0], 2, Vec2::new(-FRAC_1_SQRT_2, FRAC_1_SQRT_2)),
        (got[1], 3, Vec2::new(FRAC_1_SQRT_2, FRAC_1_SQRT_2)),
    ] {
        assert_eq!(c.edge, edge);
        assert_relative_eq!(c.normal, n, epsilon = 1e-15);
        assert_relative_eq!(c.depth, depth, max_relative = 1e-12);
    }
}

// ---------------------------------------------------------------------------------------------
// units

/// Contacts of the same scene with every length multiplied by `s`.
fn scene(s: f64) -> Vec<Vec<ContactPoint>> {
    let pa = regular(5, 0.05 * s, 0.3);
    let pb = regular(5, 0.05 * s, 1.1);
    let square = rect(0.04 * s, 0.04 * s, 0.2);
    let (da, db) = (Shape::disk(0.03 * s, 0.2), Shape::disk(0.02 * s, 0.2));
    let p = |x: f64, y: f64, a: f64| Pose2::new(Vec2::new(x * s, y * s), a);
    vec![
        run(&pa, &p(0.0855, 0.012, 0.2), &pb, &p(0.0, 0.0, -0.4)),
        run(&square, &p(0.01, 0.02, 0.3), &da, &p(0.058, 0.031, 0.0)),
        run(&da, &p(0.01, 0.02, 0.0), &db, &p(0.055, 0.03, 0.0)),
    ]
}

#[test]
fn scaling_every_length_by_1e_minus3_or_1e3_scales_depths_and_points_only() {
    let reference = scene(1.0);
    assert!(reference.iter().all(|c| !c.is_empty()), "{reference:?}");
    for s in [1e-3, 1e3] {
        let scaled = scene(s);
        for (r, g) in reference.iter().zip(&scaled) {
            assert_eq!(r.len(), g.len(), "scale {s}: {r:?} vs {g:?}");
            for (r, g) in r.iter().zip(g) {
                assert_eq!(
                    (r.vertex_side, r.vertex, r.edge),
                    (g.vertex_side, g.vertex, g.edge)
                );
                assert_relative_eq!(r.normal, g.normal, epsilon = 1e-12);
                assert_relative_eq!(g.depth / s, r.depth, max_relative = 1e-9);
                assert!((g.point / s - r.point).norm() <= 1e-12, "scale {s}");
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// output order, appending, dispatch

#[test]
fn collide_appends_without_clearing_and_repeats_bit_for_bit() {
    let a = regular(5, 0.05, 0.3);
    let b = regular(5, 0.05, 1.1);
    let (pa, pb) = (Pose2::new(Vec2::new(0.0855, 0.012), 0.2), at(0.0, 0.0));
    let sentinel = ContactPoint {
        vertex_side: Side::B,
        vertex: 7,
        edge: 9,
        point: Vec2::new(1.0, 2.0),
        normal: Vec2::new(0.0, 1.0),
        depth: 3.0,
    };
    let mut out = vec![sentinel];
    collide(&a, &pa, &b, &pb, a.delta, b.delta, &mut out);
    let k = out.len() - 1;
    assert!(k > 0);
    collide(&a, &pa, &b, &pb, a.delta, b.delta, &mut out);
    assert_eq!(out[0], sentinel);
    assert_eq!(out[1..1 + k], out[1 + k..]);
}

#[test]
fn contacts_list_a_vertices_then_b_vertices_in_ascending_index() {
    // a slab on a low roof: the slab's two bottom corners sink into the roof, the roof's
    // peak (vertex 3) into the slab
    let slab = rect(0.6, 0.2, 0.2);
    let roof = poly(
        &[
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, -0.19),
            (0.0, -0.15),
            (-1.0, -0.19),
        ],
        0.2,
    );
    let got = run_with(&slab, &Pose2::IDENTITY, &roof, &Pose2::IDENTITY, 0.2, 0.2);
    let keys: Vec<(Side, u16)> = got.iter().map(|c| (c.vertex_side, c.vertex)).collect();
    assert_eq!(
        keys,
        vec![(Side::A, 0), (Side::A, 1), (Side::B, 3)],
        "{got:?}"
    );
    // and swapped, the roof's vertex comes first
    let got = run_with(&roof, &Pose2::IDENTITY, &slab, &Pose2::IDENTITY, 0.2, 0.2);
    let keys: Vec<(Side, u16)> = got.iter().map(|c| (c.vertex_side, c.vertex)).collect();
    assert_eq!(
        keys,
        vec![(Side::A, 3), (Side::B, 0), (Side::B, 1)],
        "{got:?}"
    );
}

#[test]
fn dispatch_table_picks_the_routine_of_each_pair_kind() {
    let sq = unit_square();
    let disk = Shape::disk(0.3, 0.2);
    let pa = Pose2::IDENTITY;
    let cases: [(&Shape, &Shape, Pose2, CollideFn); 4] = [
        (
            &sq,
            &sq,
            Pose2::new(Vec2::new(0.3, 1.05), 0.2),
            polygon_polygon::collide,
        ),
        (&sq, &disk, at(0.3, 0.75), polygon_disk::collide),
        (
            &disk,
            &sq,
            at(0.3, 0.75),
            polygon_disk::collide_disk_polygon,
        ),
        (&disk, &disk, at(0.3, 0.5), disk_disk::collide),
    ];
    for (a, b, pb, f) in cases {
        let via_table = run(a, &pa, b, &pb);
        assert!(!via_table.is_empty(), "{:?} {:?}", a.kind, b.kind);
        let mut direct = Vec::new();
        f(
            a,
            &Frame::new(&pa),
            b,
            &Frame::new(&pb),
            a.delta,
            b.delta,
            &mut direct,
        );
        assert_eq!(via_table, direct);
    }
    // the table is indexed [kind of a][kind of b] with polygon first
    let mut via = Vec::new();
    COLLIDE_TABLE[1][0](
        &disk,
        &Frame::new(&pa),
        &sq,
        &Frame::new(&at(0.3, 0.75)),
        0.0,
        0.0,
        &mut via,
    );
    assert_eq!(via, run(&disk, &pa, &sq, &at(0.3, 0.75)));
}

// ---------------------------------------------------------------------------------------------
// cost

#[test]
#[ignore = "timing: run with --ignored --nocapture to print the cost per call"]
fn polygon_polygon_call_cost_for_pentagons() {
    // broad-phase candidates: bounding circles overlap, about half the pairs really touch
    let mut seed = 12345u64;
    let mut unit = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let shapes: Vec<Shape> = (0..64)
        .map(|_| {
            let r = 0.02 + 0.02 * unit();
            let v = (0..5)
                .map(|k| {
                    let th = TAU * (k as f64 + 0.3 * (unit() - 0.5)) / 5.0;
                    Vec2::new(r * th.cos(), r * (0.7 + 0.3 * unit()) * th.sin())
                })
                .collect();
            Shape::polygon(v, 0.2).unwrap()
        })
        .collect();
    let pairs: Vec<(usize, Pose2, usize, Pose2)> = (0..1024)
        .map(|k| {
            let (i, j) = (k % 64, (k * 7 + 3) % 64);
            let dir = TAU * unit();
            let reach = shapes[i].radius + shapes[j].radius;
            let d = reach * (0.75 + 0.25 * unit());
            let pa = Pose2::new(Vec2::new(d * dir.cos(), d * dir.sin()), TAU * unit());
            (i, pa, j, Pose2::new(Vec2::zeros(), TAU * unit()))
        })
        .collect();
    // the minimum over batches is the figure least disturbed by other load on the machine
    let mut out = Vec::with_capacity(64);
    let (batches, rounds) = (25, 200);
    let mut contacts = 0usize;
    let mut per_call = Vec::with_capacity(batches);
    for _ in 0..batches {
        let start = std::time::Instant::now();
        for _ in 0..rounds {
            for (i, pa, j, pb) in &pairs {
                out.clear();
                let (a, b) = (&shapes[*i], &shapes[*j]);
                collide(a, pa, b, pb, a.delta, b.delta, &mut out);
                contacts += out.len();
            }
        }
        per_call.push(start.elapsed().as_secs_f64() * 1e9 / (rounds * pairs.len()) as f64);
    }
    per_call.sort_by(f64::total_cmp);
    let calls = batches * rounds * pairs.len();
    println!(
        "polygon-polygon (pentagons): {:.1} ns per call (min), {:.1} (median), \
         {:.2} contacts per call",
        per_call[0],
        per_call[batches / 2],
        contacts as f64 / calls as f64
    );
    assert!(contacts > 0);
}

#[test]
fn shapes_know_whether_they_are_convex() {
    assert!(regular(5, 0.01, 0.0).convex && rect(0.1, 0.005, 0.2).convex);
    // a straight-through vertex keeps a square convex
    let with_collinear = poly(
        &[(0.0, 0.0), (0.5, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)],
        0.2,
    );
    assert!(with_collinear.convex);
    let ell = poly(
        &[
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ],
        0.2,
    );
    assert!(!ell.convex);
    assert!(!Shape::disk(0.01, 0.2).convex);
}

// the convex shortcut (stop at the first edge line a vertex is above) finds the same contacts
// as the full test with the even-odd fallback, on random convex pairs
#[test]
fn the_convex_shortcut_finds_what_the_full_test_finds() {
    let mut rng = mbs_core::Rng::new(41);
    let (mut fast, mut full) = (Vec::new(), Vec::new());
    let mut found = 0;
    for _ in 0..3000 {
        let a = regular(3 + rng.below(6) as usize, rng.range(0.5, 1.0), 0.0);
        let b = regular(3 + rng.below(6) as usize, rng.range(0.5, 1.0), 0.0);
        let pa = Pose2::new(Vec2::zeros(), rng.range(-3.0, 3.0));
        let pb = Pose2::new(
            Vec2::new(rng.range(-1.6, 1.6), rng.range(-1.6, 1.6)),
            rng.range(-3.0, 3.0),
        );
        let (mut a_full, mut b_full) = (a.clone(), b.clone());
        a_full.convex = false;
        b_full.convex = false;
        fast.clear();
        full.clear();
        collide(&a, &pa, &b, &pb, a.delta, b.delta, &mut fast);
        collide(&a_full, &pa, &b_full, &pb, a.delta, b.delta, &mut full);
        assert_eq!(fast, full, "poses {pa:?} {pb:?}");
        found += fast.len();
    }
    assert!(
        found > 300,
        "only {found} contacts: the poses rarely overlap"
    );
}
