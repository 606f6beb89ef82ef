//! Overrides of a model file's values by element path (what a sweep does to each job): the
//! file's text edited where the value is written, or the key added to the table that should
//! hold it, and every error of the edited file read back to where it belongs: an overridden
//! value's to where the override was asked for, any other to its place in the file as
//! written.

use mbs_models::{Location, ModelError, Override, OverrideError, apply_overrides};
use std::path::Path;
use std::sync::Arc;

const MODEL: &str = r#"version = 1

[model]
name = "lifted pendulum"

[[bodies]]
name = "bob"
mass = 1.0
inertia = 0.1

[[drives]]
name = "lift"
kind = "smooth_step"
start = 0.0
end = 1.0
to = 0.5

[[joints]]
name = "pivot"
body = "bob"
chain = [
  { tt = "w", drive = "lift" },
  { rv = true, dof = "theta", initial = 0.5 },
  { tc = "w", value = -1.0 },
]

[integrator]
method = "bdf2"
step = 1.0e-3
end_time = 1.0
"#;

fn path() -> &'static Path {
    Path::new("lifted.toml")
}

// where a sweep asks for the override: `study.sweep.toml`, line `line`
fn at(line: usize, element: &str) -> Location {
    Location {
        file: Arc::from(Path::new("study.sweep.toml")),
        line,
        column: 10,
        path: element.into(),
    }
}

// an override of `key` by the TOML value `value`, its key asked for on line 10 and its value
// on line 11
fn set(key: &str, value: &str) -> Override {
    let v: toml::Table = toml::from_str(&format!("v = {value}")).unwrap();
    Override {
        key: key.into(),
        value: v["v"].clone(),
        key_at: at(10, "axes[0].key"),
        value_at: at(11, "axes[0].values[1]"),
    }
}

fn load(overrides: &[Override]) -> Result<mbs_models::LoadedModel, OverrideError> {
    let o = apply_overrides(MODEL, path(), overrides)?;
    mbs_models::load_str(o.text(), path(), &Default::default()).map_err(|e| o.explain(e))
}

// the 1-based line of the model that holds `needle`
fn line_of(needle: &str) -> usize {
    MODEL.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn an_override_replaces_a_written_value_and_the_model_compiles_with_it() {
    let m = load(&[
        set("integrator.step", "2.0e-3"),
        set("bodies.bob.mass", "3.0"),
    ])
    .unwrap();
    assert_eq!(m.options.step, 2.0e-3);
    assert_eq!(m.model.bodies[0].mass, 3.0);
    // by index as by name
    let m = load(&[set("joints[0].chain[1].initial", "0.25")]).unwrap();
    assert_eq!(m.simulation().unwrap().state().q[0], 0.25);
}

#[test]
fn a_key_the_file_does_not_write_is_added_to_the_table_that_should_hold_it() {
    let m = load(&[
        // after the header of [model]
        set("model.description", "\"swept\""),
        // a table the file does not have, at the top of the file
        set("output.every", "5"),
        // inside an inline table
        set("joints.pivot.chain[1].rate", "0.2"),
    ])
    .unwrap();
    assert_eq!(m.file.model.description.as_deref(), Some("swept"));
    assert_eq!(m.output.every, 5);
    assert_eq!(m.simulation().unwrap().state().v[0], 0.2);
}

#[test]
fn a_refused_value_is_located_where_the_override_was_asked_for_and_names_the_model_key() {
    let e = load(&[set("bodies.bob.mass", "-1.0")]).unwrap_err();
    let OverrideError::Refused(r) = &e else {
        panic!("{e:?}")
    };
    assert_eq!(r.at, at(11, "axes[0].values[1]"));
    assert_eq!(
        (r.key.as_str(), r.value.as_str()),
        ("bodies.bob.mass", "-1.0")
    );
    assert_eq!(r.element, "bodies[0] (\"bob\").mass");
    let shown = e.to_string();
    assert!(
        shown.starts_with(
            "study.sweep.toml:11:10: axes[0].values[1]: bodies.bob.mass = -1.0 is refused by lifted.toml: bodies[0] (\"bob\").mass: "
        ) && shown.contains("mass"),
        "{shown}"
    );
}

#[test]
fn an_unknown_key_is_refused_where_the_key_was_asked_for() {
    let e = load(&[set("integrator.stp", "1.0e-3")]).unwrap_err();
    let OverrideError::Refused(r) = &e else {
        panic!("{e:?}")
    };
    assert_eq!(r.at, at(10, "axes[0].key"));
    assert!(r.message.contains("unknown key `stp`"), "{e}");
}

#[test]
fn an_error_elsewhere_keeps_its_place_in_the_file_as_written() {
    // a line added after [model] moves every later line of the edited text down by one; the
    // renamed drive leaves the joint's reference to "lift" unknown
    let e = load(&[
        set("model.description", "\"swept\""),
        set("drives.lift.name", "\"raise\""),
    ])
    .unwrap_err();
    let OverrideError::Elsewhere { error, overrides } = &e else {
        panic!("{e:?}")
    };
    assert!(
        matches!(**error, ModelError::UnknownReference { .. }),
        "{error}"
    );
    let l = error.location();
    assert_eq!(&*l.file, path());
    assert_eq!(l.line, line_of("drive = \"lift\""));
    assert!(l.path.starts_with("joints[0] (\"pivot\").chain[0]"), "{l}");
    assert_eq!(overrides.len(), 2);
    assert!(
        overrides[1].starts_with("drives.lift.name = \"raise\" (study.sweep.toml:11:10"),
        "{overrides:?}"
    );
}

#[test]
fn a_key_that_names_nothing_or_an_element_set_twice_is_refused_at_the_key() {
    for (overrides, words) in [
        (
            vec![set("bodies.nobody.mass", "2.0")],
            "no element of `bodies` has the name \"nobody\" (they are \"bob\")",
        ),
        (
            vec![set("bodies.bob.mass.kg", "2.0")],
            "is a value, not a table",
        ),
        (vec![set("integrator", "2.0")], "its own header"),
        (vec![set("bodies..mass", "2.0")], "where a key should be"),
        (
            vec![set("bodies[0].mass", "2.0"), set("bodies.bob.mass", "3.0")],
            "sets `bodies[0] (\"bob\").mass`, which `bodies[0].mass`",
        ),
    ] {
        let e = apply_overrides(MODEL, path(), &overrides).unwrap_err();
        let OverrideError::Key { at: where_, .. } = &e else {
            panic!("{e:?}")
        };
        assert_eq!(*where_, at(10, "axes[0].key"));
        assert!(e.to_string().contains(words), "{e}");
    }
}
