//! The errors of loading plugin libraries and creating their elements.

use std::path::PathBuf;

// `a`, `b`, `c` for an error message, or a note that there is nothing to list
fn list<T: std::fmt::Display>(items: &[T]) -> String {
    if items.is_empty() {
        return "(none)".to_owned();
    }
    items
        .iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn list_paths(items: &[PathBuf]) -> String {
    if items.is_empty() {
        return "(no directories)".to_owned();
    }
    items
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

// what to do about a library that was not found
fn not_found_advice(build: &Option<String>) -> String {
    let place =
        "put the file into one of these directories or into a directory listed in MBS_PLUGIN_PATH";
    match build {
        Some(cmd) => {
            format!("build its Cargo package next to this executable with `{cmd}`, or {place}")
        }
        None => place.to_owned(),
    }
}

/// Why a plugin library could not be loaded or one of its elements could not be created. Every
/// variant names the library path (canonical once the file has been found).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PluginError {
    /// The library file does not exist.
    #[error("plugin library {} does not exist", path.display())]
    FileMissing {
        /// The path as given.
        path: PathBuf,
    },

    /// A library given by bare name was not found in any search directory.
    #[error(
        "plugin library `{name}` (file `{file_name}`) was not found; searched: {}; {}",
        list_paths(searched),
        not_found_advice(build)
    )]
    NotFound {
        /// The name as given.
        name: String,
        /// The file name looked for, e.g. `libhysteretic_spring.so`.
        file_name: String,
        /// The directories searched, in order.
        searched: Vec<PathBuf>,
        /// The command that builds the Cargo package of that name next to the running
        /// executable, when it is a Cargo build's (`cargo build --release -p
        /// hysteretic-spring`).
        build: Option<String>,
    },

    /// The dynamic loader refused the file.
    #[error("cannot load plugin library {}: {message}", path.display())]
    LoadFailed {
        /// The library.
        path: PathBuf,
        /// The loader's message (from `dlopen` or the file system).
        message: String,
    },

    /// The library does not export the plugin entry symbol.
    #[error(
        "plugin library {} does not export the symbol `{symbol}` (is it a force-element plugin?): {message}",
        path.display()
    )]
    MissingSymbol {
        /// The library.
        path: PathBuf,
        /// The symbol looked up.
        symbol: String,
        /// The loader's message.
        message: String,
    },

    /// A table declares an ABI version this host does not implement.
    #[error(
        "plugin library {}: table {index} of `{symbol}` has ABI version {found}, this host implements version {expected}; rebuild the plugin against mbs-plugin-api",
        path.display()
    )]
    AbiMismatch {
        /// The library.
        path: PathBuf,
        /// The entry symbol.
        symbol: String,
        /// Index of the table in the library's array.
        index: usize,
        /// The version the table declares.
        found: u32,
        /// The version this host implements.
        expected: u32,
    },

    /// A table is smaller than the layout of this host's ABI version.
    #[error(
        "plugin library {}: table {index} of `{symbol}` is {found} bytes, smaller than the {expected} bytes of ABI version 1",
        path.display()
    )]
    TableTooSmall {
        /// The library.
        path: PathBuf,
        /// The entry symbol.
        symbol: String,
        /// Index of the table in the library's array.
        index: usize,
        /// The size the table declares (bytes).
        found: usize,
        /// The size this host needs (bytes).
        expected: usize,
    },

    /// The tables break the ABI contract in another way (null pointers, bad names, ...).
    #[error("plugin library {}: invalid table from `{symbol}`: {reason}", path.display())]
    InvalidTable {
        /// The library.
        path: PathBuf,
        /// The entry symbol.
        symbol: String,
        /// What is wrong.
        reason: String,
    },

    /// The library has no element of that name.
    #[error(
        "plugin library {} has no element `{element}`; available: {}",
        path.display(),
        list(available)
    )]
    UnknownElement {
        /// The library.
        path: PathBuf,
        /// The name asked for.
        element: String,
        /// The names it has.
        available: Vec<String>,
    },

    /// A parameter that the element does not declare.
    #[error(
        "plugin element `{element}` ({}) has no parameter `{parameter}`; expected: {}",
        path.display(),
        list(expected)
    )]
    UnknownParameter {
        /// The library.
        path: PathBuf,
        /// The element.
        element: String,
        /// The parameter given.
        parameter: String,
        /// The parameters the element declares.
        expected: Vec<String>,
    },

    /// A declared parameter that was not given.
    #[error(
        "plugin element `{element}` ({}) is missing parameter `{parameter}`; expected: {}",
        path.display(),
        list(expected)
    )]
    MissingParameter {
        /// The library.
        path: PathBuf,
        /// The element.
        element: String,
        /// The parameter missing.
        parameter: String,
        /// The parameters the element declares.
        expected: Vec<String>,
    },

    /// A parameter given twice.
    #[error(
        "plugin element `{element}` ({}) got parameter `{parameter}` twice; expected each of: {}",
        path.display(),
        list(expected)
    )]
    DuplicateParameter {
        /// The library.
        path: PathBuf,
        /// The element.
        element: String,
        /// The parameter repeated.
        parameter: String,
        /// The parameters the element declares.
        expected: Vec<String>,
    },

    /// The plugin's `create` refused the parameters.
    #[error("plugin element `{element}` ({}) could not be created: {message}", path.display())]
    CreateFailed {
        /// The library.
        path: PathBuf,
        /// The element.
        element: String,
        /// The plugin's message.
        message: String,
    },

    /// A plugin function panicked while an element was being created (the panic was caught
    /// inside the plugin).
    #[error("plugin element `{element}` ({}) panicked in `{function}`: {message}", path.display())]
    Panicked {
        /// The library.
        path: PathBuf,
        /// The element.
        element: String,
        /// The plugin function, e.g. `create` or `init_state`.
        function: &'static str,
        /// The panic message.
        message: String,
    },

    /// A plugin function other than `create` failed while an element was being created.
    #[error("plugin element `{element}` ({}) failed in `{function}`: {message}", path.display())]
    CallFailed {
        /// The library.
        path: PathBuf,
        /// The element.
        element: String,
        /// The plugin function, e.g. `n_state`.
        function: &'static str,
        /// The plugin's message.
        message: String,
    },
}
