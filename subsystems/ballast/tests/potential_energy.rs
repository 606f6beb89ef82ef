//! The medium's potential energy (docs/physics.md §7): its particles' weight and the springs
//! of its contacts, in the simulation's total.

mod common;
use common::*;
use mbs_ballast::config::PairConfig;
use mbs_core::*;

const G: f64 = 9.81;

#[test]
fn a_disk_at_rest_on_the_floor_adds_its_height_times_its_weight_and_its_contacts_spring() {
    // a 1 cm disk on manual constants settles on one contact carrying its weight: the spring
    // holds (m g)^2 / (2 c); friction 0, so no tangential spring
    let c = 2.0e5;
    let pair = PairConfig {
        stiffness: Some(c),
        damping: Some(500.0),
        friction: 0.0,
        ..Default::default()
    };
    let disk = particle(
        mbs_ballast::Shape::disk(0.01, 0.2),
        2600.0,
        Vec2::new(0.0, 0.0101),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(pair),
        vec![disk],
        options(Method::Bdf2, 2e-5),
    );
    sim.run_until(0.15, &mut ()).unwrap();
    let m = ballast(&sim).masses()[0];
    let w = sim.state().q[sim.model().nq() + 1];
    let spring = sim.potential_energy() - m * G * w;
    let exact = (m * G).powi(2) / (2.0 * c);
    // the penetration is within 1e-3 of m g / c at this time (analytic_static.rs), its square
    // within 2e-3
    assert!(
        (spring - exact).abs() < 2e-3 * exact,
        "contact spring {spring:.6e} J, (m g)^2 / 2c = {exact:.6e} J"
    );
}

#[test]
fn a_falling_disk_trades_potential_for_kinetic_energy_to_round_off() {
    // no contact and no ground layer: velocity Verlet integrates a constant force exactly
    let disk = particle(
        mbs_ballast::Shape::disk(0.01, 0.2),
        2600.0,
        Vec2::new(0.0, 0.5),
        0.3,
        Vec2::new(0.2, 0.0),
        1.0,
    );
    let mut sim = scene(
        false,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(100.0, 0.3, 0.5)),
        vec![disk],
        options(Method::VelocityVerlet, 1e-4),
    );
    let e0 = sim.kinetic_energy() + sim.potential_energy();
    let p0 = sim.potential_energy();
    sim.run_until(0.2, &mut ()).unwrap();
    let fall = p0 - sim.potential_energy();
    // 0.2 s of free fall: g t^2 / 2 = 0.196 m of height given up
    let m = ballast(&sim).masses()[0];
    assert!(
        (fall - m * G * 0.5 * G * 0.04).abs() < 1e-9 * fall,
        "{fall} J"
    );
    let e = sim.kinetic_energy() + sim.potential_energy();
    assert!((e - e0).abs() < 1e-12 * e0.abs(), "{e0} J then {e} J");
}
