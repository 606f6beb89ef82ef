//! Finding a plugin library from a path or a bare name.

use crate::cargo_build::CargoBuild;
use crate::error::PluginError;
use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};

/// The environment variable that lists extra plugin directories, separated like `PATH`
/// (`:` on Unix, `;` on Windows).
pub const PLUGIN_PATH_VAR: &str = "MBS_PLUGIN_PATH";

/// The platform file name of a plugin given by its crate-like name: `-` becomes `_` (as Cargo
/// does for library names), then the platform prefix and suffix are added, so
/// `"hysteretic-spring"` and `"hysteretic_spring"` both give `libhysteretic_spring.so` on Linux.
pub fn library_file_name(name: &str) -> OsString {
    libloading::library_filename(name.replace('-', "_"))
}

/// An ordered list of directories in which bare plugin names are looked up.
///
/// [`SearchPath::new`] builds the standard order:
///
/// 1. the directories given by the caller, in order (e.g. the model file's directory);
/// 2. the directories listed in [`PLUGIN_PATH_VAR`] (`MBS_PLUGIN_PATH`), in order;
/// 3. the directory of the running executable, then its `deps/` subdirectory, then its
///    parent, so that a Cargo build's `target/<profile>/` is found both from the `ballast`
///    binary (`target/<profile>/ballast`) and from a test (`target/<profile>/deps/<test>`).
///
/// The first directory that holds the file wins. Duplicates are dropped, keeping the first.
/// When the executable is a Cargo build's, a name that is not found is reported with the
/// `cargo build` that puts it next to the executable ([`CargoBuild`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SearchPath {
    dirs: Vec<PathBuf>,
    cargo: Option<CargoBuild>,
}

impl SearchPath {
    /// The standard search order (see the type docs) with the caller's directories first.
    pub fn new<I, P>(caller_dirs: I) -> Self
    where
        I: IntoIterator<Item = P>,
        P: Into<PathBuf>,
    {
        let env = std::env::var_os(PLUGIN_PATH_VAR);
        let exe = std::env::current_exe().ok();
        Self::from_parts(caller_dirs, env.as_deref(), exe.as_deref())
    }

    /// The standard search order from explicit parts: the caller's directories, the value of
    /// [`PLUGIN_PATH_VAR`] (if any) and the path of the running executable (if known).
    pub fn from_parts<I, P>(caller_dirs: I, plugin_path: Option<&OsStr>, exe: Option<&Path>) -> Self
    where
        I: IntoIterator<Item = P>,
        P: Into<PathBuf>,
    {
        let mut dirs: Vec<PathBuf> = caller_dirs.into_iter().map(Into::into).collect();
        if let Some(value) = plugin_path {
            dirs.extend(std::env::split_paths(value).filter(|d| !d.as_os_str().is_empty()));
        }
        if let Some(exe_dir) = exe.and_then(Path::parent) {
            dirs.push(exe_dir.to_owned());
            dirs.push(exe_dir.join("deps"));
            if let Some(parent) = exe_dir.parent() {
                dirs.push(parent.to_owned());
            }
        }
        let mut unique: Vec<PathBuf> = Vec::with_capacity(dirs.len());
        for d in dirs {
            if !unique.contains(&d) {
                unique.push(d);
            }
        }
        Self {
            dirs: unique,
            cargo: exe.and_then(CargoBuild::of_executable),
        }
    }

    /// The directories, in search order.
    pub fn dirs(&self) -> &[PathBuf] {
        &self.dirs
    }

    /// Resolves a library given as a path or as a bare name.
    ///
    /// * A spec with a directory separator (or an absolute one) is a path, used as it is
    ///   (relative to the working directory); it must exist.
    /// * Otherwise it is a name. A name ending in the platform suffix (`.so`, `.dylib`,
    ///   `.dll`) is the file name itself; any other is turned into one by
    ///   [`library_file_name`]. The file is looked up in [`SearchPath::dirs`], in order.
    pub fn resolve(&self, spec: &str) -> Result<PathBuf, PluginError> {
        let as_path = Path::new(spec);
        let is_path = as_path.is_absolute() || as_path.components().count() > 1;
        if is_path {
            return if as_path.exists() {
                Ok(as_path.to_owned())
            } else {
                Err(PluginError::FileMissing {
                    path: as_path.to_owned(),
                })
            };
        }
        let file_name = if spec.ends_with(std::env::consts::DLL_SUFFIX) {
            OsString::from(spec)
        } else {
            library_file_name(spec)
        };
        self.dirs
            .iter()
            .map(|d| d.join(&file_name))
            .find(|candidate| candidate.is_file())
            .ok_or_else(|| PluginError::NotFound {
                name: spec.to_owned(),
                file_name: file_name.to_string_lossy().into_owned(),
                searched: self.dirs.clone(),
                build: self.cargo.as_ref().map(|c| c.command(spec)),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn search_order_is_caller_then_env_then_executable_dirs() {
        let env = std::env::join_paths(["/env/a", "", "/env/b"]).expect("joinable");
        let sp = SearchPath::from_parts(
            ["/caller"],
            Some(env.as_os_str()),
            Some(Path::new("/t/debug/deps/test-123")),
        );
        let want: Vec<PathBuf> = [
            "/caller",
            "/env/a",
            "/env/b",
            "/t/debug/deps",
            "/t/debug/deps/deps",
            "/t/debug",
        ]
        .iter()
        .map(PathBuf::from)
        .collect();
        assert_eq!(sp.dirs(), want.as_slice());
    }

    #[test]
    fn crate_names_map_hyphens_to_underscores() {
        assert_eq!(
            library_file_name("hysteretic-spring"),
            libloading::library_filename("hysteretic_spring")
        );
    }

    #[test]
    fn unresolved_name_lists_every_searched_dir() {
        let sp = SearchPath::from_parts(["/nowhere/one", "/nowhere/two"], None, None);
        let err = sp.resolve("no_such_plugin").expect_err("not found");
        let msg = err.to_string();
        assert!(matches!(err, PluginError::NotFound { ref searched, .. } if searched.len() == 2));
        assert!(
            msg.contains("/nowhere/one") && msg.contains("/nowhere/two"),
            "{msg}"
        );
        assert!(msg.contains("no_such_plugin"), "{msg}");
    }

    #[test]
    fn a_name_not_found_from_a_cargo_build_names_the_cargo_build_that_makes_it() {
        let target = std::env::temp_dir().join(format!("mbs-search-cargo-{}", std::process::id()));
        std::fs::create_dir_all(target.join("release")).unwrap();
        std::fs::write(
            target.join("CACHEDIR.TAG"),
            "Signature: 8a477f597d28d172789f06886806bc55\n",
        )
        .unwrap();
        let exe = target.join("release/ballast");
        let sp = SearchPath::from_parts(["/nowhere"], None, Some(exe.as_path()));
        let msg = sp
            .resolve("some_plugin")
            .expect_err("not found")
            .to_string();
        let want = format!(
            "`cargo build --release -p some-plugin --target-dir {}`",
            target.display()
        );
        assert!(msg.contains(&want), "{msg}");
        // from an installed program, where to put it instead
        let installed =
            SearchPath::from_parts(["/nowhere"], None, Some(Path::new("/usr/bin/ballast")));
        let msg = installed
            .resolve("some_plugin")
            .expect_err("not found")
            .to_string();
        assert!(
            !msg.contains("cargo") && msg.contains("MBS_PLUGIN_PATH"),
            "{msg}"
        );
    }

    #[test]
    fn missing_explicit_path_names_the_path() {
        let sp = SearchPath::from_parts(Vec::<PathBuf>::new(), None, None);
        let err = sp.resolve("/nowhere/libx.so").expect_err("missing");
        assert!(
            matches!(err, PluginError::FileMissing { ref path } if path == Path::new("/nowhere/libx.so"))
        );
    }
}
