//! The example plugin loaded through the C ABI: its table, its forces, its analytic Jacobians
//! against finite differences, and its hysteresis against the elastic–perfectly-plastic loop.

mod common;

use approx::assert_relative_eq;
use mbs_core::force::finite_difference_jacobian;
use mbs_core::{ForceElement, ForceInput, PortKind};
use mbs_plugin_host::{PluginRegistry, SearchPath};

// k = 2e4 N/m, c = 50 N s/m, F_y = 100 N: yield at 5 mm
const K: f64 = 2.0e4;
const C: f64 = 50.0;
const FY: f64 = 100.0;
const Q0: f64 = 0.01;

fn spring(registry: &PluginRegistry) -> Box<dyn ForceElement> {
    spring_with_damping(registry, C)
}

fn spring_with_damping(registry: &PluginRegistry, damping: f64) -> Box<dyn ForceElement> {
    let params = common::params(&[
        ("stiffness", K),
        ("damping", damping),
        ("yield_force", FY),
        ("free_value", Q0),
    ]);
    registry
        .create_force(
            &common::library("hysteretic-spring"),
            "hysteretic_spring",
            &params,
        )
        .expect("the hysteretic spring is created")
}

fn force(e: &dyn ForceElement, q: f64, qd: f64, q_p: f64) -> f64 {
    let mut f = [0.0];
    e.eval(
        &ForceInput {
            t: 0.0,
            x: &[q],
            xd: &[qd],
            state: &[q_p],
        },
        &mut f,
    )
    .expect("eval succeeds");
    f[0]
}

fn commit(e: &dyn ForceElement, q: f64, q_p: f64) -> f64 {
    let mut out = [0.0];
    e.commit(
        &ForceInput {
            t: 0.0,
            x: &[q],
            xd: &[0.0],
            state: &[q_p],
        },
        1e-3,
        &mut out,
    )
    .expect("commit succeeds");
    out[0]
}

// analytic Jacobians against central differences, relative to the largest entry
fn assert_jacobian_matches_fd(e: &dyn ForceElement, x: &[f64], xd: &[f64], state: &[f64]) {
    let n = x.len();
    let input = ForceInput {
        t: 0.3,
        x,
        xd,
        state,
    };
    let (mut ka, mut ra) = (vec![0.0; n * n], vec![0.0; n * n]);
    let (mut kf, mut rf) = (vec![0.0; n * n], vec![0.0; n * n]);
    e.jacobian(&input, &mut ka, &mut ra)
        .expect("analytic jacobian");
    finite_difference_jacobian(e, &input, &mut kf, &mut rf).expect("fd jacobian");
    let scale = kf.iter().chain(&rf).fold(1.0f64, |m, v| m.max(v.abs()));
    for i in 0..n * n {
        assert!(
            (ka[i] - kf[i]).abs() <= 1e-6 * scale,
            "{} K[{}][{}]: analytic {} vs fd {}",
            e.kind(),
            i / n,
            i % n,
            ka[i],
            kf[i]
        );
        assert!(
            (ra[i] - rf[i]).abs() <= 1e-6 * scale,
            "{} R[{}][{}]: analytic {} vs fd {}",
            e.kind(),
            i / n,
            i % n,
            ra[i],
            rf[i]
        );
    }
}

#[test]
fn library_found_by_bare_name_exports_both_elements_with_their_tables() {
    let search = SearchPath::from_parts([common::plugin_dir()], None, None);
    let registry = PluginRegistry::new();
    let lib = registry
        .load_from("hysteretic_spring", &search)
        .expect("found by bare name");
    assert_eq!(lib.element_names(), ["hysteretic_spring", "cubic_bushing"]);
    assert_eq!(
        registry.element_names(),
        ["hysteretic_spring", "cubic_bushing"]
    );
    let info = lib.element("hysteretic_spring").expect("listed");
    assert_eq!(
        info.params(),
        ["stiffness", "damping", "yield_force", "free_value"]
    );
    let e = spring(&registry);
    assert_eq!(e.kind(), "hysteretic_spring");
    assert_eq!(e.port_kinds(), [PortKind::Dof]);
    assert_eq!(e.n_state(), 1);
    assert!(e.has_analytic_jacobian());
    let mut s = [f64::NAN];
    e.init_state(&mut s);
    assert_eq!(s, [0.0]);
}

#[test]
fn force_is_the_clamped_trial_force_minus_damping() {
    let registry = PluginRegistry::new();
    let e = spring(&registry);
    // elastic: 2 mm from the free value, with an offset of 1 mm
    assert_relative_eq!(
        force(&*e, Q0 + 0.002, 0.3, 0.001),
        -K * 0.001 - C * 0.3,
        max_relative = 1e-12
    );
    // beyond yield on both sides
    assert_relative_eq!(
        force(&*e, Q0 + 0.02, 0.1, 0.0),
        -FY - C * 0.1,
        max_relative = 1e-12
    );
    assert_relative_eq!(force(&*e, Q0 - 0.02, 0.0, 0.0), FY, max_relative = 1e-12);
}

#[test]
fn hysteretic_jacobian_matches_finite_differences_elastic_and_yielding() {
    let registry = PluginRegistry::new();
    let e = spring(&registry);
    assert_jacobian_matches_fd(&*e, &[Q0 + 0.002], &[0.4], &[0.001]);
    assert_jacobian_matches_fd(&*e, &[Q0 + 0.03], &[-0.2], &[0.001]);
    assert_jacobian_matches_fd(&*e, &[Q0 - 0.03], &[0.0], &[-0.002]);
}

#[test]
fn cubic_bushing_jacobian_matches_finite_differences() {
    let registry = PluginRegistry::new();
    let params = common::params(&[
        ("stiffness", 3.0e3),
        ("cubic_stiffness", 4.0e6),
        ("torsional_stiffness", 150.0),
        ("damping", 12.0),
    ]);
    let e = registry
        .create_force(
            &common::library("hysteretic-spring"),
            "cubic_bushing",
            &params,
        )
        .expect("the bushing is created");
    assert_eq!(e.port_kinds(), [PortKind::Body, PortKind::Body]);
    assert_eq!(e.n_state(), 0);
    assert_jacobian_matches_fd(
        &*e,
        &[0.01, -0.02, 0.1, 0.05, 0.03, -0.2],
        &[0.1, 0.2, -0.3, -0.1, 0.4, 0.5],
        &[],
    );
}

#[test]
fn eval_without_commit_leaves_the_spring_virgin() {
    let registry = PluginRegistry::new();
    let e = spring(&registry);
    // far beyond yield, many times, without committing
    for _ in 0..10 {
        force(&*e, Q0 + 0.5, 0.0, 0.0);
    }
    assert_relative_eq!(
        force(&*e, Q0 + 0.001, 0.0, 0.0),
        -K * 0.001,
        max_relative = 1e-12
    );
}

#[test]
fn unloading_after_yield_leaves_a_residual_offset_equal_to_the_plastic_slip() {
    let registry = PluginRegistry::new();
    let e = spring(&registry);
    let amplitude = 0.02;
    let steps = 1000;
    let mut q_p = 0.0;
    // load quasi-statically to the amplitude, committing every step
    for i in 1..=steps {
        let q = Q0 + amplitude * i as f64 / steps as f64;
        q_p = commit(&*e, q, q_p);
    }
    let slip = amplitude - FY / K;
    assert_relative_eq!(q_p, slip, max_relative = 1e-12);
    // unload back towards the free value: elastic, the offset stays
    for i in (0..steps).rev() {
        let q = Q0 + slip + (amplitude - slip) * i as f64 / steps as f64;
        q_p = commit(&*e, q, q_p);
    }
    assert_relative_eq!(q_p, slip, max_relative = 1e-12);
    // the force vanishes at the residual offset, not at the free value, and the spring is
    // elastic about it
    assert!(force(&*e, Q0 + slip, 0.0, q_p).abs() < 1e-9);
    assert!(force(&*e, Q0, 0.0, q_p) > 0.0);
    assert_relative_eq!(
        force(&*e, Q0 + slip - 0.002, 0.0, q_p),
        K * 0.002,
        max_relative = 1e-9
    );
}

// work done on the spring, -integral f dq, along q(t) = Q0 + amplitude sin(w t) over one
// period starting at the first peak (a closed loop), committing every step
fn dissipated_over_one_cycle(e: &dyn ForceElement, amplitude: f64, omega: f64) -> f64 {
    let period = 2.0 * std::f64::consts::PI / omega;
    let steps_per_cycle = 20_000;
    let h = period / steps_per_cycle as f64;
    let q_at = |t: f64| Q0 + amplitude * (omega * t).sin();
    let qd_at = |t: f64| amplitude * omega * (omega * t).cos();
    let mut q_p = 0.0;
    let mut t = 0.0;
    // the first quarter period reaches the peak from the virgin state
    while t < 0.25 * period - 0.5 * h {
        t += h;
        q_p = commit(e, q_at(t), q_p);
    }
    let mut work = 0.0;
    let mut f_prev = force(e, q_at(t), qd_at(t), q_p);
    for _ in 0..steps_per_cycle {
        let (q_old, t_new) = (q_at(t), t + h);
        // the force at the end of the step with the offset of its start, then commit
        let f_new = force(e, q_at(t_new), qd_at(t_new), q_p);
        q_p = commit(e, q_at(t_new), q_p);
        work -= 0.5 * (f_prev + f_new) * (q_at(t_new) - q_old);
        f_prev = f_new;
        t = t_new;
    }
    work
}

#[test]
fn closed_cycle_dissipates_the_elastic_plastic_loop_area() {
    let registry = PluginRegistry::new();
    let e = spring_with_damping(&registry, 0.0);
    let amplitude = 0.02;
    let area = 4.0 * FY * (amplitude - FY / K);
    let work = dissipated_over_one_cycle(&*e, amplitude, 2.0);
    assert_relative_eq!(work, area, max_relative = 0.01);
}

#[test]
fn damped_cycle_adds_the_viscous_dissipation_to_the_loop_area() {
    let registry = PluginRegistry::new();
    let e = spring(&registry);
    let (amplitude, omega) = (0.02, 20.0);
    let area = 4.0 * FY * (amplitude - FY / K);
    let viscous = std::f64::consts::PI * C * omega * amplitude * amplitude;
    let work = dissipated_over_one_cycle(&*e, amplitude, omega);
    assert_relative_eq!(work, area + viscous, max_relative = 0.01);
}
