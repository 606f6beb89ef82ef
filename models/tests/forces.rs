//! Attachment points are given in the body frame; the core wants them relative to the centre
//! of mass. These tests pin the conversion by the forces and moments it produces.

use approx::assert_relative_eq;
use mbs_core::{ForceInput, Port};
use mbs_models::LoadOptions;
use std::path::Path;

// a free block whose centre of mass is 0.5 m to the right of its body frame's origin
const BLOCK: &str = r#"
version = 1
[model]
name = "block"
gravity = [0.0, 0.0]
[[bodies]]
name = "block"
mass = 2.0
inertia = 0.5
com = [0.5, 0.0]
[[joints]]
name = "free"
body = "block"
chain = [{ tv = "u", dof = "x" }, { tv = "w", dof = "z" }, { rv = true, dof = "phi" }]
"#;

fn eval(m: &mbs_core::Model, name: &str, x: &[f64]) -> Vec<f64> {
    let slot = m.forces.iter().find(|f| f.name == name).expect("the force");
    let xd = vec![0.0; x.len()];
    let mut f = vec![0.0; x.len()];
    slot.element
        .eval(
            &ForceInput {
                t: 0.0,
                x,
                xd: &xd,
                state: &[],
            },
            &mut f,
        )
        .unwrap();
    f
}

#[test]
fn a_point_spring_damper_pulls_at_the_body_frame_point() {
    // the body-frame point (1, 0) is 0.5 m right of the centre of mass; the base point (1, 1)
    // is straight above it, 1 m away; free length 0.5 m and 100 N/m give 50 N upwards there
    let text = format!(
        "{BLOCK}\n[[forces]]\nname = \"s\"\nkind = \"point_spring_damper\"\nbody_a = \"base\"\n\
         point_a = [1.0, 1.0]\nbody_b = \"block\"\npoint_b = [1.0, 0.0]\nstiffness = 100.0\n\
         free_length = 0.5\n\n[[forces]]\nname = \"relaxed\"\nkind = \"point_spring_damper\"\n\
         body_a = \"base\"\npoint_a = [1.0, 1.0]\nbody_b = \"block\"\npoint_b = [1.0, 0.0]\n\
         stiffness = 100.0\n"
    );
    let m = mbs_models::load_str(&text, Path::new("s.toml"), &LoadOptions::default()).unwrap();
    let model = &m.model;
    let slot = model.forces.iter().find(|f| f.name == "s").unwrap();
    assert_eq!(slot.ports[0], Port::Ground);
    // body ports carry the centre of mass (u, w) and the angle: here (0.5, 0, 0)
    let x = [0.0, 0.0, 0.0, 0.5, 0.0, 0.0];
    let f = eval(model, "s", &x);
    assert_relative_eq!(f[3], 0.0, epsilon = 1e-12);
    assert_relative_eq!(f[4], 50.0, epsilon = 1e-12);
    // moment about the centre of mass: r x F = (0.5, 0) x (0, 50)
    assert_relative_eq!(f[5], 25.0, epsilon = 1e-12);
    // without free_length the spring is relaxed at t = 0: the distance of the body-frame point
    let f = eval(model, "relaxed", &x);
    assert_relative_eq!(f[4], 0.0, epsilon = 1e-12);
    // turned by 90 degrees about the com, the point moves to (0.5, 0.5): the pull turns with it
    let x = [0.0, 0.0, 0.0, 0.5, 0.0, std::f64::consts::FRAC_PI_2];
    let f = eval(model, "s", &x);
    let d = nalgebra::Vector2::<f64>::new(1.0 - 0.5, 1.0 - 0.5);
    let tension = 100.0 * (d.norm() - 0.5);
    let force = d / d.norm() * tension;
    assert_relative_eq!(f[3], force.x, epsilon = 1e-9);
    assert_relative_eq!(f[4], force.y, epsilon = 1e-9);
    // r = (0, 0.5) from the com
    assert_relative_eq!(f[5], -0.5 * force.x, epsilon = 1e-9);
}

#[test]
fn a_body_force_acts_at_its_body_frame_point_or_at_the_centre_of_mass() {
    let text = format!(
        "{BLOCK}\n[[forces]]\nname = \"at_origin\"\nkind = \"body_force\"\nbody = \"block\"\n\
         force = [0.0, 10.0]\npoint = [0.0, 0.0]\n\n[[forces]]\nname = \"at_com\"\n\
         kind = \"body_force\"\nbody = \"block\"\nforce = [0.0, 10.0]\n"
    );
    let m = mbs_models::load_str(&text, Path::new("f.toml"), &LoadOptions::default()).unwrap();
    // the frame origin is 0.5 m left of the centre of mass: (-0.5, 0) x (0, 10) = -5 N m
    let f = eval(&m.model, "at_origin", &[0.5, 0.0, 0.0]);
    assert_eq!(f, vec![0.0, 10.0, -5.0]);
    let f = eval(&m.model, "at_com", &[0.5, 0.0, 0.0]);
    assert_eq!(f, vec![0.0, 10.0, 0.0]);
}

#[test]
fn a_point_spring_holds_the_offset_block_where_the_loader_put_it() {
    // two relaxed vertical springs under the block: with gravity it must sag evenly (no tilt)
    // only if both points are converted the same way about the offset centre of mass
    let text = BLOCK.replace("gravity = [0.0, 0.0]", "gravity = [0.0, -9.81]")
        + "\n[[forces]]\nname = \"left\"\nkind = \"point_spring_damper\"\nbody_a = \"base\"\n\
           point_a = [0.0, -1.0]\nbody_b = \"block\"\npoint_b = [0.0, 0.0]\nstiffness = 1.0e4\n\
           damping = 100.0\n\n[[forces]]\nname = \"right\"\nkind = \"point_spring_damper\"\n\
           body_a = \"base\"\npoint_a = [1.0, -1.0]\nbody_b = \"block\"\npoint_b = [1.0, 0.0]\n\
           stiffness = 1.0e4\ndamping = 100.0\n";
    let m = mbs_models::load_str(&text, Path::new("b.toml"), &LoadOptions::default()).unwrap();
    let mut sim = mbs_core::Simulation::new(m.model.clone(), m.options, vec![]).unwrap();
    sim.run_until(2.0, &mut ()).unwrap();
    let phi = m.model.dof_id("phi").unwrap().0;
    let z = m.model.dof_id("z").unwrap().0;
    let q = &sim.state().q;
    assert!(q[phi].abs() < 1e-6, "tilted by {} rad", q[phi]);
    assert_relative_eq!(q[z], -2.0 * 9.81 / 2.0e4, max_relative = 0.02);
}
