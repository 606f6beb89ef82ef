//! An output directory that turns read-only under a run (a full or remounted disk): the run
//! stops with exit 1 naming the file it could not write, loses nothing it had written, and
//! continues to the bits of an uninterrupted run once the directory is writable again.
//!
//! Root cannot be refused a write by permissions, so the directory is made read-only by a
//! read-only bind mount of itself. Where this process may not mount (an unprivileged user, a
//! container without the capability), the test says so and why, and checks nothing.

mod common;

use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

// a read-only bind mount of a directory over itself, undone when dropped
struct ReadOnly(PathBuf);

impl ReadOnly {
    fn mount(dir: &Path) -> Result<ReadOnly, String> {
        let run = |args: &[&str]| -> Result<(), String> {
            let o = Command::new("mount")
                .args(args)
                .output()
                .map_err(|e| format!("mount: {e}"))?;
            match o.status.success() {
                true => Ok(()),
                false => Err(String::from_utf8_lossy(&o.stderr).trim().to_string()),
            }
        };
        let d = arg(dir);
        run(&["--bind", &d, &d])?;
        let guard = ReadOnly(dir.to_path_buf());
        run(&["-o", "remount,bind,ro", &d])?;
        Ok(guard)
    }
}

impl Drop for ReadOnly {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

fn fill(out: &Path, until: &str, resume: bool) -> std::process::Output {
    let model = arg(&library("box-test1.toml"));
    let o = arg(out);
    let mut a = vec!["-q", "fill", &model, "--out", &o, "--until", until];
    a.extend(["--checkpoint-every", "0.01"]);
    if resume {
        a.push("--resume");
    }
    ballast(&a)
}

#[test]
fn a_fill_whose_output_turns_read_only_stops_naming_the_file_loses_nothing_and_resumes_later() {
    let out = scratch("read-only-out");
    let o = fill(&out, "0.02", false);
    assert!(o.status.success(), "{}", stderr(&o));
    let files = ["fill.csv", "checkpoint.mbs", "final.png", "summary.json"];
    let before: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
    {
        let _ro = match ReadOnly::mount(&out) {
            Ok(g) => g,
            Err(why) => {
                eprintln!("SKIPPED: cannot make a read-only directory here ({why})");
                return;
            }
        };
        let o = fill(&out, "0.05", true);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(&arg(&out)) && e.contains("Read-only file system"),
            "{e}"
        );
        let after: Vec<Vec<u8>> = files
            .iter()
            .map(|f| std::fs::read(out.join(f)).unwrap())
            .collect();
        assert!(before == after, "a file changed under a read-only mount");
    }
    // writable again: the resume continues the trajectory of one fill to 0.05 s
    let o = fill(&out, "0.05", true);
    assert!(o.status.success(), "{}", stderr(&o));
    let whole = scratch("read-only-out-whole");
    let o = fill(&whole, "0.05", false);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["fill.csv", "checkpoint.mbs", "final.png"] {
        assert!(
            std::fs::read(out.join(f)).unwrap() == std::fs::read(whole.join(f)).unwrap(),
            "{f} differs from the uninterrupted fill's"
        );
    }
}
