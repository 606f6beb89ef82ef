//! Geometry statistics (`.bst`) and particle generation (docs/physics.md §2.1): each test pins one
//! claim of `mbs_ballast::bst` and `mbs_ballast::generate`.

use mbs_ballast::bst::{BstError, Fraction, GeometryStats};
use mbs_ballast::generate::{
    GeneratedParticle, ParticleGenerator, RealizedStats, cut_acute_corners, interior_angles,
};
use mbs_ballast::{Shape, ShapeKind};
use mbs_core::geometry::bounds;
use mbs_core::math::cross;
use mbs_core::{Polygon, Rng, Vec2};
use proptest::prelude::*;

const TEST1: &str = include_str!("../../../models/library/test1.bst");
const TEST2: &str = include_str!("../../../models/library/test2.bst");

// a valid two-fraction document that the malformed cases below edit
const BASE: &str = r#"version = 1
convex = true
irregularity = 0.3

[[fractions]]
vertices = 4
ratio = 1.0
density = 2400.0
horizontal_sizes = [0.01, 0.02]
vertical_sizes = [0.01, 0.02]
rates = [[1.0, 0.0], [0.0, 1.0]]

[[fractions]]
vertices = 5
ratio = 2.0
density = 1800.0
horizontal_sizes = [0.01, 0.02, 0.03]
vertical_sizes = [0.01, 0.02]
rates = [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]
"#;

// one fraction of one cell, no rotation, default cut
fn single(vertices: u32, width: f64, height: f64) -> GeometryStats {
    GeometryStats {
        version: 1,
        convex: true,
        irregularity: 0.0,
        random_orientation: false,
        min_corner_angle_deg: 60.0,
        corner_cut: 0.05,
        sa_depth_ratio: 0.2,
        fractions: vec![Fraction {
            vertices,
            ratio: 1.0,
            density: 2000.0,
            circle: false,
            horizontal_sizes: vec![width],
            vertical_sizes: vec![height],
            rates: vec![vec![1.0]],
            convex: None,
            irregularity: None,
            random_orientation: None,
            min_corner_angle_deg: None,
            corner_cut: None,
            sa_depth_ratio: None,
        }],
    }
}

// several cells of very different aspect, so shapes are stretched both ways
fn mixed_cells(vertices: u32) -> GeometryStats {
    let mut s = single(vertices, 0.01, 0.01);
    s.fractions[0].horizontal_sizes = vec![0.01, 0.04, 0.1];
    s.fractions[0].vertical_sizes = vec![0.02, 0.1];
    s.fractions[0].rates = vec![vec![1.0, 1.0, 1.0], vec![1.0, 1.0, 1.0]];
    s
}

fn generate(stats: &GeometryStats, n: usize, seed: u64) -> Vec<GeneratedParticle> {
    ParticleGenerator::new(stats)
        .expect("valid statistics")
        .generate_many(n, &mut Rng::new(seed))
}

fn cell_size(stats: &GeometryStats, p: &GeneratedParticle) -> (f64, f64) {
    let f = &stats.fractions[p.fraction];
    (f.horizontal_sizes[p.cell.1], f.vertical_sizes[p.cell.0])
}

// the 1-based line and column where `needle` starts in `text`, found by hand
fn position_of(text: &str, needle: &str) -> (usize, usize) {
    let at = text.find(needle).expect("needle in text");
    let line = text[..at].matches('\n').count() + 1;
    let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

fn load_err(text: &str) -> BstError {
    GeometryStats::from_toml_str(text).expect_err("malformed statistics must be rejected")
}

// |count - N p| <= 3 sd of the multinomial marginal
fn within_three_sigma(count: usize, n: usize, p: f64) -> bool {
    let sd = (n as f64 * p * (1.0 - p)).sqrt();
    (count as f64 - n as f64 * p).abs() <= 3.0 * sd
}

// area, centroid and polar moment by a fan of triangles from the vertex mean
fn fan_properties(v: &[Vec2]) -> (f64, Vec2, f64) {
    let n = v.len();
    let o = v.iter().sum::<Vec2>() / n as f64;
    let (mut area, mut first, mut polar_o) = (0.0, Vec2::zeros(), 0.0);
    for i in 0..n {
        let (a, b) = (v[i] - o, v[(i + 1) % n] - o);
        let t = 0.5 * cross(a, b);
        area += t;
        first += t * (a + b) / 3.0;
        // polar moment of triangle (o, a, b) about o
        polar_o += t / 6.0 * (a.dot(&a) + a.dot(&b) + b.dot(&b));
    }
    let c = first / area;
    (area, o + c, polar_o - area * c.norm_squared())
}

fn bits(shapes: &[GeneratedParticle]) -> Vec<u64> {
    let mut out = Vec::new();
    for p in shapes {
        out.push(p.shape.area.to_bits());
        out.push(p.shape.radius.to_bits());
        for v in p.shape.vertices() {
            out.push(v.x.to_bits());
            out.push(v.y.to_bits());
        }
    }
    out
}

// the checks every generated polygon must pass; `size` scales the tolerances
fn assert_valid_polygon(shape: &Shape, convex: bool, min_angle_deg: f64) {
    assert_eq!(shape.kind, ShapeKind::Polygon);
    let poly = Polygon::new(shape.vertices().to_vec()).expect("a simple CCW polygon");
    if convex {
        assert!(poly.is_convex(), "not convex: {:?}", shape.vertices());
    }
    for a in interior_angles(shape.vertices()) {
        assert!(
            a.to_degrees() >= min_angle_deg * (1.0 - 1e-6),
            "corner of {} deg left below {min_angle_deg}",
            a.to_degrees()
        );
    }
}

#[test]
fn library_test1_is_the_manuals_example_1_and_validates() {
    let s = GeometryStats::from_toml_str(TEST1).expect("test1.bst loads");
    s.validate().expect("test1.bst validates");
    assert!(s.convex);
    assert_eq!(s.irregularity, 0.0);
    assert_eq!(s.fractions.len(), 1);
    let f = &s.fractions[0];
    assert_eq!(
        (f.vertices, f.ratio, f.density, f.circle),
        (5, 1.0, 1800.0, false)
    );
    assert_eq!(f.horizontal_sizes, vec![0.05, 0.10, 0.20]);
    assert_eq!(f.vertical_sizes, vec![0.05, 0.10, 0.20]);
    assert_eq!(
        f.rates,
        vec![
            vec![6.0, 0.0, 0.0],
            vec![0.0, 2.0, 0.0],
            vec![0.0, 0.0, 1.0]
        ]
    );
}

#[test]
fn library_test2_is_the_manuals_example_2_and_validates() {
    let s = GeometryStats::from_toml_str(TEST2).expect("test2.bst loads");
    s.validate().expect("test2.bst validates");
    assert!(s.convex);
    let [squares, disks] = s.fractions.as_slice() else {
        panic!("two fractions expected");
    };
    assert_eq!(
        (squares.vertices, squares.ratio, squares.density),
        (4, 1.0, 2400.0)
    );
    assert!(!squares.circle);
    assert_eq!(squares.horizontal_sizes, vec![0.002]);
    assert_eq!(squares.vertical_sizes, vec![0.002]);
    assert_eq!(
        (disks.vertices, disks.ratio, disks.density),
        (7, 6.0, 2400.0)
    );
    assert!(disks.circle);
    assert_eq!(disks.horizontal_sizes, vec![0.00057]);
    assert_eq!(disks.vertical_sizes, vec![0.00057]);
}

#[test]
fn library_files_load_through_from_path() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/library");
    for name in ["test1.bst", "test2.bst"] {
        GeometryStats::from_path(format!("{dir}/{name}")).expect("library file loads");
    }
    let missing = GeometryStats::from_path(format!("{dir}/no-such-file.bst"))
        .expect_err("a missing file is an error");
    assert!(
        missing.to_string().contains("no-such-file.bst"),
        "{missing}"
    );
}

#[test]
fn to_toml_string_round_trips_to_an_equal_value() {
    let mut with_overrides = GeometryStats::from_toml_str(BASE).expect("base loads");
    with_overrides.fractions[1].convex = Some(false);
    with_overrides.fractions[1].irregularity = Some(0.1 + 0.2); // not a short decimal
    with_overrides.fractions[0].min_corner_angle_deg = Some(75.5);
    with_overrides.fractions[0].sa_depth_ratio = Some(1.0 / 3.0);
    let cases = [
        GeometryStats::from_toml_str(TEST1).expect("test1"),
        GeometryStats::from_toml_str(TEST2).expect("test2"),
        with_overrides,
    ];
    for s in cases {
        let text = s.to_toml_string().expect("writes");
        let back = GeometryStats::from_toml_str(&text).expect("reads back");
        assert_eq!(back, s, "{text}");
    }
}

#[test]
fn negative_density_names_the_fraction_density_and_its_line() {
    let text = BASE.replace("density = 1800.0", "density = -1800.0");
    let err = load_err(&text);
    assert!(
        matches!(err.kind(), BstError::NotPositive { element, value }
            if element == "fractions[1].density" && *value == -1800.0),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .contains("fractions[1].density: must be positive"),
        "{err}"
    );
    let (line, _) = position_of(&text, "density = -1800.0");
    assert_eq!(err.position(), Some((line, 11)), "{err}");
}

#[test]
fn wrong_number_of_rate_rows_names_the_rates() {
    let text = BASE.replace(
        "rates = [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]",
        "rates = [[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]",
    );
    let err = load_err(&text);
    assert!(
        err.to_string()
            .ends_with("fractions[1].rates: expected 2 rows (one per vertical size), found 3"),
        "{err}"
    );
    let (line, column) = position_of(&text, "[[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0");
    assert_eq!(err.position(), Some((line, column)));
}

#[test]
fn wrong_number_of_rate_columns_names_the_row() {
    let text = BASE.replace(
        "rates = [[1.0, 0.0], [0.0, 1.0]]",
        "rates = [[1.0, 0.0], [0.0]]",
    );
    let err = load_err(&text);
    assert!(
        err.to_string().ends_with(
            "fractions[0].rates[1]: expected 2 columns (one per horizontal size), found 1"
        ),
        "{err}"
    );
}

#[test]
fn zero_ratio_names_the_ratio() {
    let err = load_err(&BASE.replace("ratio = 2.0", "ratio = 0.0"));
    assert_eq!(err.element(), Some("fractions[1].ratio"));
    assert!(
        err.to_string()
            .contains("fractions[1].ratio: must be positive, found 0"),
        "{err}"
    );
}

#[test]
fn all_zero_rates_name_the_rates() {
    let err = load_err(&BASE.replace("[[1.0, 0.0], [0.0, 1.0]]", "[[0.0, 0.0], [0.0, 0.0]]"));
    assert_eq!(err.element(), Some("fractions[0].rates"));
    assert!(matches!(err.kind(), BstError::ZeroRates { .. }), "{err}");
}

#[test]
fn negative_rate_names_the_cell() {
    let err = load_err(&BASE.replace("[[1.0, 0.0], [0.0, 1.0]]", "[[1.0, -1.0], [0.0, 1.0]]"));
    assert_eq!(err.element(), Some("fractions[0].rates[0][1]"));
}

#[test]
fn two_vertices_name_the_vertex_count() {
    let err = load_err(&BASE.replace("vertices = 5", "vertices = 2"));
    assert!(
        matches!(err.kind(), BstError::VertexCount { element, found: 2, .. }
            if element == "fractions[1].vertices"),
        "{err:?}"
    );
}

#[test]
fn non_positive_size_names_the_size() {
    let err = load_err(&BASE.replace(
        "vertical_sizes = [0.01, 0.02]\nrates = [[1.0, 1.0",
        "vertical_sizes = [0.01, 0.0]\nrates = [[1.0, 1.0",
    ));
    assert_eq!(err.element(), Some("fractions[1].vertical_sizes[1]"));
}

#[test]
fn circle_with_unequal_sizes_in_a_drawable_cell_is_rejected() {
    let text = BASE.replacen(
        "horizontal_sizes = [0.01, 0.02]",
        "circle = true\nhorizontal_sizes = [0.01, 0.02]",
        1,
    );
    // the diagonal cells are square: accepted
    GeometryStats::from_toml_str(&text).expect("square cells of a circle fraction are fine");
    let text = text.replace(
        "rates = [[1.0, 0.0], [0.0, 1.0]]",
        "rates = [[1.0, 1.0], [0.0, 1.0]]",
    );
    let err = load_err(&text);
    assert!(
        matches!(err.kind(), BstError::NonRoundCircle { element, width, height }
            if element == "fractions[0].rates[0][1]" && *width == 0.02 && *height == 0.01),
        "{err:?}"
    );
}

#[test]
fn out_of_range_global_and_override_keys_name_their_element() {
    let err = load_err(&BASE.replace("irregularity = 0.3", "irregularity = -0.3"));
    assert_eq!(err.element(), Some("irregularity"));
    let err = load_err(&BASE.replace("ratio = 2.0", "ratio = 2.0\ncorner_cut = 0.6"));
    assert_eq!(err.element(), Some("fractions[1].corner_cut"));
    let err = load_err(&BASE.replace(
        "irregularity = 0.3",
        "irregularity = 0.3\nmin_corner_angle_deg = 170",
    ));
    assert_eq!(err.element(), Some("min_corner_angle_deg"));
    let err = load_err(&BASE.replace("version = 1", "version = 2"));
    assert!(
        matches!(
            err.kind(),
            BstError::Version {
                found: 2,
                expected: 1
            }
        ),
        "{err:?}"
    );
}

#[test]
fn unknown_key_gives_line_column_and_element() {
    let text = BASE.replace("ratio = 2.0", "ratio = 2.0\nrate = 3.0");
    let err = load_err(&text);
    let (line, column) = position_of(&text, "rate = 3.0");
    assert!(
        matches!(&err, BstError::Toml { line: Some(l), column: Some(c), element: Some(e), message }
            if (*l, *c) == (line, column) && e == "fractions[1].rate"
                && message.contains("unknown field `rate`")),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .starts_with(&format!("line {line}, column {column}: ")),
        "{err}"
    );
    // a misspelt top-level key too
    let text = BASE.replace("convex = true", "convx = true");
    let err = load_err(&text);
    assert_eq!(err.position(), Some(position_of(&text, "convx")));
    assert_eq!(err.element(), Some("convx"));
}

#[test]
fn syntax_error_gives_line_and_column() {
    let text = BASE.replace("density = 2400.0", "density = 2400.0.0");
    let err = load_err(&text);
    let (line, _) = position_of(&text, "density = 2400.0.0");
    let Some((l, c)) = err.position() else {
        panic!("no position in {err:?}");
    };
    assert_eq!(l, line, "{err}");
    assert!(c >= 11, "{err}");
    assert!(matches!(err, BstError::Toml { .. }));
    // an unclosed array is reported at its line or after it, never without a position
    let text = BASE.replace(
        "rates = [[1.0, 0.0], [0.0, 1.0]]",
        "rates = [[1.0, 0.0], [0.0, 1.0]",
    );
    let err = load_err(&text);
    assert!(err.position().is_some(), "{err:?}");
}

#[test]
fn wrongly_typed_value_names_the_element() {
    let text = BASE.replace("vertices = 4", "vertices = \"four\"");
    let err = load_err(&text);
    assert_eq!(err.element(), Some("fractions[0].vertices"), "{err:?}");
    let (line, _) = position_of(&text, "vertices = \"four\"");
    assert_eq!(err.position().map(|p| p.0), Some(line));
}

#[test]
fn generated_polygons_are_ccw_simple_and_convex_when_asked() {
    for vertices in [3, 4, 5, 7, 12] {
        let mut s = mixed_cells(vertices);
        s.irregularity = 2.0;
        s.random_orientation = true;
        for p in generate(&s, 300, u64::from(vertices)) {
            assert!(mbs_core::geometry::signed_area(p.shape.vertices()) > 0.0);
            assert_valid_polygon(&p.shape, true, s.min_corner_angle_deg);
        }
    }
}

#[test]
fn non_convex_statistics_can_give_non_convex_simple_polygons() {
    let mut s = mixed_cells(10);
    s.convex = false;
    s.irregularity = 3.0;
    let particles = generate(&s, 300, 11);
    let mut non_convex = 0;
    for p in &particles {
        assert_valid_polygon(&p.shape, false, s.min_corner_angle_deg);
        if !Polygon::new(p.shape.vertices().to_vec())
            .expect("simple")
            .is_convex()
        {
            non_convex += 1;
        }
    }
    assert!(non_convex > 30, "only {non_convex} of 300 non-convex");
}

#[test]
fn no_interior_angle_is_left_below_the_corner_limit() {
    for (limit, vertices) in [(60.0, 3), (60.0, 5), (120.0, 3), (120.0, 4), (150.0, 6)] {
        let mut s = mixed_cells(vertices);
        s.irregularity = 5.0;
        s.convex = vertices != 5;
        s.min_corner_angle_deg = limit;
        let particles = generate(&s, 300, 5);
        let cut: usize = particles.iter().map(|p| p.corners_cut).sum();
        assert!(
            cut > 0,
            "limit {limit}, {vertices} vertices: nothing was cut"
        );
        for p in &particles {
            assert_valid_polygon(&p.shape, s.convex, limit);
        }
    }
}

#[test]
fn cutting_replaces_each_sharp_corner_by_two_points_at_the_cut_distance() {
    // a 30-degree isosceles spike: apex at the origin, legs of length 1 and 2 sin(15 deg) base
    let half = 15f64.to_radians();
    let v = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(half.cos(), -half.sin()),
        Vec2::new(half.cos(), half.sin()),
    ];
    let cut = cut_acute_corners(&v, 60.0, 0.1);
    // three corners: the apex (30) and the base corners (75 each); only the apex is cut
    assert_eq!(cut.corners_cut, 1);
    assert!(cut.converged);
    assert_eq!(cut.vertices.len(), 4);
    assert_eq!(&cut.vertices[2..], &v[1..], "the other corners stay");
    // the new corners are 90 + 30 / 2 = 105 degrees
    let angles = interior_angles(&cut.vertices);
    assert!((angles[0].to_degrees() - 105.0).abs() < 1e-9);
    assert!((angles[1].to_degrees() - 105.0).abs() < 1e-9);
    // both edges at the apex are legs of length 1: the new points are 0.1 from it
    let d = 0.1;
    assert!((cut.vertices[0].norm() - d).abs() < 1e-15);
    assert!((cut.vertices[1].norm() - d).abs() < 1e-15);
    for a in interior_angles(&cut.vertices) {
        assert!(a.to_degrees() > 60.0);
    }
}

#[test]
fn unrotated_bounding_box_is_exactly_the_cell_size_without_cuts() {
    for (vertices, convex) in [(3, true), (5, false), (8, true), (11, false)] {
        let mut s = mixed_cells(vertices);
        s.irregularity = 1.5;
        s.convex = convex;
        s.min_corner_angle_deg = 0.0;
        for p in generate(&s, 200, 3) {
            let (w, h) = cell_size(&s, &p);
            let (lo, hi) = bounds(p.shape.vertices());
            assert!(
                ((hi.x - lo.x) - w).abs() <= 1e-12 * w,
                "width {} vs {w}",
                hi.x - lo.x
            );
            assert!(
                ((hi.y - lo.y) - h).abs() <= 1e-12 * h,
                "height {} vs {h}",
                hi.y - lo.y
            );
            assert_eq!(p.corners_cut, 0);
        }
    }
}

#[test]
fn unrotated_bounding_box_shrinks_only_by_the_corner_cuts() {
    let mut s = mixed_cells(3);
    s.irregularity = 1.0;
    s.min_corner_angle_deg = 90.0;
    let c = s.corner_cut;
    let mut shrunk = 0;
    for p in generate(&s, 300, 4) {
        let (w, h) = cell_size(&s, &p);
        let diag = w.hypot(h);
        // each side moves in by at most c d (1 + 2c + (2c)^2 + ...) with d <= the diagonal
        let slack = c * diag / (1.0 - 2.0 * c);
        let (lo, hi) = bounds(p.shape.vertices());
        let (bw, bh) = (hi.x - lo.x, hi.y - lo.y);
        assert!(
            bw <= w * (1.0 + 1e-12) && bw >= w - 2.0 * slack,
            "width {bw} of {w}"
        );
        assert!(
            bh <= h * (1.0 + 1e-12) && bh >= h - 2.0 * slack,
            "height {bh} of {h}"
        );
        if bw < w * (1.0 - 1e-9) || bh < h * (1.0 - 1e-9) {
            shrunk += 1;
        }
    }
    assert!(
        shrunk > 0,
        "no cut touched a bounding box: the test shows nothing"
    );
}

#[test]
fn mass_properties_equal_a_triangulation_from_the_vertex_mean() {
    let mut s = mixed_cells(9);
    s.irregularity = 2.0;
    s.convex = false;
    s.random_orientation = true;
    for p in generate(&s, 200, 9) {
        let (area, centroid, polar) = fan_properties(p.shape.vertices());
        let size = p.shape.radius;
        assert!((p.shape.area - area).abs() <= 1e-12 * area, "area");
        assert!(
            (p.shape.centroid - centroid).norm() <= 1e-12 * size,
            "centroid"
        );
        assert!(
            centroid.norm() <= 1e-12 * size,
            "the frame origin is the centroid"
        );
        assert!(
            (p.shape.polar_moment - polar).abs() <= 1e-12 * polar,
            "polar moment"
        );
    }
}

#[test]
fn test1_realizes_the_6_2_1_size_ratio_within_three_sigma() {
    let s = GeometryStats::from_toml_str(TEST1).expect("test1");
    let n = 9000;
    let particles = generate(&s, n, 2024);
    let mut counts = [0usize; 3];
    for p in &particles {
        assert_eq!(p.fraction, 0);
        assert_eq!(p.cell.0, p.cell.1, "only the diagonal has rates");
        counts[p.cell.0] += 1;
        assert_eq!(p.density, 1800.0);
    }
    for (k, expected) in [6.0 / 9.0, 2.0 / 9.0, 1.0 / 9.0].into_iter().enumerate() {
        assert!(
            within_three_sigma(counts[k], n, expected),
            "cell {k}: {counts:?}"
        );
    }
}

#[test]
fn test1_pentagons_are_regular_with_the_area_of_their_cell() {
    let s = GeometryStats::from_toml_str(TEST1).expect("test1");
    // a unit regular pentagon with a vertex at 45 degrees, measured with the platform's trig
    let unit: Vec<Vec2> = (0..5)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_4 + 2.0 * std::f64::consts::PI * k as f64 / 5.0;
            Vec2::new(a.cos(), a.sin())
        })
        .collect();
    let (lo, hi) = bounds(&unit);
    assert!(
        ((hi.x - lo.x) - (hi.y - lo.y)).abs() < 1e-14,
        "its bounding box is square"
    );
    let unit_area = 2.5 * (72f64.to_radians()).sin();
    for p in generate(&s, 300, 8) {
        let side = s.fractions[0].horizontal_sizes[p.cell.1];
        let scale = side / (hi.x - lo.x);
        let expected = unit_area * scale * scale;
        assert!((p.shape.area - expected).abs() <= 1e-12 * expected);
        assert_eq!(p.shape.vertices().len(), 5);
        assert_eq!(p.corners_cut, 0, "108-degree corners are not cut");
    }
}

#[test]
fn test2_realizes_1_to_6_squares_to_disks_with_true_squares_and_true_disks() {
    let s = GeometryStats::from_toml_str(TEST2).expect("test2");
    let n = 7000;
    let particles = generate(&s, n, 77);
    let squares = particles.iter().filter(|p| p.fraction == 0).count();
    assert!(
        within_three_sigma(squares, n, 1.0 / 7.0),
        "{squares} squares of {n}"
    );
    for p in &particles {
        assert_eq!(p.density, 2400.0);
        match p.fraction {
            0 => {
                assert_eq!(p.shape.kind, ShapeKind::Polygon);
                assert_eq!(p.shape.vertices().len(), 4);
                assert_eq!(p.corners_cut, 0);
                assert!(
                    (p.shape.area - 4e-6).abs() <= 1e-12 * 4e-6,
                    "{}",
                    p.shape.area
                );
                for a in interior_angles(p.shape.vertices()) {
                    assert!((a.to_degrees() - 90.0).abs() < 1e-9);
                }
            }
            1 => {
                assert_eq!(p.shape.kind, ShapeKind::Disk);
                assert!(p.shape.vertices().is_empty());
                assert!((p.shape.radius - 0.285e-3).abs() <= 1e-15 * 0.285e-3);
                let area = std::f64::consts::PI * 0.285e-3 * 0.285e-3;
                assert!((p.shape.area - area).abs() <= 1e-14 * area);
            }
            other => panic!("fraction {other}"),
        }
    }
}

#[test]
fn same_seed_gives_identical_shapes_bit_for_bit() {
    let mut s = mixed_cells(7);
    s.irregularity = 0.8;
    s.convex = false;
    s.random_orientation = true;
    s.min_corner_angle_deg = 100.0;
    let a = generate(&s, 400, 99);
    let b = generate(&s, 400, 99);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
}

#[test]
fn generated_bits_are_pinned_across_machines() {
    // FNV-1a of the bits of 100 particles; change only with a deliberate change of the algorithm
    let mut s = mixed_cells(6);
    s.irregularity = 0.7;
    s.convex = false;
    s.random_orientation = true;
    s.min_corner_angle_deg = 90.0;
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for word in bits(&generate(&s, 100, 1)) {
        for byte in word.to_le_bytes() {
            hash = (hash ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    assert_eq!(hash, 0x0bc0_846b_3f9e_192b, "hash {hash:#018x}");
}

#[test]
fn different_seeds_give_different_shapes() {
    let mut s = mixed_cells(6);
    s.irregularity = 0.5;
    s.random_orientation = true;
    let a = generate(&s, 20, 1);
    let b = generate(&s, 20, 2);
    let differing = a.iter().zip(&b).filter(|(p, q)| p.shape != q.shape).count();
    assert!(differing >= 19, "only {differing} of 20 differ");
    // without irregularity and rotation, only the cell choice is random
    let regular = GeometryStats::from_toml_str(TEST1).expect("test1");
    let cells = |seed| {
        generate(&regular, 50, seed)
            .iter()
            .map(|p| p.cell)
            .collect::<Vec<_>>()
    };
    assert_ne!(cells(1), cells(2));
}

#[test]
fn regular_pentagon_has_equal_edges_108_degree_angles_and_consistent_contact_data() {
    let s = single(5, 0.1, 0.1);
    let p = generate(&s, 1, 0).remove(0);
    let sh = &p.shape;
    assert_eq!(sh.len(), 5);
    let l0 = sh.edge_length(0);
    for i in 0..5 {
        let next = sh.vertices()[(i + 1) % 5];
        let edge = next - sh.vertices()[i];
        assert!((sh.edge_length(i) - l0).abs() <= 1e-12 * l0, "edges equal");
        assert!(
            (edge.norm() - sh.edge_length(i)).abs() <= 1e-12 * l0,
            "l_i is the edge length"
        );
        assert!(
            (sh.edge_dir(i) * sh.edge_length(i) - edge).norm() <= 1e-12 * l0,
            "e_i"
        );
        assert!((sh.edge_dir(i).norm() - 1.0).abs() < 1e-12);
        assert!(
            sh.normals()[i].dot(&sh.edge_dir(i)).abs() < 1e-12,
            "normals orthogonal"
        );
        assert!((sh.normals()[i].norm() - 1.0).abs() < 1e-12);
        // outward: the centroid (origin) is behind every edge
        assert!(sh.normals()[i].dot(&sh.vertices()[i]) > 0.0);
        let b = sh.bisectors()[i];
        let (before, after) = (sh.normals()[(i + 4) % 5].dot(&b), sh.normals()[i].dot(&b));
        assert!((b.norm() - 1.0).abs() < 1e-12, "unit bisector");
        assert!(
            (before - after).abs() < 1e-12 && after > 0.0,
            "bisector splits the corner"
        );
        // for a regular polygon the bisector points from the centre through the vertex
        assert!(cross(b, sh.vertices()[i]).abs() <= 1e-12 * sh.radius);
    }
    for a in interior_angles(sh.vertices()) {
        assert!((a.to_degrees() - 108.0).abs() < 1e-9);
    }
    // the inscribed radius is the apothem, and delta follows sa_depth_ratio
    let apothem = l0 / (2.0 * 36f64.to_radians().tan());
    assert!((sh.inscribed_radius - apothem).abs() <= 1e-12 * apothem);
    assert!((sh.delta - 0.2 * apothem).abs() <= 1e-12 * apothem);
}

#[test]
fn realized_report_counts_areas_and_masses_of_the_particles() {
    let s = GeometryStats::from_toml_str(BASE).expect("base");
    let particles = generate(&s, 600, 6);
    let thickness = 0.25;
    let r = RealizedStats::from_particles(&s, &particles, thickness);
    assert_eq!(r.count, 600);
    assert_eq!(r.unmatched, 0);
    assert_eq!(r.fractions.iter().map(|f| f.count).sum::<usize>(), 600);
    let mass: f64 = particles
        .iter()
        .map(|p| p.density * p.shape.area * thickness)
        .sum();
    assert!((r.total_mass - mass).abs() <= 1e-12 * mass);
    let area: f64 = particles.iter().map(|p| p.shape.area).sum();
    assert!((r.total_area - area).abs() <= 1e-12 * area);
    assert!((r.fractions[1].requested_share - 2.0 / 3.0).abs() < 1e-15);
    for (k, f) in r.fractions.iter().enumerate() {
        let mine: Vec<_> = particles.iter().filter(|p| p.fraction == k).collect();
        assert_eq!(f.count, mine.len());
        let mean = mine.iter().map(|p| p.shape.area).sum::<f64>() / mine.len() as f64;
        assert!((f.mean_area.expect("non-empty") - mean).abs() <= 1e-12 * mean);
        assert_eq!(f.cells.iter().map(|c| c.count).sum::<usize>(), f.count);
    }
    // fraction 0 has two drawable cells of four; fraction 1 all six
    assert_eq!(r.fractions[0].cells.len(), 2);
    assert_eq!(r.fractions[1].cells.len(), 6);
    let cuts: usize = particles.iter().map(|p| p.corners_cut).sum();
    assert_eq!(r.corners_cut, cuts);
    let lo = r.min_angle_deg.expect("polygons");
    assert!(lo >= 60.0 * (1.0 - 1e-6) && r.max_angle_deg.expect("polygons") < 180.0);
    let table = r.to_string();
    for needle in [
        "requested vs realized",
        "requested",
        "realized",
        "(1, 2)",
        "total mass",
    ] {
        assert!(table.contains(needle), "{needle} missing in\n{table}");
    }
}

#[test]
fn per_fraction_overrides_replace_the_global_keys() {
    // globally irregular and rotated; fraction 0 overrides both: axis-aligned true squares
    let text = BASE.replace(
        "ratio = 1.0",
        "ratio = 1.0\nirregularity = 0.0\nrandom_orientation = false",
    );
    let s = GeometryStats::from_toml_str(&text).expect("overrides load");
    let p0 = s.params(0).expect("fraction 0");
    let p1 = s.params(1).expect("fraction 1");
    assert_eq!((p0.irregularity, p0.random_orientation), (0.0, false));
    assert_eq!((p1.irregularity, p1.random_orientation), (0.3, true));
    assert!(s.params(2).is_none());
    let particles = generate(&s, 400, 12);
    // fraction 1 keeps the global keys: areas vary within a cell, boxes are rotated
    let (mut areas, mut rotated) = (Vec::new(), 0);
    for p in &particles {
        let (w, h) = cell_size(&s, p);
        let (lo, hi) = bounds(p.shape.vertices());
        if p.fraction == 0 {
            assert!(
                (p.shape.area - w * h).abs() <= 1e-12 * w * h,
                "a square fills its cell"
            );
            assert!(((hi.x - lo.x) - w).abs() <= 1e-12 * w, "and is not rotated");
        } else {
            if p.cell == (0, 0) {
                areas.push(p.shape.area);
            }
            if ((hi.x - lo.x) - w).abs() > 1e-6 * w {
                rotated += 1;
            }
        }
    }
    let spread =
        areas.iter().cloned().fold(0.0, f64::max) - areas.iter().cloned().fold(1.0, f64::min);
    assert!(
        areas.len() > 10 && spread > 0.05 * areas[0],
        "irregular areas: {areas:?}"
    );
    assert!(rotated > 100, "only {rotated} rotated");
}

#[test]
fn generate_in_draws_only_existing_cells_of_positive_rate() {
    let s = GeometryStats::from_toml_str(BASE).expect("base");
    let g = ParticleGenerator::new(&s).expect("valid");
    let mut rng = Rng::new(1);
    let p = g.generate_in(0, (1, 1), &mut rng).expect("a drawable cell");
    assert_eq!((p.fraction, p.cell), (0, (1, 1)));
    assert!(g.generate_in(0, (0, 1), &mut rng).is_none(), "zero rate");
    assert!(
        g.generate_in(2, (0, 0), &mut rng).is_none(),
        "no such fraction"
    );
    assert!(g.generate_in(1, (2, 0), &mut rng).is_none(), "no such cell");
}

#[test]
fn generator_rejects_invalid_statistics() {
    let mut s = single(5, 0.1, 0.1);
    s.fractions[0].density = 0.0;
    let err = ParticleGenerator::new(&s).expect_err("density 0");
    assert_eq!(err.element(), Some("fractions[0].density"));
}

#[test]
fn shape_polygon_rejects_two_vertices_without_panicking() {
    let two = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0)];
    assert!(Shape::polygon(two, 0.2).is_err());
    assert!(Shape::polygon(Vec::new(), 0.2).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn any_seed_and_irregularity_gives_a_valid_simple_polygon(
        seed in any::<u64>(),
        irregularity in 0.0f64..=1.0,
        vertices in 3u32..=12,
        convex in any::<bool>(),
        width in 1e-3f64..1.0,
        aspect in 0.1f64..10.0,
        limit in 0.0f64..=150.0,
    ) {
        let mut s = single(vertices, width, width * aspect);
        s.irregularity = irregularity;
        s.convex = convex;
        s.min_corner_angle_deg = limit;
        for p in generate(&s, 8, seed) {
            let poly = Polygon::new(p.shape.vertices().to_vec());
            prop_assert!(poly.is_ok(), "{:?}", poly);
            if convex {
                prop_assert!(poly.expect("checked").is_convex());
            }
            for a in interior_angles(p.shape.vertices()) {
                prop_assert!(a.to_degrees() >= limit * (1.0 - 1e-6));
            }
            let (lo, hi) = bounds(p.shape.vertices());
            prop_assert!(hi.x - lo.x <= width * (1.0 + 1e-12));
            prop_assert!(hi.y - lo.y <= width * aspect * (1.0 + 1e-12));
        }
    }

    #[test]
    fn very_large_irregularity_still_gives_valid_polygons(
        seed in any::<u64>(),
        irregularity in 1.0f64..1e6,
        vertices in 3u32..=20,
    ) {
        let mut s = single(vertices, 0.05, 0.02);
        s.irregularity = irregularity;
        s.convex = false;
        s.random_orientation = true;
        for p in generate(&s, 8, seed) {
            prop_assert!(Polygon::new(p.shape.vertices().to_vec()).is_ok());
            prop_assert!(p.redraws < mbs_ballast::generate::MAX_DRAFTS);
        }
    }
}

#[test]
fn sizes_beyond_a_micrometre_to_a_hundred_kilometres_name_the_size_and_its_range() {
    for bad in ["1e-200", "1e200"] {
        let err = load_err(&BASE.replacen(
            "horizontal_sizes = [0.01, 0.02]",
            &format!("horizontal_sizes = [{bad}, 0.02]"),
            1,
        ));
        assert_eq!(err.element(), Some("fractions[0].horizontal_sizes[0]"));
        assert!(
            err.to_string()
                .contains(&format!("must lie in [1e-6, 100000], found {bad}")),
            "{err}"
        );
    }
}
