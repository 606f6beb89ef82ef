//! Every model of the library loads; every one with a Ballast subsystem fills in a short run.

mod common;
use common::*;

#[test]
fn every_library_model_with_a_ballast_subsystem_fills_without_error_in_a_short_run() {
    let mut filled = 0;
    for entry in std::fs::read_dir(root().join("models/library")).unwrap() {
        let path = entry.unwrap().path();
        // a sweep file names a model: `tests/sweep.rs` and its header's test run it
        if path.extension().is_none_or(|e| e != "toml") || arg(&path).ends_with(".sweep.toml") {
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
        // `--until` pauses after the whole step that reaches it
        let (t, h) = (
            report["time"].as_f64().unwrap(),
            report["run"]["max_step"].as_f64().unwrap(),
        );
        assert!(
            (0.02..0.02 + h).contains(&t),
            "{name}: t = {t} s, step {h} s"
        );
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
        // a sweep file names a model: `tests/sweep.rs` and its header's test run it
        if path.extension().is_none_or(|e| e != "toml") || arg(&path).ends_with(".sweep.toml") {
            continue;
        }
        ok(&["check", &arg(&path), "--plugin-dir", &arg(&plugins)]);
    }
}
