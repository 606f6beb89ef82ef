//! Builds the plugin and fixture cdylibs on demand and finds them.
//!
//! Neither `cargo test -p mbs-plugin-host` nor `cargo test --workspace` builds the workspace's
//! cdylibs, so the first test that needs one runs a nested `cargo build` for all of them, once
//! per test process (a `OnceLock` serializes concurrent tests behind the one build):
//!
//! * the profile is derived from the test executable, `<target>/<dir>/deps/<exe>`: `debug`
//!   (written by both `dev` and `test`) is built as `dev`, `release` as `release`, any other
//!   directory as the custom profile of that name. `dev` rather than `test` because a cdylib's
//!   file name carries no hash: both profiles would write the same `debug/libX.so`, and
//!   alternating with a `cargo build --workspace` would rebuild and replace it every time;
//!   float results do not depend on the optimization level;
//! * the target directory is `<target>`, passed as `--target-dir`, so the libraries land next
//!   to the test whatever `CARGO_TARGET_DIR` or the Cargo config say;
//! * `MBS_TEST_PLUGIN_DIR`, when set, names a directory with prebuilt libraries and skips the
//!   build (for CI that runs `cargo build --workspace` first).

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The packages built for the tests.
const PACKAGES: &[&str] = &[
    "hysteretic-spring",
    "fixture-wrong-abi",
    "fixture-panicking",
    "fixture-no-symbol",
];

/// The directory with the built libraries (building them the first time).
pub fn plugin_dir() -> &'static Path {
    static DIR: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    match DIR.get_or_init(build) {
        Ok(dir) => dir,
        Err(e) => panic!("could not build the test plugins: {e}"),
    }
}

/// The path of a built library, by its crate name (`"fixture-wrong-abi"`).
pub fn library(crate_name: &str) -> PathBuf {
    plugin_dir().join(mbs_plugin_host::library_file_name(crate_name))
}

fn build() -> Result<PathBuf, String> {
    if let Some(dir) = std::env::var_os("MBS_TEST_PLUGIN_DIR") {
        return Ok(PathBuf::from(dir));
    }
    let exe = std::env::current_exe().map_err(|e| format!("current_exe: {e}"))?;
    // <target>/<profile dir>/deps/<exe>
    let profile_dir = exe
        .parent()
        .and_then(Path::parent)
        .ok_or_else(|| format!("unexpected test executable path {}", exe.display()))?;
    let target_dir = profile_dir
        .parent()
        .ok_or_else(|| format!("no target directory above {}", profile_dir.display()))?;
    let dir_name = profile_dir
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| format!("odd profile directory {}", profile_dir.display()))?;
    let profile = match dir_name {
        "debug" => "dev",
        other => other,
    };
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| env!("CARGO").into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("build")
        .arg("--profile")
        .arg(profile)
        .arg("--target-dir")
        .arg(target_dir);
    for p in PACKAGES {
        cmd.args(["-p", p]);
    }
    let out = cmd.output().map_err(|e| format!("running {cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{cmd:?} failed ({}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(profile_dir.to_owned())
}

/// Parameters as the model file would give them.
pub fn params(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|(n, v)| ((*n).to_owned(), *v)).collect()
}
