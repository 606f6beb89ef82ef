//! The physical checks of every accepted step: a diverging run is stopped at the step that
//! reaches a limit, and the state it keeps is the last one that passed every check, except
//! that symplectic Euler, which evaluates the forces at a step's start, finds a state's
//! contacts too deep only in the step after it.

mod common;

use common::beads::Beads;
use mbs_core::*;
use std::sync::Arc;

/// The beads' check limit (m): ten times their initial distance from rest.
const LIMIT: f64 = 1.0;

// one bead (omega = 20 rad/s, stable step 0.1 s) stepped by `method` at `ratio` times its
// stable step, checked as `check` says
fn bead(method: Method, ratio: f64, check: Option<Seen>) -> Simulation {
    let model = Model::build(ModelParts {
        name: "beads".into(),
        gravity: Vec2::zeros(),
        ..Default::default()
    })
    .unwrap();
    let options = SimOptions {
        method,
        step: ratio * 0.1,
        ..Default::default()
    };
    let mut beads = Beads::new(&[0.0]);
    beads.check = check.map(|s| (LIMIT, s));
    Simulation::new(Arc::new(model), options, vec![Box::new(beads)]).unwrap()
}

// the bead's distance from rest after every step of an unchecked run, until it passes 10 LIMIT
fn unchecked_path(method: Method, ratio: f64) -> Vec<(f64, f64, f64)> {
    let mut sim = bead(method, ratio, None);
    let mut path = vec![(sim.time(), sim.state().q[0], sim.state().v[0])];
    while path.last().unwrap().1.abs() < 10.0 * LIMIT {
        sim.step().unwrap();
        path.push((sim.time(), sim.state().q[0], sim.state().v[0]));
        assert!(path.len() < 10_000, "the bead does not diverge");
    }
    path
}

// runs the checked bead to its failure and returns the error and the state kept
fn fail(method: Method, ratio: f64, seen: Seen) -> (CoreError, (f64, f64, f64)) {
    let mut sim = bead(method, ratio, Some(seen));
    let e = loop {
        if let Err(e) = sim.step() {
            break e;
        }
        assert!(sim.time() < 1e3, "the checked bead never failed");
    };
    (e, (sim.time(), sim.state().q[0], sim.state().v[0]))
}

#[test]
fn a_step_whose_new_state_is_beyond_its_limit_is_refused_and_its_start_is_kept() {
    let path = unchecked_path(Method::VelocityVerlet, 1.2);
    let first_beyond = path.iter().position(|p| p.1.abs() >= LIMIT).unwrap();
    let (e, kept) = fail(Method::VelocityVerlet, 1.2, Seen::NewState);
    assert!(matches!(e, CoreError::Unphysical(_)), "{e}");
    assert_eq!(kept, path[first_beyond - 1]);
}

#[test]
fn symplectic_euler_keeps_the_first_state_its_evaluation_finds_beyond_the_limit_and_says_so() {
    // the step from state k evaluates at k and finds it beyond the limit: k is kept, the
    // first state beyond it, not a later one
    let path = unchecked_path(Method::SymplecticEuler, 1.2);
    let first_beyond = path.iter().position(|p| p.1.abs() >= LIMIT).unwrap();
    let (e, kept) = fail(Method::SymplecticEuler, 1.2, Seen::LastEvaluation);
    assert_eq!(kept, path[first_beyond]);
    let m = e.to_string();
    assert!(
        m.contains("symplectic Euler measures a state's contacts in the step after it"),
        "{m}"
    );
}

#[test]
fn the_refusal_names_the_body_the_quantity_and_the_step_against_the_stable_step() {
    let (e, _) = fail(Method::SymplecticEuler, 3.0, Seen::NewState);
    let m = e.to_string();
    for part in [
        "bead 0",
        "\"beads\"",
        "distance from rest",
        "beyond the 1.000e0 m",
        "the step 3.000e-1 s is 3.00x the stable step 1.000e-1 s",
    ] {
        assert!(m.contains(part), "{part:?} is not in: {m}");
    }
}

#[test]
fn a_stable_run_passes_every_check_to_its_end() {
    let mut sim = bead(Method::SymplecticEuler, 0.5, Some(Seen::LastEvaluation));
    let mut go_on = |_: &Simulation, _: &StepStats| std::ops::ControlFlow::Continue(());
    let end = sim.run_until(20.0, &mut go_on).unwrap();
    assert_eq!(end.ending, Ending::EndTime);
}

#[test]
fn without_the_checks_the_diverging_run_goes_on_past_the_limit() {
    let mut sim = bead(Method::VelocityVerlet, 1.2, Some(Seen::NewState));
    sim.set_physics_checks(false);
    while sim.state().q[0].abs() < 10.0 * LIMIT {
        sim.step().unwrap();
    }
}
