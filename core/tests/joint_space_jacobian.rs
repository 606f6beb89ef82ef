//! The main system's joint-space stiffness (force-element blocks mapped through the body
//! Jacobians plus the geometric term of the chain) against finite differences of `Q(q)`.

mod common;
use common::*;
use mbs_core::*;

fn generalized_forces(main: &mut MainSystem, q: &[f64], v: &[f64]) -> Vec<f64> {
    let ctx = StepContext {
        t: 0.0,
        t_start: 0.0,
        h: 1e-3,
        gravity: main.model().gravity,
        policy: JacobianPolicy::Full,
        point: 0,
    };
    let x = Coords { q, v };
    main.prepare(&ctx, x).unwrap();
    let mut f = vec![0.0; q.len()];
    let mut loads = BodyLoads::default();
    loads.reset(main.model().bodies.len());
    main.load_forces(&ctx, x, &(), &mut f, &mut loads).unwrap();
    f
}

fn check(sim: Simulation) {
    let model = sim.model().clone();
    let nq = model.nq();
    let mut main = MainSystem::new(model.clone());
    let (q, _) = main.initial();
    let v = vec![0.0; nq];
    // analytic: K only (c_k = 1) at rest, where the velocity-product terms vanish
    let ctx = StepContext {
        t: 0.0,
        t_start: 0.0,
        h: 1e-3,
        gravity: model.gravity,
        policy: JacobianPolicy::Full,
        point: 0,
    };
    generalized_forces(&mut main, &q, &v);
    let mut sink = JacobianSink::default();
    sink.configure(true, nq, &[(0, nq)]);
    main.load_jacobian(
        &ctx,
        Coords { q: &q, v: &v },
        &(),
        KrmCoeffs::STIFFNESS,
        0,
        &mut sink,
    )
    .unwrap();
    let k = sink.to_dense();
    let scale = k.iter().fold(1e-300f64, |m, x| m.max(x.abs()));
    for j in 0..nq {
        let step = 1e-6;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[j] += step;
        qm[j] -= step;
        let fp = generalized_forces(&mut main, &qp, &v);
        let fm = generalized_forces(&mut main, &qm, &v);
        for i in 0..nq {
            let fd = -(fp[i] - fm[i]) / (2.0 * step);
            assert!(
                (k[i * nq + j] - fd).abs() <= 1e-6 * scale,
                "{}: K[{i}][{j}] analytic {} vs fd {fd}",
                model.name,
                k[i * nq + j]
            );
        }
    }
}

#[test]
fn joint_space_stiffness_of_gravity_on_a_double_pendulum_matches_finite_differences() {
    check(double_pendulum(Method::Bdf2, 1e-3, JacobianPolicy::Full));
}

#[test]
fn joint_space_stiffness_of_a_rope_on_a_free_body_matches_finite_differences() {
    check(hanging_block(Method::Bdf2, 1e-3, JacobianPolicy::Full));
}
