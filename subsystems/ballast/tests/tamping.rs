//! The library's tamping cycle, `models/library/tamping-in-box.toml`, run whole as its chain
//! of stages (fill, sleeper, penetrate, squeeze, lift): the squeeze packs the ballast under the
//! sleeper, no grain leaves the box, the tines stop above the floor and are not touched before
//! they move, and the force on a tine is what the bed's bearing capacity makes plausible. A
//! tamping stage whose drives would take its tine into the floor is refused before anything
//! runs.

use mbs_ballast::{Ballast, BallastSection};
use mbs_models::{LoadOptions, LoadedModel, SectionRegistry};
use mbs_stages::chain::{ChainConfig, ChainHooks, ChainPlan, ChainReport, StageSummary};
use mbs_stages::{compile_chain, run_chain};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/library")
}

fn options() -> LoadOptions {
    LoadOptions {
        sections: SectionRegistry::new().with(BallastSection),
        ..Default::default()
    }
}

/// What the tests read of one run of the chain (it runs once for all of them).
struct Run {
    report: ChainReport,
    /// Per stage, from its checkpoint at its end: the grains' centres out of the box's
    /// interior, as (stage, grain, u, w).
    outside: Vec<(String, usize, f64, f64)>,
    /// The grains in the medium at each stage's end.
    grains: Vec<usize>,
    /// The lowest point of each tine's outline at the end of the penetration (m above the
    /// floor).
    tips_down: Vec<(String, f64)>,
    /// The sleeper's bottom at the end of the sleeper stage, of the squeeze and of the lift
    /// (m).
    sleeper_bottom: [f64; 3],
    /// The largest contact force on either tine in the series of each tamping stage (N).
    tines_peak: Vec<(String, f64)>,
    /// The largest contact force on either tine in the series of the fill and of the
    /// sleeper stage, before the tines move (N).
    untouched: f64,
}

fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let path = library().join("tamping-in-box.toml");
        let loaded = mbs_models::load_with(&path, &options()).unwrap_or_else(|e| panic!("{e}"));
        let plan =
            compile_chain(&loaded, &mbs_ballast::stages::kinds()).unwrap_or_else(|e| panic!("{e}"));
        let out = std::env::temp_dir().join(format!("mbs-tamping-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let cfg = ChainConfig {
            out: out.clone(),
            from: None,
            only: None,
            resume: false,
            checkpoint_every: 0.25,
            force_model_change: false,
        };
        let mut hooks = ChainHooks {
            frames: None,
            picture: &|_, _, _| Ok(None),
            progress: &mut |_| {},
            plots: &|_, _| Ok(Vec::new()),
        };
        let wall = std::time::Instant::now();
        let report = run_chain(&loaded, &plan, &cfg, &mut hooks).unwrap_or_else(|e| panic!("{e}"));
        eprintln!("the chain ran in {:.1} s", wall.elapsed().as_secs_f64());
        let run = measure(&loaded, &plan, &out, report);
        let _ = std::fs::remove_dir_all(&out);
        run
    })
}

// the state at the end of stage `k`, from its checkpoint
fn end_of(loaded: &LoadedModel, plan: &ChainPlan, out: &Path, k: usize) -> mbs_core::Simulation {
    let st = &plan.stages[k];
    let path = out.join(st.dir_name()).join("checkpoint.mbs");
    let c = mbs_io::checkpoint::read_if_present(&path)
        .unwrap()
        .unwrap_or_else(|| panic!("no checkpoint {}", path.display()));
    mbs_core::Simulation::restore(
        st.model.clone(),
        loaded.options,
        loaded.subsystems().unwrap(),
        c.state,
    )
    .unwrap()
}

// the lowest point of body `name`'s outline now (m, world w)
fn lowest(sim: &mbs_core::Simulation, name: &str) -> f64 {
    let id = sim.model().body_id(name).unwrap();
    let frame = sim.main().kinematics()[id.0].frame;
    let surface = sim.model().bodies[id.0].surface.as_ref().unwrap();
    surface
        .outline
        .vertices()
        .iter()
        .map(|&v| frame.transform_point(v).y)
        .fold(f64::INFINITY, f64::min)
}

// the largest magnitude of the force on either tine in a stage's series (N)
fn series_peak(out: &Path, dir: &str) -> f64 {
    let text = std::fs::read_to_string(out.join(dir).join("series.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let cols: Vec<(usize, usize)> = ["tine_left", "tine_right"]
        .iter()
        .map(|t| (col(&format!("{t}_Fu_N")), col(&format!("{t}_Fw_N"))))
        .collect();
    lines
        .map(|l| {
            let x: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            cols.iter()
                .map(|&(u, w)| x[u].hypot(x[w]))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn measure(loaded: &LoadedModel, plan: &ChainPlan, out: &Path, report: ChainReport) -> Run {
    let mut outside = Vec::new();
    let mut grains = Vec::new();
    let mut tips_down = Vec::new();
    let mut sleeper_bottom = [f64::NAN; 3];
    for (k, st) in plan.stages.iter().enumerate() {
        let sim = end_of(loaded, plan, out, k);
        let h = sim.find::<Ballast>().unwrap();
        let (b, x) = sim.with_coords(h);
        let bx = b.params().interior();
        let (u_lo, u_hi) = (bx.u_lo, bx.u_hi);
        grains.push(b.len());
        for i in 0..b.len() {
            let (u, w) = (x.q[3 * i], x.q[3 * i + 1]);
            if !(u > u_lo && u < u_hi && w > bx.bottom && w < bx.top) {
                outside.push((st.name.clone(), i, u, w));
            }
        }
        match st.name.as_str() {
            "sleeper" => sleeper_bottom[0] = lowest(&sim, "sleeper"),
            "squeeze" => sleeper_bottom[1] = lowest(&sim, "sleeper"),
            "lift" => sleeper_bottom[2] = lowest(&sim, "sleeper"),
            "penetrate" => {
                for t in ["tine_left", "tine_right"] {
                    tips_down.push((t.to_string(), lowest(&sim, t)));
                }
            }
            _ => {}
        }
    }
    let untouched = ["01-fill", "02-sleeper"]
        .iter()
        .map(|d| series_peak(out, d))
        .fold(0.0, f64::max);
    let tines_peak = plan
        .stages
        .iter()
        .filter(|st| st.kind == "tamping")
        .map(|st| (st.name.clone(), series_peak(out, &st.dir_name())))
        .collect();
    Run {
        report,
        outside,
        grains,
        tips_down,
        sleeper_bottom,
        tines_peak,
        untouched,
    }
}

fn stage(name: &str) -> &'static StageSummary {
    run()
        .report
        .stages
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no stage {name}"))
}

fn result(s: &StageSummary, key: &str) -> f64 {
    eprintln!("{} {key} = {}", s.name, s.results[key]);
    s.results[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} in {}", s.results))
}

#[test]
fn the_tines_squeeze_the_ballast_under_the_sleeper_denser() {
    let s = stage("squeeze");
    let (before, after) = (
        result(s, "porosity_under_start"),
        result(s, "porosity_under_end"),
    );
    // a window of 0.26 m by 0.21 m holds about 25 grains of 5 cm: 0.02 is one grain more
    assert!(
        after < before - 0.02,
        "porosity under the sleeper {before} before the squeeze, {after} after"
    );
    // the packed ballast lifts the sleeper a little, as tamping lifts the track
    let [placed, tamped, lifted] = run().sleeper_bottom;
    eprintln!(
        "sleeper's bottom {placed:.4} m when placed, {tamped:.4} m after the squeeze, {lifted:.4} m after the lift"
    );
    assert!(tamped > placed && tamped < placed + 0.05);
}

#[test]
fn no_grain_leaves_the_box_during_the_tamping_cycle() {
    let r = run();
    // a grain that leaves the box over a wall or through it ends outside it: beside the box,
    // on a wall's top, or below the floor
    assert!(
        r.outside.is_empty(),
        "grains out of the box at the end of a stage (stage, grain, u, w): {:?}",
        r.outside
    );
    let count = r.grains[0];
    assert!(count >= 250 && r.grains.iter().all(|&n| n == count));
}

#[test]
fn the_tines_stop_above_the_floor_and_nothing_touches_them_before_they_move() {
    let r = run();
    for (tine, tip) in &r.tips_down {
        eprintln!("{tine}: tip {tip:.4} m above the floor after the penetration");
        // the drive's 0.38 m, to round-off
        assert!((tip - 0.38).abs() < 1e-9, "{tine} tip at {tip} m");
    }
    // 0.15-0.25 m below the sleeper's bottom
    let below = r.sleeper_bottom[0] - 0.38;
    assert!(
        (0.15..=0.25).contains(&below),
        "tip {below} m under the sleeper"
    );
    assert_eq!(r.untouched, 0.0, "a tine was touched before it moved");
}

// The bound: the bed's bearing capacity under the tip, q B = gamma B (D N_q + B N_gamma / 2)
// for a strip B = 6 cm wide at D = 0.2 m below the surface in a bed of unit weight
// gamma = 1800 kg/m^3 * 0.76 * 9.81 m/s^2 = 13.4 kN/m^3, is 13 kN per metre at a friction
// angle of 40 deg and 28 kN at 45 deg, the steepest a packing of angular grains with friction
// 0.5 shows; the vibrating tine's knock on a 3 kg grain at 1 m/s over a 100 Hz contact,
// m v omega, adds 2 kN. 40 kN leaves room for the scatter of a bed of 260 grains; a tine that
// drives into grains it cannot push aside (test1's 20 cm stones) goes far beyond it.
const BOUND: f64 = 40e3;

#[test]
fn the_tine_forces_are_plausible() {
    for name in ["penetrate", "squeeze", "lift"] {
        let s = stage(name);
        assert_eq!(s.results["tool"], "tine_left");
        let peak = result(s, "tool_peak_force_N");
        let at = result(s, "tool_peak_at_s");
        assert!(at >= s.started_at_s && at <= s.ended_at_s);
        assert!(peak > 0.0 && peak < BOUND, "{name}: peak {peak} N");
    }
    // the right tine too, as its stages' series sample it (every 20 steps)
    for (name, peak) in &run().tines_peak {
        eprintln!("{name}: largest force on a tine in the series {peak:.0} N");
        assert!(*peak < BOUND, "{name}: {peak} N on a tine");
    }
    // entering the bed takes at least what it takes to lift the grains above the tip out of
    // its way: more than their weight over the tine's width, 13.4 kN/m^3 * 0.06 m * 0.2 m
    assert!(result(stage("penetrate"), "tool_peak_force_N") > 160.0);
}

#[test]
fn a_tamping_stage_that_would_drive_its_tine_into_the_floor_is_refused_before_anything_runs() {
    let text = r#"version = 1
[model]
name = "a tine driven into the floor"

[[bodies]]
name = "tine"
mass = 20.0
inertia = 0.6
outline = [[-0.03, 0.0], [0.03, 0.0], [0.03, 0.6], [-0.03, 0.6]]
contact = "external"

[[joints]]
name = "holder"
body = "tine"
chain = [
  { tc = "w", value = 1.4 },
  { tt = "w", drive = "plunge" },
]

[[drives]]
name = "plunge"
kind = "smooth_step"
start = 0.0
end = 0.5
to = -1.5

[integrator]
end_time = 1.0

[ballast]
geometry_file = "test1.bst"
seed = 1

[ballast.box]
width = 1.0
height = 2.0
wall_thickness = 0.2

[ballast.infill]
count = 10
width = 0.95

[ballast.contact.particle]
frequency = 100.0
damping_ratio = 0.3
friction = 0.5

[[stages]]
name = "fill"
kind = "fill"

[[stages]]
name = "plunge"
kind = "tamping"
tool = "tine"
drives = ["plunge"]
duration = 0.6
"#;
    let path = library().join("tine-into-the-floor.toml");
    let loaded = mbs_models::load_str(text, &path, &options()).unwrap_or_else(|e| panic!("{e}"));
    let Err(e) = compile_chain(&loaded, &mbs_ballast::stages::kinds()) else {
        panic!("a tine driven 0.1 m into the floor compiled");
    };
    let message = e.to_string();
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with("drives = [\"plunge\"]"))
        .unwrap();
    for part in [
        format!("tine-into-the-floor.toml:{line}:"),
        "stages[1]".to_string(),
        "\"tine\"".to_string(),
        "enters the box floor".to_string(),
    ] {
        assert!(message.contains(&part), "`{part}` not in: {message}");
    }
}
