//! Helpers of the end-to-end tests.
#![allow(dead_code)]

pub mod checkpoint;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A library model or data file.
pub fn library(name: &str) -> PathBuf {
    root().join("models/library").join(name)
}

/// A fresh empty directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ballast-e2e-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `box-test1.toml` with each `(from, to)` of `edits` replaced (every one must be found),
/// written as `file` into `dir`, its geometry file named by its absolute path.
pub fn box_test1_edited(dir: &Path, file: &str, edits: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(library("box-test1.toml")).unwrap();
    let bst = format!("geometry_file = {:?}", arg(&library("test1.bst")));
    for (from, to) in edits
        .iter()
        .chain(&[("geometry_file = \"test1.bst\"", bst.as_str())])
    {
        assert!(text.contains(from), "box-test1.toml has no {from:?}");
        text = text.replace(from, to);
    }
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

/// Fills box-test1 to 0.3 s into `out`, recording a frame every `interval` seconds with the
/// contacts; returns `out`.
pub fn recorded_fill(out: &Path, interval: &str) -> PathBuf {
    ok(&[
        "-q",
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.3",
        "--record-interval",
        interval,
        "--record-contacts",
        "--out",
        &arg(out),
    ]);
    out.to_path_buf()
}

/// Runs `scripts/NAME` with `args`, requires success, and returns what it printed (trimmed).
pub fn script(name: &str, args: &[&str]) -> String {
    let o = Command::new("bash")
        .arg(root().join("scripts").join(name))
        .args(args)
        .output()
        .expect("bash runs");
    assert!(
        o.status.success(),
        "scripts/{name} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

/// The Python of the virtual environment that `scripts/python-env.sh` makes once (numpy,
/// pandas, VTK).
pub fn python() -> PathBuf {
    let venv = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-env");
    PathBuf::from(script("python-env.sh", &[&arg(&venv)]))
}

/// Runs the `ballast` binary.
pub fn ballast(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ballast"))
        .args(args)
        .output()
        .expect("the ballast binary runs")
}

/// Stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs and requires success, returning stdout.
pub fn ok(args: &[&str]) -> String {
    let o = ballast(args);
    assert!(
        o.status.success(),
        "ballast {args:?} failed ({:?}):\n{}\n{}",
        o.status.code(),
        stdout(&o),
        stderr(&o)
    );
    stdout(&o)
}

/// Path as a string argument.
pub fn arg(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// Builds the example plugin once, in the profile of this test binary, and returns the
/// directory that holds it.
pub fn plugin_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| build_package("hysteretic-spring"))
        .clone()
}

/// Builds the workspace's package `package` (a plugin crate) in the profile of this test
/// binary, into the directory that holds the `ballast` binary the tests run, where its
/// plugin search looks; returns that directory.
pub fn build_package(package: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    // <target>/<profile dir>/deps/<test>
    let profile_dir = exe.parent().unwrap().parent().unwrap().to_path_buf();
    let target = profile_dir.parent().unwrap().to_path_buf();
    let profile = match profile_dir.file_name().unwrap().to_str().unwrap() {
        "debug" => "dev".to_string(),
        other => other.to_string(),
    };
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .current_dir(root())
        .args([
            "build",
            "-p",
            package,
            "--profile",
            &profile,
            "--target-dir",
        ])
        .arg(&target)
        .status()
        .expect("cargo runs");
    assert!(status.success(), "building {package} failed");
    profile_dir
}
