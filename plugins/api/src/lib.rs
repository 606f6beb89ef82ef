//! `mbs-plugin-api`: the C ABI of force-element plugins, version 1.
//!
//! A plugin is a dynamic library (`crate-type = ["cdylib"]`) that exports **one** symbol,
//! [`ENTRY_SYMBOL`] (`mbs_force_plugins_v1`), of type [`EntryFn`]. It returns a static array of
//! [`ForcePluginV1`] tables, one per force element the library provides. Only `#[repr(C)]` data
//! and `extern "C"` functions cross the boundary: Rust's own ABI (trait objects, `String`, `Vec`,
//! `Result`) is not stable between compilers, so it never does.
//!
//! Plugin authors do not write any of that by hand. They implement the safe trait
//! [`ForcePlugin`] and call [`export_force_plugins!`], which generates the shims and the entry
//! symbol and catches every panic:
//!
//! ```
//! // the exported entry symbol is `#[unsafe(no_mangle)]`
//! #![allow(unsafe_code)]
//!
//! use mbs_plugin_api::{ForcePlugin, Input, PortKind, export_force_plugins};
//!
//! /// A linear spring on one joint coordinate: `f = -stiffness q` (N).
//! pub struct Linear {
//!     stiffness: f64,
//! }
//!
//! impl ForcePlugin for Linear {
//!     const NAME: &'static str = "linear";
//!     const PARAMS: &'static [&'static str] = &["stiffness"];
//!     const PORTS: &'static [PortKind] = &[PortKind::Dof];
//!
//!     fn create(p: &[f64]) -> Result<Self, String> {
//!         Ok(Self { stiffness: p[0] })
//!     }
//!
//!     fn eval(&self, input: &Input<'_>, f: &mut [f64]) -> Result<(), String> {
//!         f[0] = -self.stiffness * input.x[0];
//!         Ok(())
//!     }
//! }
//!
//! export_force_plugins!(Linear);
//! # fn main() {
//! #     let mut n = 0;
//! #     // SAFETY: a valid out pointer.
//! #     let tables = unsafe { mbs_force_plugins_v1(&mut n) };
//! #     assert!(!tables.is_null() && n == 1);
//! # }
//! ```
//!
//! # The ABI contract (version [`ABI_VERSION`] = 1)
//!
//! **Discovery.** The host calls [`ENTRY_SYMBOL`] with a valid `*mut usize`. The plugin writes
//! the number of tables and returns a pointer to the first one, or null (and `0`) on failure.
//! The array is owned by the plugin, immutable, and valid until the library is unloaded.
//! Entries are laid out [`ForcePluginV1::struct_size`] bytes apart: a host steps through the
//! array by `struct_size`, never by its own `size_of`, so that later minor versions may append
//! fields. The first two fields, `abi_version` and `struct_size`, keep their place in every
//! version; a host reads them first and rejects a table whose `abi_version` it does not know or
//! whose `struct_size` is smaller than its own [`ForcePluginV1`].
//!
//! **Ports and sizes.** An element is attached to ports ([`PortKind`]): a body or the base has 3
//! coordinates (`u`, `w` of the centre of mass in m, `phi` in rad), a joint coordinate has 1.
//! All per-call arrays have `n` = the sum of the port sizes, in port order; `k_out` and `r_out`
//! have `n * n` values, row-major. The internal state has `n_state` values.
//!
//! **Parameters.** The host resolves parameters by name and passes their values in the order of
//! [`ForcePluginV1::param_names`] to `create`. The plugin copies what it needs; the array is only
//! valid during the call.
//!
//! **Ownership.** `create` allocates the instance inside the plugin and returns it through
//! `out_instance`; only the plugin's `destroy` frees it, exactly once, after every other call on
//! that instance has returned. Every array passed to a call (inputs, outputs, the error buffer)
//! is allocated and freed by the host and is valid only for the duration of that call; the
//! plugin never keeps a pointer to it.
//!
//! **State versus data.** An instance is *data*: immutable after `create`, rebuildable from the
//! parameters, never saved. Everything that evolves is *state*: `n_state` values that live in
//! the host's simulation state (and its checkpoints). `eval` and `jacobian` read the committed
//! state and never change it; `commit` writes the state for an accepted step into `state_out`.
//! `n_state` and `init_state` are pure functions of the parameters.
//!
//! **Errors.** Every fallible call returns a status: [`STATUS_OK`], [`STATUS_ERROR`] or
//! [`STATUS_PANIC`]. On anything but `STATUS_OK` the plugin writes a UTF-8 message, NUL
//! terminated and truncated to fit, into the host's `err` buffer of `err_cap` bytes (when `err`
//! is non-null and `err_cap > 0`). Using a per-call buffer instead of a "last error" slot keeps
//! error reporting correct when several threads call one instance at once.
//!
//! **Panics.** A panic that unwinds out of an `extern "C"` function aborts the process, so every
//! shim catches it with [`std::panic::catch_unwind`] and returns [`STATUS_PANIC`]. A plugin built
//! with `panic = "abort"` cannot be caught: it takes the host down with it. `destroy` has no
//! status; a panic inside it is caught and discarded.
//!
//! **Threads.** An instance is `Send + Sync`: the host may create and destroy it on any thread,
//! and may call `n_state`, `init_state`, `eval`, `jacobian` and `commit` concurrently from
//! several threads, on the same instance or on distinct ones.
//!
//! **Unloading.** The host keeps the library loaded while any instance is alive.

// the shims behind the C ABI have to dereference the raw pointers the host passes in; every
// unsafe block states which part of the contract above makes it sound
#![allow(unsafe_code)]

mod abi;
mod checks;
mod export;
mod guard;
mod plugin;
mod port;
mod shims;

pub use abi::{
    ABI_VERSION, CommitFn, CreateFn, DestroyFn, ENTRY_SYMBOL, EntryFn, EvalFn, ForcePluginV1,
    InitStateFn, JacobianFn, NStateFn, RawInput, STATUS_ERROR, STATUS_OK, STATUS_PANIC,
};
pub use plugin::{ForcePlugin, Input};
pub use port::PortKind;

/// Implementation details of [`export_force_plugins!`]; not a stable API.
#[doc(hidden)]
pub mod __private {
    pub use crate::checks::{check_plugin, check_unique_names};
    pub use crate::export::{Strings, Tables, export, table};
    pub use crate::shims::{
        shim_commit, shim_create, shim_destroy, shim_eval, shim_init_state, shim_jacobian,
        shim_n_state,
    };
}
