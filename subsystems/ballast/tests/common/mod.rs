//! Tiny scenes for the Ballast subsystem's analytic tests.
#![allow(dead_code)]

use mbs_ballast::ballast::{Ballast, NewParticle};
use mbs_ballast::config::*;
use mbs_ballast::{BallastParams, Shape};
use mbs_core::*;
use std::sync::Arc;

/// Parameters with the given particle–particle constants (walls use the same).
pub fn params(pair: PairConfig) -> BallastParams {
    BallastParams {
        version: None,
        geometry_file: None,
        geometry: None,
        thickness: 1.0,
        seed: 7,
        box_: Some(BoxConfig {
            width: 1.0,
            height: 1.0,
            wall_thickness: 0.1,
            shift: 0.0,
        }),
        container: None,
        infill: InfillConfig {
            method: InfillMethod::Rectangle,
            count: 0,
            width: 1.0,
            bottom: 0.0,
            top: None,
            gap: 0.0,
            vertical_translation: 0.0,
            amplitude: 0.0,
            wavelength: None,
        },
        feeding: None,
        ground_layer: None,
        contact: ContactConfig {
            particle: pair,
            vertical_wall: None,
            horizontal_wall: None,
            external: None,
        },
        compaction: CompactionConfig::default(),
        rest: RestConfig::default(),
        aabb_margin: 0.2,
    }
}

/// A square of side `a` (m), axis-aligned.
pub fn square(a: f64) -> Shape {
    rectangle(a, a)
}

/// A `w x h` rectangle (m), axis-aligned.
pub fn rectangle(w: f64, h: f64) -> Shape {
    Shape::polygon(
        vec![
            Vec2::new(-w / 2.0, -h / 2.0),
            Vec2::new(w / 2.0, -h / 2.0),
            Vec2::new(w / 2.0, h / 2.0),
            Vec2::new(-w / 2.0, h / 2.0),
        ],
        0.2,
    )
    .unwrap()
}

/// A regular polygon of `n` vertices and circumscribed radius `r` (m), one vertex up.
pub fn regular(n: usize, r: f64) -> Shape {
    let v = (0..n)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_2 + 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            Vec2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    Shape::polygon(v, 0.2).unwrap()
}

pub fn particle(
    shape: Shape,
    density: f64,
    pos: Vec2,
    angle: f64,
    vel: Vec2,
    omega: f64,
) -> NewParticle {
    NewParticle {
        shape,
        density,
        fraction: 0,
        pose: Pose2::new(pos, angle),
        vel,
        omega,
    }
}

/// A fixed floor: the rectangle `[-half, half] x [-0.1, 0]` (top face at w = 0).
pub fn floor_body(half: f64) -> Body {
    Body {
        name: "floor".into(),
        mass: 0.0,
        inertia: 0.0,
        com: Vec2::zeros(),
        surface: Some(ContactSurface {
            outline: Polygon::new(vec![
                Vec2::new(-half, -0.1),
                Vec2::new(half, -0.1),
                Vec2::new(half, 0.0),
                Vec2::new(-half, 0.0),
            ])
            .unwrap(),
            tag: SurfaceRole::HorizontalWall.tag(),
        }),
    }
}

/// A simulation of particles over an optional fixed floor.
pub fn scene(
    with_floor: bool,
    gravity: Vec2,
    params: BallastParams,
    particles: Vec<NewParticle>,
    options: SimOptions,
) -> Simulation {
    let floor = with_floor.then(|| floor_body(1.0));
    scene_over(floor, gravity, params, particles, options)
}

/// The model of a scene: an optional fixed body (its frame at the origin).
pub fn model_over(floor: Option<Body>, gravity: Vec2) -> Arc<Model> {
    let mut parts = ModelParts {
        name: "scene".into(),
        gravity,
        ..Default::default()
    };
    if let Some(floor) = floor {
        parts.bodies.push(floor);
        parts.joints.push(Joint {
            name: "floor".into(),
            parent: None,
            child: BodyId(0),
            chain: vec![Elementary {
                axis: ElementaryAxis::TranslateU,
                motion: Motion::Constant(0.0),
            }],
        });
    }
    Arc::new(Model::build(parts).unwrap())
}

/// A simulation of particles over an optional fixed body (its frame at the origin).
pub fn scene_over(
    floor: Option<Body>,
    gravity: Vec2,
    params: BallastParams,
    particles: Vec<NewParticle>,
    options: SimOptions,
) -> Simulation {
    let model = model_over(floor, gravity);
    let mut b = Ballast::new(params).unwrap();
    b.place_particles(particles);
    Simulation::new(model, options, vec![Box::new(b)]).unwrap()
}

/// The simulation's medium.
pub fn ballast(sim: &Simulation) -> &Ballast {
    sim.get(medium(sim))
}

/// The handle of the simulation's medium.
pub fn medium(sim: &Simulation) -> Handle<Ballast> {
    sim.find::<Ballast>().expect("a medium")
}

pub fn options(method: Method, h: f64) -> SimOptions {
    SimOptions {
        method,
        step: h,
        newton: mbs_core::NewtonOptions {
            tolerance: 1e-9,
            max_iterations: 20,
            max_halvings: 8,
        },
        ..Default::default()
    }
}

/// Geometry statistics of convex pentagons of 12 and 18 mm (2,600 kg/m^3), for small fills.
pub const PENTAGONS: &str = r#"
version = 1
convex = true
irregularity = 0.3
[[fractions]]
vertices = 5
ratio = 1.0
density = 2600.0
horizontal_sizes = [0.012, 0.018]
vertical_sizes = [0.012, 0.018]
rates = [[1.0, 0.0], [0.0, 1.0]]
"#;
