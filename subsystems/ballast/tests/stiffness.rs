//! Stiffness experiments against their closed forms, through the load stage
//! ([`MediumStage`] with a [`LoadProbe`]):
//! * a rigid sleeper on one row of `n` equal disks on the rigid floor, loaded slowly, has the
//!   vertical stiffness `n c_s c_f / (c_s + c_f)`: each disk's two contact springs in series,
//!   `c_s` to the sleeper and `c_f` to the floor, each from its own pair's constants;
//! * a sleeper pressed onto blocks that stick to the floor, pushed sideways, resists with
//!   `mu (W + F_v)` once it slides.

mod common;
use mbs_ballast::Shape;
use mbs_ballast::ballast::{Ballast, NewParticle};
use mbs_ballast::config::*;
use mbs_ballast::hard_box::hard_box;
use mbs_ballast::stages::medium::{LoadControl, LoadProbe, MediumStage};
use mbs_ballast::stages::stiffness::Stiffness;
use mbs_core::force::{BodyForce, DisplacementControl, ForceFrame};
use mbs_core::*;
use mbs_stages::{Stage, StageConfig, run_stage};
use std::sync::Arc;

const C_SLEEPER: f64 = 2.0e6; // N/m: particle-external pairs
const C_FLOOR: f64 = 5.0e6; // N/m: particle-horizontal wall pairs
const N: usize = 5;
const SLEEPER_MASS: f64 = 50.0; // kg

fn manual(stiffness: f64, friction: f64) -> PairConfig {
    PairConfig {
        stiffness: Some(stiffness),
        damping: Some(2.0e3),
        friction,
        ..Default::default()
    }
}

fn params(external_friction: f64) -> BallastParams {
    let mut p = common::params(manual(1.0e6, 0.5));
    p.box_.as_mut().unwrap().height = 0.6;
    p.contact.horizontal_wall = Some(manual(C_FLOOR, 0.9));
    p.contact.external = Some(manual(C_SLEEPER, external_friction));
    p
}

// the box, a sleeper 0.6 m wide and 0.1 m high whose bottom is at `bottom`, free along w
// (and along u when `slides`), and two loads on it: vertical `fv` (N) at once, and the
// probe's ramp (the force `probe` over `ramp` s from the switch)
fn model(
    p: &BallastParams,
    bottom: f64,
    slides: bool,
    fv: f64,
    probe: Arc<dyn ForceElement>,
) -> Arc<Model> {
    let bx = hard_box(p, &[], 0, 0);
    let (nb, nd) = (bx.bodies.len(), bx.drives.len());
    let (a, h) = (0.3, 0.05);
    let outline = Polygon::new(vec![
        Vec2::new(-a, -h),
        Vec2::new(a, -h),
        Vec2::new(a, h),
        Vec2::new(-a, h),
    ])
    .unwrap();
    let mut bodies = bx.bodies;
    bodies.push(Body {
        name: "sleeper".into(),
        mass: SLEEPER_MASS,
        inertia: SLEEPER_MASS * (4.0 * a * a + 4.0 * h * h) / 12.0,
        com: Vec2::zeros(),
        surface: Some(ContactSurface {
            outline,
            tag: SurfaceRole::External.tag(),
        }),
    });
    let mut chain = vec![Elementary {
        axis: ElementaryAxis::TranslateW,
        motion: Motion::Dof(DofId(0)),
    }];
    let mut dofs = vec![Dof {
        name: "sleeper_w".into(),
        joint: 3,
        kind: DofKind::Translation,
        initial_value: bottom + h,
        initial_rate: 0.0,
    }];
    if slides {
        chain.insert(
            0,
            Elementary {
                axis: ElementaryAxis::TranslateU,
                motion: Motion::Dof(DofId(1)),
            },
        );
        dofs.push(Dof {
            name: "sleeper_u".into(),
            joint: 3,
            kind: DofKind::Translation,
            initial_value: 0.0,
            initial_rate: 0.0,
        });
    }
    let mut joints = bx.joints;
    joints.push(Joint {
        name: "sleeper".into(),
        parent: None,
        child: BodyId(nb),
        chain,
    });
    let force = |name: &str, f: Vec2, drive: Option<Drive>| ForceSlot {
        name: name.into(),
        ports: vec![Port::Body(BodyId(nb))],
        element: Arc::new(BodyForce {
            force: f,
            moment: 0.0,
            point: Vec2::zeros(),
            frame: ForceFrame::World,
            drive,
        }),
    };
    let forces = vec![
        force("press", Vec2::new(0.0, -fv), None),
        ForceSlot {
            name: "probe".into(),
            ports: vec![Port::Body(BodyId(nb))],
            element: probe,
        },
    ];
    assert_eq!(nd, 0);
    Arc::new(
        Model::build(ModelParts {
            name: "sleeper on a row".into(),
            gravity: Vec2::new(0.0, -9.81),
            bodies,
            joints,
            dofs,
            drives: bx.drives,
            forces,
            ..Default::default()
        })
        .unwrap(),
    )
}

// a force `f` rising from 0 over `ramp` s
fn ramped_force(f: Vec2, ramp: f64) -> Arc<dyn ForceElement> {
    Arc::new(BodyForce {
        force: f,
        moment: 0.0,
        point: Vec2::zeros(),
        frame: ForceFrame::World,
        drive: Some(Drive::Ramp {
            start: 0.0,
            end: ramp,
            from: 0.0,
            to: 1.0,
        }),
    })
}

// `N` grains in a row on the floor, 0.12 m apart: disks of radius `r`, or squares of side 2r
fn row(r: f64, squares: bool) -> Vec<NewParticle> {
    (0..N)
        .map(|i| {
            let shape = match squares {
                false => Shape::disk(r, 0.2),
                true => Shape::polygon(
                    vec![
                        Vec2::new(-r, -r),
                        Vec2::new(r, -r),
                        Vec2::new(r, r),
                        Vec2::new(-r, r),
                    ],
                    0.2,
                )
                .unwrap(),
            };
            NewParticle {
                shape,
                density: 2600.0,
                fraction: 0,
                pose: Pose2 {
                    pos: Vec2::new(0.12 * (i as f64 - 2.0), r),
                    angle: 0.0,
                },
                vel: Vec2::zeros(),
                omega: 0.0,
            }
        })
        .collect()
}

// settles `model` with the probe off for 0.3 s, then runs the load stage for `duration`
// a directory of its own for every experiment (tests run them side by side)
static RUN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn experiment(
    p: BallastParams,
    model: Arc<Model>,
    grains: Vec<NewParticle>,
    probe: LoadProbe,
    duration: f64,
    threads: usize,
    tag: &str,
) -> Stiffness {
    let mut b = Ballast::new(p).unwrap();
    b.place_particles(grains);
    let options = SimOptions {
        method: Method::VelocityVerlet,
        auto_step: Some(0.5),
        ..Default::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::new(model, options, vec![Box::new(b)]).unwrap();
        sim.switch_force(probe.force, false).unwrap();
        sim.run_until(0.3, &mut ()).unwrap();
        sim.switch_force(probe.force, true).unwrap();
        if let LoadControl::Displacement(_) = probe.control {
            let p = sim.main().kinematics()[probe.body.0].com;
            sim.set_force_state(probe.force, &[p.x, p.y]).unwrap();
        }
        let medium = sim.find::<Ballast>().unwrap();
        let mut stage =
            MediumStage::new("load", &sim, medium, Vec::new()).with_load(&sim, probe.clone());
        let dir = std::env::temp_dir().join(format!(
            "mbs-stiffness-{}-{threads}-{tag}-{}",
            std::process::id(),
            RUN.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
        ));
        let cfg = StageConfig {
            name: "load".into(),
            out_dir: dir,
            series_file: "series.csv".into(),
            checkpoint_file: "checkpoint.mbs".into(),
            end_time: sim.time() + duration,
            series_every: 100,
            checkpoint_every: None,
            model: None,
            record: None,
        };
        run_stage(&mut sim, &mut stage, &cfg, None, &mut |_| {}).unwrap();
        let r = stage.results(&sim);
        let samples = stage.start().load_samples.clone();
        assert!(
            r["secant_stiffness_N_m"].is_number() || probe.direction.x != 0.0,
            "{r}"
        );
        Stiffness::of(&samples, probe.magnitude(&samples))
    })
}

fn vertical(threads: usize) -> Stiffness {
    let r = 0.04;
    let p = params(0.5);
    let m = model(
        &p,
        2.0 * r,
        false,
        0.0,
        ramped_force(Vec2::new(0.0, -10_000.0), 2.0),
    );
    let probe = LoadProbe {
        body: m.body_id("sleeper").unwrap(),
        direction: Vec2::new(0.0, -1.0),
        force: m.force_index("probe").unwrap(),
        ramp_time: 2.0,
        control: LoadControl::Force {
            magnitude: 10_000.0,
        },
        max_displacement: None,
    };
    experiment(p, m, row(r, false), probe, 2.2, threads, "vertical")
}

#[test]
fn a_sleeper_on_a_row_of_disks_has_the_stiffness_of_two_springs_in_series_per_disk() {
    let expected = N as f64 * C_SLEEPER * C_FLOOR / (C_SLEEPER + C_FLOOR);
    let s = vertical(1);
    let k = s.secant.unwrap();
    eprintln!(
        "vertical: secant {k:.6e}, tangent {:?}, closed form {expected:.6e}",
        s.tangent
    );
    assert!(
        (k - expected).abs() < 0.01 * expected,
        "secant {k:.6e} N/m, closed form {expected:.6e} N/m"
    );
    let t = s.tangent.unwrap();
    assert!(
        (t - expected).abs() < 0.01 * expected,
        "tangent {t:.6e} N/m, closed form {expected:.6e} N/m"
    );
}

#[test]
fn the_stiffness_does_not_depend_on_the_thread_count() {
    let (a, b) = (vertical(1), vertical(2));
    assert_eq!(a.secant.unwrap().to_bits(), b.secant.unwrap().to_bits());
}

#[test]
fn a_pressed_sleeper_pushed_sideways_resists_with_mu_times_its_normal_load_once_it_slides() {
    let (r, mu, fv) = (0.04, 0.3, 2_000.0);
    let p = params(mu);
    let normal = SLEEPER_MASS * 9.81 + fv;
    let push = 2.0 * mu * normal;
    let m = model(
        &p,
        2.0 * r,
        true,
        fv,
        ramped_force(Vec2::new(push, 0.0), 2.0),
    );
    let probe = LoadProbe {
        body: m.body_id("sleeper").unwrap(),
        direction: Vec2::new(1.0, 0.0),
        force: m.force_index("probe").unwrap(),
        ramp_time: 2.0,
        control: LoadControl::Force { magnitude: push },
        max_displacement: Some(0.01),
    };
    let s = experiment(p, m, row(r, true), probe, 2.0, 1, "push-force");
    let expected = mu * normal;
    eprintln!(
        "push: peak {:.3} N at {:.4e} m, mu (W + F_v) = {expected:.3} N",
        s.peak_resistance, s.displacement_at_peak
    );
    assert!(
        (s.peak_resistance - expected).abs() < 0.01 * expected,
        "peak resistance {:.3} N, mu (W + F_v) = {expected:.3} N",
        s.peak_resistance
    );
    assert!(s.displacement_at_peak > 0.0);
}

#[test]
fn a_pressed_sleeper_pushed_by_displacement_resists_with_mu_times_its_normal_load() {
    let (r, mu, fv) = (0.04, 0.3, 2_000.0);
    let p = params(mu);
    let normal = SLEEPER_MASS * 9.81 + fv;
    // 5 mm over 2 s through a control spring of 5e7 N/m (the body follows within 0.01 mm)
    let control = DisplacementControl {
        direction: Vec2::new(1.0, 0.0),
        displacement: Drive::Ramp {
            start: 0.0,
            end: 2.0,
            from: 0.0,
            to: 0.005,
        },
        stiffness: 5.0e7,
        damping: (5.0e7 * SLEEPER_MASS).sqrt(),
    };
    let m = model(&p, 2.0 * r, true, fv, Arc::new(control.clone()));
    let probe = LoadProbe {
        body: m.body_id("sleeper").unwrap(),
        direction: Vec2::new(1.0, 0.0),
        force: m.force_index("probe").unwrap(),
        ramp_time: 2.0,
        control: LoadControl::Displacement(control),
        max_displacement: None,
    };
    let s = experiment(p, m, row(r, true), probe, 2.0, 1, "push-displacement");
    let expected = mu * normal;
    eprintln!(
        "push by displacement: peak {:.3} N at {:.4e} m, end {:?}, mu (W + F_v) = {expected:.3} N",
        s.peak_resistance, s.displacement_at_peak, s.end
    );
    assert!(
        (s.peak_resistance - expected).abs() < 0.01 * expected,
        "peak resistance {:.3} N, mu (W + F_v) = {expected:.3} N",
        s.peak_resistance
    );
    // it slid the whole way, resisting with the Coulomb limit at the end too
    assert!((s.end.1 - 0.005).abs() < 2e-4, "{:?}", s.end);
    assert!((s.end.0 - expected).abs() < 0.02 * expected, "{:?}", s.end);
}
