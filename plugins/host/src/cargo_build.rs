//! The Cargo build the running executable came from, and the command that builds a plugin
//! crate next to it.
//!
//! A plugin given by bare name is searched next to the executable, so a program run from a
//! Cargo workspace (`cargo run --release` puts it in `<workspace>/target/release/`) finds the
//! workspace's plugin crates once they are built into the same directory. Cargo builds only
//! the packages it is asked for, so a missing plugin's error names the exact `cargo build`
//! that puts it there.
//!
//! An executable is a Cargo build's when it lies in `<target>/<profile dir>/` (or in its
//! `deps/`, as a test does) and `<target>` holds the `CACHEDIR.TAG` that Cargo writes into
//! every target directory it creates.

use std::path::{Path, PathBuf};

/// The file Cargo writes at the top of its target directories.
const CARGO_TAG: &str = "CACHEDIR.TAG";

/// Where a Cargo build put the running executable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CargoBuild {
    /// The target directory (`<workspace>/target` unless configured otherwise).
    pub target_dir: PathBuf,
    /// The profile's directory in it: `release`, `debug` (the `dev` and `test` profiles) or a
    /// custom profile's name.
    pub profile_dir: String,
}

impl CargoBuild {
    /// The Cargo build that produced the executable at `exe`, or `None` when it does not lie
    /// in a Cargo target directory (an installed program).
    pub fn of_executable(exe: &Path) -> Option<CargoBuild> {
        let mut dir = exe.parent()?;
        if dir.file_name().is_some_and(|n| n == "deps") {
            dir = dir.parent()?;
        }
        let profile_dir = dir.file_name()?.to_str()?.to_owned();
        let target_dir = dir.parent()?;
        target_dir.join(CARGO_TAG).is_file().then(|| CargoBuild {
            target_dir: target_dir.to_owned(),
            profile_dir,
        })
    }

    /// The command that builds the Cargo package of the plugin library `library` (a bare
    /// name, as a model file gives it) into this build's directory: Cargo names a package's
    /// library after the package with `-` turned into `_`, so the package of
    /// `hysteretic_spring` is `hysteretic-spring`. A target directory other than the
    /// workspace's `target` is passed on with `--target-dir`.
    pub fn command(&self, library: &str) -> String {
        let mut cmd = String::from("cargo build");
        match self.profile_dir.as_str() {
            "release" => cmd.push_str(" --release"),
            "debug" => {}
            custom => {
                cmd.push_str(" --profile ");
                cmd.push_str(custom);
            }
        }
        cmd.push_str(" -p ");
        cmd.push_str(&package_of(library));
        if self.target_dir.file_name().is_none_or(|n| n != "target") {
            cmd.push_str(&format!(" --target-dir {}", self.target_dir.display()));
        }
        cmd
    }
}

/// The Cargo package whose library is `library` (a bare name or the platform's file name of
/// one, `libx.so`).
fn package_of(library: &str) -> String {
    let stem = library
        .strip_suffix(std::env::consts::DLL_SUFFIX)
        .map(|s| s.strip_prefix(std::env::consts::DLL_PREFIX).unwrap_or(s))
        .unwrap_or(library);
    stem.replace('_', "-")
}

#[cfg(test)]
mod tests {
    use super::*;

    // a directory tree `<tmp>/<name>/<target>/<profile>/` with Cargo's tag in `<target>`
    fn target_tree(name: &str, target: &str, profile: &str) -> PathBuf {
        let root =
            std::env::temp_dir().join(format!("mbs-cargo-build-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let profile_dir = root.join(target).join(profile);
        std::fs::create_dir_all(profile_dir.join("deps")).unwrap();
        std::fs::write(
            root.join(target).join(CARGO_TAG),
            "Signature: 8a477f597d28d172789f06886806bc55\n",
        )
        .unwrap();
        profile_dir
    }

    #[test]
    fn a_release_binary_gets_the_release_build_of_the_hyphenated_package() {
        let dir = target_tree("release", "target", "release");
        let build = CargoBuild::of_executable(&dir.join("ballast")).expect("a Cargo build");
        assert_eq!(
            build.command("hysteretic_spring"),
            "cargo build --release -p hysteretic-spring"
        );
    }

    #[test]
    fn a_test_in_deps_of_debug_gets_the_dev_build() {
        let dir = target_tree("debug", "target", "debug");
        let build = CargoBuild::of_executable(&dir.join("deps/test-0123")).expect("a Cargo build");
        let file = libloading::library_filename("my_plugin");
        assert_eq!(
            build.command(file.to_str().unwrap()),
            "cargo build -p my-plugin"
        );
    }

    #[test]
    fn a_custom_profile_and_target_directory_are_passed_on() {
        let dir = target_tree("custom", "elsewhere", "profiling");
        let build = CargoBuild::of_executable(&dir.join("ballast")).expect("a Cargo build");
        assert_eq!(
            build.command("p"),
            format!(
                "cargo build --profile profiling -p p --target-dir {}",
                dir.parent().unwrap().display()
            )
        );
    }

    #[test]
    fn an_executable_outside_a_cargo_target_directory_has_no_build() {
        let root =
            std::env::temp_dir().join(format!("mbs-cargo-build-none-{}", std::process::id()));
        std::fs::create_dir_all(root.join("bin")).unwrap();
        assert_eq!(CargoBuild::of_executable(&root.join("bin/ballast")), None);
    }
}
