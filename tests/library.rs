//! Every model of the library loads; every one with a Ballast subsystem fills in a short run.

mod common;
use common::*;

#[test]
fn every_library_model_with_a_ballast_subsystem_fills_without_error_in_a_short_run() {
    let mut filled = 0;
    for entry in std::fs::read_dir(root().join("models/library")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        if !text.contains("[ballast]") {
            continue;
        }
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let dir = scratch(&format!("lib-{name}"));
        let out = ok(&["fill", &arg(&path), "--until", "0.02", "--out", &arg(&dir)]);
        assert!(out.contains("porosity"), "{name}: {out}");
        // the whole medium the model asks for, at the time asked for, every grain in motion
        let loaded = ballast_cli::commands::load(&path, &Default::default()).unwrap();
        let setup = loaded.section::<mbs_ballast::BallastSetup>().unwrap();
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap())
                .unwrap();
        let report = &summary["report"];
        assert_eq!(report["particles"], setup.params.infill.count, "{name}");
        assert_eq!(report["time"], 0.02, "{name}");
        let ke = report["kinematics"]["kinetic_energy"].as_f64().unwrap();
        assert!(ke.is_finite() && ke > 0.0, "{name}: kinetic energy {ke} J");
        filled += 1;
    }
    assert!(filled >= 6, "only {filled} ballast models in the library");
}

#[test]
fn every_library_model_passes_check() {
    let plugins = plugin_dir();
    for entry in std::fs::read_dir(root().join("models/library")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        ok(&["check", &arg(&path), "--plugin-dir", &arg(&plugins)]);
    }
}

// a stage's summary in the chain's directory
fn stage_summary(dir: &std::path::Path, stage: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(stage).join("summary.json")).unwrap())
        .unwrap()
}

#[test]
fn the_box_test1_chain_runs_to_its_end_with_the_figures_of_a_ballast_bed() {
    let dir = scratch("box-test1-stages");
    ok(&[
        "stages",
        &arg(&library("box-test1-stages.toml")),
        "--out",
        &arg(&dir),
        "-q",
    ]);
    let r = |stage: &str, key: &str| -> f64 {
        let s = stage_summary(&dir, stage);
        s["results"][key]
            .as_f64()
            .unwrap_or_else(|| panic!("{stage}: {key} in {}", s["results"]))
    };
    // the fill comes to rest; its eigenfrequencies lie between the 25 Hz vibration and the
    // 400 Hz contacts, as the manual asks
    assert_eq!(stage_summary(&dir, "01-fill")["results"]["at_rest"], true);
    let modes = &stage_summary(&dir, "02-modes")["results"];
    assert_eq!(
        modes["resonance"]["holds"], true,
        "{}",
        modes["resonance"]["verdict"]
    );
    assert_eq!(modes["analysis"]["modes"].as_array().unwrap().len(), 20);
    assert!(dir.join("02-modes/frequencies.csv").exists());
    // both vibrations compact the medium
    for v in ["03-vertical", "04-combined"] {
        assert!(r(v, "shrinkage") > 0.0, "{v}");
        assert!(r(v, "porosity_end") < r(v, "porosity_start"), "{v}");
        assert!(
            (r(v, "peak_acceleration_vertical_g") - 2.515).abs() < 1e-3,
            "{v}"
        );
    }
    // the sleeper is carried at rest
    assert!(
        stage_summary(&dir, "06-sleeper")["stopped"]
            .as_str()
            .unwrap()
            .contains("at rest")
    );
    // the bed's vertical stiffness per metre of sleeper is of the order of a real bed's
    // (5e7 N/m per metre), softer by the coarse test1 grains
    let k = r("07-press", "secant_stiffness_N_m");
    assert!((1e6..1e8).contains(&k), "vertical stiffness {k} N/m");
    // the lateral resistance of the pressed sleeper is at least its base friction
    let (w, fv, mu) = (115.0 * 9.81, 20_000.0, 0.4);
    let peak = r("09-push", "peak_resistance_N");
    assert!(
        peak > 0.9 * mu * (w + fv) && peak < 3.0 * mu * (w + fv),
        "peak {peak} N"
    );
    assert!(dir.join("09-push/force-displacement.csv").exists());
    assert!(
        stage_summary(&dir, "08-hold")["stopped"]
            .as_str()
            .unwrap()
            .contains("at rest")
    );
}
