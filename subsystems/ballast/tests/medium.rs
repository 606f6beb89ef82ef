//! The medium: infill forms and checks, feeding, the ground layer, adding and shifting
//! particles.

mod common;
use common::*;
use mbs_ballast::ballast::{Ballast, NewParticle};
use mbs_ballast::config::*;
use mbs_ballast::{BallastError, infill};
use mbs_core::*;

const PENTAGONS: &str = r#"
version = 1
convex = true
irregularity = 0.2
[[fractions]]
vertices = 5
ratio = 1.0
density = 2600.0
horizontal_sizes = [0.02]
vertical_sizes = [0.02]
rates = [[1.0]]
"#;

fn generated(n: usize, seed: u64) -> Vec<mbs_ballast::generate::GeneratedParticle> {
    let stats = mbs_ballast::bst::GeometryStats::from_toml_str(PENTAGONS).unwrap();
    let g = mbs_ballast::generate::ParticleGenerator::new(&stats).unwrap();
    g.generate_many(n, &mut Rng::new(seed))
}

#[test]
fn sinusoidal_infill_follows_its_lower_boundary_without_overlaps() {
    let mut p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    p.infill.method = InfillMethod::Sinusoidal;
    p.infill.width = 0.4;
    p.infill.bottom = 0.01;
    p.infill.amplitude = 0.05;
    p.infill.wavelength = Some(0.4);
    p.infill.gap = 0.001;
    let placed = infill::place(&p, generated(120, 1)).unwrap();
    infill::check_no_overlap(&placed).unwrap();
    // the lowest particle under the crest (u = 0.1) sits about an amplitude higher than the
    // lowest under the trough (u = -0.1)
    let lowest = |u: f64| {
        placed
            .iter()
            .filter(|q| (q.pose.pos.x - u).abs() < 0.02)
            .map(|q| q.pose.pos.y)
            .fold(f64::INFINITY, f64::min)
    };
    let rise = lowest(0.1) - lowest(-0.1);
    assert!((rise - 0.05).abs() < 0.015, "rise {rise}");
}

// A row's gap used to be written into the skyline at the height of the particle before it,
// lowering a taller neighbour of the row below; a particle of the next row then sat inside
// that neighbour (found with 2,000 test1 pentagons in a box 8 m wide).
#[test]
fn a_gap_over_a_taller_neighbour_does_not_lower_the_skyline() {
    let mut p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    p.infill.width = 1.0;
    p.infill.bottom = 0.0;
    p.infill.gap = 0.1;
    let piece = |w: f64, h: f64| mbs_ballast::generate::GeneratedParticle {
        shape: rectangle(w, h),
        fraction: 0,
        cell: (0, 0),
        density: 2600.0,
        corners_cut: 0,
        redraws: 0,
    };
    // row 1: a square and a tall bar at u in [0.1, 0.45]; row 2: a flat plate whose gap
    // reaches over the bar's left edge, then one on the bar; row 3: a plate ending over the bar
    let pieces = vec![
        piece(0.5, 0.5),
        piece(0.35, 1.0),
        piece(0.55, 0.1),
        piece(0.3, 0.1),
        piece(0.62, 0.1),
    ];
    let placed = infill::place(&p, pieces).unwrap();
    infill::check_no_overlap(&placed).unwrap();
    let bar_top = placed[1].pose.pos.y + 0.5;
    let last_bottom = placed[4].pose.pos.y - 0.05;
    assert!(
        last_bottom >= bar_top + p.infill.gap - 1e-12,
        "the last plate starts at {last_bottom}, under the bar's top {bar_top}"
    );
}

#[test]
fn overlapping_placement_is_rejected_naming_the_pair() {
    let shape = regular(5, 0.01);
    let mk = |x: f64| NewParticle {
        shape: shape.clone(),
        density: 2600.0,
        fraction: 0,
        pose: Pose2::new(Vec2::new(x, 0.05), 0.0),
        vel: Vec2::zeros(),
        omega: 0.0,
    };
    let r = infill::check_no_overlap(&[mk(0.0), mk(0.1), mk(0.015)]);
    assert_eq!(r, Err(BallastError::Overlap { a: 0, b: 2 }));
    assert!(infill::check_no_overlap(&[mk(0.0), mk(0.1), mk(0.03)]).is_ok());
    // two thin bars crossing like a '+': no vertex of either is inside the other
    let bar = |angle: f64| NewParticle {
        shape: rectangle(0.1, 0.01),
        density: 2600.0,
        fraction: 0,
        pose: Pose2::new(Vec2::new(0.5, 0.5), angle),
        vel: Vec2::zeros(),
        omega: 0.0,
    };
    let r = infill::check_no_overlap(&[bar(0.0), bar(std::f64::consts::FRAC_PI_2)]);
    assert_eq!(r, Err(BallastError::Overlap { a: 0, b: 1 }));
}

// one pentagon 0.6 m up, above a feeding's drop height of 0.5 m (feed speed 0.8 m/s), moving
// at `velocity` (m/s), under gravity, with velocity Verlet at 0.1 ms
fn one_above_the_drop_height(velocity: Vec2) -> Simulation {
    let mut p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    p.feeding = Some(FeedingConfig {
        drop_height: 0.5,
        feed_speed: 0.8,
    });
    let one = particle(
        regular(5, 0.01),
        2600.0,
        Vec2::new(0.0, 0.6),
        0.0,
        velocity,
        0.0,
    );
    scene(
        false,
        Vec2::new(0.0, -9.81),
        p,
        vec![one],
        options(Method::VelocityVerlet, 1e-4),
    )
}

#[test]
fn a_particle_above_the_drop_height_falls_at_the_feed_speed_then_under_gravity() {
    let mut sim = one_above_the_drop_height(Vec2::new(0.0, -0.8));
    // above the drop height: constant speed, no gravity
    sim.run_until(0.1, &mut ()).unwrap();
    assert!(
        (sim.state().v[1] + 0.8).abs() < 1e-12,
        "{}",
        sim.state().v[1]
    );
    assert!(!ballast(&sim).info()[0].fed);
    // a run restored while the particle is not yet fed goes on as this one (the gravity flag
    // of the per-step record comes back from the saved one)
    let state = State::from_bytes(&sim.snapshot().to_bytes()).unwrap();
    let fresh = Ballast::new(ballast(&sim).params().clone()).unwrap();
    let mut restored = Simulation::restore(
        sim.model().clone(),
        *sim.options(),
        vec![Box::new(fresh)],
        state,
    )
    .unwrap();
    restored.run_until(0.3, &mut ()).unwrap();
    // it crosses 0.5 m at t = 0.125 s, then accelerates for good
    sim.run_until(0.3, &mut ()).unwrap();
    assert_eq!(restored.state_hash(), sim.state_hash());
    assert!(ballast(&sim).info()[0].fed);
    let expect = -0.8 - 9.81 * (0.3 - 0.125);
    assert!(
        (sim.state().v[1] - expect).abs() < 0.01,
        "{} vs {expect}",
        sim.state().v[1]
    );
}

#[test]
fn the_ground_layer_gives_the_terminal_speed_m_g_over_mu() {
    let mut p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    p.ground_layer = Some(GroundLayerConfig {
        damping: 7.5,
        angular_damping: 1.3,
        height: 10.0,
    });
    let one = particle(
        regular(5, 0.02),
        2600.0,
        Vec2::new(0.0, 5.0),
        0.0,
        Vec2::zeros(),
        3.0,
    );
    let mut sim = scene(
        false,
        Vec2::new(0.0, -9.81),
        p,
        vec![one],
        options(Method::Bdf2, 1e-3),
    );
    let m = ballast(&sim).masses()[0];
    // the grain falls freely through where the box's floor would be (the scene has no box
    // bodies), which the physical checks refuse
    sim.set_physics_checks(false);
    // the relaxation time is m / mu = 0.33 s: after 6 s the speed is terminal
    sim.run_until(6.0, &mut ()).unwrap();
    let terminal = -m * 9.81 / 7.5;
    assert!(
        (sim.state().v[1] - terminal).abs() < 1e-6 * terminal.abs(),
        "{} vs {terminal}",
        sim.state().v[1]
    );
    // the spin decays with the rate eta / J
    assert!(sim.state().v[2].abs() < 1e-3);
}

#[test]
fn particles_added_to_a_running_medium_join_it() {
    let p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    let first = particle(
        regular(5, 0.01),
        2600.0,
        Vec2::new(0.0, 0.011),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    let mut sim = scene(
        true,
        Vec2::new(0.0, -9.81),
        p,
        vec![first],
        options(Method::VelocityVerlet, 1e-4),
    );
    sim.run_until(0.05, &mut ()).unwrap();
    let t = sim.time();
    let more = (0..3)
        .map(|k| {
            particle(
                regular(5, 0.01),
                2600.0,
                Vec2::new(0.03 * k as f64 - 0.03, 0.1),
                0.0,
                Vec2::zeros(),
                0.0,
            )
        })
        .collect();
    let h = medium(&sim);
    sim.edit(h, |b, c| b.add_particles(c, more, t)).unwrap();
    sim.run_until(0.4, &mut ()).unwrap();
    let (b, x) = sim.with_coords(h);
    assert_eq!(b.len(), 4);
    assert_eq!(b.info()[3].birth, t);
    let q = x.q;
    // the first particle stayed put; the new ones fell onto the floor
    assert!(
        (q[0]).abs() < 1e-3 && (q[1] - 0.0081).abs() < 3e-3,
        "{} {}",
        q[0],
        q[1]
    );
    for i in 1..4 {
        assert!(
            q[3 * i + 1] < 0.05,
            "particle {i} did not fall: {}",
            q[3 * i + 1]
        );
    }
}

#[test]
fn selected_particles_shift_by_id_and_by_rectangle() {
    let p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    let ps: Vec<_> = (0..4)
        .map(|k| {
            particle(
                regular(5, 0.01),
                2600.0,
                Vec2::new(0.05 * k as f64, 0.5),
                0.0,
                Vec2::zeros(),
                0.0,
            )
        })
        .collect();
    let mut sim = scene(
        false,
        Vec2::zeros(),
        p,
        ps,
        options(Method::VelocityVerlet, 1e-4),
    );
    sim.step().unwrap();
    let h = medium(&sim);
    let (b, c) = sim.with_coords(h);
    let chosen = b.select_in_rectangle(c, Vec2::new(0.04, 0.4), Vec2::new(0.11, 0.6));
    assert_eq!(chosen, vec![1, 2]);
    sim.edit(h, |b, c| b.shift_particles(c, &chosen, Vec2::new(0.0, 0.1)))
        .unwrap()
        .unwrap();
    assert_eq!(
        sim.edit(h, |b, c| b.shift_particles(c, &[99], Vec2::zeros()))
            .unwrap(),
        Err(BallastError::UnknownParticle(99))
    );
    sim.step().unwrap();
    let q = sim.coords(h.index()).q;
    assert!((q[4] - 0.6).abs() < 1e-9 && (q[7] - 0.6).abs() < 1e-9);
    assert!((q[1] - 0.5).abs() < 1e-9 && (q[10] - 0.5).abs() < 1e-9);
    let _ = Ballast::new(params(PairConfig::automatic(1.0, 0.0, 0.0))).unwrap();
}

#[test]
fn the_box_walls_follow_width_height_thickness_and_shift() {
    let mut p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    p.box_ = Some(BoxConfig {
        width: 0.6,
        height: 0.5,
        wall_thickness: 0.05,
        shift: 0.2,
    });
    let parts = mbs_ballast::hard_box::hard_box(&p, &[], 0, 0);
    let (l, r, d, h) = (0.2 - 0.3, 0.2 + 0.3, 0.05, 0.5);
    // (name, role, lower-left, upper-right) of each outline, in world coordinates
    let expected = [
        ("box.left", SurfaceRole::VerticalWall, (l - d, -d), (l, h)),
        ("box.right", SurfaceRole::VerticalWall, (r, -d), (r + d, h)),
        (
            "box.bottom",
            SurfaceRole::HorizontalWall,
            (l - d, -d),
            (r + d, 0.0),
        ),
    ];
    assert_eq!(parts.bodies.len(), 3);
    for (body, (name, role, lo, hi)) in parts.bodies.iter().zip(expected) {
        assert_eq!(body.name, name);
        let surface = body.surface.as_ref().unwrap();
        assert_eq!(surface.tag, role.tag(), "{name}");
        let v = surface.outline.vertices();
        assert_eq!(v.len(), 4, "{name}");
        assert!(
            mbs_core::geometry::signed_area(v) > 0.0,
            "{name} is counter-clockwise"
        );
        let (a, b) = mbs_core::geometry::bounds(v);
        let tol = 1e-12;
        assert!(
            (a.x - lo.0).abs() < tol
                && (a.y - lo.1).abs() < tol
                && (b.x - hi.0).abs() < tol
                && (b.y - hi.1).abs() < tol,
            "{name}: {a:?} {b:?}"
        );
    }
    // no compaction: fixed bodies, no drives
    assert!(parts.drives.is_empty());
}

#[test]
fn the_vertical_translation_lifts_every_placed_particle_by_its_value() {
    let mut p = params(PairConfig::automatic(100.0, 0.3, 0.5));
    p.infill.width = 0.3;
    p.infill.gap = 0.001;
    let at_rest = infill::place(&p, generated(40, 3)).unwrap();
    p.infill.vertical_translation = 0.07;
    let lifted = infill::place(&p, generated(40, 3)).unwrap();
    assert_eq!(at_rest.len(), 40);
    for (a, b) in at_rest.iter().zip(&lifted) {
        assert_eq!(a.pose.pos.x, b.pose.pos.x);
        assert!((b.pose.pos.y - a.pose.pos.y - 0.07).abs() < 1e-12);
    }
}

// a medium of the given particles, and its coordinates
fn medium_of(particles: Vec<NewParticle>) -> (Ballast, Vec<f64>) {
    let mut b = Ballast::new(params(PairConfig::automatic(100.0, 0.3, 0.5))).unwrap();
    b.place_particles(particles);
    let (mut q, mut v) = (vec![0.0; b.ndof()], vec![0.0; b.ndof()]);
    b.write_coordinates(&mut q, &mut v);
    (b, q)
}

#[test]
fn porosity_and_top_level_of_three_rows_of_squares_with_a_gappy_middle_row() {
    // rows of eight squares of side a over [-4a, 4a]: full at the bottom and the top, every
    // other square in the middle, so that S = 8a x 3a, S1 = 20 a^2 and the porosity is 1/6
    let a = 0.02;
    let mut ps = Vec::new();
    for row in 0..3 {
        for k in 0..8 {
            if row == 1 && k % 2 == 1 {
                continue;
            }
            let c = Vec2::new(-3.5 * a + k as f64 * a, (row as f64 + 0.5) * a);
            ps.push(particle(square(a), 2000.0, c, 0.0, Vec2::zeros(), 0.0));
        }
    }
    let (b, q) = medium_of(ps);
    let s = mbs_ballast::metrics::structure(&b, &q, -4.0 * a, 4.0 * a);
    let tol = 1e-9;
    assert!((s.top_level - 3.0 * a).abs() < tol * a, "{}", s.top_level);
    assert!((s.occupied_area - 24.0 * a * a).abs() < tol * a * a);
    assert!((s.particle_area - 20.0 * a * a).abs() < tol * a * a);
    assert!((s.porosity - 1.0 / 6.0).abs() < tol, "{}", s.porosity);
    // the local porosity of the middle row alone is one half
    let mid = mbs_ballast::metrics::local_porosity(
        &b,
        &q,
        Vec2::new(-4.0 * a, a),
        Vec2::new(4.0 * a, 2.0 * a),
    );
    assert!((mid - 0.5).abs() < tol, "{mid}");
}

#[test]
fn a_particle_whose_box_is_refreshed_onto_a_wall_touches_it_in_the_same_detection() {
    // the bodies are tested against each particle's box as it is after the refresh: a disk
    // moved from high above the floor into it must touch it at once, although the box it
    // had does not reach the floor
    let model = model_over(Some(floor_body(1.0)), Vec2::zeros());
    let mut main = MainSystem::new(model);
    let mut b = Ballast::new(params(PairConfig::automatic(100.0, 0.3, 0.5))).unwrap();
    let high = particle(
        mbs_ballast::Shape::disk(0.01, 0.2),
        2000.0,
        Vec2::new(0.0, 0.5),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    b.place_particles(vec![high]);
    let ctx = StepContext {
        t: 0.0,
        t_start: 0.0,
        h: 1e-5,
        gravity: Vec2::zeros(),
        policy: JacobianPolicy::BlockDiagonal,
        point: 0,
    };
    let none = Coords { q: &[], v: &[] };
    main.prepare(&ctx, none).unwrap();
    // the disk 0.1 mm into the floor, at rest
    let (q, v) = ([0.0, 0.0099, 0.0], [0.0; 3]);
    let x = Coords { q: &q, v: &v };
    b.prepare(&ctx, x).unwrap();
    assert!(
        b.broad_phase().boxes()[0].min.y > 0.4,
        "the box is still the high one"
    );
    b.detect(&ctx, x, &main).unwrap();
    assert!(
        b.broad_phase().boxes()[0].min.y < 0.0,
        "the box was refreshed"
    );
    assert_eq!(b.contacts().len(), 1, "the disk touches the floor");
    assert_eq!(b.contacts()[0].e, mbs_ballast::ballast::BodyRef::Body(0));
}

// regression: a grain of the feeding's column knocked upwards by the medium below drifted
// without gravity for ever (the track bed's fill never came to rest)
#[test]
fn a_particle_above_the_drop_height_that_a_contact_turns_upwards_falls_back_under_gravity() {
    // as it leaves a contact below it: above the drop height, moving up and sideways
    let mut sim = one_above_the_drop_height(Vec2::new(0.3, 0.2));
    sim.run_until(0.1, &mut ()).unwrap();
    assert!(ballast(&sim).info()[0].fed, "gravity is on");
    // it rises 2 mm and comes back down, at 0.2 - 9.81 t but for the step and a half before
    // gravity acted (velocity Verlet averages a step's two accelerations)
    let expect = 0.2 - 9.81 * (0.1 - 1.5e-4);
    assert!(
        (sim.state().v[1] - expect).abs() < 1e-9,
        "{} vs {expect}",
        sim.state().v[1]
    );
}
