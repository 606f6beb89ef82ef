//! Parameters are passed by name: unknown, missing and duplicate names are errors that name the
//! element and the parameter and list the expected names; values reach the plugin by name.

mod common;

use mbs_core::{ForceElement, ForceInput};
use mbs_plugin_host::{PluginError, PluginRegistry};

const ELEMENT: &str = "hysteretic_spring";
const EXPECTED: [&str; 4] = ["stiffness", "damping", "yield_force", "free_value"];

fn create(pairs: &[(&str, f64)]) -> Result<Box<dyn ForceElement>, PluginError> {
    PluginRegistry::new().create_force(
        &common::library("hysteretic-spring"),
        ELEMENT,
        &common::params(pairs),
    )
}

fn assert_names_element_and_parameter(err: &PluginError, parameter: &str) {
    let msg = err.to_string();
    assert!(msg.contains(&format!("`{ELEMENT}`")), "{msg}");
    assert!(msg.contains(&format!("`{parameter}`")), "{msg}");
    for name in EXPECTED {
        assert!(msg.contains(name), "{msg} should list {name}");
    }
}

#[test]
fn unknown_parameter_names_element_and_parameter() {
    let err = create(&[
        ("stiffness", 1.0),
        ("damping", 0.0),
        ("yield_force", 1.0),
        ("free_value", 0.0),
        ("stifness", 2.0),
    ])
    .err()
    .expect("unknown parameter");
    assert!(
        matches!(&err, PluginError::UnknownParameter { element, parameter, expected, .. }
            if element == ELEMENT && parameter == "stifness" && *expected == EXPECTED),
        "{err:?}"
    );
    assert_names_element_and_parameter(&err, "stifness");
}

#[test]
fn missing_parameter_names_element_and_parameter() {
    let err = create(&[("stiffness", 1.0), ("damping", 0.0), ("free_value", 0.0)])
        .err()
        .expect("missing parameter");
    assert!(
        matches!(&err, PluginError::MissingParameter { element, parameter, .. }
            if element == ELEMENT && parameter == "yield_force"),
        "{err:?}"
    );
    assert_names_element_and_parameter(&err, "yield_force");
}

#[test]
fn duplicate_parameter_names_element_and_parameter() {
    let err = create(&[
        ("stiffness", 1.0),
        ("damping", 0.0),
        ("damping", 1.0),
        ("yield_force", 1.0),
        ("free_value", 0.0),
    ])
    .err()
    .expect("duplicate parameter");
    assert!(
        matches!(&err, PluginError::DuplicateParameter { element, parameter, .. }
            if element == ELEMENT && parameter == "damping"),
        "{err:?}"
    );
    assert_names_element_and_parameter(&err, "damping");
}

#[test]
fn parameters_reach_the_plugin_by_name_in_any_order() {
    let e = create(&[
        ("free_value", 0.5),
        ("yield_force", 1e9),
        ("damping", 3.0),
        ("stiffness", 200.0),
    ])
    .expect("created");
    let mut f = [0.0];
    e.eval(
        &ForceInput {
            t: 0.0,
            x: &[0.6],
            xd: &[2.0],
            state: &[0.0],
        },
        &mut f,
    )
    .expect("eval");
    // -200 (0.6 - 0.5) - 3 * 2
    assert!((f[0] - (-26.0)).abs() < 1e-12, "f = {}", f[0]);
}

#[test]
fn rejected_value_reports_the_plugins_message() {
    let err = create(&[
        ("stiffness", -1.0),
        ("damping", 0.0),
        ("yield_force", 1.0),
        ("free_value", 0.0),
    ])
    .err()
    .expect("negative stiffness");
    let msg = err.to_string();
    assert!(
        matches!(&err, PluginError::CreateFailed { element, message, .. }
            if element == ELEMENT && message.contains("`stiffness`")),
        "{err:?}"
    );
    let file = mbs_plugin_host::library_file_name("hysteretic_spring");
    assert!(msg.contains(&*file.to_string_lossy()), "{msg}");
}
