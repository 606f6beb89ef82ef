//! End-to-end tests of `ballast stages`: a directory per stage, partial runs and resumes that
//! reach the bits of a whole chain, inserts restored from their checkpoints, and bad stage
//! definitions refused before anything runs.

mod common;
use common::*;

#[test]
fn stages_writes_a_directory_per_stage_with_checkpoint_series_plots_picture_and_summary() {
    let dir = scratch("stages");
    let model = root().join("tests/data/stages/short-chain.toml");
    let out = ok(&["stages", &arg(&model), "--out", &arg(&dir)]);
    assert!(
        out.contains("stage       2 shake (vibrocompaction)"),
        "{out}"
    );
    for (k, name) in ["01-fill", "02-shake", "03-rest"].iter().enumerate() {
        let d = dir.join(name);
        for f in [
            "checkpoint.mbs",
            "series.csv",
            "final.png",
            "summary.json",
            "summary.txt",
        ] {
            assert!(d.join(f).exists(), "{name}/{f} missing");
        }
        let plots = std::fs::read_dir(d.join("plots"))
            .unwrap()
            .filter(|e| {
                let n = e.as_ref().unwrap().file_name();
                n.to_string_lossy().ends_with(".png")
            })
            .count();
        assert!(plots >= 5, "{name}: {plots} plots");
        assert!(
            d.join("plots/speeds.png").exists(),
            "{name}: no speeds plot"
        );
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(s["number"], k + 1);
    }
    let shake: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("02-shake/summary.json")).unwrap())
            .unwrap();
    let g = shake["results"]["peak_acceleration_vertical_g"]
        .as_f64()
        .unwrap();
    let w = 2.0 * std::f64::consts::PI * 25.0;
    assert!((g - 0.001 * w * w / 9.81).abs() < 1e-12, "{g}");
    // the chain's stages follow each other in time
    let fill: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("01-fill/summary.json")).unwrap())
            .unwrap();
    assert_eq!(fill["ended_at_s"], shake["started_at_s"]);
}

#[test]
fn stages_from_only_and_resume_continue_a_chain_to_the_bits_of_a_whole_run() {
    let model = root().join("tests/data/stages/short-chain.toml");
    let whole = scratch("stages-whole");
    ok(&["stages", &arg(&model), "--out", &arg(&whole), "-q"]);
    let parts = scratch("stages-parts");
    ok(&[
        "stages",
        &arg(&model),
        "--out",
        &arg(&parts),
        "--only",
        "fill",
        "-q",
    ]);
    // the third stage needs the second's checkpoint
    let o = ballast(&[
        "stages",
        &arg(&model),
        "--out",
        &arg(&parts),
        "--only",
        "rest",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("run that stage first"),
        "{}",
        stderr(&o)
    );
    ok(&[
        "stages",
        &arg(&model),
        "--out",
        &arg(&parts),
        "--from",
        "shake",
        "-q",
    ]);
    let again = ok(&["stages", &arg(&model), "--out", &arg(&parts), "--resume"]);
    assert!(again.contains("skipped     rest (done)"), "{again}");
    let hash = |d: &std::path::Path, s: &str| -> serde_json::Value {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(s).join("summary.json")).unwrap())
                .unwrap();
        v["motion_hash"].clone()
    };
    for s in ["01-fill", "02-shake", "03-rest"] {
        assert_eq!(hash(&whole, s), hash(&parts, s), "{s}");
    }
    // a stage run afresh makes the later results stale: they are no longer marked done
    ok(&[
        "stages",
        &arg(&model),
        "--out",
        &arg(&parts),
        "--only",
        "shake",
        "-q",
    ]);
    assert!(!parts.join("03-rest/summary.json").exists());
    assert!(parts.join("01-fill/summary.json").exists());
}

#[test]
fn bad_stage_definitions_are_refused_naming_file_line_and_stage_before_anything_runs() {
    let base = std::fs::read_to_string(root().join("tests/data/stages/short-chain.toml"))
        .unwrap()
        .replace(
            "../../../models/library/test1.bst",
            &arg(&library("test1.bst")),
        );
    let head = &base[..base.find("[[stages]]").unwrap()];
    let cases = [
        (
            "[[stages]]\nname = \"fill\"\nkind = \"fill\"\n[[stages]]\nname = \"x\"\nkind = \"vibrate\"\nduration = 1.0\n",
            "unknown stage kind `vibrate`",
            "stages[1]",
        ),
        (
            "[[stages]]\nname = \"fill\"\nkind = \"fill\"\n[[stages]]\nname = \"press\"\nkind = \"load\"\nbody = \"sleeper\"\ndirection = \"vertical\"\nforce = 1000.0\nramp_time = 0.5\nduration = 1.0\n",
            "sleeper",
            "stages[1]",
        ),
        (
            "[[stages]]\nname = \"fill\"\nkind = \"fill\"\n[[stages]]\nname = \"wait\"\nkind = \"run\"\nrest = { max_speed = 0.001, hold_time = 0.1 }\n",
            "duration",
            "stages[1]",
        ),
        (
            "[[stages]]\nname = \"shake\"\nkind = \"vibrocompaction\"\ndirection = \"vertical\"\nfrequency = 25.0\nduration = 1.0\n",
            "amplitude",
            "stages[0]",
        ),
        (
            "[[stages]]\nname = \"fill\"\nkind = \"fill\"\n[[stages]]\nname = \"fill2\"\nkind = \"fill\"\n",
            "must be the first stage",
            "stages[1]",
        ),
    ];
    let dir = scratch("bad-stages");
    for (i, (stages, message, element)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad-{i}.toml"));
        std::fs::write(&path, format!("{head}{stages}")).unwrap();
        let o = ballast(&[
            "stages",
            &arg(&path),
            "--out",
            &arg(&dir.join(format!("out-{i}"))),
        ]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "case {i}: {err}");
        assert!(err.contains(message), "case {i}: {err}");
        assert!(err.contains(element), "case {i}: {err}");
        assert!(err.contains(&format!("bad-{i}.toml:")), "case {i}: {err}");
        assert!(
            !dir.join(format!("out-{i}")).exists(),
            "case {i}: something ran"
        );
        // check refuses it too
        let o = ballast(&["check", &arg(&path)]);
        assert_eq!(o.status.code(), Some(1), "check, case {i}");
    }
}

#[test]
fn a_checkpoint_after_an_insert_restores_and_continues_to_the_bits_of_the_whole_chain() {
    let model = root().join("tests/data/stages/short-insert.toml");
    let whole = scratch("insert-whole");
    ok(&["stages", &arg(&model), "--out", &arg(&whole), "-q"]);
    // every stage from the checkpoint of the one before, the sleeper's model rebuilt each time
    let parts = scratch("insert-parts");
    for s in ["fill", "sleeper", "rest"] {
        ok(&[
            "stages",
            &arg(&model),
            "--out",
            &arg(&parts),
            "--only",
            s,
            "-q",
        ]);
    }
    for s in ["01-fill", "02-sleeper", "03-rest"] {
        let hash = |d: &std::path::Path| -> serde_json::Value {
            let v: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(d.join(s).join("summary.json")).unwrap(),
            )
            .unwrap();
            v["motion_hash"].clone()
        };
        assert_eq!(hash(&whole), hash(&parts), "{s}");
    }
    // the sleeper is in the series of the stages after its insert, carried by the medium
    let csv = std::fs::read_to_string(whole.join("03-rest/series.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("sleeper_Fw_N"));
}

#[test]
fn a_chain_continues_after_an_edit_of_a_later_stage_and_refuses_one_of_a_stage_already_run() {
    let dir = scratch("stages-stamp");
    let bst = format!("geometry_file = {:?}", arg(&library("test1.bst")));
    let text = std::fs::read_to_string(root().join("tests/data/stages/short-chain.toml"))
        .unwrap()
        .replace(
            "geometry_file = \"../../../models/library/test1.bst\"",
            &bst,
        );
    assert!(text.contains(&bst));
    let model = dir.join("chain.toml");
    let write = |t: &str| std::fs::write(&model, t).unwrap();
    write(&text);
    let out = dir.join("out");
    let only = |stage: &str, extra: &[&str]| {
        let mut a = vec![
            "stages",
            model.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(["--only", stage, "-q"]);
        a.extend(extra);
        ballast(&a)
    };
    assert!(only("fill", &[]).status.success());
    // a later stage edited: the fill's checkpoint still belongs to the model through the fill
    let later = text.replace("duration = 0.2", "duration = 0.25");
    assert_ne!(later, text);
    write(&later);
    let o = only("shake", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // the friction of every stage edited: the fill's checkpoint is another model's
    write(&later.replace("friction = 0.5", "friction = 0.6"));
    let o = only("shake", &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("01-fill/checkpoint.mbs")
            && e.contains("through its stage \"fill\"")
            && e.contains("--force-model-change"),
        "{e}"
    );
    // what differs, from the fill's record of its model; the later stage's edit is not listed
    let friction = "friction: 0.5 then, 0.6 now";
    assert!(e.contains(friction) && !e.contains("duration"), "{e}");
    let o = only("shake", &["--force-model-change"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("forced      ") && stdout(&o).contains(friction));
}

#[test]
fn a_stage_started_from_its_predecessors_checkpoint_records_the_contacts_of_its_start_state() {
    // a restored state has no contacts until its first step; the stage observes it first
    let model = root().join("tests/data/stages/short-chain.toml");
    let dir = scratch("stages-first-row");
    let m = arg(&model);
    let d = arg(&dir);
    ok(&["stages", &m, "--out", &d, "--only", "fill", "-q"]);
    ok(&["stages", &m, "--out", &d, "--only", "shake", "-q"]);
    let rows = |stage: &str| -> (Vec<String>, Vec<Vec<f64>>) {
        let text = std::fs::read_to_string(dir.join(stage).join("series.csv")).unwrap();
        let mut lines = text.lines();
        let head = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        (head, rows)
    };
    let (head, fill) = rows("01-fill");
    let (shake_head, shake) = rows("02-shake");
    let col = |h: &[String], name: &str| h.iter().position(|c| c == name).unwrap();
    let (last, first) = (fill.last().unwrap(), &shake[0]);
    assert_eq!(first[0], last[0], "the shake starts where the fill ended");
    let contacts = first[col(&shake_head, "contacts")];
    assert!(contacts > 100.0, "{contacts} contacts at the shake's start");
    assert_eq!(contacts, last[col(&head, "contacts")]);
    // the bottom carries the medium's weight (N per metre of thickness)
    let bottom = first[col(&shake_head, "box.bottom_Fw_N")];
    let settled = last[col(&head, "box.bottom_Fw_N")];
    assert!(
        bottom < 0.0 && ((bottom - settled) / settled).abs() < 1e-3,
        "{bottom} against {settled}"
    );
}
