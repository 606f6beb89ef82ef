//! Regressions of contact bugs found while filling the library media.

mod common;
use common::*;
use mbs_ballast::config::PairConfig;
use mbs_ballast::narrow::oracle;
use mbs_core::*;

fn overlap_ratio(sim: &Simulation, i: usize, j: usize) -> f64 {
    let (b, x) = sim.with_coords(medium(sim));
    let q = x.q;
    let wi = mbs_ballast::metrics::world_polygon(&b.shapes()[i], q, i).unwrap();
    let wj = mbs_ballast::metrics::world_polygon(&b.shapes()[j], q, j).unwrap();
    oracle::convex_overlap_area(&wi, &wj) / b.shapes()[i].area
}

// a small square falling corner first at 2 m/s on the face of a large one (soft contacts, no
// gravity): the corner goes about four times the large square's sensitivity depth deep
fn corner_impact() -> Simulation {
    let big = particle(square(0.04), 2600.0, Vec2::zeros(), 0.0, Vec2::zeros(), 0.0);
    let corner = 0.01 * std::f64::consts::SQRT_2;
    let small = particle(
        square(0.02),
        2600.0,
        Vec2::new(0.0, 0.02 + corner + 1e-4),
        std::f64::consts::FRAC_PI_4,
        Vec2::new(0.0, -2.0),
        0.0,
    );
    scene(
        false,
        Vec2::zeros(),
        params(PairConfig::automatic(20.0, 0.1, 0.0)),
        vec![big, small],
        options(Method::VelocityVerlet, 2e-5),
    )
}

// saves `first`, restores it into a fresh simulation of the same model, steps it `steps`
// more times and checks that it ends where the uninterrupted run `whole` is
fn assert_continues_to_the_same_bits(whole: &Simulation, first: &Simulation, steps: usize) {
    let state = State::from_bytes(&first.snapshot().to_bytes()).unwrap();
    let fresh = mbs_ballast::Ballast::new(ballast(first).params().clone()).unwrap();
    let mut second = Simulation::restore(
        first.model().clone(),
        *first.options(),
        vec![Box::new(fresh)],
        state,
    )
    .unwrap();
    for _ in 0..steps {
        second.step().unwrap();
    }
    assert_eq!(whole.snapshot().hash(), second.snapshot().hash());
}

#[test]
fn a_vertex_pressed_deeper_than_the_sensitivity_depth_keeps_its_contact() {
    // a small square falls corner first on the face of a large one (central impact, no
    // gravity); with soft contacts the corner goes ~1.6 cm deep, four times the large square's
    // sensitivity depth (4 mm) but less than its inscribed radius (2 cm): it must bounce off,
    // not pass through
    let corner = 0.01 * std::f64::consts::SQRT_2;
    let mut sim = corner_impact();
    let delta = ballast(&sim).shapes()[0].delta;
    let mut deepest: f64 = 0.0;
    sim.run_until(0.06, &mut |s: &Simulation, _: &StepStats| {
        let q = &s.state().q;
        deepest = deepest.max((0.02 + corner) - (q[4] - q[1]));
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    let v = &sim.state().v;
    eprintln!(
        "deepest penetration {deepest:.3e} m, sensitivity depth {delta:.3e} m, relative velocity {:.3}",
        v[4] - v[1]
    );
    assert!(deepest > 2.0 * delta, "the test must press beyond delta");
    assert!(
        v[4] - v[1] > 1.0,
        "it did not bounce: relative velocity {}",
        v[4] - v[1]
    );
    assert!(
        sim.state().q[4] > sim.state().q[1] + 0.02,
        "it went through"
    );
}

#[test]
fn a_run_restored_while_a_contact_is_tracked_beyond_delta_continues_to_the_same_bits() {
    // the corner impact above; the split falls while the corner is deeper than delta, so the
    // restored run must rebuild the tracked contact from the saved history alone
    let mut whole = corner_impact();
    let mut first = corner_impact();
    for _ in 0..1500 {
        whole.step().unwrap();
    }
    for _ in 0..500 {
        first.step().unwrap();
    }
    let corner = 0.01 * std::f64::consts::SQRT_2;
    let q = &first.state().q;
    let depth = (0.02 + corner) - (q[4] - q[1]);
    assert!(
        ballast(&first).tracked > 0 && depth > ballast(&first).shapes()[0].delta,
        "the split must fall while the corner is tracked beyond delta (depth {depth:.3e} m)"
    );
    assert_continues_to_the_same_bits(&whole, &first, 1000);
}

#[test]
fn equal_squares_face_to_face_with_nearly_coincident_corners_do_not_sink_into_each_other() {
    // the top square lands flush on the bottom one, corners a millionth of a side apart: each
    // corner is nearer the other square's side edge than the face it came through
    let a = 0.002;
    let bottom = particle(
        square(a),
        2400.0,
        Vec2::new(0.0, a / 2.0),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    let top = particle(
        square(a),
        2400.0,
        Vec2::new(1e-6 * a, 1.5 * a + 2e-5),
        1e-7,
        Vec2::zeros(),
        0.0,
    );
    let mut sim = scene(
        true,
        Vec2::new(0.0, -9.81),
        params(PairConfig::automatic(1500.0, 0.4, 0.4)),
        vec![bottom, top],
        options(Method::SymplecticEuler, 2e-6),
    );
    sim.run_until(0.05, &mut ()).unwrap();
    let k = sim.model().nq();
    let ratio = overlap_ratio(&sim, 0, 1);
    eprintln!(
        "overlap {ratio:.3e} of a square, top at {:.6e} m",
        sim.state().q[k + 4]
    );
    assert!(
        ratio < 1e-3,
        "the squares sink into each other: overlap {ratio:.3e}"
    );
    assert!(sim.state().q[k + 4] > 1.49 * a);
}

// The broad phase's strips are chosen from the boxes when a run starts or is restored, so a
// restored run of a wide medium has another layout than the uninterrupted one: the pairs,
// and so the bits, must not depend on it.
#[test]
fn a_run_restored_in_a_medium_of_several_strips_continues_to_the_same_bits() {
    use mbs_ballast::scenes::{Grain, PileScene};
    let scene = PileScene {
        grain: Grain::Pentagon,
        n: 1200,
        per_row: 200,
        aligned: false,
    };
    let options = SimOptions {
        method: Method::SymplecticEuler,
        auto_step: Some(0.5),
        end_time: 1.0,
        ..Default::default()
    };
    let (mut whole, mut first) = (scene.simulation(options), scene.simulation(options));
    assert!(ballast(&first).broad_phase().strip_count() > 2);
    // the bottom row lands after about 900 steps and the rows above it on each other later:
    // at the split half the grains touch another or the floor
    for _ in 0..10_000 {
        whole.step().unwrap();
    }
    for _ in 0..8000 {
        first.step().unwrap();
    }
    let contacts = ballast(&first).loaded_contacts();
    assert!(contacts > scene.n / 2, "{contacts} contacts at the split");
    assert_continues_to_the_same_bits(&whole, &first, 2000);
}

#[test]
fn a_velocity_that_is_not_finite_stops_the_explicit_step_naming_the_particle_and_keeps_the_state() {
    // the explicit updates check their results in the same pass (no second scan when all is
    // well): a NaN must still stop the step, name the coordinate and leave the state as it was
    for method in [Method::SymplecticEuler, Method::VelocityVerlet] {
        let pair = PairConfig::automatic(200.0, 0.3, 0.5);
        let falling = |vel| particle(square(0.01), 2000.0, Vec2::new(0.0, 0.1), 0.0, vel, 0.0);
        let mut particles = vec![falling(Vec2::zeros()); 3];
        particles[1].pose = Pose2::new(Vec2::new(0.1, 0.1), 0.0);
        particles[2].pose = Pose2::new(Vec2::new(0.2, 0.1), 0.0);
        particles[1].vel = Vec2::new(0.0, f64::NAN);
        let gravity = Vec2::new(0.0, -9.81);
        let mut sim = scene(
            false,
            gravity,
            params(pair),
            particles,
            options(method, 1e-4),
        );
        let before = (sim.time(), sim.state_hash());
        match sim.step() {
            Err(CoreError::NonFinite { subsystem, dof, .. }) => {
                assert_eq!(subsystem, "ballast", "{method:?}");
                assert!(dof.starts_with("particle 1 "), "{method:?}: {dof}");
            }
            other => panic!("{method:?}: expected a non-finite coordinate, got {other:?}"),
        }
        assert_eq!((sim.time(), sim.state_hash()), before, "{method:?}");
    }
}
