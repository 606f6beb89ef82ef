//! The measures the stages report (docs/physics.md §7): the box's current placement, levels
//! and porosities relative to the moving box, the shrinkage, the highest point over an
//! interval, and segregation. The ground layer on a moving bottom is in `ground_layer.rs`.

mod common;
use common::*;
use mbs_ballast::ballast::{Ballast, NewParticle};
use mbs_ballast::config::*;
use mbs_ballast::hard_box::hard_box;
use mbs_ballast::metrics::{self, Along, BoxFrame, MeasureError, Small, Window};
use mbs_ballast::{BallastParams, Shape};
use mbs_core::*;
use std::f64::consts::{FRAC_PI_4, PI};
use std::sync::Arc;

// a box 1 m wide and 1 m high whose centre line is at u = 0.1
fn box_params() -> BallastParams {
    let mut p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    p.box_.as_mut().unwrap().shift = 0.1;
    p
}

// the hard box of `p`, held displaced by `offset` (m) from its rest pose
fn displaced_box(p: &BallastParams, offset: Vec2) -> Arc<Model> {
    let mut bx = hard_box(p, &[], 0, 0);
    for j in &mut bx.joints {
        j.chain = vec![
            Elementary {
                axis: ElementaryAxis::TranslateU,
                motion: Motion::Constant(offset.x),
            },
            Elementary {
                axis: ElementaryAxis::TranslateW,
                motion: Motion::Constant(offset.y),
            },
        ];
    }
    box_model(bx)
}

fn box_model(bx: mbs_ballast::hard_box::BoxParts) -> Arc<Model> {
    Arc::new(
        Model::build(ModelParts {
            name: "box".into(),
            gravity: Vec2::new(0.0, -9.81),
            bodies: bx.bodies,
            joints: bx.joints,
            drives: bx.drives,
            ..Default::default()
        })
        .unwrap(),
    )
}

// a simulation of `particles` shifted by `offset` (m) in the box of `p` displaced by the same
fn moved_with_the_box(p: &BallastParams, particles: &[NewParticle], offset: Vec2) -> Simulation {
    let mut b = Ballast::new(p.clone()).unwrap();
    b.place_particles(
        particles
            .iter()
            .map(|n| {
                let mut n = n.clone();
                n.pose.pos += offset;
                n
            })
            .collect(),
    );
    Simulation::new(
        displaced_box(p, offset),
        options(Method::VelocityVerlet, 1e-4),
        vec![Box::new(b)],
    )
    .unwrap()
}

fn at(shape: Shape, u: f64, w: f64, angle: f64) -> NewParticle {
    particle(shape, 2000.0, Vec2::new(u, w), angle, Vec2::zeros(), 0.0)
}

fn of_fraction(mut n: NewParticle, fraction: u16) -> NewParticle {
    n.fraction = fraction;
    n
}

// a medium of the given particles, and its coordinates
fn medium_of(particles: Vec<NewParticle>) -> (Ballast, Vec<f64>) {
    let mut b = Ballast::new(box_params()).unwrap();
    b.place_particles(particles);
    let (mut q, mut v) = (vec![0.0; b.ndof()], vec![0.0; b.ndof()]);
    b.write_coordinates(&mut q, &mut v);
    (b, q)
}

// a heap in the box of `box_params`: two rows of squares, a narrower third, a tilted pentagon
// and a disk on top
fn heap() -> Vec<NewParticle> {
    let a = 0.04;
    let mut ps = Vec::new();
    for (row, count) in [(0, 9), (1, 7), (2, 4)] {
        for k in 0..count {
            let u = 0.1 + (k as f64 - (count - 1) as f64 / 2.0) * a;
            ps.push(at(square(a), u, (row as f64 + 0.5) * a, 0.0));
        }
    }
    ps.push(at(regular(5, 0.02), 0.08, 3.0 * a + 0.02, 0.3));
    ps.push(at(Shape::disk(0.015, 0.2), 0.13, 3.0 * a + 0.015, 0.0));
    ps
}

#[test]
fn a_vertically_moved_box_shows_no_shrinkage_of_a_medium_moved_with_it() {
    let p = box_params();
    let rest = moved_with_the_box(&p, &heap(), Vec2::zeros());
    let medium = rest.find::<Ballast>().unwrap();
    let (b, x) = rest.with_coords(medium);
    let s0 = metrics::structure_in_box(&rest, medium);
    // at rest the measure in the box is the world's, bit for bit
    let (lo, hi) = (p.interior().u_lo, p.interior().u_hi);
    assert_eq!(s0, metrics::structure(b, x.q, lo, hi));
    let h0 = s0.top_level;
    let middle0 =
        metrics::top_level_in(b, x.q, &metrics::box_frame(&rest, medium), -0.1, 0.1).unwrap();
    for dw in [0.002, -0.002, 0.5] {
        let moved = moved_with_the_box(&p, &heap(), Vec2::new(0.0, dw));
        let medium = moved.find::<Ballast>().unwrap();
        let s = metrics::structure_in_box(&moved, medium);
        let xi = metrics::shrinkage(h0, s.top_level);
        assert!(xi.abs() < 1e-12, "dw {dw}: shrinkage {xi}");
        assert!((s.porosity - s0.porosity).abs() < 1e-12, "dw {dw}");
        let (b, x) = moved.with_coords(medium);
        let frame = metrics::box_frame(&moved, medium);
        let middle = metrics::top_level_in(b, x.q, &frame, -0.1, 0.1).unwrap();
        assert!(metrics::shrinkage(middle0, middle).abs() < 1e-12, "dw {dw}");
        // measured in the world, the same medium seems to have shrunk by about -dw / H0 (the
        // columns at the ends of the span, which no outline reaches, stay at 0)
        let world = metrics::structure(b, x.q, lo, hi).top_level;
        let seeming = metrics::shrinkage(h0, world);
        assert!(
            seeming * h0 / dw < -0.9 && seeming * h0 / dw > -1.0,
            "dw {dw}: {seeming}"
        );
    }
}

#[test]
fn the_box_offset_is_the_displacement_of_the_vibrating_bottom() {
    let mut p = box_params();
    p.compaction = CompactionConfig {
        horizontal_amplitude: 0.001,
        horizontal_frequency: 5.0,
        vertical_amplitude: 0.002,
        vertical_frequency: 20.0,
    };
    let mut sim = Simulation::new(
        box_model(hard_box(&p, &[], 0, 0)),
        options(Method::VelocityVerlet, 1e-4),
        vec![Box::new(Ballast::new(p.clone()).unwrap())],
    )
    .unwrap();
    let medium = sim.find::<Ballast>().unwrap();
    assert_eq!(metrics::box_offset(&sim, medium), Vec2::zeros());
    sim.run_until(0.0123, &mut ()).unwrap();
    let t = sim.time();
    let (wu, ww) = (2.0 * PI * 5.0, 2.0 * PI * 20.0);
    let expect = Vec2::new(0.001 * (wu * t).sin(), 0.002 * (ww * t).sin());
    let rate = Vec2::new(0.001 * wu * (wu * t).cos(), 0.002 * ww * (ww * t).cos());
    let frame = metrics::box_frame(&sim, medium);
    // to round-off of the amplitudes
    assert!(
        (frame.offset - expect).norm() < 1e-12 * 0.002,
        "{:?}",
        frame.offset
    );
    assert!(
        (frame.velocity - rate).norm() < 1e-12,
        "{:?}",
        frame.velocity
    );
    assert_eq!(frame.bottom, frame.offset.y);
    assert!((frame.u_lo - (0.1 - 0.5 + expect.x)).abs() < 1e-12 * 0.002);
    assert!((frame.u_hi - (0.1 + 0.5 + expect.x)).abs() < 1e-12 * 0.002);
    // a restored simulation, whose main system has not stepped yet, sees the box where it is
    let restored = Simulation::restore(
        sim.model().clone(),
        *sim.options(),
        vec![Box::new(Ballast::new(p.clone()).unwrap())],
        sim.snapshot(),
    )
    .unwrap();
    assert_eq!(metrics::box_frame(&restored, medium), frame);
    // a fixed box and a model without a box are at rest
    let fixed = moved_with_the_box(&box_params(), &[], Vec2::zeros());
    let m = fixed.find::<Ballast>().unwrap();
    assert_eq!(metrics::box_offset(&fixed, m), Vec2::zeros());
    let bare = scene(
        false,
        Vec2::zeros(),
        box_params(),
        vec![],
        options(Method::Bdf2, 1e-3),
    );
    assert_eq!(
        metrics::box_frame(&bare, common::medium(&bare)),
        BoxFrame::at_rest(&box_params().interior())
    );
}

#[test]
fn local_porosity_of_a_window_full_of_one_square_is_zero() {
    // a square of 4 cm on the box's centre line (u = 0.1), on the bottom
    let (b, q) = medium_of(vec![at(square(0.04), 0.1, 0.02, 0.0)]);
    let frame = BoxFrame::at_rest(&box_params().interior());
    let window = |xb, xe, yb, ye| Window {
        name: "core".into(),
        xb,
        xe,
        yb,
        ye,
    };
    let inside = metrics::local_porosity_in(&b, &q, &frame, &window(-0.015, 0.01, 0.005, 0.035));
    assert!(inside.unwrap().abs() < 1e-12);
    // a window over the square's top half and as much air above is half empty
    let half = metrics::local_porosity_in(&b, &q, &frame, &window(-0.02, 0.02, 0.02, 0.06));
    assert!((half.unwrap() - 0.5).abs() < 1e-12);
}

#[test]
fn a_window_that_is_not_a_rectangle_is_refused_naming_it() {
    let (b, q) = medium_of(vec![at(square(0.04), 0.1, 0.02, 0.0)]);
    let frame = BoxFrame::at_rest(&box_params().interior());
    let good = Window {
        name: "left".into(),
        xb: -0.2,
        xe: -0.1,
        yb: 0.0,
        ye: 0.05,
    };
    assert_eq!(good.validate(), Ok(()));
    for (bad, says) in [
        (
            Window {
                xe: -0.3,
                ..good.clone()
            },
            "xe = -0.3 m must be greater than xb",
        ),
        (
            Window {
                ye: 0.0,
                ..good.clone()
            },
            "ye = 0 m must be greater than yb",
        ),
        (
            Window {
                yb: f64::NAN,
                ..good.clone()
            },
            "yb = NaN is not a finite",
        ),
    ] {
        let message = bad.validate().unwrap_err();
        assert!(message.starts_with(says), "{message}");
        let e = metrics::local_porosity_in(&b, &q, &frame, &bad).unwrap_err();
        assert!(matches!(e, MeasureError::Window { .. }));
        assert!(
            e.to_string().starts_with("porosity window \"left\": "),
            "{e}"
        );
    }
}

#[test]
fn local_porosity_window_moves_with_the_box() {
    // a square of 4 cm on the bottom at the centre line, a window over its upper right corner
    let p = box_params();
    let square_on_the_bottom = [at(square(0.04), 0.1, 0.02, 0.0)];
    let window = Window {
        name: "corner".into(),
        xb: 0.0,
        xe: 0.04,
        yb: 0.03,
        ye: 0.05,
    };
    let rest = moved_with_the_box(&p, &square_on_the_bottom, Vec2::zeros());
    let at_rest = metrics::local_porosity_in_box(&rest, medium(&rest), &window).unwrap();
    assert!((at_rest - 0.75).abs() < 1e-12, "{at_rest}");
    for offset in [
        Vec2::new(0.0, 0.002),
        Vec2::new(0.0, -0.002),
        Vec2::new(0.006, -0.004),
    ] {
        let moved = moved_with_the_box(&p, &square_on_the_bottom, offset);
        let m = medium(&moved);
        let porosity = metrics::local_porosity_in_box(&moved, m, &window).unwrap();
        assert!((porosity - at_rest).abs() < 1e-12, "{offset:?}: {porosity}");
        // the window left where the box was at rest sees the square elsewhere
        let (lo, hi) = window.world(&BoxFrame::at_rest(&p.interior()));
        let (b, x) = moved.with_coords(m);
        let fixed = metrics::local_porosity(b, x.q, lo, hi);
        assert!((fixed - at_rest).abs() > 0.025, "{offset:?}: {fixed}");
    }
}

#[test]
fn surface_under_finds_the_highest_point_over_the_interval() {
    // a disk of 1 cm at u = 0, a 2 cm square turned by 45 degrees at u = 0.1 (its top vertex
    // at 3 cm + 1 cm sqrt 2), a disk far away
    let (b, q) = medium_of(vec![
        at(Shape::disk(0.01, 0.2), 0.0, 0.05, 0.0),
        at(square(0.02), 0.1, 0.03, FRAC_PI_4),
        at(Shape::disk(0.01, 0.2), 0.5, 1.0, 0.0),
    ]);
    let tol = 1e-10 * 0.01;
    let under = |u0, u1| metrics::surface_under(&b, &q, u0, u1);
    let near = |got: Option<f64>, want: f64| got.is_some_and(|y| (y - want).abs() < tol);
    // the disk's top, and its flank where the interval ends
    assert!(near(under(-0.005, 0.005), 0.06));
    assert!(near(under(0.005, 0.02), 0.05 + (1e-4f64 - 2.5e-5).sqrt()));
    // the square's top vertex, and its edge where the interval ends left of it
    let top = 0.03 + 0.01 * 2f64.sqrt();
    assert!(near(under(0.095, 0.105), top));
    assert!(near(under(0.09, 0.095), top - 0.005));
    // both: the higher disk wins
    assert!(near(under(-0.02, 0.2), 0.06));
    // nothing, and a reversed interval
    assert_eq!(under(0.2, 0.4), None);
    assert_eq!(under(0.005, -0.005), None);
}

#[test]
fn the_top_level_between_the_slopes_of_a_heap_is_its_middle_height() {
    let (b, q) = medium_of(heap());
    let a = 0.04;
    // over the third row's span the envelope is three rows high, save the pentagon and the
    // disk on top
    let middle = metrics::top_level_between(&b, &q, 0.1 - 2.0 * a, 0.1 + 2.0 * a, 0.0).unwrap();
    let whole = metrics::structure(&b, &q, -0.4, 0.6);
    assert!(middle > 3.0 * a && middle < 3.0 * a + 0.02, "{middle}");
    assert!(whole.top_level < middle, "{} vs {middle}", whole.top_level);
    // over the span the structure covers it is the structure's level, bit for bit
    let (lo, hi) = (whole.surface[0].0, whole.surface[whole.surface.len() - 1].0);
    let dx = whole.surface[1].0 - whole.surface[0].0;
    let span = metrics::top_level_between(&b, &q, lo - dx / 2.0, hi + dx / 2.0, 0.0).unwrap();
    assert!((span - whole.top_level).abs() < 1e-12 * a);
    // an interval of no width is refused
    assert_eq!(
        metrics::top_level_between(&b, &q, 0.1, 0.1, 0.0),
        Err(MeasureError::Interval { u0: 0.1, u1: 0.1 })
    );
}

#[test]
fn shrinkage_is_the_relative_fall_of_the_top_level() {
    assert!((metrics::shrinkage(0.5, 0.45) - 0.1).abs() < 1e-15);
    assert_eq!(metrics::shrinkage(0.5, 0.5), 0.0);
    assert!(metrics::shrinkage(0.5, 0.55) < 0.0);
    assert!(metrics::shrinkage(0.0, 0.1).is_nan());
}

// a row of disks at the bottom, 2.5 cm apart from u = -0.2, of the given kinds: small disks
// (5 mm, fraction 1) and big ones (1 cm, fraction 0)
fn row(kinds: &str, w: f64) -> Vec<NewParticle> {
    kinds
        .chars()
        .enumerate()
        .map(|(k, c)| {
            let u = -0.2 + 0.025 * k as f64;
            match c {
                's' => of_fraction(at(Shape::disk(0.005, 0.2), u, w + 0.005, 0.0), 1),
                _ => of_fraction(at(Shape::disk(0.01, 0.2), u, w + 0.01, 0.0), 0),
            }
        })
        .collect()
}

#[test]
fn small_disks_on_the_left_of_big_ones_give_a_strongly_negative_position_index() {
    let (b, q) = medium_of(row("ssssssssssbbbbbbbbbb", 0.0));
    let s = metrics::segregation(&b, &q, Along::Position, 4, Small::SmallestFraction).unwrap();
    assert!(s.index < -0.8, "{}", s.index);
    assert_eq!(s.bins.len(), 4);
    assert_eq!(s.bins.iter().map(|b| b.particles).sum::<usize>(), 20);
    assert_eq!(s.bins[0].small_fraction, 1.0);
    assert_eq!(s.bins[3].small_fraction, 0.0);
    assert_eq!(s.bins[0].from, -0.2);
    assert_eq!(s.bins[3].to, -0.2 + 0.025 * 19.0);
    // mirrored, the index changes sign
    let (b, q) = medium_of(row("bbbbbbbbbbssssssssss", 0.0));
    let s = metrics::segregation(&b, &q, Along::Position, 4, Small::SmallestFraction).unwrap();
    assert!(s.index > 0.8, "{}", s.index);
}

#[test]
fn a_mixed_row_of_disks_gives_a_segregation_index_near_zero() {
    let (b, q) = medium_of(row("sbbssbbssbbssbbssbbs", 0.0));
    let s = metrics::segregation(&b, &q, Along::Position, 5, Small::SmallestFraction).unwrap();
    assert!(s.index.abs() < 1e-9, "{}", s.index);
    for bin in &s.bins {
        assert_eq!(bin.small_fraction, 0.5, "{bin:?}");
    }
}

#[test]
fn small_disks_under_big_ones_give_a_positive_depth_index() {
    let mut ps = row("ssssssssssssssss", 0.0);
    ps.extend(row("ssssssssssssssss", 0.01));
    ps.extend(row("bbbbbbbbbbbbbbbb", 0.02));
    ps.extend(row("bbbbbbbbbbbbbbbb", 0.04));
    let (b, q) = medium_of(ps);
    let s = metrics::segregation(&b, &q, Along::Depth, 3, Small::SmallestFraction).unwrap();
    assert!(s.index > 0.8, "{}", s.index);
    // the top row of big disks lies one radius below the surface (6 cm), the lowest small
    // disks 5.5 cm
    let r = 0.01;
    assert!((s.bins[0].from - r).abs() < 1e-10 * r, "{:?}", s.bins[0]);
    assert!(
        (s.bins[2].to - 5.5 * r).abs() < 1e-10 * r,
        "{:?}",
        s.bins[2]
    );
    assert_eq!(s.bins[0].small_fraction, 0.0);
    assert_eq!(s.bins[2].small_fraction, 1.0);
}

#[test]
fn a_radius_threshold_picks_the_small_grains_of_one_fraction() {
    let mut ps = row("ssssssssssbbbbbbbbbb", 0.0);
    for p in &mut ps {
        p.fraction = 0;
    }
    let (b, q) = medium_of(ps);
    // one fraction: every grain is of the smallest, nothing is segregated
    let s = metrics::segregation(&b, &q, Along::Position, 4, Small::SmallestFraction).unwrap();
    assert_eq!(s.index, 0.0);
    let s = metrics::segregation(&b, &q, Along::Position, 4, Small::RadiusBelow(0.0075)).unwrap();
    assert!(s.index < -0.8, "{}", s.index);
    assert_eq!(
        metrics::segregation(&b, &q, Along::Position, 4, Small::RadiusBelow(-1.0)),
        Err(MeasureError::SmallRadius(-1.0))
    );
    assert_eq!(
        metrics::segregation(&b, &q, Along::Depth, 0, Small::SmallestFraction),
        Err(MeasureError::NoBins)
    );
}
