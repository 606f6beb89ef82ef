//! Every model in `models/library` runs with the command its header names, to the figures
//! the header states.
//!
//! A library model's header (the comment lines before its first key) says what the model
//! shows, the command that runs it and what that command's summary holds at the end. Each
//! test here reads one header, runs every command it names from the built binary as a user
//! would from the repository's root (the README's first command built the binary; the test
//! runs it directly), with each `out/...` path moved into a scratch folder, and compares the
//! header's figures with the summaries. Header and test cannot drift: the figures are read
//! from the header.
//!
//! The header's format:
//! * a command is an indented comment line `#   cargo run --release -- ARGS`; one that needs a
//!   plugin builds its package first, `#   cargo build --release -p PACKAGE && cargo run
//!   --release -- ARGS` (on one line; the test builds the package in its own profile next to
//!   the binary, where the plugin search looks, as `cargo build --release` does next to
//!   `target/release/ballast`). The commands that name the model file run, in order, and so
//!   do a sweep file's commands on the sweep's folder (`sweep run-one`, `sweep gather`); one on
//!   their results (`play` of a recording) is left to that command's tests, and the test
//!   checks that the results it reads were written;
//! * a block of figures follows a comment line that names a summary `out/.../summary.json`
//!   and ends with `:`: its indented lines `#   KEY VALUE UNIT ...` give a key of that JSON
//!   file (a path such as `report.structure.porosity`, array elements by their index) and
//!   the value the summary holds; the block ends at the first line of another form. Every
//!   block states the end time (a key `time`, `report.time` or `ended_at_s`).
//!
//! A figure is the summary's value rounded to the digits the header writes: it must lie
//! within half a unit of its last digit (`0.191` admits 0.1905 to 0.1915, 0.26 % of it; three
//! significant digits admit at most 0.5 %, an integer such as a count of particles admits
//! nothing else).

mod common;
use common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// The prefix of a command that runs the binary.
const RUN: &str = "cargo run --release -- ";
/// The prefix of a command that builds a package first.
const BUILD: &str = "cargo build --release -p ";

/// The indentation of a line that goes on with the remark of the figure above it (a figure's
/// own line is indented by three spaces).
const CONTINUED: &str = "          ";

/// One command of a header.
#[derive(Debug)]
enum Step {
    /// `cargo build --release -p PACKAGE`.
    Build(String),
    /// `cargo run --release -- ARGS`.
    Run(Vec<String>),
}

/// A figure of a header: a key of a summary and the value written.
#[derive(Debug)]
struct Figure {
    key: String,
    written: String,
    line: usize,
}

/// What a header names: its commands, in order, and its blocks of figures by summary file.
#[derive(Debug, Default)]
struct Header {
    steps: Vec<Step>,
    blocks: Vec<(String, Vec<Figure>)>,
}

// the comment lines before a model file's first key, with their line numbers
fn header_lines(text: &str) -> Vec<(usize, &str)> {
    text.lines()
        .enumerate()
        .take_while(|(_, l)| l.starts_with('#') || l.trim().is_empty())
        .filter(|(_, l)| l.starts_with('#'))
        .map(|(i, l)| (i + 1, l.trim_start_matches('#')))
        .collect()
}

// a figure line: `   KEY VALUE ...` with a key path and a number
fn figure(line: usize, text: &str) -> Option<Figure> {
    if !text.starts_with("   ") {
        return None;
    }
    let mut words = text.split_whitespace();
    let (key, written) = (words.next()?, words.next()?);
    let is_key = key
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.');
    (is_key && written.parse::<f64>().is_ok()).then(|| Figure {
        key: key.into(),
        written: written.into(),
        line,
    })
}

// one command line (after `#` and its indentation)
fn steps(file: &str, line: usize, command: &str) -> Vec<Step> {
    command
        .split(" && ")
        .map(|part| {
            if let Some(package) = part.strip_prefix(BUILD) {
                Step::Build(package.trim().into())
            } else if let Some(args) = part.strip_prefix(RUN) {
                Step::Run(args.split_whitespace().map(String::from).collect())
            } else {
                panic!("{file}:{line}: a command of a form the test cannot run: {part}")
            }
        })
        .collect()
}

// the commands and figures of the header of library model `file`
fn header(file: &str) -> Header {
    let text = std::fs::read_to_string(library(file)).unwrap();
    let mut h = Header::default();
    let mut block: Option<(String, Vec<Figure>)> = None;
    for (line, l) in header_lines(&text) {
        if let Some((_, figures)) = &mut block {
            match figure(line, l) {
                Some(f) => {
                    figures.push(f);
                    continue;
                }
                // blank comment lines may stand between the summary's line and its figures
                None if figures.is_empty() && l.trim().is_empty() => continue,
                // a figure's remark may go on in a line indented under it
                None if !figures.is_empty() && l.starts_with(CONTINUED) => continue,
                None => h.blocks.extend(block.take()),
            }
        }
        // a figure outside a block would be checked against nothing (the tamping header's
        // figures were, while its summary's line did not end with `:`)
        if let Some(f) = figure(line, l).filter(|_| !l.starts_with(CONTINUED)) {
            panic!(
                "{file}:{line}: the figure {} is not in a block: the line naming its summary \
                 must end with `:`",
                f.key
            );
        }
        let trimmed = l.trim();
        if trimmed.starts_with("cargo ") {
            h.steps.extend(steps(file, line, trimmed));
        } else if trimmed.ends_with(':')
            && let Some(path) = trimmed
                .split_whitespace()
                .find(|w| w.starts_with("out/") && w.ends_with("summary.json"))
        {
            block = Some((path.into(), Vec::new()));
        }
    }
    h.blocks.extend(block);
    h
}

// an argument with its `out/` moved into `scratch`
fn moved(arg: &str, scratch: &Path) -> String {
    match arg.starts_with("out/") {
        true => common::arg(&scratch.join(arg)),
        false => arg.to_string(),
    }
}

// runs every command of the header of `file` in a scratch folder; returns the folder that
// stands for the repository's root in the `out/` paths
fn run_commands(file: &str) -> PathBuf {
    let h = header(file);
    assert!(
        h.steps.iter().any(|s| matches!(s, Step::Run(_))),
        "{file}: its header names no `{RUN}...` command"
    );
    let dir = scratch(&format!("header-{}", file.trim_end_matches(".toml")));
    let model = format!("models/library/{file}");
    for step in &h.steps {
        match step {
            Step::Build(package) => {
                build_package(package);
            }
            // a command on the model's results (`play` of its recording) is left to that
            // command's tests: the results it reads must be there; a sweep's commands on its
            // folder (`sweep run-one`, `sweep gather`) are the sweep's run and run
            Step::Run(args) if !args.contains(&model) && args[0] != "sweep" => {
                let inputs = args
                    .iter()
                    .enumerate()
                    .filter(|(i, a)| a.starts_with("out/") && (*i == 0 || args[i - 1] != "--out"));
                for (_, input) in inputs {
                    assert!(
                        dir.join(input).exists(),
                        "{file}: `ballast {}` reads {input}, which the model's commands did not write",
                        args.join(" ")
                    );
                }
            }
            Step::Run(args) => {
                let args: Vec<String> = args.iter().map(|a| moved(a, &dir)).collect();
                let o = std::process::Command::new(env!("CARGO_BIN_EXE_ballast"))
                    .current_dir(root())
                    .args(&args)
                    .output()
                    .expect("the ballast binary runs");
                assert!(
                    o.status.success(),
                    "{file}: `ballast {}` failed ({:?}):\n{}",
                    args.join(" "),
                    o.status.code(),
                    stderr(&o)
                );
            }
        }
    }
    dir
}

// the commands of `file`'s header run once per test process, shared by the tests that read
// their results
fn ran(file: &'static str) -> PathBuf {
    static RUNS: Mutex<BTreeMap<&str, Arc<OnceLock<PathBuf>>>> = Mutex::new(BTreeMap::new());
    let cell = RUNS.lock().unwrap().entry(file).or_default().clone();
    cell.get_or_init(|| run_commands(file)).clone()
}

// the value at a dotted key path of a JSON document
fn at<'a>(doc: &'a serde_json::Value, key: &str) -> Option<&'a serde_json::Value> {
    key.split('.').try_fold(doc, |v, k| match v {
        serde_json::Value::Array(a) => a.get(k.parse::<usize>().ok()?),
        other => other.get(k),
    })
}

// half a unit of the last digit of a number as written (`0.191`: 5e-4; `-7.36e-5`: 5e-8)
fn half_unit(written: &str) -> f64 {
    let (mantissa, exponent) = match written.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap()),
        None => (written, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    0.5 * 10f64.powi(exponent - decimals)
}

// the summaries of the header of `file`, after its commands ran, hold its figures
fn runs_as_its_header_says(file: &'static str) {
    let h = header(file);
    assert!(!h.blocks.is_empty(), "{file}: its header states no figures");
    let dir = ran(file);
    let mut wrong = Vec::new();
    for (summary, figures) in &h.blocks {
        assert!(
            figures.iter().any(|f| {
                let last = f.key.rsplit('.').next().unwrap();
                last == "time" || last == "ended_at_s"
            }),
            "{file}: the figures of {summary} do not state the end time"
        );
        let path = dir.join(summary);
        let doc: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{file}: {summary}: {e}")),
        )
        .unwrap();
        for f in figures {
            let written: f64 = f.written.parse().unwrap();
            let got = at(&doc, &f.key).and_then(|v| v.as_f64());
            match got {
                Some(x) if (x - written).abs() <= half_unit(&f.written) * (1.0 + 1e-9) => {}
                _ => wrong.push(format!(
                    "{file}:{}: {summary}: {} is {:?}, the header says {}",
                    f.line,
                    f.key,
                    at(&doc, &f.key),
                    f.written
                )),
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The tests, one per library model, and the list of the models they cover.
macro_rules! header_tests {
    ($($test:ident: $file:literal,)*) => {
        /// The library models that have a test here.
        const MODELS: &[&str] = &[$($file),*];
        $(
            #[test]
            fn $test() {
                runs_as_its_header_says($file);
            }
        )*
    };
}

header_tests! {
    pendulum_runs_to_the_figures_its_header_states: "pendulum.toml",
    double_pendulum_runs_to_the_figures_its_header_states: "double-pendulum.toml",
    planar_arm_runs_to_the_figures_its_header_states: "planar-arm.toml",
    sleeper_on_springs_runs_to_the_figures_its_header_states: "sleeper-on-springs.toml",
    tamping_tool_runs_to_the_figures_its_header_states: "tamping-tool.toml",
    hysteretic_plugin_builds_and_runs_to_the_figures_its_header_states: "hysteretic-plugin.toml",
    box_test1_fills_to_the_figures_its_header_states: "box-test1.toml",
    base_test1_fills_to_the_figures_its_header_states: "base-test1.toml",
    base_wall_test1_fills_to_the_figures_its_header_states: "base-wall-test1.toml",
    box_from_blt_fills_to_the_figures_its_header_states: "box-from-blt.toml",
    track_bed_container_fills_to_the_figures_its_header_states: "track-bed-container.toml",
    stratification_test2_fills_and_pours_to_the_figures_its_header_states: "stratification-test2.toml",
    tamping_in_box_runs_its_chain_to_the_figures_its_header_states: "tamping-in-box.toml",
    box_test1_stages_runs_its_chain_to_the_figures_its_header_states: "box-test1-stages.toml",
    box_test1_sweep_plans_and_runs_its_first_job_to_the_figures_its_header_states: "box-test1.sweep.toml",
}

#[test]
fn every_library_model_has_a_header_test() {
    let mut files: Vec<String> = std::fs::read_dir(root().join("models/library"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    files.sort();
    let mut covered: Vec<String> = MODELS.iter().map(|s| s.to_string()).collect();
    covered.sort();
    assert_eq!(files, covered);
}

#[test]
fn a_figure_admits_half_a_unit_of_its_last_digit() {
    assert_eq!(half_unit("100"), 0.5);
    assert!((half_unit("0.191") - 5e-4).abs() < 1e-18);
    assert!((half_unit("-7.36e-5") - 5e-8).abs() < 1e-22);
    assert!((half_unit("1.5E3") - 50.0).abs() < 1e-12);
}

// a stage's summary in the chain's directory
fn stage_summary(dir: &Path, stage: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(stage).join("summary.json")).unwrap())
        .unwrap()
}

#[test]
fn the_box_test1_chain_runs_to_its_end_with_the_figures_of_a_ballast_bed() {
    // the README's first command, run once with its header's test
    let dir = ran("box-test1-stages.toml").join("out/box-test1-stages");
    let r = |stage: &str, key: &str| -> f64 {
        let s = stage_summary(&dir, stage);
        s["results"][key]
            .as_f64()
            .unwrap_or_else(|| panic!("{stage}: {key} in {}", s["results"]))
    };
    // The figures of one packing of 100 coarse grains scatter widely from packing to packing:
    // over the seeds 1 to 6 (docs/stages.md, "Over seeds") the lowest eigenfrequency is
    // 12.9 to 40.0 Hz, the vertical stiffness 1.0e6 to 8.5e6 N/m and the peak lateral
    // resistance 1.2 to 12.5 kN. The claims below hold for every one of them but the first
    // two, which hold for 5 of the 6 and are this packing's: the fill comes to rest (seed 6
    // still rattles at 6 s), and its eigenfrequencies lie between the 25 Hz vibration and the
    // 400 Hz contacts, as the manual asks (seed 3's lowest is 12.9 Hz)
    assert_eq!(stage_summary(&dir, "01-fill")["results"]["at_rest"], true);
    let modes = &stage_summary(&dir, "02-modes")["results"];
    assert_eq!(
        modes["resonance"]["holds"], true,
        "{}",
        modes["resonance"]["verdict"]
    );
    assert_eq!(modes["analysis"]["modes"].as_array().unwrap().len(), 20);
    assert!(dir.join("02-modes/frequencies.csv").exists());
    // the vertical vibration compacts the loose fill (by 3 to 6 % over the seeds); the
    // combined one, which starts dense, keeps it compacted: its level moves by less than 2 %
    // (-0.8 to +3.3 %) and the porosity stays below the fill's
    assert!(r("03-vertical", "shrinkage") > 0.01);
    assert!(r("03-vertical", "porosity_end") < r("03-vertical", "porosity_start"));
    assert!(r("04-combined", "shrinkage") > -0.02);
    assert!(r("04-combined", "porosity_end") < r("03-vertical", "porosity_start"));
    for v in ["03-vertical", "04-combined"] {
        assert!(
            (r(v, "peak_acceleration_vertical_g") - 2.515).abs() < 1e-3,
            "{v}"
        );
    }
    // the sleeper is carried at rest
    assert!(
        stage_summary(&dir, "06-sleeper")["stopped"]
            .as_str()
            .unwrap()
            .contains("at rest")
    );
    // the bed's vertical stiffness per metre of sleeper is of the order of a real bed's
    // (5e7 N/m per metre), softer by the coarse test1 grains
    let k = r("07-press", "secant_stiffness_N_m");
    assert!((1e6..1e8).contains(&k), "vertical stiffness {k} N/m");
    // the pressed sleeper meets a lateral resistance of the order of its base friction: the
    // 26 cm sleeper rests on one or two grains of up to 20 cm, which roll under it or are
    // pushed along, so the resistance is 0.15 to 1.5 times mu (W + F_v) over the seeds
    let (w, fv, mu) = (115.0 * 9.81, 20_000.0, 0.4);
    let peak = r("09-push", "peak_resistance_N");
    assert!(
        peak > 0.1 * mu * (w + fv) && peak < 3.0 * mu * (w + fv),
        "peak {peak} N"
    );
    assert!(dir.join("09-push/force-displacement.csv").exists());
    assert!(
        stage_summary(&dir, "08-hold")["stopped"]
            .as_str()
            .unwrap()
            .contains("at rest")
    );
}
