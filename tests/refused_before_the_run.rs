//! A step that cannot work is refused before the run, naming where it came from: a fixed
//! explicit step above the stable step of the stiffest contact (unless
//! `--allow-unstable-step`), and a step too small to advance the time; a fill resumed
//! from a checkpoint that is not there; and a plugin library that is not built.

mod common;
use common::*;

// box-test1 with a fixed step `h` (s) in its file, in a scratch folder `dir`
fn box_test1_with_step(dir: &str, h: f64) -> std::path::PathBuf {
    let step = format!("step = {h:e}");
    box_test1_edited(
        &scratch(dir),
        "box-fixed-step.toml",
        &[("auto_step = 0.5", &step)],
    )
}

#[test]
fn a_fixed_step_three_times_the_stable_one_is_refused_naming_the_option_and_the_ratio() {
    let out = scratch("unstable-step-out");
    let o = ballast(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--step",
        "1e-3",
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    for part in [
        "--step: the step 1.000e-3 s is 3.12x the explicit stable step 3.207e-4 s",
        "--allow-unstable-step",
    ] {
        assert!(e.contains(part), "{part:?} in {e}");
    }
    assert!(!out.join("fill.csv").exists(), "nothing ran");
}

#[test]
fn the_models_own_fixed_step_above_the_stable_one_is_refused_naming_the_file_and_key() {
    let model = box_test1_with_step("unstable-step-model", 1e-3);
    let o = ballast(&["run", &arg(&model), "--out", &arg(&scratch("unstable-run"))]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(&format!(
            "{}:25:8: integrator.step: the step",
            model.display()
        )),
        "{e}"
    );
    // check shows it beside the stable step before anything runs
    let c = ok(&["check", &arg(&model)]);
    assert!(c.contains("ABOVE the stable step"), "{c}");
}

#[test]
fn an_unstable_step_runs_when_allowed_and_a_stable_fixed_one_runs_anyway() {
    let out = scratch("allowed-step-out");
    ok(&[
        "-q",
        "fill",
        &arg(&library("box-test1.toml")),
        "--step",
        "1e-3",
        "--allow-unstable-step",
        "--until",
        "0.01",
        "--out",
        &arg(&out),
    ]);
    let model = box_test1_with_step("stable-step-model", 2e-4);
    ok(&[
        "-q",
        "fill",
        &arg(&model),
        "--until",
        "0.01",
        "--out",
        &arg(&scratch("stable-step-out")),
    ]);
}

#[test]
fn a_step_below_the_rounding_of_the_end_time_is_refused_before_the_run() {
    let o = ballast(&[
        "stages",
        &arg(&library("box-test1-stages.toml")),
        "--step",
        "1e-320",
        "--out",
        &arg(&scratch("tiny-step-out")),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--step: the step 1e-320 s does not advance the time"),
        "{e}"
    );
}

#[test]
fn resuming_a_fill_without_a_checkpoint_is_refused_naming_the_missing_file() {
    let out = scratch("resume-nothing");
    let o = ballast(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--resume",
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--resume: there is no checkpoint") && e.contains("checkpoint.mbs"),
        "{e}"
    );
    assert!(!out.join("fill.csv").exists());
}

#[test]
fn an_automatic_step_too_small_to_run_is_refused_naming_the_stiffest_input() {
    // a ground layer a hundred billion times too viscous: the automatic step falls to 1.5e-12 s
    // (velocity Verlet is stable to h lambda = 1 on a viscous rate)
    let model = box_test1_edited(
        &scratch("too-many-steps"),
        "viscous.toml",
        &[("damping = 7.5 ", "damping = 1e12 ")],
    );
    let o = ballast(&[
        "fill",
        &arg(&model),
        "--out",
        &arg(&scratch("too-many-out")),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    for part in [
        "viscous.toml:58:11: ballast.ground_layer.damping: the step 1.516e-12 s would take",
        "more than 1e9",
        "the stiffest element is ballast.ground_layer.damping",
    ] {
        assert!(e.contains(part), "{part:?} in {e}");
    }
}

#[test]
fn a_plugin_library_that_is_not_built_is_refused_naming_the_cargo_build_that_makes_it() {
    let dir = scratch("absent-plugin");
    let text = std::fs::read_to_string(library("hysteretic-plugin.toml")).unwrap();
    let from = "library = \"hysteretic_spring\"";
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with(from))
        .expect("the model names its plugin library");
    let model = dir.join("absent-plugin.toml");
    std::fs::write(&model, text.replace(from, "library = \"absent_plugin\"")).unwrap();
    let o = ballast(&["check", &arg(&model)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    // the binary lies in a Cargo target directory: the package of that name, built in its
    // profile, lands next to it
    let profile = match std::path::Path::new(env!("CARGO_BIN_EXE_ballast"))
        .parent()
        .and_then(|d| d.file_name())
        .and_then(|n| n.to_str())
    {
        Some("release") => "--release ",
        Some("debug") => "",
        other => panic!("the binary in an unexpected directory {other:?}"),
    };
    for part in [
        format!("absent-plugin.toml:{line}:11: forces[0] (\"spring\").library"),
        format!(
            "`{}absent_plugin{}`) was not found",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        ),
        format!("`cargo build {profile}-p absent-plugin"),
    ] {
        assert!(e.contains(&part), "{part:?} in {e}");
    }
}
