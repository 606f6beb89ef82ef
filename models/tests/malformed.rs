//! Every file in `tests/malformed/` has one defect, named by the file; each must fail to load
//! with a message that starts with `file:line:` and names the element and the defect.

use std::path::{Path, PathBuf};

/// `(file stem, line, element path, what the message says)`.
const CASES: &[(&str, usize, &str, &str)] = &[
    (
        "syntax-error",
        8,
        "bodies[0] (\"bob\").mass",
        "TOML syntax error",
    ),
    (
        "unknown-key-top-level",
        2,
        "gravty",
        "unknown key `gravty`; expected one of `version`, `model`",
    ),
    (
        "unknown-key-in-body",
        8,
        "bodies[0] (\"bob\").masss",
        "expected one of `name`, `mass`, `inertia`",
    ),
    (
        "unknown-key-in-chain-element",
        14,
        "joints[0] (\"pivot\").chain[0].dfo",
        "unknown key `dfo`",
    ),
    (
        "unknown-key-in-drive",
        21,
        "drives[0] (\"move\").phse",
        "expected one of `name`, `kind`, `amplitude`, `frequency`, `phase`, `offset`",
    ),
    (
        "missing-body-mass",
        6,
        "bodies[0] (\"bob\")",
        "missing key `mass` (kg)",
    ),
    ("missing-model-section", 1, "model", "missing key `model`"),
    (
        "wrong-type-mass-is-a-string",
        8,
        "bodies[0] (\"bob\").mass",
        "invalid type: string \"heavy\", expected a number",
    ),
    (
        "negative-mass",
        8,
        "bodies[0] (\"bob\").mass",
        "mass must be finite and non-negative, got -1 kg",
    ),
    (
        "negative-inertia",
        9,
        "bodies[0] (\"bob\").inertia",
        "inertia must be finite and non-negative",
    ),
    (
        "clockwise-outline",
        10,
        "bodies[0] (\"bob\").outline",
        "the vertices run clockwise",
    ),
    (
        "self-intersecting-outline",
        10,
        "bodies[0] (\"bob\").outline",
        "the polygon is not simple",
    ),
    (
        "degenerate-outline",
        10,
        "bodies[0] (\"bob\").outline",
        "degenerate",
    ),
    (
        "contact-without-outline",
        10,
        "bodies[0] (\"bob\").contact",
        "needs an `outline`",
    ),
    (
        "body-named-base",
        7,
        "bodies[0] (\"base\").name",
        "\"base\" is the fixed base",
    ),
    (
        "unknown-body-in-joint",
        13,
        "joints[0] (\"pivot\").body",
        "unknown body \"bobb\" (known: \"bob\")",
    ),
    (
        "unknown-parent",
        14,
        "joints[0] (\"pivot\").parent",
        "unknown parent body \"arm\"",
    ),
    (
        "unknown-drive-in-chain",
        14,
        "joints[0] (\"pivot\").chain[1].drive",
        "unknown drive \"lift\"",
    ),
    (
        "chain-element-with-two-kinds",
        14,
        "joints[0] (\"pivot\").chain[1]",
        "`tc` and `rv` in one element",
    ),
    (
        "chain-element-without-kind",
        14,
        "joints[0] (\"pivot\").chain[1]",
        "a chain element needs its kind",
    ),
    (
        "chain-rv-false",
        14,
        "joints[0] (\"pivot\").chain[0].rv",
        "write `true`",
    ),
    (
        "chain-value-is-nan",
        14,
        "joints[0] (\"pivot\").chain[1].value",
        "must be finite (m), got NaN",
    ),
    (
        "duplicate-body-name",
        12,
        "bodies[1] (\"bob\").name",
        "duplicate body name \"bob\" (first defined at line 7)",
    ),
    (
        "duplicate-joint-name",
        22,
        "joints[1] (\"pivot\").name",
        "duplicate joint name \"pivot\" (first defined at line 17)",
    ),
    (
        "duplicate-dof-name",
        14,
        "joints[0] (\"free\").chain[1]",
        "duplicate dof name \"x\"",
    ),
    (
        "duplicate-force-name",
        23,
        "forces[1] (\"spring\").name",
        "duplicate force name \"spring\"",
    ),
    (
        "body-with-two-joints",
        18,
        "joints[1] (\"slide\").body",
        "body \"bob\" already has a joint (line 11)",
    ),
    (
        "body-without-joint",
        11,
        "bodies[1] (\"orphan\")",
        "body \"orphan\" has no joint",
    ),
    (
        "joint-cycle",
        19,
        "joints[0] (\"a_on_b\").parent",
        "closes a loop (a -> b -> a)",
    ),
    (
        "massless-dof",
        14,
        "joints[0] (\"pivot\").chain[0]",
        "degree of freedom \"theta\" moves no mass",
    ),
    (
        "non-positive-step",
        18,
        "integrator.step",
        "`step` must be positive and finite, got 0 s",
    ),
    (
        "too-many-halvings",
        19,
        "integrator.max_halvings",
        "`max_halvings` must be at most 60",
    ),
    (
        "unknown-method",
        17,
        "integrator.method",
        "unknown variant `runge-kutta`, expected one of `symplectic-euler`",
    ),
    (
        "negative-newton-iterations",
        17,
        "integrator.newton_max_iterations",
        "expected a non-negative integer",
    ),
    (
        "adaptive-with-explicit-method",
        19,
        "integrator.adaptive",
        "needs an implicit method",
    ),
    (
        "bad-plane",
        5,
        "model.plane",
        "unknown variant `ZX`, expected one of `YZ`, `XZ`, `XY`",
    ),
    (
        "version-missing",
        1,
        "version",
        "the file must start with `version = 1`",
    ),
    (
        "version-2",
        1,
        "version",
        "unsupported model file version 2",
    ),
    (
        "output-unknown-dof",
        18,
        "output.dofs[1]",
        "unknown dof \"phi\" (known: \"theta\")",
    ),
    (
        "unknown-dof-in-force",
        19,
        "forces[0] (\"spring\").dof",
        "unknown dof \"thetta\"",
    ),
    (
        "spring-with-zero-stiffness-and-damping",
        16,
        "forces[0] (\"spring\")",
        "does nothing",
    ),
    (
        "negative-stiffness",
        20,
        "forces[0] (\"spring\").stiffness",
        "must be finite and non-negative",
    ),
    (
        "unknown-force-kind",
        18,
        "forces[0] (\"spring\").kind",
        "unknown variant `torsion_spring`",
    ),
    (
        "unknown-drive-in-body-force",
        21,
        "forces[0] (\"push\").drive",
        "unknown drive \"shake\"",
    ),
    (
        "point-spring-on-one-body",
        21,
        "forces[0] (\"tie\").body_b",
        "both ends are on the same body",
    ),
    (
        "plugin-unknown-library",
        19,
        "forces[0] (\"spring\").library",
        "plugin library \"no_such_plugin\"",
    ),
    (
        "smooth-step-end-before-start",
        20,
        "drives[0] (\"move\").end",
        "end time 0.2 s must be after start time 0.5 s",
    ),
    (
        "table-with-decreasing-times",
        19,
        "drives[0] (\"move\").points[2]",
        "table times must increase",
    ),
    (
        "drive-key-of-another-kind",
        21,
        "drives[0] (\"move\").start",
        "`start` does not belong to a `sine` drive",
    ),
    (
        "unknown-drive-kind",
        18,
        "drives[0] (\"move\").kind",
        "unknown variant `sinus`",
    ),
    (
        "sum-term-with-negative-frequency",
        21,
        "drives[0] (\"move\").terms[1].frequency",
        "frequency must be non-negative",
    ),
    (
        "stage-without-name",
        31,
        "stages[1]",
        "missing key `name` (the stage's name",
    ),
    (
        "stage-without-kind",
        31,
        "stages[1] (\"insert\")",
        "missing key `kind`",
    ),
    (
        "stage-duplicate-name",
        32,
        "stages[1] (\"fill\").name",
        "duplicate stage name \"fill\" (first defined at line 28)",
    ),
    (
        "stage-name-not-directory-safe",
        32,
        "stages[1] (\"insert sleeper\").name",
        "stage name \"insert sleeper\" is not safe for a directory name",
    ),
    (
        "stage-unknown-body",
        34,
        "stages[1] (\"insert\").bodies[1]",
        "unknown body \"clips\" (known: \"sleeper\", \"clip\")",
    ),
    (
        "stage-body-in-two-stages",
        35,
        "stages[1] (\"clip-on\").bodies[0]",
        "body \"clip\" is already added by stage \"insert\" (line 30)",
    ),
    (
        "stage-parent-of-a-base-body",
        34,
        "stages[1] (\"insert\").bodies[0]",
        "body \"sleeper\" is the parent of \"clip\" (joint \"clip_pin\", line 21), which joins earlier, in the base model",
    ),
    (
        "stage-parent-of-an-earlier-stage-body",
        35,
        "stages[1] (\"insert\").bodies[0]",
        "body \"sleeper\" is the parent of \"clip\" (joint \"clip_pin\", line 21), which joins earlier, with stage \"clip-on\"",
    ),
    (
        "stage-parent-of-a-urdf-include",
        35,
        "stages[0] (\"insert\").bodies[0]",
        "body \"sleeper\" is the parent of the URDF include \"../../library/planar-arm.urdf\" (line 27), whose bodies are in the base model",
    ),
    (
        "stage-body-dof-in-output",
        28,
        "output.dofs[1]",
        "dof \"phi\" is of body \"clip\", which a stage adds: [output] records dofs of the base model only",
    ),
    (
        "urdf-missing-file",
        8,
        "urdf[0] (\"no-such-arm.urdf\").file",
        "no such file",
    ),
    (
        "urdf-non-planar-revolute",
        7,
        "urdf[0] (\"non-planar.urdf\")",
        "joint \"twist\" (revolute): axis (1.000000, 0.000000, 0.000000) is not parallel to the plane normal",
    ),
    (
        "urdf-unknown-parent",
        9,
        "urdf[0] (\"../../library/planar-arm.urdf\").parent",
        "unknown parent body \"carriage\"",
    ),
    (
        "urdf-unknown-package",
        8,
        "urdf[0] (\"package://some_robot/urdf/robot.urdf\").file",
        "add `package_paths = { some_robot = \"dir\" }`",
    ),
];

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/malformed")
}

#[test]
fn every_malformed_file_fails_with_its_line_element_and_defect() {
    let mut failures = Vec::new();
    for &(stem, line, element, what) in CASES {
        let path = dir().join(format!("{stem}.toml"));
        let message = match mbs_models::load(&path) {
            Ok(_) => {
                failures.push(format!("{stem}: loaded without error"));
                continue;
            }
            Err(e) => e.to_string(),
        };
        let prefix = format!("{}:{line}:", path.display());
        let element_at = format!(": {element}");
        if !message.starts_with(&prefix)
            || !message.contains(&element_at)
            || !message.contains(what)
        {
            failures.push(format!(
                "{stem}: expected `{prefix}` ... `{element}` ... `{what}`\n    got: {message}"
            ));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn every_file_in_the_malformed_directory_is_in_the_table() {
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(dir()).expect("tests/malformed exists") {
        let p = entry.expect("a directory entry").path();
        if p.extension().is_some_and(|e| e == "toml") {
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
            if !CASES.iter().any(|c| c.0 == stem) {
                missing.push(stem.to_string());
            }
        }
    }
    assert!(missing.is_empty(), "not in CASES: {missing:?}");
    assert!(CASES.len() >= 25);
}

#[test]
fn errors_carry_their_location_as_data() {
    let path = dir().join("negative-mass.toml");
    let e = mbs_models::load(&path).unwrap_err();
    let at = e.location();
    assert_eq!((at.line, at.column), (8, 8));
    assert_eq!(at.path, "bodies[0] (\"bob\").mass");
    assert!(matches!(e, mbs_models::ModelError::InvalidValue { .. }));
    let e = mbs_models::load(&dir().join("unknown-key-in-body.toml")).unwrap_err();
    match e {
        mbs_models::ModelError::UnknownKey { key, expected, .. } => {
            assert_eq!(key, "masss");
            assert!(expected.contains(&"mass".to_string()));
        }
        other => panic!("expected UnknownKey, got {other:?}"),
    }
}

#[test]
fn a_missing_model_file_is_an_io_error_naming_it() {
    let path = dir().join("there-is-no-such-model.toml");
    let e = mbs_models::load(&path).unwrap_err();
    assert!(matches!(e, mbs_models::ModelError::Io { .. }), "{e}");
    assert!(e.to_string().contains("there-is-no-such-model.toml"));
}
