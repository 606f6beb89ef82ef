//! URDF import: the library arm against hand-computed values, package:// resolution, and the
//! planarity rules.

use approx::assert_relative_eq;
use mbs_core::Plane;
use mbs_core::math::Vec2;
use mbs_models::urdf::{self, ImportOptions, UrdfImportError};
use mbs_models::{Axis, ChainElement, ModelError};
use std::path::{Path, PathBuf};

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn body<'a>(m: &'a mbs_core::Model, name: &str) -> &'a mbs_core::Body {
    &m.bodies[m
        .body_id(name)
        .unwrap_or_else(|| panic!("no body {name}"))
        .0]
}

fn outline(b: &mbs_core::Body) -> Vec<Vec2> {
    b.surface
        .as_ref()
        .expect("an outline")
        .outline
        .vertices()
        .to_vec()
}

fn bounds(v: &[Vec2]) -> (Vec2, Vec2) {
    mbs_core::geometry::bounds(v)
}

#[test]
fn the_library_arm_imports_four_bodies_and_two_dofs() {
    let m = mbs_models::load(&manifest().join("library/planar-arm.toml")).unwrap();
    let model = &m.model;
    assert_eq!(model.bodies.len(), 4);
    assert_eq!(model.nq(), 2);
    let names: Vec<&str> = model.dofs.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["arm_shoulder", "arm_elbow"]);
    assert_eq!(m.imported.len(), 1);
    assert_eq!(m.imported[0].joints.len(), 4); // the mount and three URDF joints
}

#[test]
fn the_library_arm_has_hand_computed_masses_and_planar_inertias() {
    let m = mbs_models::load(&manifest().join("library/planar-arm.toml")).unwrap();
    let model = &m.model;
    for (name, mass) in [
        ("arm_base_link", 5.0),
        ("arm_upper_arm", 2.0),
        ("arm_forearm", 1.2),
        ("arm_gripper", 0.3),
    ] {
        assert_eq!(body(model, name).mass, mass, "{name}");
    }
    // plane XZ: the normal is -Y, so the planar inertia is the yy component in the world.
    // the upper arm's inertial frame is rolled by 0.3 rad about x: c^2 iyy + s^2 izz
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let upper = c * c * 0.04273333 + s * s * 0.04193333;
    assert_relative_eq!(
        body(model, "arm_upper_arm").inertia,
        upper,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        body(model, "arm_forearm").inertia,
        0.01627,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        body(model, "arm_gripper").inertia,
        0.000192,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        body(model, "arm_base_link").inertia,
        0.02,
        max_relative = 1e-12
    );
    // centres of mass: inertial/origin/xyz projected onto (x, z)
    assert_eq!(body(model, "arm_upper_arm").com, Vec2::new(0.25, 0.0));
    assert_eq!(body(model, "arm_forearm").com, Vec2::new(0.2, 0.0));
}

#[test]
fn the_library_arm_outlines_are_the_shadows_of_its_collision_geometry() {
    let m = mbs_models::load(&manifest().join("library/planar-arm.toml")).unwrap();
    let model = &m.model;
    // the rolled box: x in [0, 0.5], z within the rolled half-height
    let up = outline(body(model, "arm_upper_arm"));
    assert_eq!(up.len(), 4);
    let h = 0.02 * 0.3f64.sin() + 0.04 * 0.3f64.cos();
    let (lo, hi) = bounds(&up);
    assert_relative_eq!(lo, Vec2::new(0.0, -h), epsilon = 1e-12);
    assert_relative_eq!(hi, Vec2::new(0.5, h), epsilon = 1e-12);
    // the cylinder laid along x: a 0.4 m x 0.06 m rectangle
    let fore = outline(body(model, "arm_forearm"));
    let (lo, hi) = bounds(&fore);
    assert_relative_eq!(lo, Vec2::new(0.0, -0.03), epsilon = 1e-9);
    assert_relative_eq!(hi, Vec2::new(0.4, 0.03), epsilon = 1e-9);
    // the sphere: a circle of 32 points of radius 0.04
    let grip = outline(body(model, "arm_gripper"));
    assert_eq!(grip.len(), urdf::CIRCLE_SAMPLES);
    for p in &grip {
        assert_relative_eq!(p.norm(), 0.04, epsilon = 1e-12);
    }
    // all counter-clockwise
    for b in &model.bodies {
        if let Some(s) = &b.surface {
            assert!(s.outline.area_properties().area > 0.0, "{}", b.name);
        }
    }
}

#[test]
fn the_library_arm_joint_origins_become_constant_transformations() {
    let m = mbs_models::load(&manifest().join("library/planar-arm.toml")).unwrap();
    let joints = &m.imported[0].joints;
    // mount: 1 m up; shoulder: 0.1 m up, then the dof
    assert_eq!(
        joints[0].chain,
        vec![ChainElement::Tc {
            axis: Axis::W,
            value: 1.0
        }]
    );
    assert_eq!(joints[1].name, "arm_shoulder");
    assert!(matches!(
        joints[1].chain.as_slice(),
        [ChainElement::Tc { axis: Axis::W, value }, ChainElement::Rv { .. }] if *value == 0.1
    ));
    // elbow: 0.5 m along the upper arm, bent up by 0.5 rad (rpy "0 -0.5 0" about -Y = n)
    match joints[2].chain.as_slice() {
        [
            ChainElement::Tc {
                axis: Axis::U,
                value,
            },
            ChainElement::Rc { angle },
            ChainElement::Rv { dof: Some(d), .. },
        ] => {
            assert_eq!(*value, 0.5);
            assert_relative_eq!(*angle, 0.5, epsilon = 1e-12);
            assert_eq!(d, "arm_elbow");
        }
        other => panic!("elbow chain {other:?}"),
    }
    // at q = 0 the gripper sits at the end of the bent forearm
    let model = &m.model;
    let mut kin = Vec::new();
    mbs_core::kinematics::compute(model, &[0.0, 0.0], &[0.0, 0.0], 0.0, &mut kin);
    let g = kin[model.body_id("arm_gripper").unwrap().0].frame;
    assert_relative_eq!(
        g.pos,
        Vec2::new(0.5 + 0.4 * 0.5f64.cos(), 1.1 + 0.4 * 0.5f64.sin()),
        epsilon = 1e-12
    );
    assert_relative_eq!(g.angle, 0.5, epsilon = 1e-12);
}

#[test]
fn package_uris_resolve_through_package_paths_for_the_urdf_and_its_meshes() {
    let m = mbs_models::load(&manifest().join("tests/data/mesh-arm.toml")).unwrap();
    let model = &m.model;
    assert_eq!(model.nq(), 1);
    let paddle = body(model, "paddle");
    assert_eq!(paddle.mass, 0.5);
    assert_relative_eq!(paddle.inertia, 0.002);
    // the STL's vertices scaled by (2, 1, 1) and moved 0.2 m along x, projected onto (x, z)
    let v = outline(paddle);
    let expected = [
        Vec2::new(0.2, 0.0),
        Vec2::new(0.4, 0.0),
        Vec2::new(0.4, 0.05),
        Vec2::new(0.3, 0.08),
    ];
    assert_eq!(v.len(), expected.len(), "{v:?}");
    for (a, b) in v.iter().zip(&expected) {
        assert_relative_eq!(*a, *b, epsilon = 1e-6);
    }
}

#[test]
fn without_package_paths_an_unknown_package_is_an_error_naming_it() {
    let text = std::fs::read_to_string(manifest().join("tests/data/mesh-arm.toml")).unwrap();
    let text = text.replace("package_paths = { arm_pkg = \"arm_pkg\" }", "");
    let path = manifest().join("tests/data/mesh-arm-no-packages.toml");
    let e = mbs_models::load_str(&text, &path, &Default::default()).unwrap_err();
    assert!(matches!(e, ModelError::Urdf { .. }), "{e}");
    let s = e.to_string();
    assert!(s.contains("package_paths = { arm_pkg = \"dir\" }"), "{s}");
}

fn robot(joint: &str) -> urdf_rs::Robot {
    urdf_rs::read_from_string(&format!(
        r#"<robot name="r">
             <link name="a"/>
             <link name="b"><inertial><mass value="1"/>
               <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
             {joint}
           </robot>"#
    ))
    .unwrap()
}

#[test]
fn a_revolute_joint_about_an_axis_in_the_plane_is_rejected_with_its_name() {
    let r = robot(
        r#"<joint name="tilt" type="revolute"><parent link="a"/><child link="b"/>
           <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    );
    let e = urdf::import(&r, Plane::XZ, &ImportOptions::default()).unwrap_err();
    match &e {
        UrdfImportError::NonPlanarJoint { joint, axis, .. } => {
            assert_eq!(joint, "tilt");
            assert_eq!(*axis, [1.0, 0.0, 0.0]);
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("joint \"tilt\""));
    // the same joint is fine in the YZ plane, whose normal is X
    let ok = urdf::import(&r, Plane::YZ, &ImportOptions::default()).unwrap();
    assert!(matches!(ok.joints[1].chain[..], [ChainElement::Rv { .. }]));
    assert_eq!(ok.bodies[1].inertia, 1.0); // ixx: the normal of YZ is X
}

#[test]
fn a_prismatic_joint_along_the_normal_or_a_floating_joint_is_rejected() {
    let r = robot(
        r#"<joint name="push" type="prismatic"><parent link="a"/><child link="b"/>
           <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    );
    let e = urdf::import(&r, Plane::XY, &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(&e, UrdfImportError::NonPlanarJoint { joint, .. } if joint == "push"),
        "{e}"
    );
    let r =
        robot(r#"<joint name="loose" type="floating"><parent link="a"/><child link="b"/></joint>"#);
    let e = urdf::import(&r, Plane::XY, &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(&e, UrdfImportError::UnsupportedJoint { joint, .. } if joint == "loose"),
        "{e}"
    );
}

#[test]
fn an_origin_turned_out_of_the_plane_is_rejected_with_the_joint_name() {
    let r = robot(
        r#"<joint name="bent" type="fixed"><origin xyz="0 0 0" rpy="0.2 0 0"/>
           <parent link="a"/><child link="b"/></joint>"#,
    );
    let e = urdf::import(&r, Plane::XY, &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(&e, UrdfImportError::OffPlaneOrigin { joint, .. } if joint == "bent"),
        "{e}"
    );
}

#[test]
fn a_diagonal_prismatic_joint_slides_between_a_rotation_and_its_inverse() {
    let r = robot(
        r#"<joint name="slide" type="prismatic"><parent link="a"/><child link="b"/>
           <axis xyz="1 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    );
    let imported = urdf::import(&r, Plane::XY, &ImportOptions::default()).unwrap();
    match imported.joints[1].chain.as_slice() {
        [
            ChainElement::Rc { angle: a },
            ChainElement::Tv { axis: Axis::U, .. },
            ChainElement::Rc { angle: b },
        ] => {
            assert_relative_eq!(*a, std::f64::consts::FRAC_PI_4, epsilon = 1e-12);
            assert_relative_eq!(*b, -std::f64::consts::FRAC_PI_4, epsilon = 1e-12);
        }
        other => panic!("{other:?}"),
    }
    // an axis along w is a plain tv w
    let r = robot(
        r#"<joint name="lift" type="prismatic"><parent link="a"/><child link="b"/>
           <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
    );
    let imported = urdf::import(&r, Plane::XY, &ImportOptions::default()).unwrap();
    assert!(matches!(
        imported.joints[1].chain[..],
        [ChainElement::Tv { axis: Axis::W, .. }]
    ));
}

#[test]
fn reading_a_missing_urdf_names_the_file() {
    let e = urdf::read(Path::new("/nonexistent/robot.urdf")).unwrap_err();
    assert!(matches!(e, UrdfImportError::Read { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"));
}

#[test]
fn the_library_arm_falls_clockwise_in_the_xz_view() {
    // the arm starts horizontal along +x and gravity pulls it towards -z: a negative planar
    // angle about n = -Y; the URDF axis "0 -1 0" is n itself, so the URDF angle decreases too
    let m = mbs_models::load(&manifest().join("library/planar-arm.toml")).unwrap();
    let mut sim = mbs_core::Simulation::new(m.model.clone(), m.options, vec![]).unwrap();
    sim.run_until(0.2, &mut ()).unwrap();
    let shoulder = m.model.dof_id("arm_shoulder").unwrap().0;
    assert!(
        sim.state().q[shoulder] < -0.05,
        "{}",
        sim.state().q[shoulder]
    );
}

#[test]
fn a_urdf_nested_a_hundred_thousand_deep_is_refused_before_the_parser_recurses() {
    let dir = std::env::temp_dir().join(format!("urdf-deep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let deep = format!(
        "<robot name=\"r\">\n<link name=\"a\"/>\n{}{}</robot>\n",
        "<x>".repeat(100_000),
        "</x>".repeat(100_000)
    );
    std::fs::write(dir.join("deep.urdf"), deep).unwrap();
    let text = "version = 1\n[model]\nname = \"deep\"\nplane = \"XZ\"\n[[urdf]]\nfile = \"deep.urdf\"\nparent = \"base\"\n";
    let e = mbs_models::load_str(text, &dir.join("deep.toml"), &Default::default()).unwrap_err();
    let s = e.to_string();
    assert!(matches!(e, ModelError::Urdf { .. }), "{s}");
    assert!(
        s.contains("deep.toml:6:8")
            && s.contains("deep.urdf:3: invalid URDF: elements nest deeper than 64 levels"),
        "{s}"
    );
}
