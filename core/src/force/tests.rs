//! The built-in elements' analytic Jacobians against finite differences.

use super::*;
use crate::drive::Drive;
use crate::math::Vec2;

fn compare(elem: &dyn ForceElement, x: &[f64], xd: &[f64], t: f64) {
    let n = x.len();
    let state = vec![0.0; elem.n_state()];
    let inp = ForceInput {
        t,
        x,
        xd,
        state: &state,
    };
    let (mut ka, mut ra) = (vec![0.0; n * n], vec![0.0; n * n]);
    let (mut kf, mut rf) = (vec![0.0; n * n], vec![0.0; n * n]);
    elem.jacobian(&inp, &mut ka, &mut ra).unwrap();
    finite_difference_jacobian(elem, &inp, &mut kf, &mut rf).unwrap();
    let scale = kf.iter().chain(&rf).fold(1.0f64, |m, v| m.max(v.abs()));
    for i in 0..n * n {
        assert!(
            (ka[i] - kf[i]).abs() <= 1e-6 * scale,
            "{} K[{}][{}]: analytic {} vs fd {}",
            elem.kind(),
            i / n,
            i % n,
            ka[i],
            kf[i]
        );
        assert!(
            (ra[i] - rf[i]).abs() <= 1e-6 * scale,
            "{} R[{}][{}]: analytic {} vs fd {}",
            elem.kind(),
            i / n,
            i % n,
            ra[i],
            rf[i]
        );
    }
}

#[test]
fn point_spring_damper_jacobian_matches_finite_differences() {
    let e = PointSpringDamper {
        point_a: Vec2::new(0.1, -0.05),
        point_b: Vec2::new(-0.2, 0.03),
        stiffness: 1.5e4,
        damping: 120.0,
        free_length: 0.4,
        preload: 30.0,
    };
    compare(
        &e,
        &[0.0, 0.1, 0.3, 0.5, -0.2, -0.7],
        &[0.2, -0.1, 1.5, -0.3, 0.4, 2.0],
        0.0,
    );
}

#[test]
fn body_force_jacobian_matches_finite_differences_in_both_frames() {
    for frame in [ForceFrame::World, ForceFrame::Body] {
        let e = BodyForce {
            force: Vec2::new(3.0, -10.0),
            moment: 0.5,
            point: Vec2::new(0.2, 0.1),
            frame,
            drive: Some(Drive::Sine {
                amplitude: 1.0,
                frequency: 2.0,
                phase: 0.1,
                offset: 0.5,
            }),
        };
        compare(&e, &[0.1, 0.2, 0.8], &[0.0, 0.0, 0.0], 0.3);
    }
}

#[test]
fn joint_spring_damper_and_damping_jacobians_match_finite_differences() {
    let s = JointSpringDamper {
        stiffness: 200.0,
        damping: 3.0,
        free_value: 0.1,
        preload: 1.0,
    };
    compare(&s, &[0.3], &[-0.2], 0.0);
    let d = BodyDamping {
        linear: 7.5,
        angular: 1.3,
    };
    compare(&d, &[0.0, 0.0, 0.0], &[0.3, -0.2, 4.0], 0.0);
    let g = Gravity::new(Vec2::new(0.0, -9.81), vec![2.0, 3.0]);
    compare(&g, &[0.0; 6], &[0.0; 6], 0.0);
}
