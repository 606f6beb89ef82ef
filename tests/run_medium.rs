//! `ballast run` of a model with a medium (a `[ballast]` section) records the medium: its
//! series has the whole model's energies, the medium's kinetic energy, contacts and the
//! reaction on every wall, and its potential energy counts the particles' weight.

mod common;
use common::*;
use std::path::Path;

// the series at `dir/series.csv`: its header and its rows
fn series(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

// the column named `name`
fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[k]).collect()
}

#[test]
fn run_of_a_granular_model_writes_the_mediums_series_and_summary() {
    let dir = scratch("run-medium");
    ok(&[
        "-q",
        "run",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.3",
        "--out",
        &arg(&dir),
    ]);
    let (header, rows) = series(&dir);
    // by 0.3 s the grains have landed: they touch each other and press on the bottom
    let contacts = column(&header, &rows, "contacts");
    assert!(*contacts.last().unwrap() > 0.0, "{contacts:?}");
    let bottom = column(&header, &rows, "box.bottom_Fw_N");
    assert!(*bottom.last().unwrap() < 0.0, "{bottom:?}");
    for name in [
        "kinetic_J",
        "potential_J",
        "kinetic_energy_J",
        "coordination",
        "porosity",
        "box.left_Fu_N",
        "box.right_Fu_N",
    ] {
        column(&header, &rows, name);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let medium = &summary["medium"];
    assert_eq!(medium["particles"], 100, "{medium}");
    assert!(medium["contacts"].as_u64().unwrap() > 0, "{medium}");
    assert!(
        medium["porosity_end"].as_f64().unwrap() < medium["porosity_start"].as_f64().unwrap(),
        "{medium}"
    );
}

#[test]
fn the_potential_energy_of_a_granular_run_is_what_its_falling_grains_turn_into_motion() {
    // box-test1 without the ground layer: until the lowest grains reach the bottom (2 cm of
    // free fall, 0.064 s) every grain falls freely, and velocity Verlet integrates a constant
    // force exactly, so kinetic plus potential energy stays what it was to round-off
    let dir = scratch("run-medium-fall");
    let model = box_test1_edited(
        &dir,
        "no-ground-layer.toml",
        &[(
            "[ballast.ground_layer]\ndamping = 7.5               # kg/s\nangular_damping = 1.3       # kg m^2/s\nheight = 0.04               # m\n",
            "",
        )],
    );
    let out = dir.join("out");
    ok(&[
        "-q",
        "run",
        &arg(&model),
        "--until",
        "0.06",
        "--out",
        &arg(&out),
    ]);
    let (header, rows) = series(&out);
    let kinetic = column(&header, &rows, "kinetic_J");
    let potential = column(&header, &rows, "potential_J");
    let gained = kinetic.last().unwrap() - kinetic[0];
    assert!(gained > 1.0, "the grains gained {gained} J");
    for (k, p) in kinetic.iter().zip(&potential) {
        let drift = k + p - (kinetic[0] + potential[0]);
        assert!(
            drift.abs() < 1e-12 * potential[0].abs(),
            "{drift} J of {gained} J"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["potential_energy"], *potential.last().unwrap());
}
