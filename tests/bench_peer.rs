//! `ballast bench` on honest scenes: the shifted lattice buckles into a pile, `--until-rest`
//! times the fill to its rest criterion, and `--peer lammps` runs LAMMPS on the same grains in
//! the same run (installed by `bench/peers/lammps/install.sh` when it is missing).

mod common;
use common::*;
use std::path::Path;
use std::process::Command;

// the figures of one bench run of `scenes` (from its --json file), and its printed tables
fn bench(dir: &str, scenes: &[&str], extra: &[&str]) -> (String, serde_json::Value) {
    let json = scratch(dir).join("bench.json");
    let json_arg = arg(&json);
    let mut args = vec!["--threads", "1", "bench"];
    args.extend_from_slice(scenes);
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--json", &json_arg]);
    let out = ok(&args);
    let v = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    (out, v)
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

// 300 disks of 1.2-1.8 cm, 30 a row, ten rows: landed by 0.4 s
const SCENE: &str = "pile-disks-300-row30";
const MEAN_DIAMETER: f64 = 0.015;

#[test]
fn the_shifted_disk_lattice_buckles_into_a_pile_where_the_aligned_one_stands_in_columns() {
    let aligned = format!("{SCENE}-aligned");
    let (out, v) = bench("bench-shifted", &[&aligned, SCENE], &["--time", "0.6"]);
    assert!(
        out.contains("end Z") && out.contains("end packing"),
        "{out}"
    );
    let (a, s) = (&v[0]["end"], &v[1]["end"]);
    // aligned disks carry only vertical forces: each touches the one below and above
    assert!(f(&a["coordination"]) < 2.2, "aligned {a}");
    // shifted ones fall over into a pile of about three neighbours each, and pack closer
    assert!(f(&s["coordination"]) > 2.6, "shifted {s}");
    assert!(
        f(&s["packing_fraction"]) > f(&a["packing_fraction"]) + 0.03,
        "aligned {a}, shifted {s}"
    );
    assert!(f(&s["contacts_per_particle"]) > f(&a["contacts_per_particle"]) + 0.3);
}

fn lammps_installed() -> bool {
    if Command::new("lmp").arg("-h").output().is_ok() {
        return true;
    }
    let script = root().join("bench/peers/lammps/install.sh");
    let o = Command::new("bash")
        .arg(&script)
        .output()
        .expect("bash runs");
    assert!(
        o.status.success(),
        "{} failed: {}",
        script.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    true
}

#[test]
fn lammps_on_the_same_grains_to_the_same_rest_time_gives_the_same_pile() {
    assert!(lammps_installed());
    let peers = scratch("bench-peer-dir");
    let (out, v) = bench(
        "bench-peer",
        &[SCENE],
        &[
            "--until-rest",
            "--time",
            "3",
            "--peer",
            "lammps",
            "--peer-dir",
            &arg(&peers),
        ],
    );
    // Ballast's fill came to rest, and the peer ran to that time at the same step
    let ours = &v[0];
    let at_rest = f(&ours["end"]["at_rest"]);
    assert!((0.3..3.0).contains(&at_rest), "at rest at {at_rest} s");
    let cmp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(peers.join("comparison.json")).unwrap())
            .unwrap();
    let peer = &cmp[0];
    assert_eq!(peer["scene"], SCENE);
    assert_eq!(peer["steps"], ours["steps"]);
    assert_eq!(f(&peer["step"]), f(&ours["step"]));
    assert!(f(&peer["model_seconds_per_second"]) > 0.0);
    // both speeds and their ratio are printed, with both piles
    for word in ["ballast/peer", "ballast ", "lammps "] {
        assert!(out.contains(word), "{word:?} in {out}");
    }
    // the deck holds the scene's grains
    let deck = peers.join(SCENE);
    let data = std::fs::read_to_string(deck.join("data.lammps")).unwrap();
    assert!(data.contains("\n300 atoms\n"), "{data}");
    assert!(Path::new(&deck.join("log.lammps")).is_file());
    // the two piles agree as far as their contact laws agree: the same height within half a
    // grain, the same packing within 0.03, about three neighbours per grain in both
    let (a, b) = (&ours["end"], &peer["end"]);
    assert!(
        (f(&a["top_level"]) - f(&b["top_level"])).abs() < 0.5 * MEAN_DIAMETER,
        "ballast {a}, lammps {b}"
    );
    assert!(
        (f(&a["packing_fraction"]) - f(&b["packing_fraction"])).abs() < 0.03,
        "ballast {a}, lammps {b}"
    );
    for end in [a, b] {
        assert!(f(&end["coordination"]) > 2.6, "{end}");
    }
    // LAMMPS's own contact count says what Ballast's measure of its positions says
    let z = f(&peer["peer_coordination"]);
    assert!((z - f(&b["coordination"])).abs() < 0.1, "{z} and {b}");
}

#[test]
fn the_peer_refuses_polygon_scenes_before_running_them() {
    assert!(lammps_installed());
    let o = ballast(&[
        "bench",
        "pile-pentagons-300-row30",
        "--time",
        "0.001",
        "--peer",
        "lammps",
        "--peer-dir",
        &arg(&scratch("bench-peer-pentagons")),
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("pile-pentagons-300-row30 has polygon grains"),
        "{e}"
    );
}

// The sticking spring's limit binds under velocity Verlet (0.825 against the normal spring's
// 0.961 at beta 0.4), so a softer one lengthens its step, up to the normal limit (0.961 /
// 0.825 = 1.165); under symplectic Euler both springs have the oscillator's limit and the
// normal one binds already, so the step stays.
#[test]
fn a_softer_tangential_spring_lengthens_velocity_verlets_step_and_reaches_the_peers_deck() {
    assert!(lammps_installed());
    let step_of = |dir: &str, extra: &[&str]| {
        let mut args = vec!["--time", "0.005"];
        args.extend_from_slice(extra);
        f(&bench(dir, &[SCENE], &args).1[0]["step"])
    };
    let vv = ["--integrator", "velocity-verlet"];
    let ratio = ["--tangential-ratio", "0.2857"];
    let (vv1, vv27) = (
        step_of("bench-ratio-vv-1", &vv),
        step_of("bench-ratio-vv-27", &[vv, ratio].concat()),
    );
    assert!(
        (vv27 / vv1 - 1.165).abs() < 0.01,
        "velocity Verlet: steps {vv1} and {vv27}"
    );
    let peers = scratch("bench-ratio-peer");
    let se1 = step_of("bench-ratio-1", &[]);
    let se27 = step_of(
        "bench-ratio-27",
        &[
            &ratio[..],
            &["--peer", "lammps", "--peer-dir", &arg(&peers)],
        ]
        .concat(),
    );
    assert_eq!(se1, se27, "symplectic Euler: steps {se1} and {se27}");
    // LAMMPS gets K_t = 0.2857 K_n
    let deck = std::fs::read_to_string(peers.join(SCENE).join("in.lammps")).unwrap();
    let words: Vec<&str> = deck
        .lines()
        .find(|l| l.starts_with("pair_style gran/hooke/history"))
        .unwrap()
        .split_whitespace()
        .collect();
    let (kn, kt): (f64, f64) = (words[2].parse().unwrap(), words[3].parse().unwrap());
    assert!((kt / kn - 0.2857).abs() < 1e-12, "{deck}");
}

#[test]
fn find_step_reports_the_largest_step_that_still_comes_to_rest_with_the_same_pile() {
    let json = scratch("bench-find-step").join("search.json");
    let out = ok(&[
        "bench",
        "pile-disks-60-row20",
        "--find-step",
        "--time",
        "2",
        "--json",
        &arg(&json),
    ]);
    assert!(out.contains("largest passing"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let s = &v[0];
    let auto = f(&s["reference"]["step"]);
    let largest = f(&s["largest_passing"]);
    assert!(largest >= auto, "{largest} < {auto}");
    let trials = s["trials"].as_array().unwrap();
    assert!(!trials.is_empty());
    // every step that passed came to rest, and the largest is one of them
    for t in trials {
        if t["failed"].is_null() {
            assert!(t["run"]["end"]["at_rest"].is_number(), "{t}");
        }
    }
    assert!(
        largest == auto
            || trials
                .iter()
                .any(|t| t["failed"].is_null() && f(&t["run"]["step"]) == largest)
    );
}

#[test]
fn find_step_searches_a_library_fill_through_its_own_fill_runs() {
    let dir = scratch("bench-find-step-model");
    let json = dir.join("search.json");
    let out = ok(&[
        "bench",
        &arg(&library("box-test1.toml")),
        "--find-step",
        "--time",
        "6",
        "--search-dir",
        &arg(&dir.join("fills")),
        "--json",
        &arg(&json),
    ]);
    assert!(out.contains("box-test1.toml: automatic step"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let s = &v[0];
    let auto = f(&s["reference"]["step"]);
    // box-test1 runs velocity Verlet at half its stable step: the step it allows lies
    // between the automatic one and four times it
    let largest = f(&s["largest_passing"]);
    assert!(
        largest > auto && largest < 4.0 * auto,
        "{largest} against {auto}"
    );
    // each fill of the search has its folder, the automatic one included
    assert!(dir.join("fills/box-test1/automatic/summary.json").is_file());
    let failing = s["trials"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|t| !t["failed"].is_null())
        .count();
    assert!(failing >= 1, "the search found a failing step: {s}");
}
