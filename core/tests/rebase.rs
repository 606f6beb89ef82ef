//! `Model::extended_to`: a model built whole (a later stage's) renumbered so that it extends a
//! smaller one, whatever order it was built in, and a running simulation grows into it.

mod common;

use common::*;
use mbs_core::force::{JointSpringDamper, PointSpringDamper};
use mbs_core::*;
use std::sync::Arc;

fn tilt() -> NamedDrive {
    NamedDrive {
        name: "tilt".into(),
        drive: Drive::Constant { value: 0.1 },
    }
}

fn wiggle() -> NamedDrive {
    NamedDrive {
        name: "wiggle".into(),
        drive: Drive::Sine {
            amplitude: 0.01,
            frequency: 2.0,
            phase: 0.0,
            offset: 0.0,
        },
    }
}

// body `a` slides along u on a spring; body `b` hangs from it, tilted by a drive
fn a_joint() -> Joint {
    Joint {
        name: "a_slide".into(),
        parent: None,
        child: BodyId(0),
        chain: vec![Elementary {
            axis: ElementaryAxis::TranslateU,
            motion: Motion::Dof(DofId(0)),
        }],
    }
}

// `b`'s joint, with its parent, its dof and its drive at the given indices
fn b_joint(parent: usize, child: usize, dof: usize, drive: usize) -> Joint {
    let mut chain = vec![Elementary {
        axis: ElementaryAxis::Rotate,
        motion: Motion::Driven(DriveId(drive)),
    }];
    chain.extend(arm(dof, 1.0));
    Joint {
        name: "b_arm".into(),
        parent: Some(BodyId(parent)),
        child: BodyId(child),
        chain,
    }
}

fn spring_on(dof: usize) -> ForceSlot {
    ForceSlot {
        name: "a_spring".into(),
        ports: vec![Port::Dof(DofId(dof))],
        element: Arc::new(JointSpringDamper {
            stiffness: 100.0,
            damping: 1.0,
            free_value: 0.0,
            preload: 0.0,
        }),
    }
}

// the model that runs first: `a` and `b`
fn small() -> Model {
    Model::build(ModelParts {
        name: "small".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: vec![body("a", 1.0, 0.1), body("b", 2.0, 0.1)],
        joints: vec![a_joint(), b_joint(0, 1, 1, 0)],
        dofs: vec![
            dof("a_x", 0, DofKind::Translation, 0.0, 0.0),
            dof("b_phi", 1, DofKind::Rotation, 0.3, 0.0),
        ],
        drives: vec![tilt()],
        forces: vec![spring_on(0)],
        ..Default::default()
    })
    .expect("the small model builds")
}

// the same model built whole with two more bodies: `c` (free, between `a` and `b` in the
// parts' order) and `d` (on `a`, wiggled by a new drive listed first), and a spring between
// `b` and `c`
fn full() -> Model {
    let c_free = Joint {
        name: "c_free".into(),
        parent: None,
        child: BodyId(1),
        chain: Elementary::planar(
            Motion::Dof(DofId(1)),
            Motion::Dof(DofId(2)),
            Motion::Dof(DofId(3)),
        ),
    };
    let mut d_chain = vec![Elementary {
        axis: ElementaryAxis::TranslateU,
        motion: Motion::Driven(DriveId(0)),
    }];
    d_chain.extend(arm(5, 0.5));
    let d_pin = Joint {
        name: "d_pin".into(),
        parent: Some(BodyId(0)),
        child: BodyId(3),
        chain: d_chain,
    };
    Model::build(ModelParts {
        name: "full".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: vec![
            body("a", 1.0, 0.1),
            body("c", 3.0, 0.2),
            body("b", 2.0, 0.1),
            body("d", 0.5, 0.01),
        ],
        joints: vec![a_joint(), c_free, b_joint(0, 2, 4, 1), d_pin],
        dofs: vec![
            dof("a_x", 0, DofKind::Translation, 0.0, 0.0),
            dof("c_u", 1, DofKind::Translation, 1.0, 0.0),
            dof("c_w", 1, DofKind::Translation, -1.0, 0.0),
            dof("c_phi", 1, DofKind::Rotation, 0.0, 0.0),
            dof("b_phi", 2, DofKind::Rotation, 0.3, 0.0),
            dof("d_phi", 3, DofKind::Rotation, -0.2, 0.0),
        ],
        drives: vec![wiggle(), tilt()],
        forces: vec![
            ForceSlot {
                name: "link".into(),
                ports: vec![Port::Body(BodyId(2)), Port::Body(BodyId(1))],
                element: Arc::new(PointSpringDamper {
                    point_a: Vec2::zeros(),
                    point_b: Vec2::zeros(),
                    stiffness: 50.0,
                    damping: 0.5,
                    free_length: 0.5,
                    preload: 0.0,
                }),
            },
            spring_on(0),
        ],
        ..Default::default()
    })
    .expect("the full model builds")
}

fn names<T>(items: &[T], name: impl Fn(&T) -> &str) -> Vec<&str> {
    items.iter().map(name).collect()
}

#[test]
fn the_rebased_model_extends_the_smaller_one() {
    let small = small();
    let rebased = small.extended_to(&full()).unwrap();
    assert_eq!(rebased.extends(&small), Ok(()));
}

#[test]
fn the_smaller_models_elements_keep_their_indices_and_the_new_ones_follow_in_order() {
    let rebased = small().extended_to(&full()).unwrap();
    assert_eq!(names(&rebased.bodies, |b| &b.name), ["a", "b", "c", "d"]);
    assert_eq!(
        names(&rebased.joints, |j| &j.name),
        ["a_slide", "b_arm", "c_free", "d_pin"]
    );
    assert_eq!(
        names(&rebased.dofs, |d| &d.name),
        ["a_x", "b_phi", "c_u", "c_w", "c_phi", "d_phi"]
    );
    assert_eq!(names(&rebased.drives, |d| &d.name), ["tilt", "wiggle"]);
    assert_eq!(
        names(&rebased.forces, |f| &f.name),
        ["gravity", "a_spring", "link"]
    );
}

#[test]
fn every_reference_of_the_new_elements_follows_the_renumbering() {
    let m = small().extended_to(&full()).unwrap();
    let body = |n: &str| m.body_id(n).unwrap();
    let dof = |n: &str| m.dof_id(n).unwrap();
    let d = &m.joints[body("d").0];
    assert_eq!(d.parent, Some(body("a")));
    assert_eq!(d.chain[0].motion, Motion::Driven(DriveId(1)));
    assert_eq!(d.chain[1].motion, Motion::Dof(dof("d_phi")));
    assert_eq!(m.joints[body("b").0].parent, Some(body("a")));
    assert_eq!(m.dofs[dof("c_phi").0].joint, body("c").0);
    let link = m.forces.iter().find(|f| f.name == "link").unwrap();
    assert_eq!(link.ports, [Port::Body(body("b")), Port::Body(body("c"))]);
    let gravity = &m.forces[0];
    assert_eq!(gravity.ports.len(), 4, "gravity covers the new bodies");
}

#[test]
fn a_simulation_of_the_smaller_model_grows_into_the_rebased_one_and_steps() {
    let small = Arc::new(small());
    let rebased = Arc::new(small.extended_to(&full()).unwrap());
    let options = SimOptions {
        method: Method::Bdf2,
        step: 1e-3,
        ..Default::default()
    };
    let mut sim = Simulation::new(small, options, vec![]).unwrap();
    sim.run_until(0.02, &mut ()).unwrap();
    let before: Vec<f64> = sim.state().q.clone();
    sim.extend_model(rebased).unwrap();
    assert_eq!(sim.state().q[..2], before[..]);
    assert_eq!(sim.state().q[2..], [1.0, -1.0, 0.0, -0.2]);
    sim.run_until(0.05, &mut ()).unwrap();
    assert!(sim.time() >= 0.05 - 1e-12);
    assert!(sim.state().q.iter().all(|x| x.is_finite()));
}

#[test]
fn a_body_missing_in_the_larger_model_is_refused_with_its_name() {
    let e = full().extended_to(&small()).unwrap_err();
    assert_eq!(
        e,
        ModelBuildError::MissingInExtension {
            what: "body",
            name: "c".into()
        }
    );
    assert_eq!(
        e.to_string(),
        "body \"c\" of the model is missing in the model that should extend it"
    );
}

#[test]
fn a_body_that_differs_in_the_larger_model_is_refused_with_what_differs() {
    let mut heavier = small();
    heavier.bodies[1].mass = 5.0;
    let e = heavier.extended_to(&full()).unwrap_err();
    assert_eq!(
        e,
        ModelBuildError::DiffersInExtension {
            what: "body",
            name: "b".into(),
            field: "mass"
        }
    );
}

#[test]
fn a_joint_whose_parent_differs_in_the_larger_model_is_refused() {
    let mut m = full();
    // `b` hangs from the base in this one
    m.joints[2].parent = None;
    let e = small().extended_to(&m).unwrap_err();
    assert_eq!(
        e,
        ModelBuildError::DiffersInExtension {
            what: "joint",
            name: "b_arm".into(),
            field: "parent"
        }
    );
}
