//! A plugin's errors reach the host with their message, and its panics are caught inside the
//! plugin and reported as errors: the test process never aborts and keeps using the library.

mod common;

use mbs_core::{ForceElement, ForceError, ForceInput};
use mbs_plugin_host::{PluginError, PluginForce, PluginRegistry};
use std::sync::Arc;

fn fragile(registry: &PluginRegistry, panic_in_create: f64) -> Result<PluginForce, PluginError> {
    let lib = registry
        .load(common::library("fixture-panicking"))
        .expect("the fixture loads");
    lib.create(
        "fragile",
        &[("panic_in_create", panic_in_create), ("panic_above", 1.0)],
    )
}

fn input(q: &[f64]) -> ForceInput<'_> {
    ForceInput {
        t: 0.0,
        x: q,
        xd: &[0.0],
        state: &[0.5],
    }
}

fn eval(e: &dyn ForceElement, q: f64) -> Result<f64, ForceError> {
    let mut f = [0.0];
    e.eval(&input(&[q]), &mut f).map(|()| f[0])
}

#[test]
fn panic_in_create_is_an_error_and_the_library_stays_usable() {
    let registry = PluginRegistry::new();
    let err = fragile(&registry, 1.0).expect_err("create panics");
    let msg = err.to_string();
    match &err {
        PluginError::Panicked {
            element,
            function,
            message,
            path,
        } => {
            assert_eq!(element, "fragile");
            assert_eq!(*function, "create");
            assert!(message.contains("asked to panic"), "{message}");
            assert!(
                path.ends_with(
                    common::library("fixture-panicking")
                        .file_name()
                        .expect("a file")
                )
            );
        }
        other => panic!("expected Panicked, got {other:?}"),
    }
    assert!(msg.contains("panicked"), "{msg}");
    // still alive: the next create works
    let e = fragile(&registry, 0.0).expect("a second create works");
    assert_eq!(eval(&e, 0.25).expect("eval"), -0.25);
}

#[test]
fn panic_in_eval_is_a_force_error_and_later_calls_still_work() {
    let registry = PluginRegistry::new();
    let e = fragile(&registry, 0.0).expect("created");
    let err = eval(&e, 2.0).expect_err("eval panics above 1");
    assert!(err.message.contains("panicked"), "{}", err.message);
    assert!(err.message.contains("`fragile`"), "{}", err.message);
    assert!(err.message.contains("`eval`"), "{}", err.message);
    assert!(err.message.contains("q = 2 is above 1"), "{}", err.message);
    assert!(
        err.message
            .contains(&e.library().path().display().to_string()),
        "{}",
        err.message
    );
    // the same instance keeps working
    for _ in 0..3 {
        assert_eq!(eval(&e, 0.5).expect("eval after a panic"), -0.5);
    }
}

#[test]
fn panics_in_jacobian_and_commit_are_force_errors_naming_the_function() {
    let registry = PluginRegistry::new();
    let e = fragile(&registry, 0.0).expect("created");
    let (mut k, mut r) = ([0.0], [0.0]);
    let err = e
        .jacobian(&input(&[3.0]), &mut k, &mut r)
        .expect_err("jacobian panics");
    assert!(
        err.message.contains("panicked") && err.message.contains("`jacobian`"),
        "{}",
        err.message
    );
    let mut out = [0.0];
    let err = e
        .commit(&input(&[3.0]), 1e-3, &mut out)
        .expect_err("commit panics");
    assert!(
        err.message.contains("panicked") && err.message.contains("`commit`"),
        "{}",
        err.message
    );
    // below the threshold both work, and commit advances the state as the plugin says
    e.jacobian(&input(&[0.5]), &mut k, &mut r)
        .expect("jacobian");
    assert_eq!((k, r), ([1.0], [0.0]));
    e.commit(&input(&[0.5]), 1e-3, &mut out).expect("commit");
    assert_eq!(out, [1.5]);
}

#[test]
fn plugin_error_message_reaches_the_host_without_a_panic_flag() {
    let registry = PluginRegistry::new();
    let e = fragile(&registry, 0.0).expect("created");
    let err = eval(&e, -0.25).expect_err("negative q is an error");
    assert!(
        err.message.contains("q = -0.25 is negative"),
        "{}",
        err.message
    );
    assert!(err.message.contains("failed in `eval`"), "{}", err.message);
    assert!(!err.message.contains("panicked"), "{}", err.message);
}

#[test]
fn init_state_comes_from_the_plugin() {
    let registry = PluginRegistry::new();
    let e = fragile(&registry, 0.0).expect("created");
    assert_eq!(e.n_state(), 1);
    let mut s = [0.0];
    e.init_state(&mut s);
    assert_eq!(s, [0.5]);
}

#[test]
fn concurrent_calls_on_one_instance_report_their_own_errors() {
    let registry = PluginRegistry::new();
    let e = Arc::new(fragile(&registry, 0.0).expect("created"));
    let threads: Vec<_> = (0..4)
        .map(|i| {
            let e = Arc::clone(&e);
            std::thread::spawn(move || {
                for j in 0..200 {
                    // each thread fails with its own value, panics sometimes, succeeds otherwise
                    let q = -((i * 1000 + j) as f64) - 1.0;
                    let err = eval(&*e, q).expect_err("negative");
                    assert!(
                        err.message.contains(&format!("q = {q} is negative")),
                        "{}",
                        err.message
                    );
                    if j == 0 {
                        assert!(eval(&*e, 5.0).is_err());
                    }
                    assert_eq!(eval(&*e, 0.5).expect("ok"), -0.5);
                }
            })
        })
        .collect();
    for t in threads {
        t.join().expect("no thread panicked");
    }
}

fn plain(registry: &PluginRegistry) -> PluginForce {
    registry
        .load(common::library("fixture-panicking"))
        .expect("the fixture loads")
        .create::<&str>("plain", &[])
        .expect("created")
}

#[test]
fn element_without_analytic_jacobian_gets_finite_differences() {
    let registry = PluginRegistry::new();
    let e = plain(&registry);
    assert!(!e.has_analytic_jacobian());
    assert!(!e.info().has_jacobian());
    let (mut k, mut r) = ([0.0], [0.0]);
    let q = 0.3;
    e.jacobian(
        &ForceInput {
            t: 0.0,
            x: &[q],
            xd: &[0.0],
            state: &[2.0],
        },
        &mut k,
        &mut r,
    )
    .expect("finite differences");
    // K = -df/dq = 3 s q^2
    assert!((k[0] - 3.0 * 2.0 * q * q).abs() < 1e-6, "K = {}", k[0]);
    assert_eq!(r, [0.0]);
}

#[test]
fn element_without_commit_keeps_its_state() {
    let registry = PluginRegistry::new();
    let e = plain(&registry);
    assert!(!e.info().has_commit());
    let mut s = [0.0];
    e.init_state(&mut s);
    assert_eq!(s, [2.0]);
    let mut out = [f64::NAN];
    e.commit(
        &ForceInput {
            t: 0.0,
            x: &[0.7],
            xd: &[0.1],
            state: &s,
        },
        1e-3,
        &mut out,
    )
    .expect("commit");
    assert_eq!(out, s);
}
