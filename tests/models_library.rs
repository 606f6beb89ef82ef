//! Every model in `models/library` loads and steps with its subsystems (the sections the
//! command registers), every job's model of each library sweep (`*.sweep.toml`) too, and the
//! model-file crate's complete example does as well.

use mbs_ballast::BallastSetup;
use mbs_core::{ForceInput, Model, Port, Simulation};
use mbs_models::{LoadOptions, LoadedModel, ModelError, ModelFile};
use std::path::{Path, PathBuf};
use std::process::Command;

fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models/library")
}

// the loader's options with the sections the command registers
fn options() -> LoadOptions {
    LoadOptions {
        sections: ballast_cli::commands::sections(),
        ..Default::default()
    }
}

// loads a library model as the command does
fn load(path: &Path) -> Result<LoadedModel, ModelError> {
    mbs_models::load_with(path, &options())
}

/// Steps of a model without a granular medium.
const STEPS: usize = 200;

/// Time by which the particles of every library medium have met (s): they start at rest, a
/// few centimetres apart, and the first contacts come after about 0.06 s of free fall.
const CONTACT_BY: f64 = 0.2;

/// Steps taken after the first contact, for the contacts to act on the medium.
const AFTER_CONTACT: usize = 50;

// a model with its subsystems, at t = 0
fn simulation(m: &LoadedModel) -> Simulation {
    m.simulation()
        .unwrap_or_else(|e| panic!("{}: {e}", m.source_path.display()))
}

// one step; time advances by the step taken and every coordinate stays finite
fn step_once(m: &LoadedModel, sim: &mut Simulation, i: usize) {
    let name = m.source_path.display();
    let t = sim.time();
    let h = sim
        .step()
        .unwrap_or_else(|e| panic!("{name}: step {i}: {e}"))
        .h;
    assert!(
        h > 0.0 && sim.time() == t + h,
        "{name}: step {i} of {h} s took the time from {t} s to {} s",
        sim.time()
    );
    let s = sim.state();
    assert!(
        s.q.iter().chain(&s.v).all(|x| x.is_finite()),
        "{name}: non-finite state after step {i}"
    );
}

// `steps` steps of the model with its subsystems
fn step(m: &LoadedModel, steps: usize) -> Simulation {
    let mut sim = simulation(m);
    for i in 0..steps {
        step_once(m, &mut sim, i);
    }
    assert!(sim.time() > 0.0);
    sim
}

// the vertical positions of the particles (m), which follow the main system's dofs in the state
fn heights(m: &LoadedModel, sim: &Simulation) -> Vec<f64> {
    sim.state().q[m.model.nq()..]
        .chunks(3)
        .map(|p| p[1])
        .collect()
}

// a particle pushed sideways or turned: only a contact does that, since gravity is vertical
// and the ground layer damps velocities that start at zero
fn contact_acted(m: &LoadedModel, sim: &Simulation) -> bool {
    sim.state().v[m.model.nq()..]
        .chunks(3)
        .any(|p| p[0] != 0.0 || p[2] != 0.0)
}

// a model with a [ballast] section: the whole medium is generated, falls, and its particles
// meet and push each other before `CONTACT_BY`; the run stays finite and moving
fn step_medium(m: &LoadedModel) {
    let name = m.source_path.display();
    let setup = m.section::<BallastSetup>().expect("a [ballast] section");
    let mut sim = simulation(m);
    let start = heights(m, &sim);
    assert_eq!(
        start.len(),
        setup.params.infill.count,
        "{name}: particles in the medium"
    );
    let mut i = 0;
    while !contact_acted(m, &sim) {
        assert!(
            sim.time() < CONTACT_BY,
            "{name}: no contact acted by {} s",
            sim.time()
        );
        step_once(m, &mut sim, i);
        i += 1;
    }
    for _ in 0..AFTER_CONTACT {
        step_once(m, &mut sim, i);
        i += 1;
    }
    let ke = sim.kinetic_energy();
    assert!(ke.is_finite() && ke > 0.0, "{name}: kinetic energy {ke} J");
    let mean = |h: &[f64]| h.iter().sum::<f64>() / h.len() as f64;
    let end = heights(m, &sim);
    assert!(
        mean(&end) < mean(&start),
        "{name}: the medium did not fall ({} m to {} m)",
        mean(&start),
        mean(&end)
    );
}

/// Builds the `hysteretic-spring` plugin in the test binary's profile and returns the directory
/// of its library. The nested cargo uses its own target directory next to ours
/// (`<target>/nested-plugins`), derived from this executable's path
/// (`<target>/<profile>/deps/<exe>`), so that it never waits for the lock of the outer build.
fn build_plugin() -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .ok_or("unexpected test executable path")?;
    let profile = profile_dir
        .file_name()
        .and_then(|s| s.to_str())
        .ok_or("unexpected profile directory")?
        .to_string();
    let target = profile_dir.parent().ok_or("no target directory")?;
    let nested = target.join("nested-plugins");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let mut cmd = Command::new(cargo);
    cmd.args([
        "build",
        "--quiet",
        "-p",
        "hysteretic-spring",
        "--manifest-path",
    ])
    .arg(&manifest)
    .env("CARGO_TARGET_DIR", &nested);
    if profile == "release" {
        cmd.arg("--release");
    }
    let out = cmd.output().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo build -p hysteretic-spring failed:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let dir = nested.join(&profile);
    let file = format!(
        "{}hysteretic_spring{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    if dir.join(&file).is_file() {
        Ok(dir)
    } else {
        Err(format!(
            "the plugin crate built but {} was not produced (is it a cdylib exporting the plugin table yet?)",
            dir.join(file).display()
        ))
    }
}

// a sweep file (`*.sweep.toml`): not a model, it names one
fn is_sweep(path: &Path) -> bool {
    path.to_string_lossy().ends_with(".sweep.toml")
}

#[test]
fn every_library_sweep_plans_and_the_model_of_each_of_its_jobs_loads_and_steps() {
    let cx = ballast_cli::commands::sweep_context();
    let mut sweeps = 0;
    for entry in std::fs::read_dir(library()).unwrap() {
        let path = entry.unwrap().path();
        if !is_sweep(&path) {
            continue;
        }
        let plan = mbs_sweep::plan(&path, &cx).unwrap_or_else(|e| panic!("{e}"));
        assert!(!plan.jobs.is_empty());
        for job in &plan.jobs {
            let jm = mbs_sweep::plan::job_model(&plan.model, job, plan.last_stage(), &cx)
                .unwrap_or_else(|e| panic!("{}: job {}: {e}", path.display(), job.name));
            step_medium(&jm.loaded);
        }
        sweeps += 1;
    }
    assert!(sweeps >= 1, "no sweep in the library");
}

#[test]
fn the_library_has_the_documented_models() {
    for name in [
        "pendulum.toml",
        "double-pendulum.toml",
        "sleeper-on-springs.toml",
        "tamping-tool.toml",
        "planar-arm.toml",
        "planar-arm.urdf",
        "hysteretic-plugin.toml",
    ] {
        assert!(library().join(name).is_file(), "missing {name}");
    }
}

#[test]
fn every_library_model_loads_and_steps() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(library())
        .expect("models/library exists")
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml") && !is_sweep(p))
        .collect();
    files.sort();
    assert!(files.len() >= 6);
    let mut media = 0;
    for path in files {
        if path
            .file_name()
            .is_some_and(|n| n == "hysteretic-plugin.toml")
        {
            continue; // needs the plugin library: see the next test
        }
        let m = load(&path).unwrap_or_else(|e| panic!("{e}"));
        if m.section::<BallastSetup>().is_some() {
            step_medium(&m);
            media += 1;
        } else {
            step(&m, STEPS);
        }
        // the summary lists every dof by name
        let summary = m.summary().to_string();
        for d in &m.model.dofs {
            assert!(summary.contains(&d.name), "{summary}");
        }
    }
    // the library fills a box, a base and a tamping box with ballast
    assert!(media >= 3, "{media} models with a medium");
}

#[test]
fn the_benchmark_models_load_and_step() {
    // models/bench: media too large for a test to fill; they load, generate their medium and
    // step (the benchmark fills them: docs/benchmarks.md)
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/bench");
    let mut count = 0;
    for e in std::fs::read_dir(&dir).expect("models/bench exists") {
        let path = e.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let m = load(&path).unwrap_or_else(|e| panic!("{e}"));
            step(&m, 20);
            count += 1;
        }
    }
    assert!(count >= 1);
}

#[test]
fn the_plugin_model_loads_and_steps_with_the_built_plugin() {
    let path = library().join("hysteretic-plugin.toml");
    let dir = match build_plugin() {
        Ok(d) => d,
        Err(why) => panic!(
            "the example plugin must build to load {}: {why}",
            path.display()
        ),
    };
    let options = LoadOptions {
        plugin_dirs: vec![dir],
        ..options()
    };
    let m = mbs_models::load_with(&path, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.model.nq(), 1);
    let spring = m.model.forces.iter().find(|f| f.name == "spring").unwrap();
    assert_eq!(spring.element.kind(), "hysteretic_spring");
    step(&m, STEPS);
    // written back, it loads again to the same file
    let text = m.file.to_toml_string().unwrap();
    let again = mbs_models::load_str(&text, &path, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(again.file, m.file);
    // 300 N against a spring that yields at 100 N: the mass travels far beyond the elastic
    // limit of 100 N / 1e4 N/m = 1 cm
    let mut sim = simulation(&m);
    let mut reach = 0.0f64;
    sim.run_until(1.0, &mut |s: &Simulation, _: &mbs_core::StepStats| {
        reach = reach.max(s.state().q[0].abs());
        std::ops::ControlFlow::Continue(())
    })
    .unwrap();
    assert!(reach > 0.05, "largest excursion {reach} m");
}

#[test]
fn plugin_problems_point_at_the_key_at_fault() {
    let Ok(dir) = build_plugin() else {
        panic!("the plugin crate does not build");
    };
    let options = LoadOptions {
        plugin_dirs: vec![dir],
        ..options()
    };
    let path = library().join("hysteretic-plugin.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    for (from, to, element, what) in [
        (
            "element = \"hysteretic_spring\"",
            "element = \"hysteretic_sprung\"",
            "forces[0] (\"spring\").element",
            "has no element `hysteretic_sprung`",
        ),
        (
            "yield_force = 100.0, ",
            "",
            "forces[0] (\"spring\").params",
            "missing parameter `yield_force`",
        ),
        (
            "attach = [{ dof = \"x\" }]",
            "attach = [{ body = \"mass\" }]",
            "forces[0] (\"spring\").attach[0]",
            "must be a dof",
        ),
        (
            "library = \"hysteretic_spring\"",
            "library = \"./no/libhysteretic_spring.so\"",
            "forces[0] (\"spring\").library",
            "does not exist",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let e = mbs_models::load_str(&text.replace(from, to), &path, &options).unwrap_err();
        let s = e.to_string();
        assert!(
            matches!(
                e,
                ModelError::Plugin { .. } | ModelError::InvalidValue { .. }
            ) && s.contains(element)
                && s.contains(what),
            "{s}"
        );
    }
}

#[test]
fn the_pendulum_swings_the_right_way() {
    // released at +2 rad, gravity pulls the angle back towards zero
    let m = load(&library().join("pendulum.toml")).unwrap();
    let mut sim = simulation(&m);
    for _ in 0..100 {
        sim.step().unwrap();
    }
    let s = sim.state();
    assert!(s.q[0] < 2.0 && s.v[0] < 0.0, "q {} v {}", s.q[0], s.v[0]);
}

#[test]
fn the_sleeper_settles_by_its_weight_over_the_two_springs() {
    let m = load(&library().join("sleeper-on-springs.toml")).unwrap();
    let mut sim = simulation(&m);
    // 0.5 s is many damped periods of the 58 Hz bounce
    sim.run_until(0.5, &mut ()).unwrap();
    let z = m.model.dof_id("z").unwrap().0;
    let expected = -300.0 * 9.81 / (2.0 * 2.0e7);
    let got = sim.state().q[z];
    assert!(
        (got - expected).abs() < 0.02 * expected.abs(),
        "settled at {got} m, expected {expected} m"
    );
}

#[test]
fn the_complete_example_of_the_crate_docs_loads_and_steps() {
    // the example between the first "```toml" and "```" of models/src/lib.rs, read as a model file
    // next to planar-arm.urdf
    let docs =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("models/src/lib.rs"))
            .unwrap();
    let mut text = String::new();
    let mut inside = false;
    for line in docs.lines() {
        let line = line.strip_prefix("//!").unwrap_or(line);
        let line = line.strip_prefix(' ').unwrap_or(line);
        if line.starts_with("```toml") {
            inside = true;
        } else if inside && line.starts_with("```") {
            break;
        } else if inside {
            text.push_str(line);
            text.push('\n');
        }
    }
    assert!(text.contains("[[urdf]]") && text.contains("kind = \"plugin\""));
    let path = library().join("crate-docs-example.toml");
    let options = match build_plugin() {
        Ok(dir) => LoadOptions {
            plugin_dirs: vec![dir],
            ..options()
        },
        Err(why) => panic!("the example plugin must build: {why}"),
    };
    let m = mbs_models::load_str(&text, &path, &options).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(m.model.nq(), 2 + 2); // x and phi, and the arm's two joints
    assert!(m.section::<BallastSetup>().is_some());
    step_medium(&m);
}

// the forces of an element at a sample configuration: elements are compared by what they do
fn sample_forces(m: &Model) -> Vec<(String, String, Vec<Port>, Vec<f64>)> {
    m.forces
        .iter()
        .map(|slot| {
            let n: usize = slot.ports.iter().map(Port::size).sum();
            let x: Vec<f64> = (0..n).map(|i| 0.1 + 0.37 * i as f64).collect();
            let xd: Vec<f64> = (0..n).map(|i| -0.2 + 0.11 * i as f64).collect();
            let state = vec![0.0; slot.element.n_state()];
            let mut f = vec![0.0; n];
            slot.element
                .eval(
                    &ForceInput {
                        t: 0.3,
                        x: &x,
                        xd: &xd,
                        state: &state,
                    },
                    &mut f,
                )
                .unwrap();
            (
                slot.name.clone(),
                slot.element.kind().to_string(),
                slot.ports.clone(),
                f,
            )
        })
        .collect()
}

fn assert_same_model(a: &Model, b: &Model, what: &str) {
    assert_eq!(a.name, b.name, "{what}: name");
    assert_eq!(a.plane, b.plane, "{what}: plane");
    assert_eq!(a.gravity, b.gravity, "{what}: gravity");
    assert_eq!(a.bodies, b.bodies, "{what}: bodies");
    assert_eq!(a.joints, b.joints, "{what}: joints");
    assert_eq!(a.dofs, b.dofs, "{what}: dofs");
    assert_eq!(a.drives, b.drives, "{what}: drives");
    assert_eq!(sample_forces(a), sample_forces(b), "{what}: forces");
}

fn roundtrip(file: &ModelFile, path: &Path) -> mbs_models::LoadedModel {
    let text = file.to_toml_string().expect("the file serializes");
    mbs_models::load_str(&text, path, &options())
        .unwrap_or_else(|e| panic!("{e}\n--- written:\n{text}"))
}

#[test]
fn library_models_survive_write_and_reload() {
    for entry in std::fs::read_dir(library()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml")
            || is_sweep(&path)
            || path
                .file_name()
                .is_some_and(|n| n == "hysteretic-plugin.toml")
        {
            continue;
        }
        let first = load(&path).unwrap();
        // as written (URDF includes kept: the same directory resolves them)
        let second = roundtrip(&first.file, &path);
        assert_same_model(&first.model, &second.model, &path.display().to_string());
        assert_eq!(first.options, second.options, "{}: options", path.display());
        assert_eq!(first.file, second.file);
        assert_eq!(first.output, second.output);
        // expanded: self-contained, loads from anywhere
        let elsewhere = std::env::temp_dir().join("mbs-models-roundtrip.toml");
        let third = roundtrip(&first.expanded_file(), &elsewhere);
        assert_same_model(&first.model, &third.model, &path.display().to_string());
        assert_eq!(first.options, third.options, "{}: options", path.display());
        assert!(third.file.urdf.is_empty());
    }
}
