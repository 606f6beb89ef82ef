//! Chains of stages on a medium, each claim run long enough for its stage to act: the
//! vibrocompaction's shrinkage and porosity against the peak acceleration, the ramped start,
//! and an interrupted chain resuming to the bits of an uninterrupted one.

mod chains;
use chains::{config, run_with};
use mbs_models::LoadedModel;
use mbs_stages::chain::{ChainConfig, ChainReport, StageSummary};
use mbs_stages::compile_chain;
use std::path::{Path, PathBuf};

// the box of 100 test1 pentagons, filled, then `stages`
fn model(stages: &str) -> String {
    chains::box_model("chain", &format!("{FILL}{stages}"))
}

const FILL: &str = "[[stages]]\nname = \"fill\"\nkind = \"fill\"\n";

fn load(text: &str) -> LoadedModel {
    chains::try_load(text, "chain.toml").unwrap()
}

fn out(name: &str) -> PathBuf {
    chains::out_dir("stages", name)
}

fn run(loaded: &LoadedModel, cfg: &ChainConfig) -> ChainReport {
    run_with(loaded, cfg, &mut |_| {})
}

fn result(s: &StageSummary, key: &str) -> f64 {
    s.results[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} in {}", s.results))
}

// vertical vibration of the filled medium at 25 Hz with amplitude `a` for 2 s
fn vibration(direction: &str, a: f64) -> String {
    format!(
        r#"[[stages]]
name = "vibrate"
kind = "vibrocompaction"
direction = "{direction}"
amplitude = {a}
frequency = 25.0
ramp_cycles = 5
duration = 2.0
"#
    )
}

// amplitude of a 25 Hz vibration of peak acceleration gamma g
fn amplitude(gamma: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * 25.0;
    gamma * 9.81 / (w * w)
}

// The two vibrations of the same fill, below and above 1 g: the stronger one lifts the grains
// off each other every cycle and compacts the medium; the gentle one keeps them in contact and
// leaves the level to the settling a fresh fill does anyway (a few tenths of a percent, which
// depends on the packing: under 0.2 % in one, 0.4 % in another), about a tenth (0.0040 against 0.0384).
#[test]
fn a_vertical_vibration_compacts_the_medium_far_more_at_gamma_2_5_than_at_gamma_0_3() {
    let stage_at = |gamma: f64, name: &str| {
        let r = run(
            &load(&model(&vibration("vertical", amplitude(gamma)))),
            &config(&out(name)),
        );
        let v = r.stages[1].clone();
        assert!((result(&v, "peak_acceleration_vertical_g") - gamma).abs() < 1e-9);
        v
    };
    let strong = stage_at(2.5, "strong");
    let xi = result(&strong, "shrinkage");
    assert!(xi > 1e-2, "shrinkage {xi} at gamma 2.5");
    let (p0, p1) = (
        result(&strong, "porosity_start"),
        result(&strong, "porosity_end"),
    );
    assert!(p1 < p0 - 0.005, "porosity {p0} -> {p1}");
    let gentle = result(&stage_at(0.3, "gentle"), "shrinkage");
    assert!(
        gentle.abs() < 0.2 * xi,
        "shrinkage {gentle} at gamma 0.3, {xi} at 2.5"
    );
}

// Horizontally the walls compact the medium by their displacement more than by their
// acceleration: 1 mm at 25 Hz (2.5 g) moves the level by 0.01 %, 2.4 mm at 15 Hz (2.2 g)
// by 1.8 % (docs/stages.md).
#[test]
fn a_horizontal_vibration_in_the_box_compacts_too() {
    let dir = out("horizontal");
    let stage = vibration("horizontal", 0.0024).replace("frequency = 25.0", "frequency = 15.0");
    let r = run(&load(&model(&stage)), &config(&dir));
    let v = &r.stages[1];
    assert!(result(v, "shrinkage") > 2e-3, "{}", v.results);
    assert!(result(v, "porosity_end") < result(v, "porosity_start"));
}

// the box's vertical speed right after a vibration starts, and the stage's reported jump
fn start_of_vibration(ramp_cycles: f64) -> (f64, f64) {
    let text = model(&format!(
        r#"[[stages]]
name = "vibrate"
kind = "vibrocompaction"
direction = "vertical"
amplitude = 0.001
frequency = 25.0
ramp_cycles = {ramp_cycles}
duration = 0.2
"#
    ));
    let loaded = load(&text);
    let dir = out(&format!("jump-{ramp_cycles}"));
    let report = run(&loaded, &config(&dir));
    // the box's drive from the stage's start: its rate there is the box's speed just after
    let model = loaded.model.clone();
    let d = model
        .drive_id("box.vibrate.w")
        .expect("the stage's box drive");
    let rate = model.drives[d.0].drive.eval(0.0).rate;
    (rate, result(&report.stages[1], "velocity_jump_m_s"))
}

#[test]
fn an_unramped_vibration_starts_with_the_velocity_jump_a_omega_and_a_ramped_one_without() {
    let a_omega = 0.001 * 2.0 * std::f64::consts::PI * 25.0;
    let (rate, jump) = start_of_vibration(0.0);
    assert!((rate - a_omega).abs() < 1e-12 && (jump - a_omega).abs() < 1e-12);
    let (rate, jump) = start_of_vibration(2.0);
    assert_eq!(rate, 0.0);
    assert_eq!(jump, 0.0);
}

// fill, vibrate, settle, then a plain run: the chain every resume test cuts
fn long_chain() -> String {
    model(&format!(
        "{}\n{}",
        vibration("combined", 0.001).replace("duration = 2.0", "duration = 0.6"),
        r#"[[stages]]
name = "settle"
kind = "run"
duration = 0.4
"#
    ))
}

#[test]
fn a_chain_resumed_at_a_stage_boundary_ends_in_the_bits_of_an_uninterrupted_one() {
    let loaded = load(&long_chain());
    let whole = out("whole");
    let a = run(&loaded, &config(&whole));
    // the first two stages, then the rest from the second's checkpoint
    let cut = out("cut");
    let mut c = config(&cut);
    c.only = Some("fill".into());
    run(&loaded, &c);
    c.only = Some("vibrate".into());
    run(&loaded, &c);
    c.only = None;
    c.resume = true;
    let b = run(&loaded, &c);
    assert_eq!(b.skipped, ["fill", "vibrate"]);
    assert_eq!(b.stages.len(), 1);
    assert_eq!(a.stages[2].motion_hash, b.stages[0].motion_hash);
}

#[test]
fn a_chain_interrupted_inside_a_stage_resumes_from_its_checkpoint_to_the_same_bits() {
    let loaded = load(&long_chain());
    let whole = out("whole-inside");
    // while the uninterrupted chain runs, keep a copy of the vibration's checkpoint as it
    // was some way into the stage: the state a killed run would have left
    let kept = out("kept");
    std::fs::create_dir_all(&kept).unwrap();
    let mut copied = false;
    let a = run_with(&loaded, &config(&whole), &mut |p| {
        if p.index == 1 && !copied && p.t > p.start + 0.4 {
            let d = whole.join("02-vibrate");
            for f in ["checkpoint.mbs", "series.csv"] {
                std::fs::copy(d.join(f), kept.join(f)).unwrap();
            }
            copied = true;
        }
    });
    assert!(copied);
    let cut = out("cut-inside");
    let fill = cut.join("01-fill");
    std::fs::create_dir_all(&fill).unwrap();
    for f in ["checkpoint.mbs", "summary.json"] {
        std::fs::copy(whole.join("01-fill").join(f), fill.join(f)).unwrap();
    }
    let vib = cut.join("02-vibrate");
    std::fs::create_dir_all(&vib).unwrap();
    for f in ["checkpoint.mbs", "series.csv"] {
        std::fs::copy(kept.join(f), vib.join(f)).unwrap();
    }
    let mut c = config(&cut);
    c.resume = true;
    let b = run(&loaded, &c);
    assert!(b.stages[0].resumed, "the vibration resumed inside itself");
    assert_eq!(a.stages[1].motion_hash, b.stages[0].motion_hash);
    assert_eq!(a.stages[2].motion_hash, b.stages[1].motion_hash);
    // the resumed series is the uninterrupted one
    let series = |d: &Path| std::fs::read_to_string(d.join("02-vibrate/series.csv")).unwrap();
    let (sa, sb) = (series(&whole), series(&cut));
    for (k, (la, lb)) in sa.lines().zip(sb.lines()).enumerate() {
        assert_eq!(la, lb, "row {k} of the vibration's series");
    }
    assert_eq!(sa.lines().count(), sb.lines().count());
}

#[test]
fn outside_its_chain_a_model_with_stages_holds_their_box_vibrations() {
    let loaded = load(&model(&vibration("vertical", 0.001)));
    let plan = compile_chain(&loaded, &mbs_ballast::stages::kinds()).unwrap();
    let mut sim = loaded.simulation().unwrap();
    mbs_stages::chain::initial_schedule(&mut sim, &plan).unwrap();
    sim.run_until(0.1, &mut ()).unwrap();
    let b = sim.find::<mbs_ballast::Ballast>().unwrap();
    let frame = mbs_ballast::metrics::box_frame(&sim, b);
    assert_eq!(frame.offset, mbs_core::Vec2::zeros());
    assert_eq!(frame.velocity, mbs_core::Vec2::zeros());
}

#[test]
fn a_stage_with_record_writes_a_frame_every_n_steps_and_its_last_state() {
    let text = chains::box_model(
        "recorded",
        r#"
[[stages]]
name = "fill"
kind = "fill"
duration = 0.2
record = { every = 100, contacts = true }
"#,
    );
    let loaded = load(&text);
    let out = out("recorded");
    let report = run(&loaded, &chains::config(&out));
    let steps = report.stages[0].steps;
    let path = out.join("01-fill/record.xva");
    assert!(report.stages[0].files.contains(&path));
    let mut r = mbs_io::record::RecordReader::open(&path).unwrap();
    // the start, every 100th step, and the end unless it is one of them
    let expected = 1 + steps / 100 + u64::from(!steps.is_multiple_of(100));
    assert_eq!(r.len() as u64, expected);
    let last = r.frame(r.len() - 1).unwrap();
    assert_eq!(last.t, report.stages[0].ended_at_s);
    assert_eq!(last.stage, "fill");
    assert!(r.frame(1).unwrap().step.is_multiple_of(100));
}

#[test]
fn a_bad_record_key_is_refused_naming_it() {
    let text = chains::box_model(
        "bad record",
        "[[stages]]\nname = \"fill\"\nkind = \"fill\"\nrecord = { every = 10, interval = 0.1 }\n",
    );
    let e = mbs_stages::compile_chain(&load(&text), &mbs_ballast::stages::kinds())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("record") && e.contains("not both"), "{e}");
}
