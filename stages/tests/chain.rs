//! A chain of plain runs on a model without subsystems: a drive named by a stage runs from
//! that stage's start and is held in the stages that do not name it, a force element named
//! by a stage acts only in it, and an unknown kind or a run without a duration is refused
//! before anything runs.

use mbs_models::{LoadOptions, LoadedModel};
use mbs_stages::chain::{ChainConfig, ChainHooks, ChainReport};
use mbs_stages::{StageKinds, compile_chain, run_chain};
use std::path::{Path, PathBuf};

// a slider driven along u by `shake` (a 2 Hz sine of 0.1 m) and a free slider pushed by
// `push` (1 N), in four stages: rest, shake, hold, push
const MODEL: &str = r#"version = 1
[model]
name = "sliders"
gravity = [0.0, 0.0]
[[bodies]]
name = "driven"
mass = 1.0
inertia = 0.01
[[bodies]]
name = "free"
mass = 2.0
inertia = 0.01
[[joints]]
name = "driven"
body = "driven"
chain = [{ tt = "u", drive = "shake" }]
[[joints]]
name = "free"
body = "free"
chain = [{ tv = "u", dof = "x" }]
[[drives]]
name = "shake"
kind = "sine"
amplitude = 0.1
frequency = 2.0
[[forces]]
name = "push"
kind = "body_force"
body = "free"
force = [1.0, 0.0]
[integrator]
method = "velocity-verlet"
step = 1.0e-3
[output]
every = 10
[[stages]]
name = "rest"
kind = "run"
duration = 0.3
[[stages]]
name = "shake"
kind = "run"
duration = 0.125
drives = ["shake"]
[[stages]]
name = "hold"
kind = "run"
duration = 0.2
[[stages]]
name = "push"
kind = "run"
duration = 0.5
forces = ["push"]
"#;

fn load(text: &str) -> Result<LoadedModel, mbs_models::ModelError> {
    mbs_models::load_str(text, Path::new("sliders.toml"), &LoadOptions::default())
}

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mbs-chain-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(loaded: &LoadedModel, dir: &Path) -> ChainReport {
    let plan = compile_chain(loaded, &StageKinds::generic()).unwrap();
    let cfg = ChainConfig {
        out: dir.to_path_buf(),
        from: None,
        only: None,
        resume: false,
        checkpoint_every: 0.1,
        force_model_change: false,
    };
    let mut hooks = ChainHooks {
        frames: None,
        picture: &|_, _, _| Ok(None),
        progress: &mut |_| {},
        plots: &|_, _| Ok(Vec::new()),
    };
    run_chain(loaded, &plan, &cfg, &mut hooks).unwrap()
}

// the last row of a stage's series: (t, the driven slider's... ) via the checkpoint
fn state(dir: &Path, stage: &str) -> mbs_core::State {
    mbs_io::checkpoint::read(&dir.join(stage).join("checkpoint.mbs"))
        .unwrap()
        .state
}

#[test]
fn a_staged_drive_runs_from_its_stages_start_and_is_held_after_it() {
    let loaded = load(MODEL).unwrap();
    let dir = out("drive");
    let report = run(&loaded, &dir);
    let sim_at = |stage: &str| {
        let s = state(&dir, stage);
        let model = loaded.model.clone();
        mbs_core::Simulation::restore(model, loaded.options, vec![], s).unwrap()
    };
    // held at its own time 0 while resting: the slider has not moved
    let rest = sim_at("01-rest");
    assert_eq!(rest.main().kinematics()[0].frame.pos.x, 0.0);
    // a quarter period after the shake stage's start: at the crest
    let shake = sim_at("02-shake");
    let t = report.stages[1].ended_at_s - report.stages[1].started_at_s;
    let expected = 0.1 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
    let u = shake.main().kinematics()[0].frame.pos.x;
    assert!((u - expected).abs() < 1e-12, "{u} vs {expected}");
    assert!((u - 0.1).abs() < 1e-3, "{u}");
    // held where the shake left it
    let hold = sim_at("03-hold");
    assert_eq!(hold.main().kinematics()[0].frame.pos.x, u);
    assert_eq!(hold.main().kinematics()[0].vel.x, 0.0);
}

#[test]
fn a_staged_force_acts_only_in_its_stage() {
    let loaded = load(MODEL).unwrap();
    let dir = out("force");
    let report = run(&loaded, &dir);
    // the free slider is still until the push, then x = F t^2 / (2 m)
    assert_eq!(state(&dir, "03-hold").q[0], 0.0);
    let t = report.stages[3].ended_at_s - report.stages[3].started_at_s;
    let x = state(&dir, "04-push").q[0];
    let expected = 1.0 * t * t / (2.0 * 2.0);
    assert!((x - expected).abs() < 1e-6 * expected, "{x} vs {expected}");
}

#[test]
fn an_unknown_kind_is_refused_at_its_line_naming_the_known_kinds() {
    let text = MODEL.replace(
        "name = \"hold\"\nkind = \"run\"",
        "name = \"hold\"\nkind = \"wait\"",
    );
    let e = match compile_chain(&load(&text).unwrap(), &StageKinds::generic()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("an unknown kind compiled"),
    };
    assert!(e.contains("sliders.toml:"), "{e}");
    assert!(
        e.contains("stages[2]") && e.contains("unknown stage kind `wait`") && e.contains("run"),
        "{e}"
    );
}

#[test]
fn a_run_without_a_duration_is_refused_as_it_could_never_end() {
    let text = MODEL.replace("duration = 0.2\n", "");
    let e = match compile_chain(&load(&text).unwrap(), &StageKinds::generic()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a run without a duration compiled"),
    };
    assert!(e.contains("stages[2]") && e.contains("duration"), "{e}");
}

#[test]
fn a_stage_naming_a_drive_the_model_lacks_is_refused() {
    let text = MODEL.replace("drives = [\"shake\"]", "drives = [\"shaker\"]");
    let e = match compile_chain(&load(&text).unwrap(), &StageKinds::generic()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("an unknown drive compiled"),
    };
    assert!(
        e.contains("stages[1]") && e.contains("shaker") && e.contains("shake"),
        "{e}"
    );
}
