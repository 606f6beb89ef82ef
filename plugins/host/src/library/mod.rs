//! One loaded plugin library: the validated copy of its tables and the code they point into.
//!
//! Loading the file and looking up its entry symbol happen here; the tables are validated in
//! `tables` and elements are created in `create`.

mod create;
mod element;
mod tables;

pub use element::ElementInfo;
pub(crate) use element::Entry;

use crate::error::PluginError;
use mbs_plugin_api::{ENTRY_SYMBOL, EntryFn};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use tables::parse_tables;

/// The canonical form of a library path, or the error that says it is missing.
pub(crate) fn canonical(path: &Path) -> Result<PathBuf, PluginError> {
    std::fs::canonicalize(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => PluginError::FileMissing {
            path: path.to_owned(),
        },
        _ => PluginError::LoadFailed {
            path: path.to_owned(),
            message: e.to_string(),
        },
    })
}

/// A loaded plugin library: its canonical path, the validated description of its elements and
/// the loaded code. Elements created from it hold an `Arc` to it, so the code is never unloaded
/// while an element lives; it is unloaded when the last `Arc` goes.
pub struct PluginLibrary {
    path: PathBuf,
    elements: Vec<ElementInfo>,
    entries: Vec<Entry>,
    // the code every function pointer in `entries` points into; kept last so it is dropped
    // (unloaded) after everything else
    _library: libloading::Library,
}

impl std::fmt::Debug for PluginLibrary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginLibrary")
            .field("path", &self.path)
            .field("elements", &self.elements)
            .finish_non_exhaustive()
    }
}

impl PluginLibrary {
    /// Loads the library at `path`, calls its entry symbol and validates every table.
    ///
    /// Loading runs the library's initialisers: load trusted files only. On Linux a path that
    /// is already loaded in the process is not reloaded, even if the file was rebuilt.
    pub fn open(path: impl AsRef<Path>) -> Result<Arc<Self>, PluginError> {
        let path = canonical(path.as_ref())?;
        // SAFETY: loading runs the library's initialisers; plugins are trusted code by
        // contract (see the crate docs).
        let library =
            unsafe { libloading::Library::new(&path) }.map_err(|e| PluginError::LoadFailed {
                path: path.clone(),
                message: e.to_string(),
            })?;
        // SAFETY: the symbol has the type `EntryFn` by the ABI contract.
        let entry = unsafe { library.get::<EntryFn>(ENTRY_SYMBOL) }.map_err(|e| {
            PluginError::MissingSymbol {
                path: path.clone(),
                symbol: ENTRY_SYMBOL.to_string_lossy().into_owned(),
                message: e.to_string(),
            }
        })?;
        let mut len = 0usize;
        // SAFETY: the entry point's contract: a valid `out_len`, the result valid while the
        // library is loaded (it is, for as long as `library` lives).
        let tables = unsafe { entry(&mut len) };
        // SAFETY: as above; the tables are laid out as the ABI describes.
        let parsed = unsafe { parse_tables(&path, tables, len) }?;
        let (elements, entries) = parsed.into_iter().unzip();
        Ok(Arc::new(Self {
            path,
            elements,
            entries,
            _library: library,
        }))
    }

    /// The canonical path of the library file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The elements the library provides, in table order.
    pub fn elements(&self) -> &[ElementInfo] {
        &self.elements
    }

    /// The names of the elements, in table order.
    pub fn element_names(&self) -> Vec<&str> {
        self.elements.iter().map(|e| e.name.as_str()).collect()
    }

    /// The element of that name, if the library has one.
    pub fn element(&self, name: &str) -> Option<&ElementInfo> {
        self.elements.iter().find(|e| e.name == name)
    }

    pub(crate) fn entry(&self, index: usize) -> &Entry {
        &self.entries[index]
    }

    pub(crate) fn info(&self, index: usize) -> &ElementInfo {
        &self.elements[index]
    }
}
