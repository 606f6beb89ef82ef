//! The pouring stage: grains at the given rate from the source, a pour resumed from its
//! checkpoint ending in the bits of an uninterrupted one (and the same bits on one and two
//! threads), the library's heap against the wall with its segregation in the summary, and a
//! source outside the box refused with its location.

mod chains;
use mbs_ballast::stages::{Pour, PourSource, PourStage};
use mbs_ballast::{Ballast, BallastSection, BallastSetup};

use mbs_core::Simulation;
use mbs_models::{LoadOptions, LoadedModel, ModelError, SectionRegistry};
use mbs_stages::chain::{ChainConfig, ChainReport, StageSummary};
use mbs_stages::{StageConfig, compile_chain, run_stage};
use std::path::{Path, PathBuf};

// the library's narrow box of test2 squares and disks with `infill` grains to start with,
// then `stages`
fn model(infill: usize, stages: &str) -> String {
    format!(
        r#"version = 1
[model]
name = "pour"
[integrator]
method = "symplectic-euler"
auto_step = 0.5
end_time = 1.0
[output]
every = 50
[ballast]
geometry_file = "{lib}/test2.bst"
seed = 11
[ballast.box]
width = 0.03
height = 0.06
wall_thickness = 0.005
[ballast.infill]
count = {infill}
width = 0.029
bottom = 0.0005
gap = 0.0002
[ballast.contact.particle]
frequency = 1500.0
damping_ratio = 0.4
friction = 0.4
{stages}
"#,
        lib = library().display()
    )
}

use chains::{library, run_with};

fn options() -> LoadOptions {
    LoadOptions {
        sections: SectionRegistry::new().with(BallastSection),
        ..Default::default()
    }
}

fn load(text: &str) -> LoadedModel {
    chains::try_load(text, "pour.toml").unwrap()
}

fn out(name: &str) -> PathBuf {
    chains::out_dir("pour", name)
}

// a whole chain, with a checkpoint every 0.05 s (the pour lasts under a second)
fn config(out: &Path) -> ChainConfig {
    ChainConfig {
        checkpoint_every: 0.05,
        force_model_change: false,
        ..chains::config(out)
    }
}

fn run(loaded: &LoadedModel, cfg: &ChainConfig) -> ChainReport {
    run_with(loaded, cfg, &mut |_| {})
}

fn number(s: &StageSummary, key: &str) -> f64 {
    s.results[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} in {}", s.results))
}

// the simulation at the end of stage `dir` of a chain of `loaded` (no stage adds bodies)
fn end_state(loaded: &LoadedModel, dir: &Path) -> Simulation {
    let c = mbs_io::checkpoint::read(&dir.join("checkpoint.mbs")).unwrap();
    loaded.restore(c.state).unwrap()
}

fn pour_stage(source: &str, rate: f64, count: usize, duration: f64) -> String {
    format!(
        r#"[[stages]]
name = "pour"
kind = "pour"
source = {source}
rate = {rate}
count = {count}
speed = 0.3
duration = {duration}
"#
    )
}

#[test]
fn poured_grains_arrive_at_the_given_rate_from_the_source() {
    // a point 5 mm left of the centre line, 5 cm up: at 0.3 m/s a grain has fallen 3.5 mm
    // when the next one comes, 10 ms later, clear of it
    let (rate, count) = (100.0, 20);
    let last_due = (count - 1) as f64 / rate;
    let text = model(
        0,
        &pour_stage("{ u = -0.005, w = 0.05 }", rate, count, last_due + 0.002),
    );
    let loaded = load(&text);
    let dir = out("rate");
    let report = run(&loaded, &config(&dir));
    let s = &report.stages[0];
    assert_eq!(s.results["poured"], count);
    assert_eq!(s.results["waits"], 0);
    assert_eq!(number(s, "first_grain_s"), 0.0);
    assert!((number(s, "last_grain_s") - last_due).abs() < 1e-9);
    let sim = end_state(&loaded, &dir.join("01-pour"));
    let b = sim.get(sim.find::<Ballast>().unwrap());
    assert_eq!(b.len(), count);
    for (k, p) in b.info().iter().enumerate() {
        let due = k as f64 / rate;
        assert!(
            (p.birth - due).abs() < 1e-9,
            "grain {k} born at {} s",
            p.birth
        );
    }
    // the last grain, released 2 ms before the end, has fallen straight down from the source
    let q = &sim.state().q[sim.model().nq()..];
    let i = count - 1;
    let (u, w) = (q[3 * i], q[3 * i + 1]);
    assert!((u + 0.005).abs() < 1e-9, "u = {u}");
    let fall = 0.3 * 0.002 + 0.5 * 9.81 * 0.002 * 0.002;
    assert!(
        (0.05 - w - fall).abs() < 1e-5,
        "w = {w}, fell {} m",
        0.05 - w
    );
    // the series counts the grains as they come: grain k is in the rows after its time
    let series = std::fs::read_to_string(dir.join("01-pour/series.csv")).unwrap();
    let header: Vec<&str> = series.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "poured").unwrap();
    for line in series.lines().skip(1) {
        let row: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let expect = ((row[0] * rate - 1e-6).ceil().max(0.0) as usize).min(count);
        assert_eq!(row[col] as usize, expect, "at t = {} s", row[0]);
    }

    // a line 8 mm long: the grains land along it, each somewhere else
    let width = 0.008;
    let text = model(
        0,
        &pour_stage(
            &format!("{{ u = 0.002, w = 0.05, width = {width} }}"),
            400.0,
            20,
            19.0 / 400.0 + 0.004,
        ),
    );
    let loaded = load(&text);
    let dir = out("rate-line");
    let report = run(&loaded, &config(&dir));
    assert_eq!(report.stages[0].results["poured"], 20);
    let sim = end_state(&loaded, &dir.join("01-pour"));
    let q = &sim.state().q[sim.model().nq()..];
    let us: Vec<f64> = (0..20).map(|i| q[3 * i]).collect();
    for (i, u) in us.iter().enumerate() {
        assert!(
            (u - 0.002).abs() <= 0.5 * width + 1e-12,
            "grain {i} at u = {u}"
        );
    }
    let spread = us.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - us.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        spread > 0.5 * width,
        "the grains span {spread} m of the line"
    );
    std::fs::remove_dir_all(dir).ok();
}

// a pour from a 6 mm line into the empty box, then a short plain run
fn resumable_chain() -> String {
    model(
        0,
        &format!(
            "{}\n{}",
            pour_stage("{ u = -0.008, w = 0.05, width = 0.006 }", 300.0, 60, 0.3),
            r#"[[stages]]
name = "after"
kind = "run"
duration = 0.05
"#
        ),
    )
}

#[test]
fn a_pour_resumed_from_a_checkpoint_ends_in_the_same_bits() {
    let loaded = load(&resumable_chain());
    let whole = out("whole");
    // while the uninterrupted chain runs, keep the pour's checkpoint as it was some way into
    // the pour: the state a killed run would have left
    let kept = out("kept");
    std::fs::create_dir_all(&kept).unwrap();
    let mut copied = None;
    let a = run_with(&loaded, &config(&whole), &mut |p| {
        if p.index == 0 && copied.is_none() && p.t > p.start + 0.12 {
            let d = whole.join("01-pour");
            for f in ["checkpoint.mbs", "series.csv"] {
                std::fs::copy(d.join(f), kept.join(f)).unwrap();
            }
            copied = Some(p.t);
        }
    });
    assert!(copied.is_some());
    assert_eq!(a.stages[0].results["poured"], 60);
    let ck = mbs_io::checkpoint::read(&kept.join("checkpoint.mbs")).unwrap();
    assert!(
        ck.state.t > 0.0 && ck.state.t < 59.0 / 300.0,
        "the checkpoint is inside the pour, at {} s",
        ck.state.t
    );
    let cut = out("cut");
    let pour = cut.join("01-pour");
    std::fs::create_dir_all(&pour).unwrap();
    for f in ["checkpoint.mbs", "series.csv"] {
        std::fs::copy(kept.join(f), pour.join(f)).unwrap();
    }
    let mut c = config(&cut);
    c.resume = true;
    let b = run(&loaded, &c);
    assert!(b.stages[0].resumed, "the pour resumed inside itself");
    assert_eq!(b.stages[0].results, a.stages[0].results);
    assert_eq!(a.stages[0].motion_hash, b.stages[0].motion_hash);
    assert_eq!(a.stages[1].motion_hash, b.stages[1].motion_hash);
    let series = |d: &Path| std::fs::read_to_string(d.join("01-pour/series.csv")).unwrap();
    let (sa, sb) = (series(&whole), series(&cut));
    assert_eq!(sa.lines().count(), sb.lines().count());
    for (k, (la, lb)) in sa.lines().zip(sb.lines()).enumerate() {
        assert_eq!(la, lb, "row {k} of the pour's series");
    }
    for d in [whole, kept, cut] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn a_pour_gives_the_same_bits_on_one_and_two_threads() {
    // an empty box whose stage pours (a model file's medium starts empty only so)
    let stage = pour_stage("{ u = 0.0, w = 0.04, width = 0.01 }", 600.0, 60, 0.15);
    let loaded = load(&model(0, &stage));
    let setup = loaded.section::<BallastSetup>().unwrap();
    let hash = |threads: usize| {
        let dir = out(&format!("threads-{threads}"));
        let h = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sim = loaded.simulation().unwrap();
                let medium = sim.find::<Ballast>().unwrap();
                // every loop of the medium on all threads from 8 items on
                sim.get_mut(medium).set_parallel_threshold(8);
                let pour = Pour {
                    source: PourSource {
                        u: 0.0,
                        w: 0.04,
                        width: 0.01,
                    },
                    rate: 600.0,
                    count: 60,
                    speed: 0.3,
                    seed: 5,
                    rest: None,
                    bins: 10,
                };
                let mut stage =
                    PourStage::new(&sim, medium, &setup.stats, pour, Vec::new()).unwrap();
                let cfg = StageConfig {
                    name: "pour".into(),
                    out_dir: dir.clone(),
                    series_file: "series.csv".into(),
                    checkpoint_file: "checkpoint.mbs".into(),
                    end_time: 0.15,
                    series_every: 50,
                    checkpoint_every: None,
                    model: None,
                    record: None,
                };
                run_stage(&mut sim, &mut stage, &cfg, None, &mut |_| {}).unwrap();
                assert_eq!(stage.record().poured, 60);
                sim.motion_hash()
            });
        std::fs::remove_dir_all(dir).ok();
        h
    };
    assert_eq!(hash(1), hash(2));
}

#[test]
fn the_heap_against_the_wall_has_a_segregation_index_in_the_summary() {
    let path = library().join("stratification-test2.toml");
    let loaded = mbs_models::load_with(&path, &options()).unwrap();
    let dir = out("heap");
    let wall = std::time::Instant::now();
    let report = run(&loaded, &config(&dir));
    let seconds = wall.elapsed().as_secs_f64();
    let names: Vec<&str> = report.stages.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["fill", "pour", "settle"]);
    let pour = &report.stages[1];
    eprintln!("{seconds:.1} s wall: {pour}");
    let count = pour.results["poured"].as_u64().unwrap() as usize;
    assert_eq!(count, 160, "every grain poured");
    assert!(
        pour.stopped.starts_with("every grain poured, at rest"),
        "{}",
        pour.stopped
    );
    for axis in ["position", "depth"] {
        let index = number(pour, &format!("segregation_{axis}_index"));
        assert!(index.is_finite() && index.abs() <= 1.0, "{axis}: {index}");
        let bins: Vec<u64> = pour.results[format!("segregation_{axis}_particles")]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_u64().unwrap())
            .collect();
        assert_eq!(bins.len(), 10);
        assert_eq!(bins.iter().sum::<u64>() as usize, count, "{axis}: {bins:?}");
        let shares = pour.results[format!("segregation_{axis}_small_fraction")]
            .as_array()
            .unwrap();
        assert!(
            shares
                .iter()
                .all(|x| (0.0..=1.0).contains(&x.as_f64().unwrap()))
        );
    }
    // a heap, higher at the wall it was poured against
    let angle = number(pour, "heap_angle_deg");
    assert!(angle > 3.0 && angle < 40.0, "heap angle {angle} degrees");
    let sim = end_state(&loaded, &dir.join("02-pour"));
    let (b, x) = sim.with_coords(sim.find::<Ballast>().unwrap());
    let level = |u0, u1| mbs_ballast::metrics::top_level_between(b, x.q, u0, u1, 0.0).unwrap();
    let (left, right) = (level(-0.015, -0.0075), level(0.0075, 0.015));
    eprintln!("top level {left} m in the left quarter, {right} m in the right one");
    assert!(left > right + 0.002, "left {left} m, right {right} m");
    assert!(pour.files.iter().any(|f| f.ends_with("fractions.png")));
    assert!(dir.join("02-pour/fractions.png").exists());
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_source_outside_the_box_is_refused_at_its_key() {
    for (source, key) in [
        ("{ u = 0.014, w = 0.05 }", "source.u"),
        ("{ u = -0.01, w = 0.05, width = 0.008 }", "source.u"),
        ("{ u = 0.0, w = 0.0595 }", "source.w"),
    ] {
        let text = model(0, &pour_stage(source, 100.0, 10, 1.0));
        let loaded = load(&text);
        let Err(e) = compile_chain(&loaded, &mbs_ballast::stages::kinds()) else {
            panic!("{source} was taken");
        };
        let ModelError::InvalidValue { at, message } = &e else {
            panic!("{e}")
        };
        let line = text
            .lines()
            .position(|l| l.starts_with("source ="))
            .unwrap()
            + 1;
        assert_eq!(at.line, line, "{e}");
        assert!(at.path.ends_with(key), "{} for {source}", at.path);
        assert!(message.contains("reaches outside the box"), "{message}");
    }
}
