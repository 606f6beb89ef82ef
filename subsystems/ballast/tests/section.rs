//! The `[ballast]` section, compiled by the Ballast subsystem's registered section compiler:
//! resolution of `.blt` and `.bst` files, located errors, the box bodies, the integrator
//! defaults of a granular medium, and the write-back of effective parameters.

use mbs_ballast::{BallastSection, BallastSetup};
use mbs_models::{LoadOptions, SectionRegistry};
use std::path::{Path, PathBuf};

const SECTION: &str = r#"
[ballast]
geometry_file = "../../../../../models/library/test1.bst"
seed = 7
[ballast.box]
width = 1.0
height = 1.0
wall_thickness = 0.1
[ballast.infill]
count = 12
width = 0.9
[ballast.contact.particle]
frequency = 100.0
damping_ratio = 0.3
friction = 0.5
"#;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/section")
}

fn model(section: &str) -> String {
    format!("version = 1\n[model]\nname = \"box\"\n{section}")
}

fn load(text: &str) -> Result<mbs_models::LoadedModel, mbs_models::ModelError> {
    let options = LoadOptions {
        sections: SectionRegistry::new().with(BallastSection),
        ..Default::default()
    };
    mbs_models::load_str(text, &dir().join("box.toml"), &options)
}

#[test]
fn inline_section_adds_the_three_box_bodies_and_builds_a_medium() {
    let m = load(&model(SECTION)).unwrap();
    let names: Vec<&str> = m.model.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["box.left", "box.right", "box.bottom"]);
    let setup = m.section::<BallastSetup>().unwrap();
    assert_eq!(setup.params.infill.count, 12);
    assert_eq!(setup.stats.fractions[0].vertices, 5);
    let sim = m.simulation().unwrap();
    assert_eq!(sim.state().q.len(), 3 * 12);
    // the raw section is kept and written back
    let text = m.file.to_toml_string().unwrap();
    let again = load(&text).unwrap();
    assert_eq!(
        again.section::<BallastSetup>().unwrap().params,
        setup.params
    );
}

#[test]
fn wrong_type_in_the_section_is_located_in_the_model_file() {
    let text = model(&SECTION.replace("width = 0.9", "width = \"wide\""));
    let e = load(&text).unwrap_err().to_string();
    assert!(e.contains("box.toml:14:9: ballast.infill.width"), "{e}");
}

#[test]
fn unknown_key_in_the_section_is_located_and_named() {
    let text = model(&SECTION.replace("seed = 7", "seeed = 7"));
    let e = load(&text).unwrap_err().to_string();
    assert!(
        e.contains("box.toml:7:1: ballast.seeed") && e.contains("unknown"),
        "{e}"
    );
}

#[test]
fn invalid_value_is_located_at_its_key() {
    let text = model(&SECTION.replace("damping_ratio = 0.3", "damping_ratio = 1.5"));
    let e = load(&text).unwrap_err().to_string();
    assert!(
        e.contains("box.toml:17:17: ballast.contact.particle.damping_ratio: must be in [0, 1)"),
        "{e}"
    );
}

#[test]
fn missing_geometry_is_an_error_at_the_section() {
    let text = model(&SECTION.replace(
        "geometry_file = \"../../../../../models/library/test1.bst\"\n",
        "",
    ));
    let e = load(&text).unwrap_err().to_string();
    assert!(
        e.contains("box.toml:5:1: ballast") && e.contains("geometry_file"),
        "{e}"
    );
}

#[test]
fn too_many_particles_for_the_infill_say_how_many_fit() {
    let text = model(
        &SECTION
            .replace("count = 12", "count = 500")
            .replace("width = 0.9", "width = 0.9\ntop = 0.5"),
    );
    let m = load(&text).unwrap();
    let e = m.simulation().err().unwrap().to_string();
    assert!(
        e.contains("ballast.infill") && e.contains("of the 500 particles fit"),
        "{e}"
    );
}

#[test]
fn parameters_from_a_blt_file_are_overridden_by_the_model_and_errors_name_their_file() {
    let blt = dir().join("params.blt");
    // the .blt holds everything; the model overrides the seed and the count
    let blt_text = format!(
        "version = 1\n{}",
        SECTION.replace("[ballast]\n", "").replace("[ballast.", "[")
    );
    std::fs::write(&blt, &blt_text).unwrap();
    let text = model(
        "[ballast]\nparameters = \"params.blt\"\nseed = 9\n[ballast.infill]\ncount = 5\nwidth = 0.9\n",
    );
    let m = load(&text).unwrap();
    let p = &m.section::<BallastSetup>().unwrap().params;
    assert_eq!(
        (p.seed, p.infill.count, p.box_.as_ref().unwrap().width),
        (9, 5, 1.0)
    );
    // an error in a key that only the .blt file holds names that file and line
    std::fs::write(&blt, blt_text.replace("height = 1.0", "height = -1.0")).unwrap();
    let e = load(&text).unwrap_err().to_string();
    assert!(e.contains("params.blt:") && e.contains("box.height"), "{e}");
    std::fs::remove_file(&blt).ok();
}

#[test]
fn exported_blt_loads_back_to_the_same_medium() {
    let m = load(&model(SECTION)).unwrap();
    let blt = m.section::<BallastSetup>().unwrap().blt_string().unwrap();
    let path = dir().join("exported.blt");
    std::fs::write(&path, &blt).unwrap();
    let m2 = load(&model("[ballast]\nparameters = \"exported.blt\"\n")).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(
        m.section::<BallastSetup>().unwrap().params.infill,
        m2.section::<BallastSetup>().unwrap().params.infill
    );
    let (a, b) = (m.simulation().unwrap(), m2.simulation().unwrap());
    assert_eq!(
        a.snapshot().hash(),
        b.snapshot().hash(),
        "a different medium"
    );
}

#[test]
fn a_body_named_like_a_box_body_is_rejected() {
    let text = format!(
        "version = 1\n[model]\nname = \"b\"\n[[bodies]]\nname = \"box.left\"\nmass = 1.0\ninertia = 1.0\n[[joints]]\nname = \"j\"\nbody = \"box.left\"\nchain = [{{ tc = \"u\", value = 0.0 }}]\n{SECTION}"
    );
    let e = load(&text).unwrap_err().to_string();
    assert!(
        e.contains(":5:")
            && e.contains("\"box.left\" is the name of a body of the [ballast] section"),
        "{e}"
    );
}

#[test]
fn a_granular_model_without_integrator_keys_runs_velocity_verlet_at_half_its_stable_step() {
    let m = load(&model(SECTION)).unwrap();
    assert_eq!(m.options.method, mbs_core::Method::VelocityVerlet);
    assert_eq!(m.options.auto_step, Some(0.5));
    // keys the file gives win, and a given step turns the automatic one off
    let given = format!("[integrator]\nmethod = \"bdf2\"\nstep = 1e-4\n{SECTION}");
    let m = load(&model(&given)).unwrap();
    assert_eq!(m.options.method, mbs_core::Method::Bdf2);
    assert_eq!(m.options.auto_step, None);
    let given = format!("[integrator]\nmethod = \"symplectic-euler\"\nstep = 1e-5\n{SECTION}");
    assert_eq!(load(&model(&given)).unwrap().options.auto_step, None);
}

#[test]
fn a_model_without_ballast_keeps_the_cores_default_method() {
    let m = load("version = 1\n[model]\nname = \"empty\"\n").unwrap();
    assert_eq!(m.options.method, mbs_core::SimOptions::default().method);
    assert_eq!(m.options.auto_step, None);
}

#[test]
fn absurd_lengths_and_counts_are_refused_at_their_keys() {
    for (from, to, message) in [
        (
            "width = 1.0",
            "width = 1e300",
            "box.toml:9:9: ballast.box.width: must be a length between 1e-6 m and 1e5 m, got 1e300 m",
        ),
        (
            "wall_thickness = 0.1",
            "wall_thickness = 1e-9",
            "box.toml:11:18: ballast.box.wall_thickness: must be a length between",
        ),
        (
            "count = 12",
            "count = 1000000000",
            "box.toml:13:9: ballast.infill.count: 1000000000 particles would take about 4096.0 GB",
        ),
        (
            "count = 12",
            "count = 9223372036854775807",
            "box.toml:13:9: ballast.infill.count: 9223372036854775807 particles",
        ),
        (
            "seed = 7",
            "seed = 7\nthickness = inf",
            "ballast.thickness: must be a length",
        ),
    ] {
        let text = model(&SECTION.replace(from, to));
        let e = load(&text).unwrap_err().to_string();
        assert!(e.contains(message), "{to}: {e}");
    }
}

#[test]
fn a_heavily_damped_contacts_stable_step_is_positive_and_inverse_to_its_damping() {
    // at a damping ratio beta >> 1 the explicit limit h omega < 2 / (sqrt(1 + beta^2) + beta)
    // tends to 1 / beta, so the step halves when the damping doubles; the form
    // 2 (sqrt(1 + beta^2) - beta) cancels to 0 near beta = 1e9 (U6 of the corpus)
    let step = |damping: &str| {
        let section = SECTION
            .replace("frequency = 100.0", "stiffness = 1e6")
            .replace("damping_ratio = 0.3", &format!("damping = {damping}"))
            .replace("friction = 0.5", "friction = 0.0");
        let sim = load(&model(&section)).unwrap().simulation().unwrap();
        sim.stable_step().unwrap()
    };
    let (h, h2) = (step("5e11"), step("1e12"));
    assert!(h > 0.0 && h2 > 0.0, "{h} {h2}");
    assert!((h2 / h - 0.5).abs() < 1e-6, "{h} {h2}");
}
