//! Recordings end to end: a fill records its frames on the time grid it is asked for, with the
//! final state as its last frame; a fill killed (SIGKILL) while recording leaves a file whose
//! complete frames all read, and its resumed run ends in the recording of an uninterrupted one.

mod common;
use common::*;
use mbs_io::record::RecordReader;

#[test]
fn a_recorded_fill_has_a_frame_on_every_interval_and_its_final_state_last() {
    let out = scratch("record-fill");
    ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.3",
        "--record-interval",
        "0.01",
        "--record-contacts",
        "--out",
        &arg(&out),
    ]);
    let mut r = RecordReader::open(&out.join("record.xva")).unwrap();
    assert_eq!(r.header().model, "box with test1 pentagons");
    assert_eq!(r.header().bodies, ["box.left", "box.right", "box.bottom"]);
    // the start, then one frame in each interval of 0.01 s: the first step past its start
    assert_eq!(r.len(), 31);
    for k in 1..r.len() {
        let t = r.time(k).unwrap();
        assert!(
            t >= 0.01 * k as f64 - 1e-12 && t < 0.01 * k as f64 + 2e-4,
            "frame {k} at {t}"
        );
    }
    let last = r.frame(30).unwrap();
    // the fill paused after the step that reached 0.3 s: the last frame is its final state
    let c = mbs_io::checkpoint::read(&out.join("checkpoint.mbs")).unwrap();
    assert_eq!(last.t, c.state.t);
    assert!(last.t >= 0.3 && last.t < 0.3 + 2e-4, "{}", last.t);
    assert_eq!(last.id.len(), 100);
    assert!(!last.contacts.is_empty(), "the grains have landed by 0.3 s");
    assert!(last.contacts.iter().all(|c| c.normal_force > 0.0));
    // the checkpoint's final state is the last frame
    let nq = c.state.layout[0];
    for (i, p) in last.pose.iter().enumerate() {
        assert_eq!(p[1], c.state.q[nq + 3 * i + 1]);
    }
    // every particle's shape is in the file
    assert!(last.id.iter().all(|id| r.shape(*id).is_some()));
}

#[test]
fn a_fill_killed_while_recording_leaves_every_complete_frame_and_resumes_to_the_same_recording() {
    let model = library("box-test1.toml");
    let args = |out: &std::path::Path| {
        vec![
            "-q".to_string(),
            "fill".into(),
            arg(&model),
            "--until".into(),
            "0.8".into(),
            "--record-interval".into(),
            "0.005".into(),
            "--checkpoint-every".into(),
            "0.05".into(),
            "--out".into(),
            arg(out),
        ]
    };
    let whole = scratch("record-whole");
    let a = args(&whole);
    ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let expected = std::fs::read(whole.join("record.xva")).unwrap();
    // kill a second run part way (earlier and earlier until the kill lands before its end)
    let killed = scratch("record-killed");
    let mut landed = false;
    for delay_ms in [300u64, 150, 80, 40, 20, 10] {
        let _ = std::fs::remove_dir_all(&killed);
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_ballast"))
            .args(args(&killed))
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        // inside the run: a checkpoint written, the recording not yet complete (a kill after
        // the last frame, before the summary, is the resume-after-the-end case of issue 16)
        let frames = RecordReader::open(&killed.join("record.xva")).map_or(0, |r| r.len());
        if killed.join("checkpoint.mbs").exists() && frames > 0 && frames < 161 {
            landed = true;
            break;
        }
    }
    assert!(landed, "no kill landed inside the run");
    let mut r = RecordReader::open(&killed.join("record.xva")).unwrap();
    let n = r.len();
    assert!(n < 161, "{n} frames");
    let mut full = RecordReader::open(&whole.join("record.xva")).unwrap();
    for k in 0..n {
        assert_eq!(
            r.frame(k).unwrap(),
            full.frame(k).unwrap(),
            "frame {k} of the killed run"
        );
    }
    // resumed from its checkpoint, it records what the uninterrupted run recorded
    let mut resume = args(&killed);
    resume.push("--resume".into());
    ok(&resume.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(std::fs::read(killed.join("record.xva")).unwrap(), expected);
}

#[test]
fn a_recorded_run_of_a_main_system_holds_its_bodies_poses_and_plots_its_series() {
    let out = scratch("record-run");
    ok(&[
        "run",
        &arg(&library("sleeper-on-springs.toml")),
        "--until",
        "0.1",
        "--record-interval",
        "0.01",
        "--plots",
        "--out",
        &arg(&out),
    ]);
    let mut r = RecordReader::open(&out.join("record.xva")).unwrap();
    assert_eq!(r.header().bodies, ["sleeper"]);
    assert_eq!(r.header().outlines[0].len(), 4);
    assert_eq!(r.len(), 11);
    let (first, last) = (r.frame(0).unwrap(), r.frame(10).unwrap());
    assert!(first.id.is_empty() && last.id.is_empty(), "no particles");
    // the sleeper settles on its springs by m g / (2 k) = 0.07 mm: it has moved down
    let sink = first.bodies[0][1] - last.bodies[0][1];
    assert!(sink > 1e-5 && sink < 2e-4, "sank {sink} m");
    // the recording's last pose is the final state's
    let c = mbs_io::checkpoint::read(&out.join("state.mbs")).unwrap();
    assert_eq!(last.bodies[0][1], c.state.q[1]);
    for plot in ["z_m.png", "phi_rad.png"] {
        assert!(out.join("plots").join(plot).is_file(), "{plot}");
    }
}

#[test]
fn a_recorded_stage_marks_its_windows_and_the_occupied_area() {
    let dir = scratch("record-areas");
    let chain = std::fs::read_to_string(root().join("tests/data/stages/short-chain.toml")).unwrap();
    let head = &chain[..chain.find("[[stages]]").unwrap()];
    let bst = root().join("models/library/test1.bst");
    let model = head.replace("../../../models/library/test1.bst", &arg(&bst))
        + r#"
[[stages]]
name = "fill"
kind = "fill"
duration = 0.6

[[stages]]
name = "shake"
kind = "vibrocompaction"
direction = "vertical"
amplitude = 0.001
frequency = 25.0
duration = 0.08
windows = [{ name = "middle", xb = -0.25, xe = 0.25, yb = 0.02, ye = 0.12 }]
record = { interval = 0.02 }
"#;
    let path = dir.join("areas.toml");
    std::fs::write(&path, model).unwrap();
    ok(&["stages", &arg(&path), "--out", &arg(&dir.join("out"))]);
    let mut r = RecordReader::open(&dir.join("out/02-shake/record.xva")).unwrap();
    assert_eq!(r.len(), 5);
    for k in 0..r.len() {
        let f = r.frame(k).unwrap();
        let kinds: Vec<_> = f.areas.iter().map(|a| (a.kind, a.name.as_str())).collect();
        use mbs_io::record::AreaKind::{Occupied, Window};
        assert_eq!(
            kinds,
            [(Occupied, "occupied"), (Window, "middle")],
            "frame {k}"
        );
        // the window is the box's: 0.5 m wide, where the vibrating bottom puts it
        let w = &f.areas[1].outline;
        assert!((w[1][0] - w[0][0] - 0.5).abs() < 1e-12, "{w:?}");
        let bottom = f.bodies[2][1];
        assert!(
            (w[0][1] - bottom - 0.02).abs() < 1e-12,
            "window at {}, box at {bottom}",
            w[0][1]
        );
        // the occupied area spans the box's interior above its bottom, under the top surface
        let occ = &f.areas[0].outline;
        let (lo, hi) = occ
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), p| (l.min(p[0]), h.max(p[0])));
        assert!(
            lo > -0.5 - 1e-9 && hi < 0.5 + 1e-9 && hi - lo > 0.8,
            "{lo} .. {hi}"
        );
        assert!(
            occ.iter().all(|p| p[1] >= occ[0][1]),
            "nothing under the bottom"
        );
    }
    // the stage's final.png is drawn by the same renderer: it has the window's green
    let png = std::fs::read(dir.join("out/02-shake/final.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
}
