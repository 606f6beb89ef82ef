//! The schedule: drives whose time counts from a stage's start, drives held, force elements
//! switched on and off, all kept by a checkpoint.

mod common;
use common::*;
use mbs_core::force::{BodyForce, ForceFrame};
use mbs_core::*;
use std::sync::Arc;

const A: f64 = 0.004; // m
const F: f64 = 5.0; // Hz

// a slider driven along u by a sine, and a free slider along u pushed by a ramped force
fn sliders() -> Simulation {
    let parts = ModelParts {
        name: "sliders".into(),
        gravity: Vec2::zeros(),
        bodies: vec![body("driven", 1.0, 0.01), body("pushed", 2.0, 0.01)],
        joints: vec![
            Joint {
                name: "driven".into(),
                parent: None,
                child: BodyId(0),
                chain: vec![Elementary {
                    axis: ElementaryAxis::TranslateU,
                    motion: Motion::Driven(DriveId(0)),
                }],
            },
            Joint {
                name: "pushed".into(),
                parent: None,
                child: BodyId(1),
                chain: vec![Elementary {
                    axis: ElementaryAxis::TranslateU,
                    motion: Motion::Dof(DofId(0)),
                }],
            },
        ],
        dofs: vec![dof("x", 1, DofKind::Translation, 0.0, 0.0)],
        drives: vec![NamedDrive {
            name: "shake".into(),
            drive: Drive::Sine {
                amplitude: A,
                frequency: F,
                phase: 0.0,
                offset: 0.0,
            },
        }],
        forces: vec![ForceSlot {
            name: "push".into(),
            ports: vec![Port::Body(BodyId(1))],
            element: Arc::new(BodyForce {
                force: Vec2::new(4.0, 0.0),
                moment: 0.0,
                point: Vec2::zeros(),
                frame: ForceFrame::World,
                // the force grows from 0 to 4 N over the element's first second
                drive: Some(Drive::Ramp {
                    start: 0.0,
                    end: 1.0,
                    from: 0.0,
                    to: 1.0,
                }),
            }),
        }],
        ..Default::default()
    };
    let options = SimOptions {
        method: Method::VelocityVerlet,
        step: 1e-3,
        ..Default::default()
    };
    Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap()
}

fn driven_u(sim: &Simulation) -> f64 {
    sim.main().kinematics()[0].frame.pos.x
}

#[test]
fn a_held_drive_keeps_its_body_still_and_a_started_one_counts_from_its_start() {
    let mut sim = sliders();
    let shake = sim.model().drive_id("shake").unwrap();
    sim.set_drive_clock(shake, DriveClock::Held { at: 0.0 })
        .unwrap();
    sim.run_until(0.3, &mut ()).unwrap();
    assert_eq!(driven_u(&sim), 0.0);
    let t0 = sim.time();
    sim.start_drive(shake).unwrap();
    sim.run_until(0.42, &mut ()).unwrap();
    let expected = A * (2.0 * std::f64::consts::PI * F * (sim.time() - t0)).sin();
    assert!(
        (driven_u(&sim) - expected).abs() < 1e-12 * A,
        "{} vs {expected}",
        driven_u(&sim)
    );
    // held again: the value stays where it was
    let u = driven_u(&sim);
    sim.hold_drive(shake).unwrap();
    sim.run_until(0.5, &mut ()).unwrap();
    assert!((driven_u(&sim) - u).abs() < 1e-15);
    assert_eq!(sim.main().kinematics()[0].vel.x, 0.0);
}

#[test]
fn a_force_switched_off_does_nothing_and_switched_on_counts_from_the_switch() {
    let mut sim = sliders();
    let push = sim.model().force_index("push").unwrap();
    sim.switch_force(push, false).unwrap();
    sim.run_until(0.5, &mut ()).unwrap();
    assert_eq!(sim.state().q[0], 0.0);
    let t0 = sim.time();
    sim.switch_force(push, true).unwrap();
    sim.run_until(t0 + 0.6, &mut ()).unwrap();
    // x = F0 tau^3 / (6 m) under the ramp F = F0 tau (F0 = 4 N/s, m = 2 kg)
    let tau = sim.time() - t0;
    let expected = 4.0 * tau.powi(3) / (6.0 * 2.0);
    let x = sim.state().q[0];
    assert!(
        (x - expected).abs() < 1e-3 * expected,
        "x = {x}, ramp from the switch gives {expected}"
    );
}

#[test]
fn a_checkpoint_keeps_the_schedule_and_continues_to_the_same_bits() {
    let mut a = sliders();
    let shake = a.model().drive_id("shake").unwrap();
    a.set_drive_clock(shake, DriveClock::Held { at: 0.0 })
        .unwrap();
    a.switch_force(0, false).unwrap();
    a.run_until(0.2, &mut ()).unwrap();
    a.start_drive(shake).unwrap();
    a.switch_force(0, true).unwrap();
    a.run_until(0.35, &mut ()).unwrap();
    let saved = State::from_bytes(&a.snapshot().to_bytes()).unwrap();
    a.run_until(0.6, &mut ()).unwrap();

    let fresh = sliders();
    let mut b =
        Simulation::restore(fresh.model().clone(), *fresh.options(), vec![], saved).unwrap();
    assert_eq!(b.schedule(), a.schedule());
    b.run_until(0.6, &mut ()).unwrap();
    assert_eq!(a.motion_hash(), b.motion_hash());
}

#[test]
fn a_plain_schedule_gives_the_bits_of_absolute_time() {
    // every clock from zero and every element on is what a model without stages means; the
    // explicit plain schedule set at t = 0 must not change a bit
    let mut a = sliders();
    a.run_until(0.4, &mut ()).unwrap();
    let mut b = sliders();
    let plain = Schedule::plain(b.model());
    assert_eq!(b.schedule(), &plain);
    b.set_schedule(plain).unwrap();
    b.run_until(0.4, &mut ()).unwrap();
    assert_eq!(a.motion_hash(), b.motion_hash());
}

#[test]
fn an_extended_model_keeps_the_old_schedule_and_runs_the_new_drives_plainly() {
    let mut sim = sliders();
    let shake = sim.model().drive_id("shake").unwrap();
    sim.set_drive_clock(shake, DriveClock::Held { at: 0.1 })
        .unwrap();
    sim.switch_force(0, false).unwrap();
    let more = ModelParts {
        bodies: vec![body("extra", 1.0, 0.01)],
        joints: vec![Joint {
            name: "extra".into(),
            parent: None,
            child: BodyId(2),
            chain: vec![Elementary {
                axis: ElementaryAxis::TranslateW,
                motion: Motion::Driven(DriveId(1)),
            }],
        }],
        drives: vec![NamedDrive {
            name: "lift".into(),
            drive: Drive::Linear {
                offset: 0.0,
                rate: 1.0,
            },
        }],
        ..Default::default()
    };
    let model = Arc::new(sim.model().extend(more).unwrap());
    sim.extend_model(model).unwrap();
    let s = sim.schedule();
    assert_eq!(s.drives[0], DriveClock::Held { at: 0.1 });
    assert_eq!(s.drives[1], DriveClock::default());
    assert_eq!(s.forces[0], ForceSwitch::Off);
}

#[test]
fn a_schedule_edit_naming_a_missing_drive_or_element_is_refused() {
    let mut sim = sliders();
    let e = sim.start_drive(DriveId(3)).unwrap_err();
    assert!(e.to_string().contains("drive 3"), "{e}");
    let e = sim.switch_force(7, true).unwrap_err();
    assert!(e.to_string().contains("force element 7"), "{e}");
}
