//! Static and frictional checks (docs/physics.md §8.2, §8.3): penetration at
//! rest, a stack's bottom reaction, an incline below and above the friction angle, tipping of
//! a tall block, momentum in a free collision.

mod common;
use common::*;
use mbs_ballast::config::{PairConfig, SurfaceRole};
use mbs_core::*;

const G: f64 = 9.81;

fn settle(sim: &mut Simulation, t: f64) {
    sim.run_until(t, &mut ()).unwrap();
}

// a 1 cm disk at rest 0.1 mm above the floor
fn disk_above_the_floor() -> mbs_ballast::ballast::NewParticle {
    particle(
        mbs_ballast::Shape::disk(0.01, 0.2),
        2600.0,
        Vec2::new(0.0, 0.0101),
        0.0,
        Vec2::zeros(),
        0.0,
    )
}

#[test]
fn disk_at_rest_penetrates_g_over_k_c_squared() {
    let f_c = 100.0;
    let k_c = 2.0 * std::f64::consts::PI * f_c;
    let p = disk_above_the_floor();
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(f_c, 0.5, 0.0)),
        vec![p],
        options(Method::Bdf2, 2e-5),
    );
    settle(&mut sim, 0.15);
    let k = sim.model().nq();
    let pen = 0.01 - sim.state().q[k + 1];
    let exact = G / (k_c * k_c);
    eprintln!("disk penetration {pen:.6e} m, exact {exact:.6e} m");
    assert!((pen - exact).abs() < 1e-3 * exact);
}

#[test]
fn a_disk_on_manual_constants_penetrates_its_weight_over_the_stiffness() {
    // manual mode: the stiffness c (N/m) and damping mu (N s/m, per metre of thickness) are
    // given, not derived from a frequency; at rest the penetration is m g / c
    let c = 2.0e5;
    let pair = PairConfig {
        stiffness: Some(c),
        damping: Some(500.0),
        friction: 0.0,
        ..Default::default()
    };
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(pair),
        vec![disk_above_the_floor()],
        options(Method::Bdf2, 2e-5),
    );
    settle(&mut sim, 0.15);
    let k = sim.model().nq();
    let pen = 0.01 - sim.state().q[k + 1];
    let exact = ballast(&sim).masses()[0] * G / c;
    eprintln!("manual penetration {pen:.6e} m, m g / c = {exact:.6e} m");
    assert!(
        (pen - exact).abs() < 1e-3 * exact,
        "penetration {pen:.6e} m, m g / c = {exact:.6e} m"
    );
}

#[test]
fn square_on_two_contacts_penetrates_g_over_two_k_c_squared() {
    let f_c = 100.0;
    let k_c = 2.0 * std::f64::consts::PI * f_c;
    let p = particle(
        square(0.02),
        2600.0,
        Vec2::new(0.0, 0.0101),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(f_c, 0.5, 0.3)),
        vec![p],
        options(Method::Bdf2, 2e-5),
    );
    settle(&mut sim, 0.15);
    let k = sim.model().nq();
    let pen = 0.01 - sim.state().q[k + 1];
    let exact = G / (2.0 * k_c * k_c);
    eprintln!("square penetration {pen:.6e} m, exact {exact:.6e} m");
    assert!((pen - exact).abs() < 1e-3 * exact);
}

#[test]
fn each_surface_role_carries_a_disk_with_its_own_contact_constants() {
    // the particles' own constants give 100 Hz; the floor's role alone gets 160 Hz, so the
    // penetration at rest tells which constants the contact used
    let (f_particle, f_role) = (100.0, 160.0);
    let k_role = 2.0 * std::f64::consts::PI * f_role;
    for role in [
        SurfaceRole::HorizontalWall,
        SurfaceRole::VerticalWall,
        SurfaceRole::External,
    ] {
        let mut p = params(PairConfig::automatic(f_particle, 0.5, 0.0));
        let own = Some(PairConfig::automatic(f_role, 0.5, 0.0));
        match role {
            SurfaceRole::HorizontalWall => p.contact.horizontal_wall = own,
            SurfaceRole::VerticalWall => p.contact.vertical_wall = own,
            SurfaceRole::External => p.contact.external = own,
        }
        let mut floor = floor_body(1.0);
        floor.surface.as_mut().unwrap().tag = role.tag();
        let disk = disk_above_the_floor();
        let mut sim = scene_over(
            Some(floor),
            Vec2::new(0.0, -G),
            p,
            vec![disk],
            options(Method::Bdf2, 2e-5),
        );
        settle(&mut sim, 0.15);
        let k = sim.model().nq();
        let pen = 0.01 - sim.state().q[k + 1];
        let exact = G / (k_role * k_role);
        assert!(
            (pen - exact).abs() < 1e-3 * exact,
            "{role:?}: penetration {pen:.6e} m, {exact:.6e} m with the role's constants"
        );
    }
}

// `count` copies of `shape` (height `size`) on the floor, 0.1 mm apart, each shifted right by
// `shift` (m) from the one below, friction 0.5
fn stack(shape: mbs_ballast::Shape, size: f64, count: usize, shift: f64) -> Simulation {
    let ps: Vec<_> = (0..count)
        .map(|i| {
            particle(
                shape.clone(),
                2600.0,
                Vec2::new(shift * i as f64, size / 2.0 + i as f64 * (size + 1e-4)),
                0.0,
                Vec2::zeros(),
                0.0,
            )
        })
        .collect();
    scene(
        true,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(200.0, 0.5, 0.5)),
        ps,
        options(Method::Bdf2, 2e-5),
    )
}

#[test]
fn bottom_reaction_of_a_resting_stack_equals_its_weight() {
    let a = 0.02;
    let mut sim = stack(square(a), a, 3, 0.0005);
    // the slight offsets make the stack rock; its kinetic energy decays below 1e-18 J by 0.8 s
    settle(&mut sim, 0.8);
    assert!(
        sim.kinetic_energy() < 1e-15,
        "not at rest: {}",
        sim.kinetic_energy()
    );
    let b = ballast(&sim);
    let weight: f64 = b.masses().iter().sum::<f64>() * G;
    let r = b.body_reactions(1)[0];
    eprintln!("bottom reaction {:?}, weight {weight}", r.force);
    // the particles push the floor down with their weight
    assert!(
        (r.force.y + weight).abs() < 1e-6 * weight,
        "{} vs {}",
        r.force.y,
        -weight
    );
    assert!(r.force.x.abs() < 1e-6 * weight);
}

// a square on the floor under gravity tilted by `alpha`: returns (u at t1, u at t2, v at t1, v at t2)
fn incline(tan_alpha: f64, friction: f64, w: f64, h: f64) -> (Simulation, usize) {
    let alpha = tan_alpha.atan();
    let g = Vec2::new(G * alpha.sin(), -G * alpha.cos());
    let p = particle(
        rectangle(w, h),
        2600.0,
        Vec2::new(0.0, h / 2.0),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    let sim = scene(
        true,
        g,
        params(PairConfig::automatic(200.0, 0.3, friction)),
        vec![p],
        options(Method::Bdf2, 2e-5),
    );
    let k = sim.model().nq();
    (sim, k)
}

#[test]
fn block_below_the_friction_angle_stays_stuck() {
    let (mut sim, k) = incline(0.4, 0.5, 0.02, 0.02);
    settle(&mut sim, 0.1);
    let u1 = sim.state().q[k];
    settle(&mut sim, 0.3);
    let u2 = sim.state().q[k];
    eprintln!("stuck block: u(0.1) = {u1:.3e} m, u(0.3) = {u2:.3e} m");
    // no drift after settling, and the elastic tangential deflection stays tiny
    assert!((u2 - u1).abs() < 1e-9 * 0.02, "creep {}", u2 - u1);
    assert!(u2.abs() < 1e-3 * 0.02);
}

#[test]
fn block_above_the_friction_angle_slides_with_g_sin_minus_f_cos() {
    let (tan_alpha, f) = (0.8, 0.5);
    let (mut sim, k) = incline(tan_alpha, f, 0.02, 0.02);
    settle(&mut sim, 0.05);
    let (t1, v1) = (sim.time(), sim.state().v[k]);
    settle(&mut sim, 0.2);
    let (t2, v2) = (sim.time(), sim.state().v[k]);
    let a = (v2 - v1) / (t2 - t1);
    let alpha = f64::atan(tan_alpha);
    let exact = G * (alpha.sin() - f * alpha.cos());
    eprintln!("sliding block: a = {a:.5} m/s^2, exact {exact:.5}");
    assert!((a - exact).abs() < 0.01 * exact);
}

#[test]
fn tall_block_tips_above_w_over_h_and_stands_below() {
    // w/h = 1/3 and friction 1: it cannot slide below 45 degrees
    for (tan_alpha, tips) in [(0.25, false), (0.45, true)] {
        let (mut sim, k) = incline(tan_alpha, 1.0, 0.01, 0.03);
        settle(&mut sim, 0.4);
        let phi = sim.state().q[k + 2];
        eprintln!("tall block tan(alpha) = {tan_alpha}: angle {phi:.4} rad");
        if tips {
            assert!(phi.abs() > 0.3, "did not tip: {phi}");
        } else {
            assert!(phi.abs() < 1e-3, "tipped: {phi}");
        }
    }
}

#[test]
fn free_collision_conserves_linear_momentum_to_round_off() {
    let a = particle(
        regular(5, 0.012),
        2600.0,
        Vec2::new(-0.03, 0.001),
        0.1,
        Vec2::new(1.0, 0.0),
        3.0,
    );
    let b = particle(
        regular(5, 0.009),
        1800.0,
        Vec2::new(0.03, -0.002),
        -0.4,
        Vec2::new(-0.5, 0.1),
        0.0,
    );
    let mut sim = scene(
        false,
        Vec2::zeros(),
        params(PairConfig::automatic(500.0, 0.3, 0.5)),
        vec![a, b],
        options(Method::SymplecticEuler, 1e-6),
    );
    let m = ballast(&sim).masses().to_vec();
    let momentum = |s: &Simulation| {
        let v = &s.state().v;
        Vec2::new(m[0] * v[0] + m[1] * v[3], m[0] * v[1] + m[1] * v[4])
    };
    let p0 = momentum(&sim);
    let mut touched = false;
    sim.run_until(0.08, &mut |s: &Simulation, _: &StepStats| {
        touched |= ballast(s).loaded_contacts() > 0;
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    assert!(touched, "the particles never met");
    let p1 = momentum(&sim);
    eprintln!("momentum {p0:?} -> {p1:?}");
    assert!((p1 - p0).norm() <= 1e-12 * p0.norm());
    // and the collision did something
    assert!((sim.state().v[0] - 1.0).abs() > 0.1);
}

#[test]
fn force_factor_of_a_resting_disk_stack_sums_the_weights_each_disk_carries() {
    let r = 0.01;
    let mut sim = stack(mbs_ballast::Shape::disk(r, 0.2), 2.0 * r, 2, 0.0);
    settle(&mut sim, 0.3);
    let b = ballast(&sim);
    let w: Vec<f64> = b.masses().iter().map(|m| m * G).collect();
    let ff = b.force_factor();
    eprintln!("force factor {ff:?}, weights {w:?}");
    // the upper disk carries its weight on one contact; the lower one feels that contact
    // and the floor's, which carries both weights
    let expected = [w[1] + (w[0] + w[1]), w[1]];
    for (f, e) in ff.iter().zip(expected) {
        assert!((f - e).abs() < 1e-6 * e, "{f} vs {e}");
    }
}
