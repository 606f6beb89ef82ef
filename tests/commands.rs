//! The command is thin over library functions: the tests call them directly, and what they
//! return is what the binary prints and writes.

mod common;
use ballast_cli::cli::{FillArgs, IntegratorArgs, RunArgs};
use ballast_cli::commands;
use common::*;

#[test]
fn the_fill_function_gives_the_binarys_medium_and_a_summary_to_inspect() {
    let by_binary = scratch("fill-binary");
    ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.12",
        "--out",
        &arg(&by_binary),
    ]);
    let by_call = scratch("fill-call");
    let args = FillArgs {
        model: library("box-test1.toml"),
        until: Some(0.12),
        out: by_call.clone(),
        resume: false,
        force_model_change: false,
        checkpoint_every: 0.05,
        picture_width: 1200,
        colours: Default::default(),
        record: Default::default(),
        plots: false,
        integrator: IntegratorArgs::default(),
    };
    let summary = commands::fill(&args, true).unwrap();
    assert_eq!(summary.report.particles, 100);
    // `--until` pauses after the whole step that reaches it
    let (t, h) = (summary.report.time, summary.report.run.max_step);
    assert!((0.12..0.12 + h).contains(&t), "t = {t} s, step {h} s");
    assert!(!summary.resumed);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(by_binary.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["motion_hash"], summary.motion_hash.as_str());
    for file in ["fill.csv", "checkpoint.mbs", "final.png"] {
        assert_eq!(
            std::fs::read(by_binary.join(file)).unwrap(),
            std::fs::read(by_call.join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn the_run_function_overrides_the_integrator_without_compiling_the_model_again() {
    let out = scratch("run-call");
    let args = RunArgs {
        model: library("pendulum.toml"),
        until: Some(0.25),
        out: out.clone(),
        record: Default::default(),
        plots: false,
        integrator: IntegratorArgs {
            integrator: Some("park".into()),
            step: Some(5e-4),
            ..Default::default()
        },
    };
    let summary = commands::run(&args, true).unwrap();
    assert_eq!(summary.method, "park");
    assert_eq!(summary.run.steps, 500);
    assert!((summary.time - 0.25).abs() < 1e-12, "{}", summary.time);
    // the model's options are the file's, the run's are the command line's
    let loaded = commands::load(&library("pendulum.toml"), &IntegratorArgs::default()).unwrap();
    assert_ne!(loaded.options.method.name(), "park");
    let o = commands::overridden(loaded.options, &args.integrator).unwrap();
    assert_eq!((o.method.name(), o.step, o.auto_step), ("park", 5e-4, None));
}

#[test]
fn a_command_line_step_that_cannot_run_is_refused_by_the_one_validator() {
    let loaded = commands::load(&library("pendulum.toml"), &IntegratorArgs::default()).unwrap();
    let bad = IntegratorArgs {
        step: Some(-1.0),
        ..Default::default()
    };
    let e = commands::overridden(loaded.options, &bad).unwrap_err();
    assert_eq!(
        format!("{e:#}"),
        "the command line's integrator options: `step` must be positive and finite, got -1 s"
    );
}
