//! `mbs-plugin-host`: loads force-element plugins (dynamic libraries speaking the C ABI of
//! `mbs-plugin-api`) and adapts their elements to [`mbs_core::ForceElement`].
//!
//! * [`SearchPath`] turns a library spec from a model file (a path, or a bare name such as
//!   `"hysteretic_spring"`) into a file, in a documented search order.
//! * [`PluginRegistry`] loads each library once per canonical path and creates elements with
//!   parameters given by name.
//! * [`PluginLibrary`] is one loaded library: the validated copy of its tables (ABI version,
//!   table size, names, ports and required functions are checked before anything is called)
//!   and the loaded code.
//! * [`PluginForce`] is one instance of an element. It keeps its library loaded, calls the
//!   plugin's analytic Jacobian when there is one and falls back to
//!   [`mbs_core::force::finite_difference_jacobian`] when there is not.
//!
//! ```no_run
//! use mbs_plugin_host::{PluginRegistry, SearchPath};
//!
//! let registry = PluginRegistry::new();
//! let library = registry.load_from("hysteretic_spring", &SearchPath::new(["plugins"]))?;
//! let spring = registry.create_force(
//!     &library,
//!     "hysteretic_spring",
//!     &[("stiffness", 1e6), ("damping", 1e3), ("yield_force", 5e3), ("free_value", 0.0)],
//! )?;
//! assert_eq!(spring.kind(), "hysteretic_spring");
//! # Ok::<(), mbs_plugin_host::PluginError>(())
//! ```
//!
//! Errors are [`PluginError`]s that name the library path (and the symbol, element, parameter
//! or plugin function where relevant). At run time, a plugin's error or caught panic becomes an
//! [`mbs_core::ForceError`] naming the element and the library.
//!
//! Loading a library runs its initialisers and its code runs in-process: plugins are trusted
//! code. A plugin built with `panic = "abort"` cannot have its panics caught.

// calling into a dynamic library through raw function pointers is unsafe by nature; every
// unsafe block states the part of the ABI contract (see `mbs_plugin_api`) that makes it sound
#![allow(unsafe_code)]

mod cargo_build;
mod error;
mod force;
mod library;
mod registry;
mod search;

pub use cargo_build::CargoBuild;
pub use error::PluginError;
pub use force::PluginForce;
pub use library::{ElementInfo, PluginLibrary};
pub use mbs_plugin_api::{ABI_VERSION, ENTRY_SYMBOL};
pub use registry::{LibraryRef, PluginRegistry};
pub use search::{PLUGIN_PATH_VAR, SearchPath, library_file_name};
