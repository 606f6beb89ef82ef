//! The edit API on a filled medium: a free sleeper placed on the medium and new particles
//! join a running simulation, and checkpoints written before and after the edit both restore
//! and continue to the bits of the uninterrupted edited run (the state grows in place; the
//! restore of a checkpoint of the smaller model used to fail with "the state's layout [0, 300]
//! does not match the subsystems' dofs [3, 300]").

mod common;
use common::*;
use mbs_ballast::ballast::{Ballast, NewParticle};
use mbs_ballast::bst::GeometryStats;
use mbs_ballast::config::*;
use mbs_ballast::hard_box::hard_box;
use mbs_ballast::metrics;
use mbs_core::*;
use std::sync::Arc;

// a box 0.2 m wide with 50 pentagons falling into it
fn box_params() -> BallastParams {
    let mut p = params(PairConfig::automatic(200.0, 0.4, 0.5));
    p.box_ = Some(BoxConfig {
        width: 0.2,
        height: 0.3,
        wall_thickness: 0.05,
        shift: 0.0,
    });
    p.infill.count = 50;
    p.infill.width = 0.18;
    p.infill.bottom = 0.005;
    p.infill.gap = 0.002;
    p.seed = 11;
    p
}

fn box_model(p: &BallastParams) -> Arc<Model> {
    let bx = hard_box(p, &[], 0, 0);
    Arc::new(
        Model::build(ModelParts {
            name: "box".into(),
            gravity: Vec2::new(0.0, -9.81),
            bodies: bx.bodies,
            joints: bx.joints,
            drives: bx.drives,
            ..Default::default()
        })
        .unwrap(),
    )
}

fn run_options() -> SimOptions {
    SimOptions {
        method: Method::VelocityVerlet,
        auto_step: Some(0.5),
        ..Default::default()
    }
}

fn filling() -> Simulation {
    let p = box_params();
    let stats = GeometryStats::from_toml_str(PENTAGONS).unwrap();
    let b = mbs_ballast::ballast::medium(p.clone(), &stats).unwrap();
    Simulation::new(box_model(&p), run_options(), vec![Box::new(b)]).unwrap()
}

// the box with a free sleeper (a 0.12 x 0.03 m block of 9 kg per metre) whose bottom is at
// height `bottom` (m), at rest
fn with_sleeper(model: &Model, bottom: f64) -> Arc<Model> {
    let (nb, nq, nj) = (model.bodies.len(), model.nq(), model.joints.len());
    let (a, h) = (0.06, 0.015);
    let outline = Polygon::new(vec![
        Vec2::new(-a, -h),
        Vec2::new(a, -h),
        Vec2::new(a, h),
        Vec2::new(-a, h),
    ])
    .unwrap();
    let dof = |name: &str, kind, value| Dof {
        name: name.into(),
        joint: nj,
        kind,
        initial_value: value,
        initial_rate: 0.0,
    };
    let more = ModelParts {
        bodies: vec![Body {
            name: "sleeper".into(),
            mass: 9.0,
            inertia: 9.0 * (4.0 * a * a + 4.0 * h * h) / 12.0,
            com: Vec2::zeros(),
            surface: Some(ContactSurface {
                outline,
                tag: SurfaceRole::External.tag(),
            }),
        }],
        joints: vec![Joint {
            name: "sleeper_free".into(),
            parent: None,
            child: BodyId(nb),
            chain: Elementary::planar(
                Motion::Dof(DofId(nq)),
                Motion::Dof(DofId(nq + 1)),
                Motion::Dof(DofId(nq + 2)),
            ),
        }],
        dofs: vec![
            dof("sleeper_u", DofKind::Translation, 0.0),
            dof("sleeper_w", DofKind::Translation, bottom + h),
            dof("sleeper_phi", DofKind::Rotation, 0.0),
        ],
        ..Default::default()
    };
    Arc::new(model.extend(more).unwrap())
}

// the edit at 0.2 s: a sleeper 5 mm above the medium's top and two particles beside it
fn edit(sim: &mut Simulation) {
    let medium = sim.find::<Ballast>().unwrap();
    let (b, x) = sim.with_coords(medium);
    let top = metrics::structure(b, x.q, -0.1, 0.1).top_level;
    let extended = with_sleeper(sim.model(), top + 0.005);
    sim.extend_model(extended).unwrap();
    let t = sim.time();
    let grains: Vec<NewParticle> = [-0.085, 0.085]
        .iter()
        .map(|&u| {
            particle(
                regular(5, 0.007),
                2600.0,
                Vec2::new(u, top + 0.02),
                0.3,
                Vec2::zeros(),
                0.0,
            )
        })
        .collect();
    sim.edit(medium, |b, c| b.add_particles(c, grains, t))
        .unwrap();
}

// a fresh simulation of `model` restored from a checkpoint's bytes
fn restored(model: Arc<Model>, bytes: &[u8]) -> Simulation {
    let state = State::from_bytes(bytes).unwrap();
    let empty = Ballast::new(box_params()).unwrap();
    Simulation::restore(model, run_options(), vec![Box::new(empty)], state).unwrap()
}

#[test]
fn a_sleeper_placed_on_a_filling_medium_settles_on_it_and_checkpoints_around_the_edit_agree() {
    let (t_edit, t_end) = (0.2, 0.7);
    // uninterrupted: fill, edit, go on
    let mut whole = filling();
    whole.run_until(t_edit, &mut ()).unwrap();
    let before = whole.snapshot().to_bytes();
    let small_model = whole.model().clone();
    edit(&mut whole);
    let after = whole.snapshot().to_bytes();
    let big_model = whole.model().clone();
    assert_eq!(whole.state().layout, [3, 3 * 52]);
    whole.run_until(t_end, &mut ()).unwrap();

    // the sleeper has come down onto the medium and rests on it (not on the floor)
    let b = sim_ballast(&whole);
    let sleeper = whole.model().body_id("sleeper").unwrap();
    let w = whole.state().q[1];
    let top = metrics::structure(b, whole.coords(1).q, -0.1, 0.1).top_level;
    eprintln!(
        "sleeper centre at {w} m over a medium whose top is at {top} m, moving at {} m/s",
        whole.state().v[1]
    );
    // its centre is 15 mm above its bottom: it rests on the grains, within a grain of the top
    assert!(
        w - 0.015 > top - 0.02,
        "the sleeper sank into the medium: w = {w} m"
    );
    let reaction = b.body_reactions(whole.model().bodies.len())[sleeper.0];
    eprintln!("the medium pushes it up with {:?} N", reaction.force);
    // 0.5 s after it was placed it has come to rest on the grains, which carry its weight
    let weight = 9.0 * 9.81;
    assert!(
        (reaction.force.y - weight).abs() < 0.05 * weight,
        "the medium carries the sleeper's {weight} N: {:?}",
        reaction.force
    );
    let speed = whole.state().v[1].abs();
    assert!(speed < 2e-3, "the sleeper still moves at {speed} m/s");

    // a checkpoint before the edit, restored under the box alone and edited the same way
    let mut from_before = restored(small_model, &before);
    edit(&mut from_before);
    assert_eq!(from_before.snapshot().to_bytes(), after);
    from_before.run_until(t_end, &mut ()).unwrap();
    assert_eq!(from_before.state_hash(), whole.state_hash());

    // a checkpoint after the edit, restored under the box with the sleeper
    let mut from_after = restored(big_model, &after);
    from_after.run_until(t_end, &mut ()).unwrap();
    assert_eq!(from_after.state_hash(), whole.state_hash());
}

fn sim_ballast(sim: &Simulation) -> &Ballast {
    sim.get(sim.find::<Ballast>().unwrap())
}
