//! Observers steer the one run loop, and options live apart from the model.

mod common;

use common::*;
use mbs_core::*;
use std::ops::ControlFlow;

#[test]
fn an_observer_criterion_stops_the_run_at_the_step_it_is_met_with_its_reason() {
    let mut sim = hanging_block(Method::Bdf2, 1e-3, JacobianPolicy::Full);
    let mut seen = 0u32;
    let out = sim
        .run_until(1.0, &mut |s: &Simulation, _: &StepStats| {
            seen += 1;
            if s.time() >= 0.05 - 1e-12 {
                ControlFlow::Break(Stop::Done("reached 50 ms".into()))
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap();
    assert_eq!(out.ending, Ending::Stopped("reached 50 ms".into()));
    assert_eq!(out.stats.steps, 50);
    assert_eq!(seen, 50);
    assert!(
        (sim.time() - 0.05).abs() < 1e-12,
        "stopped at {}",
        sim.time()
    );
}

#[test]
fn a_run_without_a_stop_ends_at_its_end_time() {
    let mut sim = hanging_block(Method::VelocityVerlet, 1e-3, JacobianPolicy::Full);
    let out = sim.run_until(0.0105, &mut ()).unwrap();
    assert_eq!(out.ending, Ending::EndTime);
    // ten whole steps and one shortened to land on the end time
    assert_eq!(out.stats.steps, 11);
    assert!((sim.time() - 0.0105).abs() < 1e-15);
}

#[derive(Debug, thiserror::Error)]
#[error("writing the checkpoint")]
struct WriteFailed(#[source] std::io::Error);

#[test]
fn a_failing_observer_fails_the_run_keeping_its_error_chain() {
    let mut sim = oscillator(5.0, Method::ImplicitEuler, 1e-3, JacobianPolicy::Full);
    let err = sim
        .run_until(1.0, &mut |s: &Simulation, _: &StepStats| {
            if s.state().stats.steps == 3 {
                ControlFlow::Break(Stop::failed(WriteFailed(std::io::Error::other(
                    "no space left on device",
                ))))
            } else {
                ControlFlow::Continue(())
            }
        })
        .unwrap_err();
    assert_eq!(sim.state().stats.steps, 3);
    let mut chain = vec![err.to_string()];
    let mut source = std::error::Error::source(&err);
    while let Some(s) = source {
        chain.push(s.to_string());
        source = s.source();
    }
    assert_eq!(
        chain,
        [
            "an observer failed",
            "writing the checkpoint",
            "no space left on device"
        ]
    );
}

#[test]
fn a_pair_of_observers_calls_both_and_a_failure_outranks_a_criterion() {
    let mut sim = oscillator(5.0, Method::SymplecticEuler, 1e-3, JacobianPolicy::Full);
    let (mut a, mut b) = (0, 0);
    let done = |_: &Simulation, _: &StepStats| ControlFlow::Break(Stop::Done("a".into()));
    let failed = |_: &Simulation, _: &StepStats| {
        ControlFlow::Break(Stop::failed(std::io::Error::other("b failed")))
    };
    let counting_a = |s: &Simulation, st: &StepStats| {
        a += 1;
        done(s, st)
    };
    let counting_b = |s: &Simulation, st: &StepStats| {
        b += 1;
        failed(s, st)
    };
    let err = sim
        .run_until(1.0, &mut (counting_a, counting_b))
        .unwrap_err();
    assert!(matches!(err, CoreError::Observer(_)));
    assert_eq!((a, b), (1, 1));
    let out = sim.run_until(1.0, &mut (done, ())).unwrap();
    assert_eq!(out.ending, Ending::Stopped("a".into()));
}

#[test]
fn options_change_without_rebuilding_the_model_and_are_checked_on_the_way_in() {
    let mut sim = oscillator(5.0, Method::Bdf2, 1e-3, JacobianPolicy::Full);
    let model = sim.model().clone();
    let mut o = *sim.options();
    o.method = Method::Park;
    o.step = 5e-4;
    sim.set_options(o).unwrap();
    assert!(std::sync::Arc::ptr_eq(&model, sim.model()));
    sim.run_until(0.01, &mut ()).unwrap();
    assert_eq!(sim.state().stats.steps, 20);
    o.step = -1.0;
    let e = sim.set_options(o).unwrap_err();
    assert_eq!(e.to_string(), "invalid option `step`");
    let CoreError::Options(inner) = e else {
        panic!("not an option error")
    };
    assert_eq!(
        inner.to_string(),
        "`step` must be positive and finite, got -1 s"
    );
    assert_eq!(
        sim.options().step,
        5e-4,
        "a refused option leaves the old ones"
    );
}

#[test]
fn every_option_is_checked_by_the_one_validator_naming_it() {
    let ok = SimOptions::default();
    assert_eq!(ok.validate(), Ok(()));
    let cases: Vec<(SimOptions, &str)> = vec![
        (SimOptions { step: 0.0, ..ok }, "step"),
        (
            SimOptions {
                end_time: f64::NAN,
                ..ok
            },
            "end_time",
        ),
        (
            SimOptions {
                auto_step: Some(1.5),
                ..ok
            },
            "auto_step",
        ),
        (
            SimOptions {
                newton: NewtonOptions {
                    max_iterations: 0,
                    ..ok.newton
                },
                ..ok
            },
            "newton_max_iterations",
        ),
        (
            SimOptions {
                method: Method::VelocityVerlet,
                adaptive: Some(AdaptiveOptions {
                    tolerance: 1e-4,
                    min_step: 1e-6,
                    max_step: 1e-3,
                }),
                ..ok
            },
            "adaptive",
        ),
        (
            SimOptions {
                adaptive: Some(AdaptiveOptions {
                    tolerance: 1e-4,
                    min_step: 1e-3,
                    max_step: 1e-6,
                }),
                ..ok
            },
            "adaptive.max_step",
        ),
    ];
    for (o, option) in cases {
        assert_eq!(o.validate().unwrap_err().option(), option);
    }
}
