//! The ground layer (docs/physics.md §3.4) rides on the box's bottom: its level is `height`
//! above the bottom where the bottom is now, and its drag acts on the velocity relative to the
//! bottom, so a particle moving with a moving bottom feels none of it.

mod common;
use common::*;
use mbs_ballast::BallastParams;
use mbs_ballast::Shape;
use mbs_ballast::ballast::{Ballast, NewParticle};
use mbs_ballast::config::*;
use mbs_core::*;
use std::sync::Arc;

// the manual's ground layer, 4 cm thick
fn with_layer(mut p: BallastParams) -> BallastParams {
    p.ground_layer = Some(GroundLayerConfig {
        damping: 7.5,
        angular_damping: 1.3,
        height: 0.04,
    });
    p
}

// a floor (top face at w = 0 in its frame) moved by `chain`, with `drives`, under `gravity`
fn floor_scene(
    chain: Vec<Elementary>,
    drives: Vec<NamedDrive>,
    gravity: Vec2,
    particles: Vec<NewParticle>,
    method: Method,
) -> Simulation {
    let model = Arc::new(
        Model::build(ModelParts {
            name: "floor".into(),
            gravity,
            bodies: vec![floor_body(1.0)],
            joints: vec![Joint {
                name: "floor".into(),
                parent: None,
                child: BodyId(0),
                chain,
            }],
            drives,
            ..Default::default()
        })
        .unwrap(),
    );
    let mut b = Ballast::new(with_layer(params(PairConfig::automatic(100.0, 0.3, 0.5)))).unwrap();
    b.place_particles(particles);
    Simulation::new(model, options(method, 1e-4), vec![Box::new(b)]).unwrap()
}

fn moving(shape: Shape, pos: Vec2, vel: Vec2) -> NewParticle {
    particle(shape, 2600.0, pos, 0.0, vel, 0.0)
}

// the floor's chain and drives: it moves at the constant velocity `vel` (m/s)
fn at_constant_velocity(vel: Vec2) -> (Vec<Elementary>, Vec<NamedDrive>) {
    let driven = |axis, d: usize| Elementary {
        axis,
        motion: Motion::Driven(DriveId(d)),
    };
    let linear = |name: &str, rate| NamedDrive {
        name: name.into(),
        drive: Drive::Linear { offset: 0.0, rate },
    };
    (
        vec![
            driven(ElementaryAxis::TranslateU, 0),
            driven(ElementaryAxis::TranslateW, 1),
        ],
        vec![linear("u", vel.x), linear("w", vel.y)],
    )
}

#[test]
fn the_ground_layer_damps_velocity_relative_to_the_moving_bottom() {
    // the floor moves at (0.5, 0.1) m/s and a 2 cm square rests on it, moving with it
    let floor = Vec2::new(0.5, 0.1);
    let (chain, drives) = at_constant_velocity(floor);
    let a = 0.02;
    let g = 9.81;
    let mut sim = floor_scene(
        chain,
        drives,
        Vec2::new(0.0, -g),
        vec![moving(square(a), Vec2::new(0.0, a / 2.0), floor)],
        Method::VelocityVerlet,
    );
    sim.run_until(0.3, &mut ()).unwrap();
    let (b, x) = sim.with_coords(medium(&sim));
    let m = b.masses()[0];
    // it keeps the floor's horizontal speed, and the floor carries its weight without any
    // horizontal push: the layer does not drag it
    assert!((x.v[0] - floor.x).abs() < 1e-9 * floor.x, "{}", x.v[0]);
    let reaction = b.body_reactions(1)[0].force;
    assert!(reaction.x.abs() < 1e-9 * m * g, "{reaction:?}");
    assert!((reaction.y + m * g).abs() < 1e-3 * m * g, "{reaction:?}");

    // without gravity, two disks float 1 cm above the same floor: one moves with it, the
    // other 0.1 m/s faster along it
    let (chain, drives) = at_constant_velocity(floor);
    let disk = || Shape::disk(0.005, 0.2);
    let slip = Vec2::new(0.1, 0.0);
    let mut sim = floor_scene(
        chain,
        drives,
        Vec2::zeros(),
        vec![
            moving(disk(), Vec2::new(-0.3, 0.015), floor),
            moving(disk(), Vec2::new(0.3, 0.015), floor + slip),
        ],
        Method::VelocityVerlet,
    );
    let t_end = 0.05;
    sim.run_until(t_end, &mut ()).unwrap();
    let (b, x) = sim.with_coords(medium(&sim));
    // the first keeps the floor's velocity bit for bit
    assert_eq!((x.v[0], x.v[1]), (floor.x, floor.y));
    // the other relaxes towards it at the rate d / m, still 1 cm above the floor
    let expect = slip.x * (-7.5 * t_end / b.masses()[1]).exp();
    let relative = x.v[3] - floor.x;
    assert!(
        (relative - expect).abs() < 1e-3 * expect,
        "{relative} vs {expect}"
    );
    assert!((x.q[4] - (0.015 + floor.y * t_end)).abs() < 1e-10 * 0.005);
}

#[test]
fn the_ground_layer_level_follows_the_bottom() {
    // the floor held 0.5 m down; without gravity, a disk 2 cm above it is in the layer, one at
    // w = 2 cm (52 cm above it) is not; both move at 0.1 m/s along the floor
    for method in [Method::VelocityVerlet, Method::Bdf2] {
        let chain = vec![Elementary {
            axis: ElementaryAxis::TranslateW,
            motion: Motion::Constant(-0.5),
        }];
        let vel = Vec2::new(0.1, 0.0);
        let disk = || Shape::disk(0.005, 0.2);
        let mut sim = floor_scene(
            chain,
            vec![],
            Vec2::zeros(),
            vec![
                moving(disk(), Vec2::new(0.0, -0.48), vel),
                moving(disk(), Vec2::new(0.0, 0.02), vel),
            ],
            method,
        );
        let t_end = 0.05;
        sim.run_until(t_end, &mut ()).unwrap();
        let (b, x) = sim.with_coords(medium(&sim));
        let expect = vel.x * (-7.5 * t_end / b.masses()[0]).exp();
        assert!(
            (x.v[0] - expect).abs() < 1e-3 * expect,
            "{method:?}: {} vs {expect}",
            x.v[0]
        );
        assert_eq!(x.v[3], vel.x, "{method:?}");
    }
}
