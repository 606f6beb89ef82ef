//! The contact's unit tests: Jacobians against finite differences, and Newton's third law.

use super::*;
use crate::law::{LinearViscoelasticCoulomb, PairConstants};
use mbs_core::Vec2;

fn constants() -> PairConstants {
    PairConstants {
        stiffness: 2e5,
        damping: 40.0,
        stick_stiffness: 1.5e5,
        stick_damping: 25.0,
        friction: 0.5,
    }
}

fn fd_check(g: Geometry, pv: [f64; 3], pe: [f64; 3], tv: Twist, te: Twist, history: f64) {
    let law = LinearViscoelasticCoulomb;
    let k = constants();
    let h = 1e-4;
    let (mut ka, mut ra) = ([0.0; 36], [0.0; 36]);
    let pose = |u: [f64; 3]| Pose::new(u[0], u[1], u[2]);
    jacobian(
        &law,
        &k,
        &g,
        &pose(pv),
        &pose(pe),
        &tv,
        &te,
        history,
        h,
        &mut ka,
        &mut ra,
    );
    let g_of = |u: [f64; 6], v: [f64; 6]| {
        let tv = Twist {
            vel: Vec2::new(v[0], v[1]),
            omega: v[2],
        };
        let te = Twist {
            vel: Vec2::new(v[3], v[4]),
            omega: v[5],
        };
        let f = forces(
            &law,
            &k,
            &g,
            &pose([u[0], u[1], u[2]]),
            &pose([u[3], u[4], u[5]]),
            &tv,
            &te,
            history,
            h,
        );
        [
            f.on_v[0],
            f.on_v[1],
            f.on_v[2],
            f.on_e()[0],
            f.on_e()[1],
            f.on_e()[2],
        ]
    };
    let u0 = [pv[0], pv[1], pv[2], pe[0], pe[1], pe[2]];
    let v0 = [tv.vel.x, tv.vel.y, tv.omega, te.vel.x, te.vel.y, te.omega];
    let scale = ka.iter().chain(&ra).fold(1e-300f64, |m, x| m.max(x.abs()));
    for j in 0..6 {
        for (which, base) in [(0, u0), (1, v0)] {
            let eps = if which == 0 { 1e-9 } else { 1e-7 };
            let (mut p, mut m) = (base, base);
            p[j] += eps;
            m[j] -= eps;
            let (fp, fm) = if which == 0 {
                (g_of(p, v0), g_of(m, v0))
            } else {
                (g_of(u0, p), g_of(u0, m))
            };
            for i in 0..6 {
                let fd = -(fp[i] - fm[i]) / (2.0 * eps);
                let an = if which == 0 {
                    ka[i * 6 + j]
                } else {
                    ra[i * 6 + j]
                };
                assert!(
                    (an - fd).abs() <= 1e-5 * scale,
                    "{g:?} {} [{i}][{j}]: analytic {an} fd {fd}",
                    if which == 0 { "K" } else { "R" }
                );
            }
        }
    }
}

#[test]
fn vertex_edge_jacobian_matches_finite_differences_sticking_and_sliding() {
    let g = Geometry::VertexEdge {
        rho: Vec2::new(0.02, -0.03),
        q: Vec2::new(-0.05, 0.04),
        n: Vec2::new(0.0, 1.0),
    };
    // V's vertex sits 1e-4 below E's top edge
    let pe = [0.0, 0.0, 0.0];
    let pv = [0.01, 0.04 + 0.03 - 1e-4, 0.0];
    for (tv, hist) in [
        (
            Twist {
                vel: Vec2::new(1e-5, -0.01),
                omega: 0.1,
            },
            0.0,
        ),
        (
            Twist {
                vel: Vec2::new(0.5, -0.01),
                omega: 2.0,
            },
            1e-5,
        ),
    ] {
        fd_check(
            g,
            pv,
            pe,
            tv,
            Twist {
                vel: Vec2::new(0.0, 0.02),
                omega: -0.3,
            },
            hist,
        );
    }
}

#[test]
fn rotated_vertex_edge_jacobian_matches_finite_differences() {
    let g = Geometry::VertexEdge {
        rho: Vec2::new(0.02, -0.03),
        q: Vec2::new(-0.05, 0.04),
        n: Vec2::new(0.6, 0.8),
    };
    let pe = [0.1, -0.2, 0.4];
    // place V's vertex just inside E's edge line
    let pose_e = Pose::new(pe[0], pe[1], pe[2]);
    let qw = pose_e.pos.val() + mbs_core::math::rotate(Vec2::new(-0.05, 0.04), pe[2]);
    let nw = mbs_core::math::rotate(Vec2::new(0.6, 0.8), pe[2]);
    let target = qw - nw * 2e-4;
    let phi_v: f64 = -0.7;
    let xv = target - mbs_core::math::rotate(Vec2::new(0.02, -0.03), phi_v);
    fd_check(
        g,
        [xv.x, xv.y, phi_v],
        pe,
        Twist {
            vel: Vec2::new(0.03, -0.2),
            omega: 1.0,
        },
        Twist {
            vel: Vec2::new(-0.1, 0.0),
            omega: 0.5,
        },
        -3e-6,
    );
}

#[test]
fn disk_jacobians_match_finite_differences() {
    let tv = Twist {
        vel: Vec2::new(0.02, -0.1),
        omega: 3.0,
    };
    let te = Twist {
        vel: Vec2::new(-0.01, 0.05),
        omega: -1.0,
    };
    fd_check(
        Geometry::DiskDisk {
            radius_v: 0.01,
            radius_e: 0.015,
        },
        [0.0, 0.0249, 0.3],
        [0.0003, 0.0, -0.2],
        tv,
        te,
        2e-6,
    );
    fd_check(
        Geometry::DiskEdge {
            radius: 0.01,
            q: Vec2::new(-0.05, 0.02),
            n: Vec2::new(0.0, 1.0),
        },
        [0.003, 0.0299, 0.0],
        [0.0, 0.0, 0.1],
        tv,
        te,
        0.0,
    );
    fd_check(
        Geometry::DiskVertex {
            radius: 0.01,
            vertex: Vec2::new(0.05, 0.02),
        },
        [0.058, 0.027, 0.0],
        [0.0, 0.0, 0.05],
        tv,
        te,
        1e-6,
    );
}

// a vertex 0.1 mm below a level edge, both bodies unrotated
fn pressed_vertex() -> (Geometry, Pose<f64>, Pose<f64>) {
    let g = Geometry::VertexEdge {
        rho: Vec2::new(0.02, -0.03),
        q: Vec2::new(-0.05, 0.04),
        n: Vec2::new(0.0, 1.0),
    };
    (g, Pose::new(0.01, 0.0699, 0.0), Pose::new(0.0, 0.0, 0.0))
}

#[test]
fn contact_forces_obey_newtons_third_law_with_moments_about_each_centre() {
    let law = LinearViscoelasticCoulomb;
    let (g, pv, pe) = pressed_vertex();
    let f = forces(
        &law,
        &constants(),
        &g,
        &pv,
        &pe,
        &Twist {
            vel: Vec2::new(0.1, -0.1),
            omega: 0.0,
        },
        &Twist::default(),
        0.0,
        1e-4,
    );
    assert!(f.law.normal > 0.0);
    assert_eq!(f.on_v[0], -f.on_e()[0]);
    assert_eq!(f.on_v[1], -f.on_e()[1]);
    // total moment about the origin vanishes: M_v + r_cv x F + M_e + r_ce x (-F) = 0
    let fv = Vec2::new(f.on_v[0], f.on_v[1]);
    let total = f.on_v[2] + mbs_core::math::cross(pv.pos.val(), fv) + f.on_e()[2]
        - mbs_core::math::cross(pe.pos.val(), fv);
    assert!(total.abs() < 1e-12 * fv.norm());
}

// While sticking, the law's tangential force is `-(c_t (s + h v_t) + mu_t v_t)`: the step's
// slip puts `h S` into `R`, so `S` must be `(R(h) - R(0)) / h`, with `R` checked against finite
// differences above
#[test]
fn history_stiffness_is_the_sticking_springs_part_of_the_velocity_jacobian() {
    let law = LinearViscoelasticCoulomb;
    let k = constants();
    let g = Geometry::VertexEdge {
        rho: Vec2::new(0.02, -0.03),
        q: Vec2::new(-0.05, 0.04),
        n: Vec2::new(0.0, 1.0),
    };
    let pe = Pose::new(0.0, 0.0, 0.1);
    let pv = Pose::new(0.01, 0.07222, 0.05);
    let tv = Twist {
        vel: Vec2::new(1e-5, -0.01),
        omega: 0.1,
    };
    let te = Twist {
        vel: Vec2::new(-2e-5, 0.0),
        omega: -0.05,
    };
    let (history, h) = (2e-6, 1e-4);
    let r_at = |h: f64| {
        let (mut ka, mut ra) = ([0.0; 36], [0.0; 36]);
        jacobian(
            &law, &k, &g, &pv, &pe, &tv, &te, history, h, &mut ka, &mut ra,
        );
        ra
    };
    let (r1, r0) = (r_at(h), r_at(0.0));
    let mut s = [0.0; 36];
    history_stiffness(&law, &k, &g, &pv, &pe, &tv, &te, history, 0.0, &mut s);
    let scale = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(
        scale > 0.5 * k.stick_stiffness,
        "the contact sticks: {scale}"
    );
    for i in 0..36 {
        let from_r = (r1[i] - r0[i]) / h;
        assert!(
            (s[i] - from_r).abs() <= 1e-7 * scale,
            "[{}][{}]: S {} vs (R(h) - R(0))/h {from_r}",
            i / 6,
            i % 6,
            s[i]
        );
    }
    // sliding: no sticking spring
    history_stiffness(&law, &k, &g, &pv, &pe, &tv, &te, 1.0, 0.0, &mut s);
    assert!(s.iter().all(|&x| x == 0.0));
}

// A law that is not the built-in one (the same formulas behind the trait, as a plugged-in law
// would be) takes the general path: its forces are the built-in fast path's, to the bit, in
// stick and in slip
#[test]
fn another_law_takes_the_general_path_and_the_built_in_fast_path_gives_its_bits() {
    struct Wrapped(LinearViscoelasticCoulomb);
    impl crate::law::ContactLaw for Wrapped {
        fn name(&self) -> &str {
            "wrapped"
        }
        fn evaluate(&self, k: &PairConstants, x: &crate::law::LawInput) -> crate::law::LawOutput {
            self.0.evaluate(k, x)
        }
    }
    let (builtin, wrapped) = (
        LinearViscoelasticCoulomb,
        Wrapped(LinearViscoelasticCoulomb),
    );
    assert!(crate::law::ContactLaw::as_builtin(&wrapped).is_none());
    assert!(crate::law::ContactLaw::as_builtin(&builtin).is_some());
    let (g, pv, pe) = pressed_vertex();
    for (slip, history, sticks) in [(1e-4, 1e-7, true), (0.5, 1e-3, false)] {
        let tv = Twist {
            vel: Vec2::new(slip, -0.1),
            omega: 0.3,
        };
        let at = |law: &dyn crate::law::ContactLaw| {
            forces(
                law,
                &constants(),
                &g,
                &pv,
                &pe,
                &tv,
                &Twist::default(),
                history,
                1e-4,
            )
        };
        let (a, b) = (at(&builtin), at(&wrapped));
        assert!(a.law.normal > 0.0);
        assert_eq!(a.law.sticking, sticks);
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
    }
}
