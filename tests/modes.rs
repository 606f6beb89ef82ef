//! `ballast modes` end to end: the sleeper on springs against its closed form, a settled
//! fill's modes with their files, and the refusals and warnings of bad input.

mod common;
use ballast_cli::cli::ModesArgs;
use ballast_cli::commands;
use common::*;

fn args(target: std::path::PathBuf, out: std::path::PathBuf) -> ModesArgs {
    ModesArgs {
        target,
        model: None,
        count: 2,
        solver: "auto".into(),
        damped: false,
        pictures: None,
        vibration_frequency: None,
        out,
        width: 600,
        plugin_dirs: Vec::new(),
    }
}

#[test]
fn the_sleeper_on_springs_has_its_closed_form_vertical_and_rocking_frequencies() {
    // at t = 0 the springs (k = 2e7 N/m each, 0.75 m either side) are relaxed: omega_w^2 =
    // 2 k / m, omega_phi^2 = 2 k a^2 / J, and the sideways motion is free (a zero mode)
    let out = scratch("modes-sleeper");
    let s = commands::modes(&args(library("sleeper-on-springs.toml"), out.clone())).unwrap();
    let (k, m, j, a): (f64, f64, f64, f64) = (2.0e7, 300.0, 170.2, 0.75);
    let tau = std::f64::consts::TAU;
    let want = [
        (2.0 * k * a * a / j).sqrt() / tau,
        (2.0 * k / m).sqrt() / tau,
    ];
    let got: Vec<f64> = s
        .report
        .analysis
        .modes
        .iter()
        .map(|m| m.frequency)
        .collect();
    for (g, w) in got.iter().zip(want) {
        eprintln!("{g:.12} Hz, closed form {w:.12} Hz");
        assert!((g / w - 1.0).abs() < 1e-12);
    }
    assert_eq!(s.report.analysis.zero_modes, 1);
    let rocking = &s.report.analysis.modes[0];
    assert!((rocking.participation[2] - 1.0).abs() < 1e-12);
    let csv = std::fs::read_to_string(out.join("frequencies.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3);
    assert!(out.join("summary.json").is_file());
}

#[test]
fn modes_of_a_settled_fill_write_the_table_pictures_and_resonance_check() {
    let fill = scratch("modes-fill");
    ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&fill),
    ]);
    let out = fill.join("modes");
    let text = ok(&[
        "modes",
        &arg(&fill.join("checkpoint.mbs")),
        "--model",
        &arg(&library("box-test1.toml")),
        "--count",
        "12",
        "--pictures",
        "2",
        "--vibration-frequency",
        "35",
        "--damped",
        "--out",
        &arg(&out),
    ]);
    assert!(text.contains("resonance: the manual's condition"), "{text}");
    let csv = std::fs::read_to_string(out.join("frequencies.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 12);
    let f: Vec<f64> = rows.iter().map(|r| r[2].parse().unwrap()).collect();
    assert!(f[0] > 0.0 && f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    // damped modes were asked for: every row has its damping ratio, and the participations
    // of a medium's mode sum to one
    for r in &rows {
        let zeta: f64 = r[3].parse().unwrap();
        assert!(zeta > 0.0 && zeta < 1.0);
        let p: f64 = r[5..8].iter().map(|x| x.parse::<f64>().unwrap()).sum();
        // (written with six decimals)
        assert!((p - 1.0).abs() < 2e-6, "{p}");
    }
    for file in ["mode-01.png", "mode-02.png", "summary.json", "summary.txt"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let res = &json["report"]["resonance"];
    assert_eq!(res["vibration_hz"][0].as_f64(), Some(35.0));
    assert!(res["holds"].is_boolean());
}

#[test]
fn a_state_not_at_rest_is_analysed_with_a_warning_naming_its_kinetic_energy() {
    let fill = scratch("modes-moving");
    ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.3",
        "--out",
        &arg(&fill),
    ]);
    let o = ballast(&[
        "modes",
        &arg(&fill.join("checkpoint.mbs")),
        "--model",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&fill.join("modes")),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("warning: the state is not at rest: kinetic energy"),
        "{err}"
    );
}

#[test]
fn a_medium_that_touches_nothing_is_reported_with_the_way_to_fill_it() {
    let out = scratch("modes-unfilled");
    let o = ballast(&[
        "modes",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the medium touches nothing"),
        "{}",
        stderr(&o)
    );
    assert!(stdout(&o).contains("zero modes: 300 (300 free dofs left out)"));
}

#[test]
fn bad_modes_requests_are_refused_clearly() {
    let out = scratch("modes-bad");
    // more modes than dofs
    let o = ballast(&[
        "modes",
        &arg(&library("sleeper-on-springs.toml")),
        "--count",
        "4",
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("4 modes were asked for, but the system has only 3 degrees of freedom"),
        "{}",
        stderr(&o)
    );
    // a checkpoint without its model
    let base = scratch("modes-base");
    ok(&[
        "fill",
        &arg(&library("base-test1.toml")),
        "--until",
        "0.02",
        "--out",
        &arg(&base),
    ]);
    let cp = arg(&base.join("checkpoint.mbs"));
    let o = ballast(&["modes", &cp, "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("give it with --model MODEL"),
        "{}",
        stderr(&o)
    );
    // a checkpoint of another model: the wide base's particles under the 1 m box
    let o = ballast(&[
        "modes",
        &cp,
        "--model",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("is a state of the model \"horizontal base with test1 pentagons\""),
        "{err}"
    );
    // the same model with another friction
    let moving = scratch("modes-friction");
    ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.02",
        "--out",
        &arg(&moving),
    ]);
    let text = std::fs::read_to_string(library("box-test1.toml")).unwrap();
    assert!(text.contains("friction = 0.5"));
    let edited = moving.join("box-test1.toml");
    std::fs::write(&edited, text.replace("friction = 0.5", "friction = 0.7")).unwrap();
    std::fs::copy(library("test1.bst"), moving.join("test1.bst")).unwrap();
    let o = ballast(&[
        "modes",
        &arg(&moving.join("checkpoint.mbs")),
        "--model",
        &arg(&edited),
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("the model file's values changed"),
        "{}",
        stderr(&o)
    );
}
