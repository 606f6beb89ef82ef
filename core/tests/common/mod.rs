//! Small model builders shared by the core's integration tests.
#![allow(dead_code)]

pub mod beads;

use mbs_core::force::{JointSpringDamper, PointSpringDamper};
use mbs_core::*;
use std::sync::Arc;

/// A rotation dof followed by a constant drop of `l` along local w.
pub fn arm(dof: usize, l: f64) -> Vec<Elementary> {
    vec![
        Elementary {
            axis: ElementaryAxis::Rotate,
            motion: Motion::Dof(DofId(dof)),
        },
        Elementary {
            axis: ElementaryAxis::TranslateW,
            motion: Motion::Constant(-l),
        },
    ]
}

pub fn dof(name: &str, joint: usize, kind: DofKind, q0: f64, v0: f64) -> Dof {
    Dof {
        name: name.into(),
        joint,
        kind,
        initial_value: q0,
        initial_rate: v0,
    }
}

pub fn body(name: &str, mass: f64, inertia: f64) -> Body {
    Body {
        name: name.into(),
        mass,
        inertia,
        com: Vec2::zeros(),
        surface: None,
    }
}

/// Linear oscillator: unit mass on a `tv u` joint with a spring of stiffness omega^2.
pub fn oscillator(omega: f64, method: Method, h: f64, policy: JacobianPolicy) -> Simulation {
    oscillator_with(
        omega,
        SimOptions {
            method,
            step: h,
            jacobian: policy,
            newton: NewtonOptions {
                tolerance: 1e-12,
                ..Default::default()
            },
            ..Default::default()
        },
    )
}

/// The oscillator with the given options.
pub fn oscillator_with(omega: f64, options: SimOptions) -> Simulation {
    let parts = ModelParts {
        name: "oscillator".into(),
        gravity: Vec2::zeros(),
        bodies: vec![body("mass", 1.0, 1.0)],
        joints: vec![Joint {
            name: "slider".into(),
            parent: None,
            child: BodyId(0),
            chain: vec![Elementary {
                axis: ElementaryAxis::TranslateU,
                motion: Motion::Dof(DofId(0)),
            }],
        }],
        dofs: vec![dof("x", 0, DofKind::Translation, 1.0, 0.0)],
        forces: vec![ForceSlot {
            name: "spring".into(),
            ports: vec![Port::Dof(DofId(0))],
            element: Arc::new(JointSpringDamper {
                stiffness: omega * omega,
                damping: 0.0,
                free_value: 0.0,
                preload: 0.0,
            }),
        }],
        ..Default::default()
    };
    Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap()
}

/// Double pendulum of two point-like masses on massless rods of 1 m.
pub fn double_pendulum(method: Method, h: f64, policy: JacobianPolicy) -> Simulation {
    let parts = ModelParts {
        name: "double".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: vec![body("upper", 1.0, 0.01), body("lower", 1.0, 0.01)],
        joints: vec![
            Joint {
                name: "shoulder".into(),
                parent: None,
                child: BodyId(0),
                chain: arm(0, 1.0),
            },
            Joint {
                name: "elbow".into(),
                parent: Some(BodyId(0)),
                child: BodyId(1),
                chain: arm(1, 1.0),
            },
        ],
        dofs: vec![
            dof("a1", 0, DofKind::Rotation, 1.5, 0.0),
            dof("a2", 1, DofKind::Rotation, 0.5, 0.0),
        ],
        ..Default::default()
    };
    let options = SimOptions {
        method,
        step: h,
        jacobian: policy,
        newton: NewtonOptions {
            tolerance: 1e-10,
            ..Default::default()
        },
        ..Default::default()
    };
    Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap()
}

/// A body hanging from the base on a point spring-damper, free in u, w and phi.
pub fn hanging_block(method: Method, h: f64, policy: JacobianPolicy) -> Simulation {
    hanging_block_with(SimOptions {
        method,
        step: h,
        jacobian: policy,
        newton: NewtonOptions {
            tolerance: 1e-10,
            ..Default::default()
        },
        ..Default::default()
    })
}

/// The hanging block with the given options.
pub fn hanging_block_with(options: SimOptions) -> Simulation {
    let chain = Elementary::planar(
        Motion::Dof(DofId(0)),
        Motion::Dof(DofId(1)),
        Motion::Dof(DofId(2)),
    );
    let parts = ModelParts {
        name: "hanging".into(),
        gravity: Vec2::new(0.0, -9.81),
        bodies: vec![body("block", 2.0, 0.05)],
        joints: vec![Joint {
            name: "free".into(),
            parent: None,
            child: BodyId(0),
            chain,
        }],
        dofs: vec![
            dof("u", 0, DofKind::Translation, 0.3, 0.0),
            dof("w", 0, DofKind::Translation, -1.0, 0.0),
            dof("phi", 0, DofKind::Rotation, 0.2, 1.0),
        ],
        forces: vec![ForceSlot {
            name: "rope".into(),
            ports: vec![Port::Body(BodyId(0)), Port::Ground],
            element: Arc::new(PointSpringDamper {
                point_a: Vec2::new(0.1, 0.05),
                point_b: Vec2::zeros(),
                stiffness: 800.0,
                damping: 2.0,
                free_length: 0.9,
                preload: 0.0,
            }),
        }],
        ..Default::default()
    };
    Simulation::new(Arc::new(Model::build(parts).unwrap()), options, vec![]).unwrap()
}

/// Total energy of the main system (J).
pub fn energy(sim: &Simulation) -> f64 {
    sim.kinetic_energy() + sim.potential_energy()
}
