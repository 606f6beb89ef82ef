//! The Ballast subsystem's assembled Jacobian (particle blocks, particle–particle couplings and
//! couplings to a free main-system body through its Jacobian columns) against central finite
//! differences of the assembled forces, with the contact set frozen.

mod common;
use common::*;
use mbs_ballast::ballast::Ballast;
use mbs_ballast::config::{PairConfig, SurfaceRole};
use mbs_core::*;
use std::sync::Arc;

fn slab_model() -> Arc<Model> {
    let outline = Polygon::new(vec![
        Vec2::new(-0.05, -0.01),
        Vec2::new(0.05, -0.01),
        Vec2::new(0.05, 0.01),
        Vec2::new(-0.05, 0.01),
    ])
    .unwrap();
    let chain = Elementary::planar(
        Motion::Dof(DofId(0)),
        Motion::Dof(DofId(1)),
        Motion::Dof(DofId(2)),
    );
    let dof = |name: &str, v: f64| Dof {
        name: name.into(),
        joint: 0,
        kind: DofKind::Translation,
        initial_value: 0.0,
        initial_rate: v,
    };
    Arc::new(
        Model::build(ModelParts {
            name: "slab".into(),
            gravity: Vec2::zeros(),
            bodies: vec![Body {
                name: "slab".into(),
                mass: 2.0,
                inertia: 0.01,
                com: Vec2::zeros(),
                surface: Some(ContactSurface {
                    outline,
                    tag: SurfaceRole::External.tag(),
                }),
            }],
            joints: vec![Joint {
                name: "free".into(),
                parent: None,
                child: BodyId(0),
                chain,
            }],
            dofs: vec![dof("u", 0.01), dof("w", -0.02), dof("phi", 0.3)],
            ..Default::default()
        })
        .unwrap(),
    )
}

struct Setup {
    main: MainSystem,
    ballast: Ballast,
    q: Vec<f64>,
    v: Vec<f64>,
    nq: usize,
}

fn ctx() -> StepContext {
    StepContext {
        t: 0.0,
        t_start: 0.0,
        h: 1e-4,
        gravity: Vec2::zeros(),
        policy: JacobianPolicy::Full,
        point: 0,
    }
}

// two pentagons pressed into the slab's top face and into each other
fn setup(friction: f64) -> Setup {
    setup_from(params(PairConfig::automatic(200.0, 0.3, friction)))
}

fn setup_from(params: mbs_ballast::BallastParams) -> Setup {
    let model = slab_model();
    let main = MainSystem::new(model.clone());
    let mut ballast = Ballast::new(params).unwrap();
    let r = 0.012;
    // a rests tilted on the slab (its flat bottom is 0.809 r below its centre, a vertex up);
    // b presses its flat bottom onto a's top vertex
    let ya = 0.01 + 0.809 * r - 0.0002;
    let a = particle(
        regular(5, r),
        2600.0,
        Vec2::new(-0.01, ya),
        0.02,
        Vec2::new(0.02, -0.05),
        0.4,
    );
    let b = particle(
        regular(5, r),
        2600.0,
        Vec2::new(-0.008, ya + r + 0.809 * r - 0.0003),
        0.01,
        Vec2::new(-0.03, -0.01),
        -0.2,
    );
    ballast.place_particles(vec![a, b]);
    let (q0, v0) = main.initial();
    let mut qb = vec![0.0; ballast.ndof()];
    let mut vb = vec![0.0; ballast.ndof()];
    ballast.write_coordinates(&mut qb, &mut vb);
    let nq = q0.len();
    let mut s = Setup {
        main,
        ballast,
        q: [q0, qb].concat(),
        v: [v0, vb].concat(),
        nq,
    };
    let (qm, qp) = s.q.split_at(nq);
    let (vm, vp) = s.v.split_at(nq);
    s.main.prepare(&ctx(), Coords { q: qm, v: vm }).unwrap();
    s.ballast.prepare(&ctx(), Coords { q: qp, v: vp }).unwrap();
    s.ballast
        .detect(&ctx(), Coords { q: qp, v: vp }, &s.main)
        .unwrap();
    s
}

fn forces(s: &mut Setup, q: &[f64], v: &[f64]) -> Vec<f64> {
    let nq = s.nq;
    let (qm, qp) = q.split_at(nq);
    let (vm, vp) = v.split_at(nq);
    let c = ctx();
    s.main.prepare(&c, Coords { q: qm, v: vm }).unwrap();
    s.ballast.prepare(&c, Coords { q: qp, v: vp }).unwrap();
    let mut f = vec![0.0; q.len()];
    let mut loads = BodyLoads::default();
    loads.reset(1);
    let (fm, fp) = f.split_at_mut(nq);
    s.ballast
        .load_forces(&c, Coords { q: qp, v: vp }, &s.main, fp, &mut loads)
        .unwrap();
    s.main
        .load_forces(&c, Coords { q: qm, v: vm }, &(), fm, &mut loads)
        .unwrap();
    f
}

fn jacobian(s: &mut Setup, k: KrmCoeffs) -> Vec<f64> {
    let (q, v) = (s.q.clone(), s.v.clone());
    forces(s, &q, &v);
    let nq = s.nq;
    let n = q.len();
    let mut blocks = vec![(0, nq)];
    for i in 0..s.ballast.len() {
        blocks.push((nq + 3 * i, 3));
    }
    let mut sink = JacobianSink::default();
    sink.configure(true, n, &blocks);
    let (qm, qp) = q.split_at(nq);
    let (vm, vp) = v.split_at(nq);
    let c = ctx();
    s.ballast
        .load_jacobian(&c, Coords { q: qp, v: vp }, &s.main, k, nq, &mut sink)
        .unwrap();
    s.main
        .load_jacobian(&c, Coords { q: qm, v: vm }, &(), k, 0, &mut sink)
        .unwrap();
    sink.to_dense()
}

fn check(friction: f64) {
    let mut s = setup(friction);
    use mbs_ballast::ballast::BodyRef;
    let with_body = s
        .ballast
        .contacts()
        .iter()
        .filter(|c| matches!(c.e, BodyRef::Body(_)) || matches!(c.v, BodyRef::Body(_)))
        .count();
    let between = s.ballast.contacts().len() - with_body;
    assert!(
        with_body >= 1 && between >= 1,
        "the scene needs contacts with the slab ({with_body}) and between the particles ({between})"
    );
    let n = s.q.len();
    let kk = jacobian(&mut s, KrmCoeffs::STIFFNESS);
    let rr = jacobian(&mut s, KrmCoeffs::DAMPING);
    let scale = kk.iter().chain(&rr).fold(1e-300f64, |m, x| m.max(x.abs()));
    // the slab's dofs couple to the particles' (rows 0..3, particle columns)
    let coupling = (0..3)
        .flat_map(|i| (3..n).map(move |j| (i, j)))
        .fold(0.0f64, |m, (i, j)| m.max(kk[i * n + j].abs()));
    assert!(
        coupling > 1e-3 * scale,
        "no body coupling in the assembled matrix"
    );
    let (q0, v0) = (s.q.clone(), s.v.clone());
    for j in 0..n {
        for (which, base, an) in [(0, &q0, &kk), (1, &v0, &rr)] {
            let eps = if which == 0 { 1e-9 } else { 1e-7 };
            let (mut p, mut m) = (base.clone(), base.clone());
            p[j] += eps;
            m[j] -= eps;
            let (fp, fm) = if which == 0 {
                (forces(&mut s, &p, &v0), forces(&mut s, &m, &v0))
            } else {
                (forces(&mut s, &q0, &p), forces(&mut s, &q0, &m))
            };
            for i in 0..n {
                let fd = -(fp[i] - fm[i]) / (2.0 * eps);
                let a = an[i * n + j];
                assert!(
                    (a - fd).abs() <= 2e-5 * scale,
                    "friction {friction}: {}[{i}][{j}] assembled {a} vs fd {fd} (scale {scale:.3e})",
                    if which == 0 { "K" } else { "R" }
                );
            }
        }
    }
}

#[test]
fn assembled_jacobian_with_body_couplings_matches_finite_differences_frictionless() {
    check(0.0);
}

#[test]
fn assembled_jacobian_with_body_couplings_matches_finite_differences_with_sticking_friction() {
    check(5.0);
}

#[test]
fn one_pass_accelerations_are_the_bits_of_the_forces_times_the_inverse_mass() {
    // contacts with the slab and between the particles, gravity, and a ground layer that holds
    // the lower pentagon (its centre is 2 cm up) but not the upper one
    let mut p = params(PairConfig::automatic(200.0, 0.3, 0.5));
    p.ground_layer = Some(mbs_ballast::config::GroundLayerConfig {
        damping: 3.0,
        angular_damping: 0.01,
        height: 0.03,
    });
    let mut s = setup_from(p);
    assert!(s.ballast.contacts().len() >= 2);
    let c = StepContext {
        gravity: Vec2::new(0.3, -9.81),
        ..ctx()
    };
    let (qp, vp) = (&s.q[s.nq..], &s.v[s.nq..]);
    let x = Coords { q: qp, v: vp };
    let n = qp.len();
    // the default of the trait: the forces on a cleared vector, then M^-1
    let mut f = vec![0.0; n];
    let mut expected = vec![0.0; n];
    let mut loads_expected = BodyLoads::default();
    loads_expected.reset(1);
    s.ballast
        .load_forces(&c, x, &s.main, &mut f, &mut loads_expected)
        .unwrap();
    s.ballast.apply_inverse_mass(x, &f, &mut expected).unwrap();
    // the Ballast's one pass, with junk in the scratch and the output
    let mut scratch = vec![f64::NAN; n];
    let mut a = vec![7.0; n];
    let mut loads = BodyLoads::default();
    loads.reset(1);
    s.ballast
        .accelerations(&c, x, &s.main, &mut scratch, &mut a, &mut loads)
        .unwrap();
    let bits = |v: &[f64]| v.iter().map(|z| z.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&expected));
    assert!(expected.iter().all(|z| z.is_finite() && *z != 0.0));
    let w = |l: &BodyLoads| {
        l.wrenches
            .iter()
            .flat_map(|w| [w.force.x, w.force.y, w.moment])
            .map(f64::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(w(&loads), w(&loads_expected));
    assert!(loads.wrenches[0].force.norm() > 0.0);
}
