//! The `linear-analysis` stage on settled media: its files and summary, the resonance check,
//! the dense and the sparse eigensolver agreeing on a 1,000-pentagon pile, results that do
//! not depend on the thread count, and a run that continues after an analysis in the bits of
//! one that never stopped.

mod chains;
use mbs_core::analysis::modes::{ModalOptions, ModalSolver, analyse};
use mbs_io::checkpoint;
use mbs_models::LoadedModel;

const FILL: &str = r#"
[[stages]]
name = "fill"
kind = "fill"
duration = 4.0
"#;

fn load(text: &str) -> LoadedModel {
    chains::try_load(text, "linear-analysis.toml").unwrap()
}

fn frequencies(v: &serde_json::Value) -> Vec<f64> {
    v["analysis"]["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency"].as_f64().unwrap())
        .collect()
}

#[test]
fn a_linear_analysis_after_the_fill_writes_its_table_pictures_and_resonance_check() {
    let text = chains::box_model(
        "analysed",
        &format!(
            "{FILL}
[[stages]]
name = \"modes\"
kind = \"linear-analysis\"
count = 10
pictures = 2
[[stages]]
name = \"shake\"
kind = \"vibrocompaction\"
direction = \"vertical\"
amplitude = 0.0005
frequency = 5.0
duration = 0.2
"
        ),
    );
    let loaded = load(&text);
    let out = chains::out_dir("linear", "stage");
    let cfg = chains::config(&out);
    let plan = mbs_stages::compile_chain(&loaded, &mbs_ballast::stages::kinds()).unwrap();
    let mut hooks = mbs_stages::chain::ChainHooks {
        frames: None,
        picture: &|_, _, _| Ok(None),
        progress: &mut |_| {},
        plots: &|_, _| Ok(Vec::new()),
    };
    let report = mbs_stages::run_chain(&loaded, &plan, &cfg, &mut hooks).unwrap();
    let fill = &report.stages[0];
    let modes = &report.stages[1];
    assert_eq!(modes.kind, "linear-analysis");
    // the analysis took no step and left the state as the fill ended it
    assert_eq!(modes.steps, 0);
    assert_eq!(modes.motion_hash, fill.motion_hash);
    let f = frequencies(&modes.results);
    assert_eq!(f.len(), 10);
    assert!(f[0] > 0.0 && f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    // the vibrocompaction planned after it is the check's
    let res = &modes.results["resonance"];
    assert_eq!(res["vibration_hz"][0].as_f64(), Some(5.0));
    assert!(res["verdict"].as_str().unwrap().contains("5.00 Hz"));
    let contact = res["lowest_contact_hz"].as_f64().unwrap();
    // automatic constants: every contact's partial frequency is the configured 100 Hz
    assert!((contact / 100.0 - 1.0).abs() < 1e-9, "{contact}");
    eprintln!("{}", res["verdict"]);
    let dir = out.join("02-modes");
    let csv = std::fs::read_to_string(dir.join("frequencies.csv")).unwrap();
    assert_eq!(csv.lines().count(), 11);
    for file in ["mode-01.png", "mode-02.png", "modes.txt", "frequencies.png"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    assert!(!dir.join("mode-03.png").exists());
}

// the pile of 1,000 pentagons in a 3 m box: the infill's rows fall together (no feeding) and
// settle in 4 s to an rms speed of about 2 mm/s (a few surface grains still
// rattle, which the fill's rest criterion waits for)
fn pile() -> LoadedModel {
    let text = chains::box_model("pile of 1000", FILL)
        .replace("width = 1.0\nheight = 2.0", "width = 3.0\nheight = 4.0")
        .replace("count = 100\nwidth = 0.95", "count = 1000\nwidth = 2.95")
        .replace(
            "[ballast.feeding]\ndrop_height = 1.2\nfeed_speed = 1.0\n",
            "",
        );
    assert!(!text.contains("feeding"));
    load(&text)
}

#[test]
fn dense_and_sparse_eigensolvers_agree_on_a_settled_pile_of_1000_pentagons_on_any_thread_count() {
    let loaded = pile();
    let out = chains::out_dir("linear", "pile");
    let report = chains::run_with(&loaded, &chains::config(&out), &mut |_| {});
    let r = &report.stages[0].results;
    let rms =
        (2.0 * r["kinetic_energy_J"].as_f64().unwrap() / r["mass_kg"].as_f64().unwrap()).sqrt();
    eprintln!(
        "fill: {}, rms speed {rms:.2e} m/s",
        report.stages[0].stopped
    );
    assert!(rms < 3e-3, "the pile has settled");
    let c = checkpoint::read(&out.join("01-fill/checkpoint.mbs")).unwrap();
    let analysed = |solver, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = loaded.restore_at(0, c.state.clone()).unwrap();
            analyse(
                &mut sim,
                &ModalOptions {
                    count: 20,
                    solver,
                    ..Default::default()
                },
            )
            .unwrap()
        })
    };
    let t = std::time::Instant::now();
    let dense = analysed(ModalSolver::Dense, 1);
    let dense_s = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let sparse = analysed(ModalSolver::Sparse, 1);
    let sparse_s = t.elapsed().as_secs_f64();
    eprintln!(
        "{} dofs, {} zero and {} unstable modes; dense {dense_s:.2} s, sparse {sparse_s:.2} s",
        dense.dofs,
        dense.zero_modes,
        dense.unstable.len()
    );
    assert_eq!(dense.modes.len(), 20);
    assert_eq!(sparse.modes.len(), 20);
    for (d, s) in dense.modes.iter().zip(&sparse.modes) {
        let rel = (d.frequency / s.frequency - 1.0).abs();
        eprintln!(
            "{:.6} Hz dense, {:.6} Hz sparse, rel. difference {rel:.2e}",
            d.frequency, s.frequency
        );
        assert!(rel <= 1e-8);
    }
    let two = analysed(ModalSolver::Sparse, 2);
    for (a, b) in sparse.modes.iter().zip(&two.modes) {
        assert_eq!(a.omega2.to_bits(), b.omega2.to_bits(), "one thread or two");
        assert!(
            a.shape
                .iter()
                .zip(&b.shape)
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
    }
}

#[test]
fn a_run_continued_after_a_linear_analysis_has_the_bits_of_one_that_never_stopped() {
    let loaded = load(&chains::box_model("continued", ""));
    let run = |analyse_between: bool| {
        let mut sim = loaded.simulation().unwrap();
        sim.run_until(0.6, &mut ()).unwrap();
        if analyse_between {
            let a = analyse(&mut sim, &ModalOptions::default()).unwrap();
            assert!(!a.modes.is_empty());
        }
        sim.run_until(0.7, &mut ()).unwrap();
        sim.state_hash()
    };
    assert_eq!(run(true), run(false));
}

#[test]
fn bad_linear_analysis_keys_are_refused_naming_the_key() {
    for (keys, want) in [
        (
            "solver = \"fast\"",
            "unknown solver \"fast\"; expected auto, dense or sparse",
        ),
        ("count = 0", "ask for at least one mode"),
        (
            "vibration_frequency = -5.0",
            "the frequency must be positive",
        ),
        ("colour = \"red\"", "colour"),
    ] {
        let text = chains::box_model(
            "bad",
            &format!("{FILL}\n[[stages]]\nname = \"modes\"\nkind = \"linear-analysis\"\n{keys}\n"),
        );
        let loaded = load(&text);
        let e = match mbs_stages::compile_chain(&loaded, &mbs_ballast::stages::kinds()) {
            Ok(_) => panic!("{keys} was accepted"),
            Err(e) => e.to_string(),
        };
        assert!(
            e.contains(want) && e.contains("linear-analysis.toml"),
            "{keys}: {e}"
        );
    }
}
