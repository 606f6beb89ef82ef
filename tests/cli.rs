//! The command end to end: every subcommand on library models, outputs, exit codes.

mod common;
use common::*;

#[test]
fn help_lists_every_command() {
    let out = ok(&["--help"]);
    for c in [
        "check",
        "run",
        "fill",
        "stages",
        "modes",
        "play",
        "export-frames",
        "view",
        "geometry",
        "export",
        "bench",
    ] {
        assert!(out.contains(c), "--help lacks {c}:\n{out}");
    }
    assert!(ok(&["fill", "--help"]).contains("--resume"));
    for (command, option) in [
        ("fill", "--plots"),
        ("run", "--plots"),
        ("stages", "--colour"),
    ] {
        assert!(
            ok(&[command, "--help"]).contains(option),
            "{command} lacks {option}"
        );
    }
}

#[test]
fn check_summarizes_library_models() {
    let out = ok(&["check", &arg(&library("double-pendulum.toml"))]);
    // the two bodies, each on its own joint, and their two rotational dofs
    for line in [
        "model \"double pendulum\"",
        "bodies (2):",
        "degrees of freedom (2):",
        "theta1",
        "Rotation in joint \"shoulder\"",
    ] {
        assert!(out.contains(line), "check lacks {line:?}:\n{out}");
    }
    let out = ok(&["check", &arg(&library("box-test1.toml"))]);
    // the box's three bodies, the section's summary with the manual's example 1
    for line in [
        "box.left",
        "box.right",
        "box.bottom",
        "[ballast] section",
        "infill       Rectangle: 100 particles",
        "integrator: velocity-verlet",
        "step automatic (safety 0.5;",
        "explicit stable step 3.207e-4 s, 0.50 of it (symplectic-euler's: 5.097e-4 s)",
    ] {
        assert!(out.contains(line), "check lacks {line:?}:\n{out}");
    }
}

#[test]
fn run_writes_a_series_a_summary_and_a_state() {
    let dir = scratch("run");
    let out = ok(&[
        "run",
        &arg(&library("pendulum.toml")),
        "--until",
        "0.5",
        "--out",
        &arg(&dir),
    ]);
    assert!(out.contains("newton"), "{out}");
    let series = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let mut lines = series.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("t_s,step,theta_rad,theta_rate_rad_s"),
        "{header}"
    );
    let last: Vec<f64> = lines
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((last[0] - 0.5).abs() < 1e-12);
    // the pendulum released from 2 rad has swung down after 0.5 s
    assert!(last[2] < 2.0 && last[2] > -2.0);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["method"], "bdf2");
    assert!(summary["run"]["steps"].as_u64().unwrap() >= 500);
    assert!(dir.join("state.mbs").exists() && dir.join("summary.txt").exists());
}

#[test]
fn run_accepts_integrator_overrides() {
    let dir = scratch("run-override");
    ok(&[
        "run",
        &arg(&library("sleeper-on-springs.toml")),
        "--until",
        "0.1",
        "--integrator",
        "park",
        "--jacobian",
        "full",
        "--step",
        "2e-4",
        "--out",
        &arg(&dir),
    ]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["method"], "park");
    assert_eq!(summary["run"]["steps"].as_u64().unwrap(), 500);
}

#[test]
fn run_loads_the_plugin_model() {
    let dir = scratch("run-plugin");
    let plugins = plugin_dir();
    ok(&[
        "run",
        &arg(&library("hysteretic-plugin.toml")),
        "--until",
        "0.2",
        "--plugin-dir",
        &arg(&plugins),
        "--out",
        &arg(&dir),
    ]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    // 200 steps of 1 ms: the sum of the steps is 0.2 s up to round-off
    let t = summary["time"].as_f64().unwrap();
    assert!((t - 0.2).abs() < 1e-12, "{t}");
    assert_eq!(
        summary["run"]["steps"], 200,
        "0.2 s at the model's 1 ms step"
    );
    let series = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    assert!(series.starts_with("t_s,step,x_m,x_rate_m_s"), "{series}");
    assert_eq!(
        series.lines().count(),
        1 + 201,
        "a row at t = 0 and after every step"
    );
}

#[test]
fn a_malformed_model_exits_with_code_1_and_names_file_line_and_element() {
    let dir = scratch("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "version = 1\n[model]\nname = \"m\"\n[[bodies]]\nname = \"b\"\nmass = -1.0\ninertia = 1.0\n",
    )
    .unwrap();
    let o = ballast(&["check", &arg(&bad)]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("bad.toml:6:") && e.contains("mass"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    let o = ballast(&["run", &arg(&dir.join("missing.toml"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("missing.toml"));
}

#[test]
fn bad_usage_exits_with_code_2() {
    let o = ballast(&["run"]);
    assert_eq!(o.status.code(), Some(2));
    let o = ballast(&[
        "run",
        &arg(&library("pendulum.toml")),
        "--integrator",
        "rk4",
    ]);
    // refused by the command line, naming the option
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("invalid value 'rk4' for '--integrator <METHOD>'")
            && e.contains("unknown method \"rk4\""),
        "{e}"
    );
}

// the two fill directories hold the same checkpoint and the same series, byte for byte
fn assert_same_fill(whole: &std::path::Path, parts: &std::path::Path) {
    assert_eq!(
        std::fs::read(whole.join("checkpoint.mbs")).unwrap(),
        std::fs::read(parts.join("checkpoint.mbs")).unwrap(),
        "the resumed state differs"
    );
    assert_eq!(
        std::fs::read_to_string(whole.join("fill.csv")).unwrap(),
        std::fs::read_to_string(parts.join("fill.csv")).unwrap(),
        "the resumed time series differs"
    );
}

#[test]
fn a_resumed_fill_gives_the_same_bits_as_an_uninterrupted_one() {
    // a round step, so that the first run's end is a step boundary of the whole run
    let model = arg(&library("box-test1.toml"));
    let whole = scratch("fill-whole");
    let parts = scratch("fill-parts");
    let common = ["--step", "2e-4", "--checkpoint-every", "0.01"];
    let mut a = vec!["fill", model.as_str(), "--until", "0.06", "--out"];
    let w = arg(&whole);
    a.push(&w);
    a.extend(common);
    ok(&a);
    let p = arg(&parts);
    let mut b = vec!["fill", model.as_str(), "--until", "0.03", "--out", &p];
    b.extend(common);
    ok(&b);
    let mut c = vec![
        "fill",
        model.as_str(),
        "--until",
        "0.06",
        "--out",
        &p,
        "--resume",
    ];
    c.extend(common);
    let out = ok(&c);
    assert!(out.contains("(resumed)"), "{out}");
    assert_same_fill(&whole, &parts);
}

#[test]
fn a_fill_interrupted_after_its_last_checkpoint_resumes_to_the_same_bits() {
    // a process killed between two checkpoints leaves rows of the series beyond the last
    // checkpoint: they are made here by running on to 0.045 s and putting the 0.03 s
    // checkpoint back; the resumed run must drop them and end as the uninterrupted one
    let model = arg(&library("box-test1.toml"));
    let whole = scratch("fill-whole-interrupted");
    let parts = scratch("fill-interrupted");
    let common = ["--step", "2e-4", "--checkpoint-every", "0.01"];
    let (w, p) = (arg(&whole), arg(&parts));
    let run = |until: &str, out: &str, resume: bool| {
        let mut a = vec!["fill", model.as_str(), "--until", until, "--out", out];
        a.extend(common);
        if resume {
            a.push("--resume");
        }
        ok(&a)
    };
    run("0.06", &w, false);
    run("0.03", &p, false);
    let at_checkpoint = std::fs::read(parts.join("checkpoint.mbs")).unwrap();
    run("0.045", &p, true);
    let series = std::fs::read_to_string(parts.join("fill.csv")).unwrap();
    let last_t: f64 = series
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!(
        last_t > 0.04,
        "the series runs past the checkpoint: {last_t}"
    );
    std::fs::write(parts.join("checkpoint.mbs"), at_checkpoint).unwrap();
    let out = run("0.06", &p, true);
    assert!(out.contains("(resumed)"), "{out}");
    assert_same_fill(&whole, &parts);
}

#[test]
fn fill_runs_with_the_integrator_and_step_given_on_the_command_line() {
    let dir = scratch("fill-implicit-euler");
    let out = ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.01",
        "--integrator",
        "implicit-euler",
        "--step",
        "1e-4",
        "--out",
        &arg(&dir),
    ]);
    let summary = std::fs::read_to_string(dir.join("summary.txt")).unwrap();
    assert!(
        summary.contains("integrator  implicit-euler: 100 steps"),
        "{summary}\n{out}"
    );
    let json = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(json.contains("\"method\": \"implicit-euler\""), "{json}");
}

#[test]
fn fill_reports_the_plane_the_medium_lies_in_and_the_same_medium_in_another_plane() {
    // the manual's box model laid in the XZ plane (a freight car's longitudinal plane): the
    // same planar medium, whose summary names the 3-D axes of u and w
    let dir = scratch("fill-plane-xz");
    let text = std::fs::read_to_string(library("box-test1.toml"))
        .unwrap()
        .replace("plane = \"YZ\"", "plane = \"XZ\"")
        .replace(
            "geometry_file = \"test1.bst\"",
            &format!("geometry_file = {:?}", arg(&library("test1.bst"))),
        );
    assert!(text.contains("plane = \"XZ\""));
    let model = dir.join("box-xz.toml");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(&model, text).unwrap();
    let (xz, yz) = (dir.join("xz"), dir.join("yz"));
    for (m, out) in [(model.clone(), &xz), (library("box-test1.toml"), &yz)] {
        ok(&["fill", &arg(&m), "--until", "0.01", "--out", &arg(out)]);
    }
    let summary = std::fs::read_to_string(xz.join("summary.txt")).unwrap();
    assert!(
        summary.contains("plane       XZ (u along X, w along Z)"),
        "{summary}"
    );
    let json = std::fs::read_to_string(xz.join("summary.json")).unwrap();
    assert!(json.contains("\"plane\": \"XZ\""), "{json}");
    let default = std::fs::read_to_string(yz.join("summary.txt")).unwrap();
    assert!(
        default.contains("plane       YZ (u along Y, w along Z)"),
        "{default}"
    );
    assert_eq!(
        std::fs::read_to_string(xz.join("fill.csv")).unwrap(),
        std::fs::read_to_string(yz.join("fill.csv")).unwrap(),
        "the plane changes the names of the axes, not the planar medium"
    );
}

#[test]
fn fill_of_a_model_without_ballast_is_an_input_error() {
    let o = ballast(&[
        "fill",
        &arg(&library("pendulum.toml")),
        "--out",
        &arg(&scratch("nofill")),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no [ballast] section"));
}

#[test]
fn geometry_reports_requested_and_realized_statistics_and_draws_samples() {
    let dir = scratch("geometry");
    let out = ok(&[
        "geometry",
        &arg(&library("test1.bst")),
        "--count",
        "900",
        "--seed",
        "3",
        "--out",
        &arg(&dir),
    ]);
    assert!(
        out.contains("requested") && out.contains("realized"),
        "{out}"
    );
    assert!(dir.join("sample-sheet.png").exists());
    // the written statistics load back to the same
    let a = mbs_ballast::bst::GeometryStats::from_path(library("test1.bst")).unwrap();
    let b = mbs_ballast::bst::GeometryStats::from_path(dir.join("geometry.bst")).unwrap();
    assert_eq!(a, b);
}

#[test]
fn export_writes_a_blt_and_a_bst_that_reproduce_the_medium() {
    let dir = scratch("export");
    let blt = dir.join("box.blt");
    let bst = dir.join("box.bst");
    ok(&[
        "export",
        &arg(&library("box-test1.toml")),
        "--blt",
        &arg(&blt),
        "--bst",
        &arg(&bst),
    ]);
    let model = dir.join("again.toml");
    std::fs::write(
        &model,
        "version = 1\n[model]\nname = \"again\"\n[integrator]\nmethod = \"velocity-verlet\"\nauto_step = 0.5\n[ballast]\nparameters = \"box.blt\"\n",
    )
    .unwrap();
    let load = |p: &std::path::Path| ballast_cli::commands::load(p, &Default::default()).unwrap();
    let (a, b) = (load(&library("box-test1.toml")), load(&model));
    assert_eq!(
        a.simulation().unwrap().snapshot().hash(),
        b.simulation().unwrap().snapshot().hash(),
        "the exported parameters give another medium"
    );
    assert!(mbs_ballast::bst::GeometryStats::from_path(&bst).is_ok());
}

// `ballast bench pile-disks-1000` over two milliseconds with `extra` arguments: the printed
// table and the JSON figures
fn bench_small_disk_pile(dir: &str, extra: &[&str]) -> (String, serde_json::Value) {
    let json = scratch(dir).join("bench.json");
    let mut args = vec!["bench", "pile-disks-1000", "--time", "0.002"];
    args.extend_from_slice(extra);
    let json_arg = arg(&json);
    args.extend_from_slice(&["--json", &json_arg]);
    let out = ok(&args);
    let v = serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    (out, v)
}

#[test]
fn bench_repeats_report_the_fastest_run_and_the_slowest_wall_time() {
    let (out, v) = bench_small_disk_pile("bench-repeat", &["--repeat", "3"]);
    assert!(out.contains("slowest s"), "{out}");
    assert_eq!(v[0]["runs"], 3);
    let (fastest, slowest) = (
        v[0]["wall_seconds"].as_f64().unwrap(),
        v[0]["slowest_wall_seconds"].as_f64().unwrap(),
    );
    assert!(fastest > 0.0 && fastest <= slowest, "{fastest} {slowest}");
}

#[test]
fn bench_rounds_of_thread_counts_give_a_row_per_count_in_the_same_state() {
    let (_, v) =
        bench_small_disk_pile("bench-rounds", &["--thread-counts", "1,2", "--repeat", "2"]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 2, "{v}");
    assert_eq!(
        (rows[0]["threads"].clone(), rows[1]["threads"].clone()),
        (1.into(), 2.into())
    );
    for r in rows {
        assert_eq!(r["runs"], 2, "{r}");
    }
    assert_eq!(rows[0]["state_hash"], rows[1]["state_hash"]);
}

#[test]
fn bench_prints_figures_for_a_scene() {
    let (out, v) = bench_small_disk_pile("bench", &[]);
    assert!(
        out.contains("particle-steps/s") && out.contains("pile-disks-1000"),
        "{out}"
    );
    assert_eq!(v[0]["particles"], 1000);
    assert!(v[0]["peak_memory_bytes"].as_u64().unwrap() > 0);
    // the medium's own share is part of the whole and not nothing
    let (whole, medium) = (
        v[0]["bytes_per_particle"].as_f64().unwrap(),
        v[0]["medium_bytes_per_particle"].as_f64().unwrap(),
    );
    assert!(medium > 0.0 && medium < whole, "{medium} of {whole}");
    // two milliseconds are within every box's margin: no box has been re-sorted yet
    assert_eq!(v[0]["swaps_per_particle_step"].as_f64(), Some(0.0));
}

#[test]
fn bench_bandwidth_prints_the_streaming_rate_per_working_set_and_thread_count() {
    let json = scratch("bench-bandwidth").join("bandwidth.json");
    let out = ok(&[
        "bench",
        "--bandwidth",
        "--thread-counts",
        "1,2",
        "--json",
        &arg(&json),
    ]);
    assert!(out.contains("GB/s") && out.contains("speedup"), "{out}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 6, "three working sets on two thread counts");
    for r in rows {
        assert!(r["gigabytes_per_second"].as_f64().unwrap() > 0.0, "{r}");
    }
    assert_eq!(
        rows[0]["speedup"], 1.0,
        "the first thread count is the reference"
    );
}

#[test]
fn bad_numbers_on_the_command_line_are_usage_errors_naming_the_option() {
    let model = arg(&library("box-test1.toml"));
    for (args, names) in [
        (
            vec!["fill", &model, "--until", "-1"],
            "'--until <T>': -1 s is not a positive",
        ),
        (
            vec!["fill", &model, "--step", "0"],
            "'--step <H>': 0 s is not a positive",
        ),
        (
            vec!["fill", &model, "--checkpoint-every", "-0.1"],
            "'--checkpoint-every <S>'",
        ),
        (
            vec!["run", &model, "--record-interval", "inf"],
            "'--record-interval <S>'",
        ),
        (
            vec!["fill", &model, "--picture-width", "0"],
            "0 pixels is not in 16..=16384",
        ),
        (
            vec!["--threads", "1000000", "check", &model],
            "1000000 is not in 1..=1024",
        ),
        (vec!["-j", "0", "check", &model], "'--threads <N>'"),
    ] {
        let o = ballast(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(names), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn geometry_refuses_a_count_beyond_memory_and_an_infinite_thickness_before_drawing() {
    let bst = arg(&library("test1.bst"));
    let out = arg(&scratch("geometry-refused"));
    for (extra, names) in [
        (
            ["--count", "1000000000"],
            "--count: 1000000000 particles would take about 4096.0 GB",
        ),
        (
            ["--thickness", "inf"],
            "--thickness: must be a length between 1e-6 m and 1e5 m",
        ),
    ] {
        let mut args = vec!["geometry", bst.as_str(), "--out", out.as_str()];
        args.extend(extra);
        let o = ballast(&args);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(names), "{extra:?}: {}", stderr(&o));
    }
}
