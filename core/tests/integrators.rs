//! The integrators: orders of accuracy, stiff stability, energy, policies, restarts.

mod common;
use common::*;
use mbs_core::*;

fn oscillator_error(method: Method, h: f64) -> f64 {
    let omega = 2.0 * std::f64::consts::PI;
    // measured at a phase where no error term cancels, in the energy norm
    let mut sim = oscillator(omega, method, h, JacobianPolicy::BlockDiagonal);
    sim.run_until(0.8, &mut ()).unwrap();
    let t = sim.time();
    let dx = sim.state().q[0] - (omega * t).cos();
    let dv = sim.state().v[0] + omega * (omega * t).sin();
    (dx * dx + (dv / omega) * (dv / omega)).sqrt()
}

#[test]
fn each_method_has_its_order_of_accuracy_on_the_linear_oscillator() {
    let expected = [
        (Method::SymplecticEuler, 1.0),
        (Method::VelocityVerlet, 2.0),
        (Method::ImplicitEuler, 1.0),
        (Method::Bdf2, 2.0),
        (Method::Park, 2.0),
    ];
    for (method, p) in expected {
        let hs = [4e-3, 2e-3, 1e-3];
        let e: Vec<f64> = hs.iter().map(|&h| oscillator_error(method, h)).collect();
        let orders: Vec<f64> = e.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        eprintln!(
            "{}: errors {e:?} observed orders {orders:.3?}",
            method.name()
        );
        for o in orders {
            assert!(
                (o - p).abs() < 0.15,
                "{}: observed order {o:.3}, expected {p}",
                method.name()
            );
        }
    }
}

#[test]
fn implicit_methods_are_stable_at_h_omega_ten() {
    let omega = 100.0;
    let h = 10.0 / omega;
    for method in [Method::ImplicitEuler, Method::Bdf2, Method::Park] {
        let mut sim = oscillator(omega, method, h, JacobianPolicy::Full);
        let mut max_amp: f64 = 0.0;
        for _ in 0..200 {
            sim.step().unwrap();
            max_amp = max_amp.max(sim.state().q[0].abs());
        }
        let last = sim.state().q[0].abs();
        eprintln!("{}: max |x| {max_amp:.3e}, final {last:.3e}", method.name());
        assert!(
            max_amp <= 1.0 + 1e-9,
            "{}: amplitude grew to {max_amp}",
            method.name()
        );
        assert!(
            last < 1e-3,
            "{}: no decay after 200 steps ({last})",
            method.name()
        );
    }
}

#[test]
fn double_pendulum_energy_is_conserved_by_verlet_and_implicit_methods() {
    // (method, step, tolerated relative energy drift over 5 s)
    let cases = [
        (Method::VelocityVerlet, 1e-3, 1e-5),
        (Method::Bdf2, 1e-4, 1e-3),
        (Method::Park, 1e-4, 1e-3),
    ];
    for (method, h, tol) in cases {
        let mut sim = double_pendulum(method, h, JacobianPolicy::BlockDiagonal);
        let e0 = energy(&sim);
        let scale = 2.0 * 9.81 * 2.0; // m g L of the system
        let mut worst: f64 = 0.0;
        sim.run_until(5.0, &mut |s: &Simulation, _: &StepStats| {
            worst = worst.max((energy(s) - e0).abs() / scale);
            std::ops::ControlFlow::Continue(())
        })
        .unwrap();
        eprintln!(
            "{} h={h}: max energy drift {worst:.3e} of m g L",
            method.name()
        );
        assert!(worst < tol, "{}: energy drift {worst:.3e}", method.name());
    }
}

#[test]
fn full_and_block_diagonal_policies_give_the_same_trajectory_when_blocks_are_exact() {
    // the main system is one block: both policies factor the same matrix
    let mut a = double_pendulum(Method::Bdf2, 1e-3, JacobianPolicy::BlockDiagonal);
    let mut b = double_pendulum(Method::Bdf2, 1e-3, JacobianPolicy::Full);
    a.run_until(2.0, &mut ()).unwrap();
    b.run_until(2.0, &mut ()).unwrap();
    for i in 0..2 {
        let d = (a.state().q[i] - b.state().q[i]).abs();
        assert!(
            d < 1e-9,
            "dof {i}: {} vs {}",
            a.state().q[i],
            b.state().q[i]
        );
    }
    assert_eq!(a.state().stats.steps, b.state().stats.steps);
}

#[test]
fn newton_converges_quadratically_with_the_analytic_jacobian() {
    // the rope's stiffness is geometric and nonlinear: few iterations per step mean the
    // analytic Jacobian (including the geometric term of the joint chain) is right
    let mut sim = hanging_block(Method::Bdf2, 2e-3, JacobianPolicy::Full);
    let run = sim.run_until(1.0, &mut ()).unwrap().stats;
    eprintln!(
        "hanging block: {:.2} Newton iterations per step, {} rejected",
        run.iterations_per_step(),
        run.rejected
    );
    assert!(
        run.iterations_per_step() <= 3.0,
        "{}",
        run.iterations_per_step()
    );
    assert_eq!(run.rejected, 0);
}

#[test]
fn save_restore_continue_gives_the_same_bits_as_an_uninterrupted_run() {
    for method in Method::ALL {
        let mut whole = hanging_block(method, 1e-3, JacobianPolicy::Full);
        whole.run_until(0.4, &mut ()).unwrap();
        let mut first = hanging_block(method, 1e-3, JacobianPolicy::Full);
        first.run_until(0.2, &mut ()).unwrap();
        let bytes = first.snapshot().to_bytes();
        let state = State::from_bytes(&bytes).unwrap();
        let fresh = hanging_block(method, 1e-3, JacobianPolicy::Full);
        let mut second =
            Simulation::restore(fresh.model().clone(), *fresh.options(), vec![], state)
                .expect("restore");
        second.run_until(0.4, &mut ()).unwrap();
        assert_eq!(
            whole.snapshot().to_bytes(),
            second.snapshot().to_bytes(),
            "{}: restored run differs",
            method.name()
        );
    }
}

#[test]
fn rejected_steps_are_halved_and_recover() {
    // fixed-point iteration (no Jacobian) with a small budget cannot converge on the stiff
    // rope at this step; the step is halved until it does, then grows back to the nominal one
    let mut sim = hanging_block_with(SimOptions {
        method: Method::ImplicitEuler,
        step: 2e-2,
        jacobian: JacobianPolicy::None,
        newton: mbs_core::NewtonOptions {
            tolerance: 1e-8,
            max_iterations: 6,
            max_halvings: 10,
        },
        ..Default::default()
    });
    let run = sim.run_until(0.5, &mut ()).unwrap().stats;
    eprintln!(
        "rejected {} step range [{:.2e}, {:.2e}]",
        run.rejected, run.min_step, run.max_step
    );
    assert!(run.rejected > 0, "no step was rejected");
    assert!(run.min_step < 2e-2);
    assert!(sim.time() >= 0.5 - 1e-12);
}

#[test]
fn a_step_that_cannot_converge_fails_with_a_clear_error_after_the_allowed_halvings() {
    let mut sim = hanging_block_with(SimOptions {
        method: Method::ImplicitEuler,
        step: 0.5,
        jacobian: JacobianPolicy::None,
        newton: mbs_core::NewtonOptions {
            tolerance: 1e-14,
            max_iterations: 1,
            max_halvings: 2,
        },
        ..Default::default()
    });
    let t0 = sim.time();
    let q0 = sim.state().q.clone();
    match sim.step() {
        Err(CoreError::StepFailed { halvings, .. }) => assert_eq!(halvings, 2),
        other => panic!("expected StepFailed, got {other:?}"),
    }
    // the state is the last good one
    assert_eq!(sim.time(), t0);
    assert_eq!(sim.state().q, q0);
}

#[test]
fn adaptive_step_meets_its_tolerance_on_the_oscillator() {
    let omega = 2.0 * std::f64::consts::PI;
    let mut sim = oscillator(omega, Method::Bdf2, 1e-3, JacobianPolicy::Full);
    // the options change apart from the model, which is not rebuilt
    let mut o = *sim.options();
    o.adaptive = Some(mbs_core::AdaptiveOptions {
        tolerance: 1e-7,
        min_step: 1e-6,
        max_step: 0.05,
    });
    sim.set_options(o).unwrap();
    let run = sim.run_until(1.0, &mut ()).unwrap().stats;
    let err = (sim.state().q[0] - (omega * sim.time()).cos()).abs();
    eprintln!(
        "adaptive: {} steps, h in [{:.2e}, {:.2e}], error {err:.2e}",
        run.steps, run.min_step, run.max_step
    );
    // the tolerance is local (per step): the global error stays within steps x tolerance
    assert!(err < run.steps as f64 * 1e-7, "error {err}");
    assert!(run.max_step > 1e-3, "the step never grew");
}
