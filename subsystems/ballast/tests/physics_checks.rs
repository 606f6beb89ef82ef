//! The medium's physical checks of every step: a grain far below the floor and a grain faster
//! than falling and impacts can make it are refused at once, naming the grain; a grain at
//! rest passes.

mod common;

use common::*;
use mbs_ballast::config::PairConfig;
use mbs_core::*;

// one 5 cm square at `pos` (m) moving at `vel` (m/s), in the 1 m box's interior, under gravity
fn one_grain(pos: Vec2, vel: Vec2) -> Simulation {
    let options = SimOptions {
        method: Method::VelocityVerlet,
        step: 1e-4,
        ..Default::default()
    };
    scene(
        true,
        Vec2::new(0.0, -9.81),
        params(PairConfig::automatic(100.0, 0.3, 0.5)),
        vec![particle(square(0.05), 2600.0, pos, 0.0, vel, 0.0)],
        options,
    )
}

// the first step's refusal
fn refusal(mut sim: Simulation) -> String {
    match sim.step() {
        Err(e @ CoreError::Unphysical(_)) => e.to_string(),
        other => panic!("not refused: {other:?}"),
    }
}

#[test]
fn a_grain_far_below_the_floor_is_refused_naming_it() {
    // the margin is the interior's size, 1 m, so 2 m below the floor is out
    let e = refusal(one_grain(Vec2::new(0.0, -2.0), Vec2::zeros()));
    assert!(
        e.contains("particle 0") && e.contains("distance below the floor"),
        "{e}"
    );
    assert!(e.contains("went through a wall or the floor"), "{e}");
}

#[test]
fn a_grain_faster_than_a_fall_from_the_top_can_make_it_is_refused() {
    // 4 sqrt(2 g 1 m) = 17.7 m/s is the limit in the empty 1 m box
    let e = refusal(one_grain(Vec2::new(0.0, 0.5), Vec2::new(30.0, 0.0)));
    assert!(e.contains("particle 0") && e.contains("speed"), "{e}");
    let limit = 4.0 * (2.0f64 * 9.81 * 1.0).sqrt();
    assert!(e.contains(&format!("beyond the {limit:.3e} m/s")), "{e}");
}

#[test]
fn a_grain_falling_in_the_box_passes_every_check() {
    let mut sim = one_grain(Vec2::new(0.0, 0.5), Vec2::new(1.0, 0.0));
    for _ in 0..2000 {
        sim.step().unwrap();
    }
    assert!(ballast(&sim).worst_check[1] > 0.0);
}
