//! `PluginRegistry`: the libraries loaded for one model, cached by canonical path.

use crate::error::PluginError;
use crate::library::{PluginLibrary, canonical};
use crate::search::SearchPath;
use mbs_core::ForceElement;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, MutexGuard};

/// Which library an element comes from: a path (loaded through the registry's cache) or a
/// library already loaded.
#[derive(Clone, Copy, Debug)]
pub enum LibraryRef<'a> {
    /// A path to the library file.
    Path(&'a Path),
    /// A loaded library.
    Handle(&'a Arc<PluginLibrary>),
}

impl<'a> From<&'a Path> for LibraryRef<'a> {
    fn from(p: &'a Path) -> Self {
        LibraryRef::Path(p)
    }
}

impl<'a> From<&'a PathBuf> for LibraryRef<'a> {
    fn from(p: &'a PathBuf) -> Self {
        LibraryRef::Path(p)
    }
}

impl<'a> From<&'a str> for LibraryRef<'a> {
    fn from(p: &'a str) -> Self {
        LibraryRef::Path(Path::new(p))
    }
}

impl<'a> From<&'a Arc<PluginLibrary>> for LibraryRef<'a> {
    fn from(l: &'a Arc<PluginLibrary>) -> Self {
        LibraryRef::Handle(l)
    }
}

/// The plugin libraries loaded so far, each loaded once per canonical path.
///
/// The registry is a cache, not an owner of last resort: elements keep their library alive by
/// themselves, so dropping the registry never unloads code a live element uses. It is `Sync`;
/// loading takes `&self`.
#[derive(Debug, Default)]
pub struct PluginRegistry {
    libraries: Mutex<Vec<Arc<PluginLibrary>>>,
}

impl PluginRegistry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    // the cache survives a panic elsewhere while it was locked: it is only ever appended to
    fn lock(&self) -> MutexGuard<'_, Vec<Arc<PluginLibrary>>> {
        self.libraries.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Loads the library at `path`, or returns the one already loaded from the same canonical
    /// path.
    pub fn load(&self, path: impl AsRef<Path>) -> Result<Arc<PluginLibrary>, PluginError> {
        let path = canonical(path.as_ref())?;
        let mut libraries = self.lock();
        if let Some(lib) = libraries.iter().find(|l| l.path() == path) {
            return Ok(Arc::clone(lib));
        }
        let lib = PluginLibrary::open(&path)?;
        libraries.push(Arc::clone(&lib));
        Ok(lib)
    }

    /// Resolves `spec` (a path or a bare name, see [`SearchPath::resolve`]) and loads it.
    pub fn load_from(
        &self,
        spec: &str,
        search: &SearchPath,
    ) -> Result<Arc<PluginLibrary>, PluginError> {
        self.load(search.resolve(spec)?)
    }

    /// The libraries loaded so far, in load order.
    pub fn libraries(&self) -> Vec<Arc<PluginLibrary>> {
        self.lock().clone()
    }

    /// The names of every element of every loaded library, in load order.
    pub fn element_names(&self) -> Vec<String> {
        self.lock()
            .iter()
            .flat_map(|l| l.elements().iter().map(|e| e.name().to_owned()))
            .collect()
    }

    /// Creates a force element from a library (loading it first when given by path), with
    /// parameters given by name (see [`PluginLibrary::create`]).
    pub fn create_force<'a, S: AsRef<str>>(
        &self,
        library: impl Into<LibraryRef<'a>>,
        element: &str,
        params: &[(S, f64)],
    ) -> Result<Box<dyn ForceElement>, PluginError> {
        let lib = match library.into() {
            LibraryRef::Path(p) => self.load(p)?,
            LibraryRef::Handle(l) => Arc::clone(l),
        };
        Ok(Box::new(lib.create(element, params)?))
    }
}
