//! Driven joints reproduce their prescribed motion; reactions of driven bodies are consistent.

mod common;
use common::*;
use mbs_core::*;
use std::sync::Arc;

fn drives() -> Vec<NamedDrive> {
    vec![
        NamedDrive {
            name: "shake".into(),
            drive: Drive::Sine {
                amplitude: 0.004,
                frequency: 35.0,
                phase: 0.2,
                offset: 0.0,
            },
        },
        NamedDrive {
            name: "plunge".into(),
            drive: Drive::SmoothStep {
                start: 0.05,
                end: 0.25,
                from: 0.5,
                to: 0.1,
            },
        },
        NamedDrive {
            name: "tilt".into(),
            drive: Drive::Ramp {
                start: 0.0,
                end: 0.3,
                from: 0.0,
                to: 0.4,
            },
        },
    ]
}

// a tool driven in u, w and rotation, carrying a pendulum on a free rotation
fn tool_model(method: Method) -> Simulation {
    tool_model_with(method, drives())
}

fn tool_model_with(method: Method, drives: Vec<NamedDrive>) -> Simulation {
    let mut tool = body("tool", 12.0, 0.3);
    tool.com = Vec2::new(0.02, -0.1);
    let parts = ModelParts {
        name: "tool".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: vec![tool, body("bob", 1.0, 0.001)],
        joints: vec![
            Joint {
                name: "drive".into(),
                parent: None,
                child: BodyId(0),
                chain: Elementary::planar(
                    Motion::Driven(DriveId(0)),
                    Motion::Driven(DriveId(1)),
                    Motion::Driven(DriveId(2)),
                ),
            },
            Joint {
                name: "hinge".into(),
                parent: Some(BodyId(0)),
                child: BodyId(1),
                chain: arm(0, 0.3),
            },
        ],
        dofs: vec![dof("swing", 1, DofKind::Rotation, 0.3, 0.0)],
        drives,
        ..Default::default()
    };
    let options = SimOptions {
        method,
        step: 2e-4,
        ..Default::default()
    };
    Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap()
}

#[test]
fn driven_body_follows_its_prescribed_motion_exactly() {
    for method in [Method::VelocityVerlet, Method::Bdf2] {
        let mut sim = tool_model(method);
        let d = drives();
        sim.run_until(0.3, &mut |s: &Simulation, _: &StepStats| {
            let t = s.time();
            let k = &s.main().kinematics()[0];
            let (u, w, a) = (d[0].drive.eval(t), d[1].drive.eval(t), d[2].drive.eval(t));
            let tol = 1e-12;
            assert!((k.frame.pos.x - u.value).abs() < tol);
            assert!((k.frame.pos.y - w.value).abs() < tol);
            assert!((k.frame.angle - a.value).abs() < tol);
            // the frame's velocity is the drives' rates
            let r = k.frame.pos - k.com;
            let vo = k.vel + mbs_core::math::cross_sv(k.omega, r);
            assert!((vo.x - u.rate).abs() < 1e-12 && (vo.y - w.rate).abs() < 1e-12);
            assert!((k.omega - a.rate).abs() < 1e-12);
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
    }
}

#[test]
fn reaction_on_a_driven_body_is_mass_times_acceleration_minus_applied_forces() {
    // a lone driven body: the drive must provide m (a - g) and J alpha
    let parts = ModelParts {
        name: "lone".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: vec![body("tool", 5.0, 0.2)],
        joints: vec![Joint {
            name: "drive".into(),
            parent: None,
            child: BodyId(0),
            chain: vec![
                Elementary {
                    axis: ElementaryAxis::TranslateU,
                    motion: Motion::Driven(DriveId(0)),
                },
                Elementary {
                    axis: ElementaryAxis::TranslateW,
                    motion: Motion::Driven(DriveId(1)),
                },
                Elementary {
                    axis: ElementaryAxis::Rotate,
                    motion: Motion::Driven(DriveId(0)),
                },
            ],
        }],
        drives: drives(),
        ..Default::default()
    };
    let options = SimOptions {
        method: Method::Bdf2,
        step: 1e-3,
        ..Default::default()
    };
    let mut sim = Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap();
    let d = drives();
    for _ in 0..150 {
        sim.step().unwrap();
        let t = sim.time();
        let r = sim.reactions().unwrap()[0];
        let (u, w, a) = (d[0].drive.eval(t), d[1].drive.eval(t), d[0].drive.eval(t));
        // com at the frame origin: a_com = (u'', w''), alpha = a''
        let expect = Vec2::new(5.0 * u.accel, 5.0 * (w.accel + 9.81));
        assert!(r.force.iter().all(|x| x.is_finite()));
        assert!(
            (r.force - expect).norm() <= 1e-9 * expect.norm().max(1.0),
            "t {t}: {r:?} vs {expect:?}"
        );
        assert!((r.moment - 0.2 * a.accel).abs() <= 1e-9 * (0.2 * a.accel).abs().max(1.0));
    }
}

#[test]
fn pendulum_on_a_driven_tool_keeps_energy_balance_with_the_drive_work() {
    // a consistency check of the bias terms: the drives do work on the pendulum while they
    // act; once they end (the tool at rest) its energy is constant again
    let mut d = drives();
    d[0].drive = Drive::SmoothStep {
        start: 0.0,
        end: 0.2,
        from: 0.0,
        to: 0.3,
    };
    let mut sim = tool_model_with(Method::Bdf2, d);
    let start = energy(&sim);
    sim.run_until(0.35, &mut ()).unwrap();
    let e0 = energy(&sim);
    sim.run_until(1.35, &mut ()).unwrap();
    let e1 = energy(&sim);
    let scale = 1.0 * 9.81 * 0.3;
    assert!((e0 - start).abs() > 1e-2 * scale, "the drives did no work");
    assert!((e1 - e0).abs() < 1e-4 * scale, "energy {e0} -> {e1}");
}
