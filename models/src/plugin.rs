//! The one place that talks to the plugin host: a `kind = "plugin"` force becomes a
//! [`ForceElement`] made by a dynamic library.

use mbs_core::ForceElement;
use mbs_plugin_host::{PluginError, PluginRegistry, SearchPath};
use std::path::{Path, PathBuf};

/// What the loader asks of the plugin host.
pub(crate) struct PluginRequest<'a> {
    /// The library as written: a path (relative to the model file) or a bare name.
    pub library: &'a str,
    /// The element's name inside the library.
    pub element: &'a str,
    /// Named parameters.
    pub params: &'a [(String, f64)],
    /// Directories searched for bare names, before the model file's directory and the host's
    /// own (`MBS_PLUGIN_PATH`, next to the executable).
    pub search_dirs: &'a [PathBuf],
    /// Directory of the model file.
    pub model_dir: &'a Path,
}

/// Which key of the `[[forces]]` entry is at fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Fault {
    Library,
    Element,
    Params,
}

/// Why the host could not make the element.
#[derive(Debug)]
pub(crate) struct PluginFailure {
    /// The host's message (it names the library path and the symbol).
    pub message: String,
    /// The key to point at.
    pub fault: Fault,
}

/// The library file for a request written as a path (with a directory separator): relative
/// paths are taken from the model file's directory. Bare names (even `libx.so`) are searched.
pub(crate) fn library_path(req: &PluginRequest<'_>) -> Option<PathBuf> {
    let p = Path::new(req.library);
    if p.is_absolute() {
        Some(p.to_path_buf())
    } else if p.components().count() > 1 {
        Some(req.model_dir.join(p))
    } else {
        None
    }
}

/// Loads the library (once per registry) and creates the element.
pub(crate) fn create_force(
    registry: &PluginRegistry,
    req: &PluginRequest<'_>,
) -> Result<Box<dyn ForceElement>, PluginFailure> {
    let library = match library_path(req) {
        Some(path) => registry.load(&path),
        None => {
            let mut dirs = req.search_dirs.to_vec();
            dirs.push(req.model_dir.to_path_buf());
            registry.load_from(req.library, &SearchPath::new(dirs))
        }
    }
    .map_err(|e| PluginFailure {
        message: e.to_string(),
        fault: Fault::Library,
    })?;
    registry
        .create_force(&library, req.element, req.params)
        .map_err(|e| PluginFailure {
            fault: match e {
                PluginError::UnknownElement { .. } => Fault::Element,
                PluginError::UnknownParameter { .. }
                | PluginError::MissingParameter { .. }
                | PluginError::DuplicateParameter { .. }
                | PluginError::CreateFailed { .. } => Fault::Params,
                _ => Fault::Element,
            },
            message: e.to_string(),
        })
}
