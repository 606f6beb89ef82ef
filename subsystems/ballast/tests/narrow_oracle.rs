//! The narrow-phase test oracle against closed forms: it must be right before it judges.

use approx::assert_relative_eq;
use mbs_ballast::narrow::Side;
use mbs_ballast::narrow::oracle::{
    clip_convex, closest_point_on_segment, convex_overlap_area, distance_to_boundary,
    polygons_overlap, vertex_penetrations,
};
use mbs_core::Vec2;
use mbs_core::math::rotate;
use proptest::prelude::*;
use proptest::test_runner::Config;
use std::f64::consts::{FRAC_PI_4, TAU};

/// The square of side `side` centred at `c`, turned by `angle`, counter-clockwise.
fn square(c: Vec2, side: f64, angle: f64) -> Vec<Vec2> {
    let h = 0.5 * side;
    [(-h, -h), (h, -h), (h, h), (-h, h)]
        .iter()
        .map(|&(x, y)| c + rotate(Vec2::new(x, y), angle))
        .collect()
}

#[test]
fn overlap_area_of_offset_unit_squares_is_the_product_of_the_overlaps() {
    let a = square(Vec2::zeros(), 1.0, 0.0);
    let b = square(Vec2::new(0.3, 0.4), 1.0, 0.0);
    assert_relative_eq!(convex_overlap_area(&a, &b), 0.7 * 0.6, max_relative = 1e-14);
}

#[test]
fn overlap_area_of_a_square_and_its_45_degree_turn_is_the_regular_octagon() {
    // both squares have apothem 1/2, so the octagon has area 8 (1/2)^2 tan(pi/8)
    let a = square(Vec2::new(2.0, -1.0), 1.0, 0.0);
    let b = square(Vec2::new(2.0, -1.0), 1.0, FRAC_PI_4);
    let octagon = 2.0 * (2f64.sqrt() - 1.0);
    assert_relative_eq!(convex_overlap_area(&a, &b), octagon, max_relative = 1e-13);
    assert_eq!(clip_convex(&a, &b).len(), 8);
}

#[test]
fn overlap_area_of_separated_or_nested_squares_is_zero_or_the_inner_area() {
    let big = square(Vec2::zeros(), 1.0, 0.0);
    let inner = square(Vec2::new(0.1, -0.1), 0.3, 0.5);
    let far = square(Vec2::new(3.0, 0.0), 1.0, 0.2);
    assert_eq!(convex_overlap_area(&big, &far), 0.0);
    assert_relative_eq!(
        convex_overlap_area(&big, &inner),
        0.09,
        max_relative = 1e-13
    );
    assert_relative_eq!(
        convex_overlap_area(&inner, &big),
        0.09,
        max_relative = 1e-13
    );
}

#[test]
fn closest_point_on_a_segment_clamps_to_its_ends() {
    let (a, b) = (Vec2::new(0.0, 0.0), Vec2::new(2.0, 0.0));
    assert_eq!(
        closest_point_on_segment(Vec2::new(0.5, 1.0), a, b),
        (Vec2::new(0.5, 0.0), 0.25)
    );
    assert_eq!(
        closest_point_on_segment(Vec2::new(-1.0, 1.0), a, b),
        (a, 0.0)
    );
    assert_eq!(
        closest_point_on_segment(Vec2::new(3.0, -1.0), a, b),
        (b, 1.0)
    );
}

#[test]
fn distance_to_boundary_of_a_point_inside_a_square_is_the_nearest_side() {
    let sq = square(Vec2::zeros(), 1.0, 0.0);
    let d = distance_to_boundary(&sq, Vec2::new(0.1, 0.35));
    assert_relative_eq!(d.distance, 0.15, max_relative = 1e-14);
    assert_eq!(d.edge, 2);
    assert_relative_eq!(d.foot, Vec2::new(0.1, 0.5), epsilon = 1e-15);
    assert_relative_eq!(d.second_distance, 0.4, max_relative = 1e-14);
}

#[test]
fn vertex_penetrations_lists_the_inside_vertices_of_both_polygons() {
    // a's corner 2 is inside b, b's corner 0 inside a
    let a = square(Vec2::zeros(), 1.0, 0.0);
    let b = square(Vec2::new(0.9, 0.8), 1.0, 0.0);
    let got = vertex_penetrations(&a, &b);
    assert_eq!(got.len(), 2, "{got:?}");
    assert_eq!((got[0].vertex_side, got[0].vertex), (Side::A, 2));
    assert_eq!((got[1].vertex_side, got[1].vertex), (Side::B, 0));
    // a's corner (0.5, 0.5) is 0.1 from b's left side, 0.2 from its bottom
    assert_relative_eq!(got[0].depth, 0.1, max_relative = 1e-12);
    assert_eq!(got[0].edge, 3);
    assert_relative_eq!(got[0].normal, Vec2::new(-1.0, 0.0), epsilon = 1e-15);
    assert!(vertex_penetrations(&a, &square(Vec2::new(2.0, 0.0), 1.0, 0.3)).is_empty());
}

#[test]
fn polygons_overlap_detects_crossing_edges_without_inside_vertices() {
    // a thin cross: no vertex of either bar is inside the other
    let bar = |w: f64, h: f64| {
        vec![
            Vec2::new(-w, -h),
            Vec2::new(w, -h),
            Vec2::new(w, h),
            Vec2::new(-w, h),
        ]
    };
    let (h, v) = (bar(1.0, 0.1), bar(0.1, 1.0));
    assert!(vertex_penetrations(&h, &v).is_empty());
    assert!(polygons_overlap(&h, &v));
    assert!(!polygons_overlap(
        &h,
        &square(Vec2::new(0.0, 2.0), 1.0, 0.0)
    ));
}

proptest! {
    #![proptest_config(Config { cases: 256, failure_persistence: None, ..Config::default() })]

    #[test]
    fn overlap_area_is_symmetric_and_at_most_the_smaller_area(
        sa in 0.01f64..0.2, sb in 0.01f64..0.2, angle in 0.0..TAU,
        dx in -0.2f64..0.2, dy in -0.2f64..0.2,
    ) {
        let a = square(Vec2::zeros(), sa, 0.0);
        let b = square(Vec2::new(dx, dy), sb, angle);
        let (ab, ba) = (convex_overlap_area(&a, &b), convex_overlap_area(&b, &a));
        let scale = (sa * sa).max(sb * sb);
        prop_assert!((ab - ba).abs() <= 1e-12 * scale, "{} vs {}", ab, ba);
        prop_assert!(ab <= (sa * sa).min(sb * sb) * (1.0 + 1e-12));
        // a positive area needs intersecting outlines
        prop_assert!(ab == 0.0 || polygons_overlap(&a, &b));
    }
}
