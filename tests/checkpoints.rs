//! Checkpoints that are checked: `fill --resume` refuses a damaged checkpoint, naming what
//! failed, and a checkpoint of another model unless `--force-model-change`.

mod common;
use common::*;
use std::path::{Path, PathBuf};

// a fill of box-test1 to 0.02 s in `name`, its checkpoint written
fn filled(name: &str) -> PathBuf {
    let out = scratch(name);
    let model = arg(&library("box-test1.toml"));
    ok(&["-q", "fill", &model, "--until", "0.02", "--out", &arg(&out)]);
    assert!(out.join("checkpoint.mbs").is_file());
    out
}

fn resume(model: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "-q".to_string(),
        "fill".into(),
        arg(model),
        "--until".into(),
        "0.03".into(),
        "--resume".into(),
        "--out".into(),
        arg(out),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    ballast(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn a_truncated_padded_or_flipped_checkpoint_is_refused_naming_the_damage() {
    let out = filled("checkpoint-damaged");
    let path = out.join("checkpoint.mbs");
    let good = std::fs::read(&path).unwrap();
    let mut padded = good.clone();
    padded.extend_from_slice(&[0u8; 16]);
    let mut flipped = good.clone();
    let at = good.len() / 2;
    flipped[at] ^= 0x04;
    for (bytes, damage) in [
        (good[..good.len() - 100].to_vec(), "no trailer at its end"),
        (padded, "no trailer at its end"),
        (flipped, "checksum mismatch"),
    ] {
        std::fs::write(&path, &bytes).unwrap();
        let o = resume(&library("box-test1.toml"), &out, &[]);
        assert_eq!(o.status.code(), Some(1), "{damage}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(damage) && e.contains("checkpoint.mbs"),
            "{damage}: {e}"
        );
    }
    // put back, it resumes
    std::fs::write(&path, &good).unwrap();
    let o = resume(&library("box-test1.toml"), &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_checkpoint_of_another_model_is_refused_listing_what_differs_and_resumes_only_when_forced() {
    let out = filled("checkpoint-other-model");
    // the same box with another friction
    let other = box_test1_edited(
        &scratch("checkpoint-other-model-file"),
        "box-friction.toml",
        &[("friction = 0.5 ", "friction = 0.6 ")],
    );
    let o = resume(&other, &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("is a state of the model") && e.contains("--force-model-change"),
        "{e}"
    );
    // the keys that differ, from the record of the model beside the checkpoint
    let friction = "  ballast.contact.particle.friction: 0.5 then, 0.6 now";
    assert!(e.contains("What differs:\n") && e.contains(friction), "{e}");
    let o = resume(&other, &out, &["--force-model-change"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains(friction), "{}", stderr(&o));
    // the checkpoints are now the edited model's: its own resume lists nothing
    let o = resume(&other, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("model.json")).unwrap()).unwrap();
    assert_eq!(
        record["content"]["sections"]["ballast"]["contact"]["particle"]["friction"],
        0.6
    );
}

#[test]
fn a_checkpoint_that_cannot_be_written_is_an_output_failure_with_exit_1_and_the_state_saved() {
    // a directory where the checkpoint goes: the first checkpoint of the fill fails
    let out = scratch("checkpoint-unwritable");
    std::fs::create_dir_all(out.join("checkpoint.mbs")).unwrap();
    let o = ballast(&[
        "-q",
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.06",
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("writing the results failed (the simulation itself did not)")
            && e.contains("checkpoint.mbs: Is a directory"),
        "{e}"
    );
    // the last good state is kept, and it reads
    mbs_io::checkpoint::read(&out.join("failure-state.mbs")).unwrap();
}
