//! Eigenfrequencies of small media against closed forms (docs/validation.md, linear
//! analysis): each state is placed at its exact static equilibrium, so the linearization is
//! about an equilibrium to round-off and the frequencies are compared to 1e-9 relative.

mod common;
use common::*;
use mbs_ballast::config::{PairConfig, SurfaceRole};
use mbs_core::analysis::modes::{ModalOptions, ModalSolver, analyse};
use mbs_core::*;
use std::sync::Arc;

const G: f64 = 9.81;
const DENSITY: f64 = 2600.0;

fn manual(c: f64, friction: f64) -> PairConfig {
    PairConfig {
        stiffness: Some(c),
        damping: Some(0.0),
        friction,
        ..Default::default()
    }
}

fn modes(sim: &mut Simulation, count: usize) -> mbs_core::analysis::modes::ModalAnalysis {
    analyse(
        sim,
        &ModalOptions {
            count,
            solver: ModalSolver::Dense,
            ..Default::default()
        },
    )
    .unwrap()
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    eprintln!(
        "{what}: {got:.12e}, closed form {want:.12e}, rel. error {:.2e}",
        (got / want - 1.0).abs()
    );
    assert!((got / want - 1.0).abs() <= rel, "{what}: {got} vs {want}");
}

fn disk(r: f64, x: f64, y: f64) -> mbs_ballast::ballast::NewParticle {
    particle(
        mbs_ballast::Shape::disk(r, 0.2),
        DENSITY,
        Vec2::new(x, y),
        0.0,
        Vec2::zeros(),
        0.0,
    )
}

fn disk_mass(r: f64) -> f64 {
    DENSITY * std::f64::consts::PI * r * r
}

#[test]
fn a_disk_resting_on_the_floor_has_the_partial_frequency_a_sliding_rocking_mode_and_rolling() {
    // automatic constants against a wall: c = m k_c^2, c_t = c; vertical omega = k_c; the
    // tangential spring at the contact point couples u and phi: omega^2 = 3 c / m, and
    // rolling without slip is a zero mode
    let (f_c, r) = (100.0, 0.01);
    let k_c = std::f64::consts::TAU * f_c;
    let m = disk_mass(r);
    let delta = G / (k_c * k_c);
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(f_c, 0.0, 0.5)),
        vec![disk(r, 0.0, r - delta)],
        options(Method::Bdf2, 1e-5),
    );
    let a = modes(&mut sim, 2);
    assert_eq!(a.zero_modes, 1, "rolling");
    assert!(a.unstable.is_empty());
    close(a.modes[0].omega, k_c, 1e-9, "vertical omega");
    close(
        a.modes[1].omega,
        3f64.sqrt() * k_c,
        1e-9,
        "sliding-rocking omega",
    );
    // the vertical mode is vertical motion only
    assert!((a.modes[0].participation[1] - 1.0).abs() < 1e-12);
    let _ = m;
}

// n equal frictionless disks stacked on the floor at their static equilibrium, every contact
// of stiffness c
fn stack(n: usize, r: f64, c: f64) -> Simulation {
    let m = disk_mass(r);
    let mut y = 0.0;
    let mut disks = Vec::new();
    for k in 0..n {
        // the contact below disk k carries the weight of n - k disks
        let delta = (n - k) as f64 * m * G / c;
        y += if k == 0 { r - delta } else { 2.0 * r - delta };
        disks.push(disk(r, 0.0, y));
    }
    scene(
        true,
        Vec2::new(0.0, -G),
        params(manual(c, 0.0)),
        disks,
        options(Method::Bdf2, 1e-5),
    )
}

#[test]
fn the_sparse_solver_passes_an_unstable_mode_by_lu_and_agrees_with_the_dense_one() {
    // 25 squares resting on a face and one balanced on a corner (its rocking about the corner
    // is unstable): the unstable eigenvalue lies below the shift, A - sigma I is indefinite,
    // its Cholesky factorization fails and the sparse path factorizes by LU
    let (f_c, w) = (100.0, 0.04);
    let k_c = std::f64::consts::TAU * f_c;
    let m = DENSITY * w * w;
    let c = m * k_c * k_c;
    let mut grains: Vec<_> = (0..25)
        .map(|k| {
            let y = w / 2.0 - m * G / (2.0 * c);
            particle(
                square(w),
                DENSITY,
                Vec2::new(-0.9 + 0.07 * k as f64, y),
                0.0,
                Vec2::zeros(),
                0.0,
            )
        })
        .collect();
    let y = w / 2f64.sqrt() - m * G / c;
    grains.push(particle(
        square(w),
        DENSITY,
        Vec2::new(0.9, y),
        std::f64::consts::FRAC_PI_4,
        Vec2::zeros(),
        0.0,
    ));
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(f_c, 0.0, 0.6)),
        grains,
        options(Method::Bdf2, 1e-5),
    );
    let dense = modes(&mut sim, 5);
    let sparse = analyse(
        &mut sim,
        &ModalOptions {
            count: 5,
            solver: ModalSolver::Sparse,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(sparse.solver, ModalSolver::Sparse);
    assert_eq!(dense.unstable.len(), 1, "the balanced square rocks off");
    assert_eq!(sparse.unstable.len(), 1);
    close(
        sparse.unstable[0],
        dense.unstable[0],
        1e-10,
        "unstable omega^2",
    );
    // rigid tipping about the corner: omega^2 = -m g h / (J + m h^2) = -3 g / (2 sqrt(2) w),
    // softened slightly by the contact's compliance
    close(
        dense.unstable[0],
        -3.0 * G / (2.0 * 2f64.sqrt() * w),
        2e-3,
        "tipping",
    );
    for (d, s) in dense.modes.iter().zip(&sparse.modes) {
        close(s.omega, d.omega, 1e-10, "sparse against dense");
    }
}

#[test]
fn a_vertical_stack_of_disks_has_the_frequencies_of_a_fixed_free_spring_chain() {
    // n equal disks on the floor, every contact of stiffness c, frictionless: the vertical
    // modes are omega_j = 2 sqrt(c/m) sin((2j - 1) pi / (2 (2n + 1))); the lateral motion of a
    // frictionless column is unstable (the geometric terms of the compressed contacts) and the
    // rotations are free
    let (n, r, c) = (5usize, 0.01, 2e5);
    let m = disk_mass(r);
    let mut sim = stack(n, r, c);
    let a = modes(&mut sim, n);
    assert_eq!(a.modes.len(), n);
    for (j, mode) in a.modes.iter().enumerate() {
        let s = ((2 * j + 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64)).sin();
        close(
            mode.omega,
            2.0 * (c / m).sqrt() * s,
            1e-9,
            &format!("vertical mode {}", j + 1),
        );
        assert!((mode.participation[1] - 1.0).abs() < 1e-9);
    }
    eprintln!(
        "free dofs {}, zero modes {}, unstable {:?}",
        a.free_dofs, a.zero_modes, a.unstable
    );
    // the rotations and the column's rigid sideways translation on the frictionless floor
    assert_eq!(a.zero_modes, n + 1);
    // every other sideways motion bends the column: the compressed contacts' normals turn
    assert_eq!(a.unstable.len(), n - 1, "a frictionless column buckles");
}

// two vertical walls whose inner faces are at u = -half and u = +half
fn walls(half: f64) -> Arc<Model> {
    let wall = |name: &str, x0: f64, x1: f64| Body {
        name: name.into(),
        mass: 0.0,
        inertia: 0.0,
        com: Vec2::zeros(),
        surface: Some(ContactSurface {
            outline: Polygon::new(vec![
                Vec2::new(x0, -0.5),
                Vec2::new(x1, -0.5),
                Vec2::new(x1, 0.5),
                Vec2::new(x0, 0.5),
            ])
            .unwrap(),
            tag: SurfaceRole::VerticalWall.tag(),
        }),
    };
    let fixed = |name: &str, b: usize| Joint {
        name: name.into(),
        parent: None,
        child: BodyId(b),
        chain: vec![Elementary {
            axis: ElementaryAxis::TranslateU,
            motion: Motion::Constant(0.0),
        }],
    };
    Arc::new(
        Model::build(ModelParts {
            name: "walls".into(),
            gravity: Vec2::zeros(),
            bodies: vec![
                wall("left", -half - 0.1, -half),
                wall("right", half, half + 0.1),
            ],
            joints: vec![fixed("left", 0), fixed("right", 1)],
            ..Default::default()
        })
        .unwrap(),
    )
}

#[test]
fn two_disks_squeezed_between_two_walls_have_the_frequencies_of_a_fixed_fixed_chain() {
    // wall - disk - disk - wall, three equal springs c, no gravity: omega^2 = c/m and 3 c/m
    let (r, c, delta) = (0.01, 2e5, 1e-5);
    let m = disk_mass(r);
    let half = 2.0 * r - 1.5 * delta;
    let mut b = mbs_ballast::ballast::Ballast::new(params(manual(c, 0.0))).unwrap();
    b.place_particles(vec![
        disk(r, -half + r - delta, 0.0),
        disk(r, half - r + delta, 0.0),
    ]);
    let mut sim =
        Simulation::new(walls(half), options(Method::Bdf2, 1e-5), vec![Box::new(b)]).unwrap();
    let a = modes(&mut sim, 2);
    close(a.modes[0].omega, (c / m).sqrt(), 1e-9, "in phase");
    close(a.modes[1].omega, (3.0 * c / m).sqrt(), 1e-9, "out of phase");
    for mode in &a.modes {
        assert!((mode.participation[0] - 1.0).abs() < 1e-9, "horizontal");
    }
}

#[test]
fn a_square_resting_on_a_face_has_the_vertical_and_the_coupled_sliding_rocking_frequencies() {
    // corners at (+-a, -b) from the centre, two vertex contacts of stiffness c = m k_c^2 and
    // sticking springs c_t = c: omega_y^2 = 2 c / m; (u, phi) from the 2x2 problem
    // K = [[2 c_t, 2 c_t b], [2 c_t b, 2 c a^2 + 2 c_t b^2 - m g b]], M = diag(m, J), where
    // -m g b is gravity's preload acting through the rocking contact points
    let (f_c, w) = (100.0, 0.04);
    let k_c = std::f64::consts::TAU * f_c;
    let (a, b) = (w / 2.0, w / 2.0);
    let m = DENSITY * w * w;
    let j = m * (w * w + w * w) / 12.0;
    let c = m * k_c * k_c;
    let delta = m * G / (2.0 * c);
    let p = particle(
        square(w),
        DENSITY,
        Vec2::new(0.0, b - delta),
        0.0,
        Vec2::zeros(),
        0.0,
    );
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(f_c, 0.0, 0.6)),
        vec![p],
        options(Method::Bdf2, 1e-5),
    );
    let an = modes(&mut sim, 3);
    let ct = c;
    let (kxx, kxp, kpp) = (
        2.0 * ct,
        2.0 * ct * b,
        2.0 * c * a * a + 2.0 * ct * b * b - m * G * b,
    );
    // eigenvalues of M^-1 K for the 2x2 block
    let (p11, p12, p22) = (kxx / m, kxp / (m * j).sqrt(), kpp / j);
    let mean = 0.5 * (p11 + p22);
    let disc = (0.25 * (p11 - p22).powi(2) + p12 * p12).sqrt();
    let mut want = [mean - disc, 2.0 * c / m, mean + disc];
    want.sort_by(f64::total_cmp);
    for (mode, w2) in an.modes.iter().zip(want) {
        close(mode.omega, w2.sqrt(), 1e-9, "square");
    }
    assert_eq!(an.zero_modes, 0);
    eprintln!(
        "omega / k_c: {:?}",
        an.modes.iter().map(|m| m.omega / k_c).collect::<Vec<_>>()
    );
}

#[test]
fn the_damped_modes_of_a_disk_on_the_floor_have_the_damping_ratios_of_stiffness_proportional_damping()
 {
    // automatic constants with damping ratio beta: mu = 2 beta m k_c and mu_t / c_t = mu / c,
    // so R = (2 beta / k_c) K and each mode has zeta = beta omega / k_c, damped frequency
    // omega sqrt(1 - zeta^2)
    let (f_c, r, beta) = (100.0, 0.01, 0.2);
    let k_c = std::f64::consts::TAU * f_c;
    let delta = G / (k_c * k_c);
    let mut sim = scene(
        true,
        Vec2::new(0.0, -G),
        params(PairConfig::automatic(f_c, beta, 0.5)),
        vec![disk(r, 0.0, r - delta)],
        options(Method::Bdf2, 1e-5),
    );
    let a = analyse(
        &mut sim,
        &ModalOptions {
            count: 2,
            damped: true,
            ..Default::default()
        },
    )
    .unwrap();
    for m in &a.modes {
        let zeta = beta * m.omega / k_c;
        close(m.damping_ratio.unwrap(), zeta, 1e-9, "damping ratio");
        close(
            m.damped_frequency.unwrap(),
            m.frequency * (1.0 - zeta * zeta).sqrt(),
            1e-9,
            "damped frequency",
        );
    }
}

// the floor and a free slab (a main-system body with its own dofs u, w, phi) whose centre
// starts at height `y`
fn floor_and_slab(mass: f64, inertia: f64, half: (f64, f64), y: f64) -> Arc<Model> {
    let (hw, hh) = half;
    let chain = Elementary::planar(
        Motion::Dof(DofId(0)),
        Motion::Dof(DofId(1)),
        Motion::Dof(DofId(2)),
    );
    let dof = |name: &str, kind: DofKind, v: f64| Dof {
        name: name.into(),
        joint: 1,
        kind,
        initial_value: v,
        initial_rate: 0.0,
    };
    Arc::new(
        Model::build(ModelParts {
            name: "slab on disks".into(),
            gravity: Vec2::new(0.0, -G),
            bodies: vec![
                floor_body(1.0),
                Body {
                    name: "slab".into(),
                    mass,
                    inertia,
                    com: Vec2::zeros(),
                    surface: Some(ContactSurface {
                        outline: Polygon::new(vec![
                            Vec2::new(-hw, -hh),
                            Vec2::new(hw, -hh),
                            Vec2::new(hw, hh),
                            Vec2::new(-hw, hh),
                        ])
                        .unwrap(),
                        tag: SurfaceRole::External.tag(),
                    }),
                },
            ],
            joints: vec![
                Joint {
                    name: "floor".into(),
                    parent: None,
                    child: BodyId(0),
                    chain: vec![Elementary {
                        axis: ElementaryAxis::TranslateU,
                        motion: Motion::Constant(0.0),
                    }],
                },
                Joint {
                    name: "free".into(),
                    parent: None,
                    child: BodyId(1),
                    chain,
                },
            ],
            dofs: vec![
                dof("u", DofKind::Translation, 0.0),
                dof("w", DofKind::Translation, y),
                dof("phi", DofKind::Rotation, 0.0),
            ],
            ..Default::default()
        })
        .unwrap(),
    )
}

#[test]
fn a_free_main_system_slab_on_two_disks_has_the_vertical_frequencies_of_its_two_mass_chain() {
    // the slab (mass M) rests on two disks (mass m each) on the floor, every contact of
    // stiffness c, frictionless; its vertical modes, the disks moving with each other, are
    // those of the chain floor -2c- (2 m) -2c- M: the slab's dofs couple to the particles'
    // through its Jacobian columns, its mass through the main system's block
    let (r, c, big_m) = (0.01, 2e5, 2.0);
    let m = disk_mass(r);
    let (hw, hh) = (0.05, 0.01);
    let d1 = (m + 0.5 * big_m) * G / c;
    let d2 = 0.5 * big_m * G / c;
    let yd = r - d1;
    let ys = yd + r - d2 + hh;
    let mut b = mbs_ballast::ballast::Ballast::new(params(manual(c, 0.0))).unwrap();
    b.place_particles(vec![disk(r, -0.03, yd), disk(r, 0.03, yd)]);
    let model = floor_and_slab(
        big_m,
        big_m * (4.0 * hw * hw + 4.0 * hh * hh) / 12.0,
        (hw, hh),
        ys,
    );
    let mut sim = Simulation::new(model, options(Method::Bdf2, 1e-5), vec![Box::new(b)]).unwrap();
    let a = modes(&mut sim, 4);
    // the 2x2 chain: K = [[4c, -2c], [-2c, 2c]], M = diag(2m, M)
    let (k11, k12, k22) = (
        4.0 * c / (2.0 * m),
        -2.0 * c / (2.0 * m * big_m).sqrt(),
        2.0 * c / big_m,
    );
    let mean = 0.5 * (k11 + k22);
    let disc = (0.25 * (k11 - k22).powi(2) + k12 * k12).sqrt();
    let vertical: Vec<f64> = a
        .modes
        .iter()
        .filter(|m| m.participation[1] > 1.0 - 1e-9)
        .map(|m| m.omega)
        .collect();
    assert_eq!(
        vertical.len(),
        2,
        "{:?}",
        a.modes.iter().map(|m| m.participation).collect::<Vec<_>>()
    );
    close(
        vertical[0],
        (mean - disc).sqrt(),
        1e-9,
        "slab and disks in phase",
    );
    close(
        vertical[1],
        (mean + disc).sqrt(),
        1e-9,
        "slab against the disks",
    );
}
