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
        let out = ok(&[
            "fill",
            &arg(&path),
            "--until",
            "0.02",
            "--out",
            &arg(&scratch(&format!("lib-{name}"))),
        ]);
        assert!(out.contains("porosity"), "{name}: {out}");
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
