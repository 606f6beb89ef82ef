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

use std::ffi::{CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::OnceLock;

/// The version of the table layout and calling convention described in the crate docs.
pub const ABI_VERSION: u32 = 1;

/// The one symbol a plugin library exports, of type [`EntryFn`].
pub const ENTRY_SYMBOL: &std::ffi::CStr = c"mbs_force_plugins_v1";

/// The call succeeded; outputs are written.
pub const STATUS_OK: i32 = 0;
/// The call failed; a message is in the error buffer and outputs are unspecified.
pub const STATUS_ERROR: i32 = 1;
/// The plugin panicked and the panic was caught; a message is in the error buffer.
pub const STATUS_PANIC: i32 = 2;

/// The entry point: writes the number of tables to `out_len` and returns the first table, or
/// null on failure.
pub type EntryFn = unsafe extern "C" fn(out_len: *mut usize) -> *const ForcePluginV1;

/// Creates an instance from `n_params` values in [`ForcePluginV1::param_names`] order and writes
/// it to `out_instance`.
pub type CreateFn = unsafe extern "C" fn(
    params: *const f64,
    n_params: usize,
    out_instance: *mut *mut c_void,
    err: *mut c_char,
    err_cap: usize,
) -> i32;

/// Frees an instance made by [`CreateFn`].
pub type DestroyFn = unsafe extern "C" fn(instance: *mut c_void);

/// Writes the number of internal state values of an instance to `out`.
pub type NStateFn = unsafe extern "C" fn(
    instance: *const c_void,
    out: *mut usize,
    err: *mut c_char,
    err_cap: usize,
) -> i32;

/// Writes the initial internal state (`n_state` values) into a zero-filled `state`.
pub type InitStateFn = unsafe extern "C" fn(
    instance: *const c_void,
    state: *mut f64,
    n_state: usize,
    err: *mut c_char,
    err_cap: usize,
) -> i32;

/// Writes the generalized forces on the ports (`input.n` values) to `f_out`.
pub type EvalFn = unsafe extern "C" fn(
    instance: *const c_void,
    input: *const RawInput,
    f_out: *mut f64,
    err: *mut c_char,
    err_cap: usize,
) -> i32;

/// Writes `K = -df/dx` and `R = -df/dx'` (`n * n` values each, row-major) to `k_out`, `r_out`.
pub type JacobianFn = unsafe extern "C" fn(
    instance: *const c_void,
    input: *const RawInput,
    k_out: *mut f64,
    r_out: *mut f64,
    err: *mut c_char,
    err_cap: usize,
) -> i32;

/// At an accepted step of length `h` (s) that ends at `input`, writes the new internal state
/// (`n_state` values) to `state_out`.
pub type CommitFn = unsafe extern "C" fn(
    instance: *const c_void,
    input: *const RawInput,
    h: f64,
    state_out: *mut f64,
    err: *mut c_char,
    err_cap: usize,
) -> i32;

/// The inputs of one call, as raw pointers and lengths (frozen for ABI version 1).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct RawInput {
    /// Time (s).
    pub t: f64,
    /// Number of port coordinates: the length of `x`, `xd` and the force output.
    pub n: usize,
    /// Port coordinates in port order (m, rad).
    pub x: *const f64,
    /// Their rates (m/s, rad/s).
    pub xd: *const f64,
    /// Number of internal state values: the length of `state`.
    pub n_state: usize,
    /// The committed internal state; may be null when `n_state == 0`.
    pub state: *const f64,
}

/// What a port of an element is attached to, as a byte in [`ForcePluginV1::port_kinds`].
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PortKind {
    /// A body or the base: 3 coordinates, `u`, `w` (m) and `phi` (rad) of the centre of mass.
    Body = 0,
    /// A joint coordinate: 1 coordinate (m or rad).
    Dof = 1,
}

impl PortKind {
    /// Number of coordinates of a port of this kind.
    pub const fn size(self) -> usize {
        match self {
            PortKind::Body => 3,
            PortKind::Dof => 1,
        }
    }

    /// The kind encoded by a byte of [`ForcePluginV1::port_kinds`], if it is a known one.
    pub const fn from_u8(byte: u8) -> Option<Self> {
        match byte {
            0 => Some(PortKind::Body),
            1 => Some(PortKind::Dof),
            _ => None,
        }
    }
}

/// The table describing one force element (ABI version 1). All pointers refer to data owned by
/// the plugin that is immutable and valid until the library is unloaded.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ForcePluginV1 {
    /// Always [`ABI_VERSION`] for this layout. First field in every version.
    pub abi_version: u32,
    /// `size_of::<ForcePluginV1>()` as the plugin was compiled, the stride of the table array.
    /// Second field in every version.
    pub struct_size: usize,
    /// Element name, NUL terminated, unique within the library (e.g. `"hysteretic_spring"`).
    pub name: *const c_char,
    /// Number of parameters.
    pub n_params: usize,
    /// `n_params` NUL-terminated parameter names, in the order `create` receives the values.
    pub param_names: *const *const c_char,
    /// Number of ports.
    pub n_ports: usize,
    /// `n_ports` bytes, each a [`PortKind`] (0 body or base, 1 joint coordinate).
    pub port_kinds: *const u8,
    /// Required: makes an instance.
    pub create: CreateFn,
    /// Required: frees an instance.
    pub destroy: DestroyFn,
    /// Required: number of internal state values of an instance.
    pub n_state: NStateFn,
    /// Required: initial internal state.
    pub init_state: InitStateFn,
    /// Required: generalized forces.
    pub eval: EvalFn,
    /// Optional: analytic Jacobians; `None` makes the host use finite differences.
    pub jacobian: Option<JacobianFn>,
    /// Optional: state update at an accepted step; `None` means the state never changes.
    pub commit: Option<CommitFn>,
}

// SAFETY: a table only points to immutable data that lives as long as the library, and its
// functions are thread-safe by the contract in the crate docs.
unsafe impl Sync for ForcePluginV1 {}
// SAFETY: as above; moving the plain pointers to another thread changes nothing.
unsafe impl Send for ForcePluginV1 {}

/// The inputs of one call, as the safe side of [`RawInput`].
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    /// Time (s).
    pub t: f64,
    /// Port coordinates, concatenated in port order (m, rad).
    pub x: &'a [f64],
    /// Their rates (m/s, rad/s).
    pub xd: &'a [f64],
    /// The committed internal state (`n_state` values).
    pub state: &'a [f64],
}

/// A force element implemented in safe Rust; [`export_force_plugins!`] turns it into a
/// [`ForcePluginV1`] table.
///
/// The value made by [`ForcePlugin::create`] is the instance's *data*: it is immutable (every
/// method takes `&self`) and rebuildable from the parameters. Anything that evolves is declared
/// by [`ForcePlugin::n_state`] and kept by the host. Slices passed to the methods always have
/// the lengths the ports and `n_state` imply; the shims check that before calling. A panic in
/// any method is caught and reported to the host as a panic of that function.
pub trait ForcePlugin: Send + Sync + Sized + 'static {
    /// Element name, unique within the library; no NUL bytes.
    const NAME: &'static str;
    /// Parameter names, in the order [`ForcePlugin::create`] receives the values; unique, no
    /// NUL bytes.
    const PARAMS: &'static [&'static str];
    /// The ports the element is attached to, in order; at least one.
    const PORTS: &'static [PortKind];
    /// True when [`ForcePlugin::jacobian`] is implemented; otherwise the host uses finite
    /// differences.
    const HAS_JACOBIAN: bool = false;
    /// False when the state never changes, so the host need not call
    /// [`ForcePlugin::commit`] (it keeps the state as it is). Leave it `true` whenever
    /// `commit` is overridden.
    const HAS_COMMIT: bool = true;

    /// Makes an instance from the parameter values, one per [`ForcePlugin::PARAMS`] entry.
    /// A rejected value is reported as an `Err` naming the parameter.
    fn create(params: &[f64]) -> Result<Self, String>;

    /// Number of internal state values (default none). Must only depend on the parameters.
    fn n_state(&self) -> usize {
        0
    }

    /// Writes the initial internal state into `state`, which arrives zero-filled (default:
    /// leave the zeros).
    fn init_state(&self, _state: &mut [f64]) {}

    /// `(t, x, x', state) => f`: the generalized forces on the ports (N, N m), `f.len() == x.len()`.
    fn eval(&self, input: &Input<'_>, f: &mut [f64]) -> Result<(), String>;

    /// `K = -df/dx`, `R = -df/dx'`, row-major `n x n`. Only called when
    /// [`ForcePlugin::HAS_JACOBIAN`] is true.
    fn jacobian(&self, _input: &Input<'_>, _k: &mut [f64], _r: &mut [f64]) -> Result<(), String> {
        Err(format!(
            "{} sets HAS_JACOBIAN but does not implement jacobian",
            Self::NAME
        ))
    }

    /// At an accepted step of length `h` (s) ending at `input`, writes the new internal state
    /// (default: unchanged). This is the only place the state advances. Only called when
    /// [`ForcePlugin::HAS_COMMIT`] is true.
    fn commit(&self, input: &Input<'_>, _h: f64, state_out: &mut [f64]) -> Result<(), String> {
        state_out.copy_from_slice(input.state);
        Ok(())
    }
}

/// Generates the C shims for the given [`ForcePlugin`] types and the one exported symbol,
/// [`ENTRY_SYMBOL`]. Call it once per library, at the crate root, with every element type:
/// `export_force_plugins!(HystereticSpring, CubicBushing);`.
///
/// Names are checked at compile time: an element name or parameter name that is empty or holds
/// a NUL byte, duplicate parameter names, duplicate element names and elements without ports
/// are errors. The crate that calls the macro needs `#![allow(unsafe_code)]` because the
/// exported function is `#[unsafe(no_mangle)]`.
#[macro_export]
macro_rules! export_force_plugins {
    ($($plugin:ty),+ $(,)?) => {
        const _: () = {
            $( $crate::__private::check_plugin::<$plugin>(); )+
            $crate::__private::check_unique_names(&[$(<$plugin as $crate::ForcePlugin>::NAME),+]);
        };

        /// The plugin entry point (see `mbs_plugin_api::ENTRY_SYMBOL`).
        ///
        /// # Safety
        ///
        /// `out_len` must be null or valid for a write of one `usize`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn mbs_force_plugins_v1(
            out_len: *mut usize,
        ) -> *const $crate::ForcePluginV1 {
            static TABLES: ::std::sync::OnceLock<$crate::__private::Tables> =
                ::std::sync::OnceLock::new();
            // SAFETY: the caller upholds the contract on `out_len`.
            unsafe {
                $crate::__private::export(
                    &TABLES,
                    &[$($crate::__private::table::<$plugin>),+],
                    out_len,
                )
            }
        }
    };
}

/// Implementation details of [`export_force_plugins!`]; not a stable API.
#[doc(hidden)]
pub mod __private {
    use super::*;

    /// The tables of one library and the storage their pointers refer to.
    pub struct Tables {
        tables: Vec<ForcePluginV1>,
        // the NUL-terminated names and pointer arrays the tables point into; their heap
        // buffers never move while the `Tables` lives (in a static, forever)
        _names: Vec<CString>,
        _param_lists: Vec<Vec<*const c_char>>,
    }

    // SAFETY: built once, then only read.
    unsafe impl Sync for Tables {}
    // SAFETY: as above.
    unsafe impl Send for Tables {}

    /// Storage for the C strings of one table, filled by [`table`].
    pub struct Strings {
        names: Vec<CString>,
        param_lists: Vec<Vec<*const c_char>>,
    }

    fn c_string(s: &str, strings: &mut Strings) -> *const c_char {
        // names are checked for NUL bytes at compile time; an empty string is the fallback
        let c = CString::new(s).unwrap_or_default();
        let ptr = c.as_ptr();
        strings.names.push(c);
        ptr
    }

    /// Builds the table of one element type.
    pub fn table<T: ForcePlugin>(strings: &mut Strings) -> ForcePluginV1 {
        let name = c_string(T::NAME, strings);
        let params: Vec<*const c_char> = T::PARAMS.iter().map(|p| c_string(p, strings)).collect();
        let param_names = params.as_ptr();
        strings.param_lists.push(params);
        ForcePluginV1 {
            abi_version: ABI_VERSION,
            struct_size: size_of::<ForcePluginV1>(),
            name,
            n_params: T::PARAMS.len(),
            param_names,
            n_ports: T::PORTS.len(),
            // `PortKind` is `repr(u8)`, so the slice is the byte array the ABI wants
            port_kinds: T::PORTS.as_ptr().cast::<u8>(),
            create: shim_create::<T>,
            destroy: shim_destroy::<T>,
            n_state: shim_n_state::<T>,
            init_state: shim_init_state::<T>,
            eval: shim_eval::<T>,
            jacobian: if T::HAS_JACOBIAN {
                Some(shim_jacobian::<T>)
            } else {
                None
            },
            commit: if T::HAS_COMMIT {
                Some(shim_commit::<T>)
            } else {
                None
            },
        }
    }

    /// Body of the exported entry point: builds the tables once and hands them out.
    ///
    /// # Safety
    ///
    /// `out_len` must be null or valid for a write of one `usize`.
    pub unsafe fn export(
        cell: &'static OnceLock<Tables>,
        builders: &[fn(&mut Strings) -> ForcePluginV1],
        out_len: *mut usize,
    ) -> *const ForcePluginV1 {
        let built = catch_unwind(AssertUnwindSafe(|| {
            cell.get_or_init(|| {
                let mut strings = Strings {
                    names: Vec::new(),
                    param_lists: Vec::new(),
                };
                let tables = builders.iter().map(|b| b(&mut strings)).collect();
                Tables {
                    tables,
                    _names: strings.names,
                    _param_lists: strings.param_lists,
                }
            })
        }));
        let (ptr, len) = match built {
            Ok(t) => (t.tables.as_ptr(), t.tables.len()),
            Err(payload) => {
                drop_payload(payload);
                (std::ptr::null(), 0)
            }
        };
        if !out_len.is_null() {
            // SAFETY: non-null, and the caller promised it is valid for a write.
            unsafe { out_len.write(len) };
        }
        ptr
    }

    // ---------------------------------------------------------------------------------------
    // compile-time checks of the names

    const fn bytes_eq(a: &[u8], b: &[u8]) -> bool {
        if a.len() != b.len() {
            return false;
        }
        let mut i = 0;
        while i < a.len() {
            if a[i] != b[i] {
                return false;
            }
            i += 1;
        }
        true
    }

    const fn valid_name(s: &str) -> bool {
        let b = s.as_bytes();
        if b.is_empty() {
            return false;
        }
        let mut i = 0;
        while i < b.len() {
            if b[i] == 0 {
                return false;
            }
            i += 1;
        }
        true
    }

    const fn has_duplicates(names: &[&str]) -> bool {
        let mut i = 0;
        while i < names.len() {
            let mut j = i + 1;
            while j < names.len() {
                if bytes_eq(names[i].as_bytes(), names[j].as_bytes()) {
                    return true;
                }
                j += 1;
            }
            i += 1;
        }
        false
    }

    /// Fails compilation when an element's names or ports break the rules of the ABI.
    pub const fn check_plugin<T: ForcePlugin>() {
        assert!(
            valid_name(T::NAME),
            "a plugin element name must be non-empty and hold no NUL byte"
        );
        let mut i = 0;
        while i < T::PARAMS.len() {
            assert!(
                valid_name(T::PARAMS[i]),
                "a plugin parameter name must be non-empty and hold no NUL byte"
            );
            i += 1;
        }
        assert!(
            !has_duplicates(T::PARAMS),
            "plugin parameter names must be unique"
        );
        assert!(
            !T::PORTS.is_empty(),
            "a plugin element needs at least one port"
        );
    }

    /// Fails compilation when two elements of a library share a name.
    pub const fn check_unique_names(names: &[&str]) {
        assert!(
            !has_duplicates(names),
            "plugin element names must be unique within a library"
        );
    }

    // ---------------------------------------------------------------------------------------
    // the shims

    fn n_coords<T: ForcePlugin>() -> usize {
        T::PORTS.iter().map(|p| p.size()).sum()
    }

    /// Writes `msg` into the host's buffer, truncated at a character boundary, NUL terminated.
    ///
    /// # Safety
    ///
    /// `err` must be null or valid for writes of `cap` bytes.
    unsafe fn write_error(err: *mut c_char, cap: usize, msg: &str) {
        if err.is_null() || cap == 0 {
            return;
        }
        let mut len = msg.len().min(cap - 1);
        while !msg.is_char_boundary(len) {
            len -= 1;
        }
        // SAFETY: `len + 1 <= cap` bytes, inside the buffer the caller vouched for; the
        // message is ours, so the two regions do not overlap.
        unsafe {
            std::ptr::copy_nonoverlapping(msg.as_ptr(), err.cast::<u8>(), len);
            err.add(len).write(0);
        }
    }

    // the message of a panic; the payload is dropped under its own guard, since a payload
    // whose destructor panics would otherwise unwind out of the shim
    fn payload_message(payload: Box<dyn std::any::Any + Send>) -> String {
        let msg = if let Some(s) = payload.downcast_ref::<&str>() {
            (*s).to_owned()
        } else if let Some(s) = payload.downcast_ref::<String>() {
            s.clone()
        } else {
            "a panic with a non-string payload".to_owned()
        };
        drop_payload(payload);
        msg
    }

    fn drop_payload(payload: Box<dyn std::any::Any + Send>) {
        if let Err(again) = catch_unwind(AssertUnwindSafe(move || drop(payload))) {
            std::mem::forget(again);
        }
    }

    /// Runs `body` with panics caught and maps the outcome to a status and a message.
    ///
    /// # Safety
    ///
    /// `err` must be null or valid for writes of `cap` bytes.
    unsafe fn guarded(
        err: *mut c_char,
        cap: usize,
        body: impl FnOnce() -> Result<(), String>,
    ) -> i32 {
        let (status, msg) = match catch_unwind(AssertUnwindSafe(body)) {
            Ok(Ok(())) => return STATUS_OK,
            Ok(Err(msg)) => (STATUS_ERROR, msg),
            Err(payload) => (STATUS_PANIC, payload_message(payload)),
        };
        // SAFETY: forwarded from the caller.
        unsafe { write_error(err, cap, &msg) };
        status
    }

    /// A slice from a host pointer, checked for null.
    ///
    /// # Safety
    ///
    /// Unless null, `ptr` must be valid for reads of `len` values for `'a`.
    unsafe fn slice<'a>(ptr: *const f64, len: usize, what: &str) -> Result<&'a [f64], String> {
        if len == 0 {
            return Ok(&[]);
        }
        if ptr.is_null() {
            return Err(format!("{what} is null but should hold {len} values"));
        }
        // SAFETY: non-null and valid for `len` reads by the caller's promise.
        Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
    }

    /// A mutable slice from a host pointer, checked for null.
    ///
    /// # Safety
    ///
    /// Unless null, `ptr` must be valid for reads and writes of `len` values for `'a` and not
    /// aliased by anything else the call reads.
    unsafe fn slice_mut<'a>(
        ptr: *mut f64,
        len: usize,
        what: &str,
    ) -> Result<&'a mut [f64], String> {
        if len == 0 {
            return Ok(&mut []);
        }
        if ptr.is_null() {
            return Err(format!("{what} is null but should hold {len} values"));
        }
        // SAFETY: non-null, valid and unaliased by the caller's promise.
        Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
    }

    /// The instance and the inputs of one call, checked against the element's sizes.
    ///
    /// # Safety
    ///
    /// `instance` must come from this element's `create` and not be destroyed; `input` must be
    /// null or point to a `RawInput` whose arrays are valid for their lengths.
    unsafe fn unpack<'a, T: ForcePlugin>(
        instance: *const c_void,
        input: *const RawInput,
    ) -> Result<(&'a T, Input<'a>), String> {
        if instance.is_null() {
            return Err("the instance is null".to_owned());
        }
        if input.is_null() {
            return Err("the input is null".to_owned());
        }
        // SAFETY: a live instance of `T` and a valid input, by the caller's promise.
        let (me, raw) = unsafe { (&*instance.cast::<T>(), &*input) };
        let n = n_coords::<T>();
        if raw.n != n {
            return Err(format!(
                "{} expects {n} port coordinates, got {}",
                T::NAME,
                raw.n
            ));
        }
        let n_state = me.n_state();
        if raw.n_state != n_state {
            return Err(format!(
                "{} expects {n_state} state values, got {}",
                T::NAME,
                raw.n_state
            ));
        }
        // SAFETY: lengths as the caller promised.
        let input = unsafe {
            Input {
                t: raw.t,
                x: slice(raw.x, n, "x")?,
                xd: slice(raw.xd, n, "xd")?,
                state: slice(raw.state, n_state, "state")?,
            }
        };
        Ok((me, input))
    }

    /// See [`CreateFn`].
    ///
    /// # Safety
    ///
    /// As the crate-level contract for `create`.
    pub unsafe extern "C" fn shim_create<T: ForcePlugin>(
        params: *const f64,
        n_params: usize,
        out_instance: *mut *mut c_void,
        err: *mut c_char,
        err_cap: usize,
    ) -> i32 {
        // SAFETY: the host's pointers are valid for the lengths it passes.
        unsafe {
            guarded(err, err_cap, || {
                if out_instance.is_null() {
                    return Err("out_instance is null".to_owned());
                }
                if n_params != T::PARAMS.len() {
                    return Err(format!(
                        "{} expects {} parameters, got {n_params}",
                        T::NAME,
                        T::PARAMS.len()
                    ));
                }
                let params = slice(params, n_params, "params")?;
                let me = T::create(params)?;
                out_instance.write(Box::into_raw(Box::new(me)).cast::<c_void>());
                Ok(())
            })
        }
    }

    /// See [`DestroyFn`].
    ///
    /// # Safety
    ///
    /// `instance` must be null or come from this element's `create`, and not be used again.
    pub unsafe extern "C" fn shim_destroy<T: ForcePlugin>(instance: *mut c_void) {
        if instance.is_null() {
            return;
        }
        // SAFETY: made by `Box::into_raw` in `shim_create::<T>`, freed only here, once.
        let me = unsafe { Box::from_raw(instance.cast::<T>()) };
        if let Err(payload) = catch_unwind(AssertUnwindSafe(move || drop(me))) {
            drop_payload(payload);
        }
    }

    /// See [`NStateFn`].
    ///
    /// # Safety
    ///
    /// As the crate-level contract for `n_state`.
    pub unsafe extern "C" fn shim_n_state<T: ForcePlugin>(
        instance: *const c_void,
        out: *mut usize,
        err: *mut c_char,
        err_cap: usize,
    ) -> i32 {
        // SAFETY: a live instance and a valid `out`, by the contract.
        unsafe {
            guarded(err, err_cap, || {
                if instance.is_null() || out.is_null() {
                    return Err("null instance or output".to_owned());
                }
                out.write((*instance.cast::<T>()).n_state());
                Ok(())
            })
        }
    }

    /// See [`InitStateFn`].
    ///
    /// # Safety
    ///
    /// As the crate-level contract for `init_state`.
    pub unsafe extern "C" fn shim_init_state<T: ForcePlugin>(
        instance: *const c_void,
        state: *mut f64,
        n_state: usize,
        err: *mut c_char,
        err_cap: usize,
    ) -> i32 {
        // SAFETY: a live instance and a valid state array, by the contract.
        unsafe {
            guarded(err, err_cap, || {
                if instance.is_null() {
                    return Err("the instance is null".to_owned());
                }
                let me = &*instance.cast::<T>();
                if n_state != me.n_state() {
                    return Err(format!(
                        "{} expects {} state values, got {n_state}",
                        T::NAME,
                        me.n_state()
                    ));
                }
                me.init_state(slice_mut(state, n_state, "state")?);
                Ok(())
            })
        }
    }

    /// See [`EvalFn`].
    ///
    /// # Safety
    ///
    /// As the crate-level contract for `eval`.
    pub unsafe extern "C" fn shim_eval<T: ForcePlugin>(
        instance: *const c_void,
        input: *const RawInput,
        f_out: *mut f64,
        err: *mut c_char,
        err_cap: usize,
    ) -> i32 {
        // SAFETY: a live instance, a valid input and output, by the contract.
        unsafe {
            guarded(err, err_cap, || {
                let (me, input) = unpack::<T>(instance, input)?;
                let f = slice_mut(f_out, input.x.len(), "f_out")?;
                me.eval(&input, f)
            })
        }
    }

    /// See [`JacobianFn`].
    ///
    /// # Safety
    ///
    /// As the crate-level contract for `jacobian`.
    pub unsafe extern "C" fn shim_jacobian<T: ForcePlugin>(
        instance: *const c_void,
        input: *const RawInput,
        k_out: *mut f64,
        r_out: *mut f64,
        err: *mut c_char,
        err_cap: usize,
    ) -> i32 {
        // SAFETY: a live instance, a valid input and outputs, by the contract.
        unsafe {
            guarded(err, err_cap, || {
                let (me, input) = unpack::<T>(instance, input)?;
                let nn = input.x.len() * input.x.len();
                let k = slice_mut(k_out, nn, "k_out")?;
                let r = slice_mut(r_out, nn, "r_out")?;
                me.jacobian(&input, k, r)
            })
        }
    }

    /// See [`CommitFn`].
    ///
    /// # Safety
    ///
    /// As the crate-level contract for `commit`.
    pub unsafe extern "C" fn shim_commit<T: ForcePlugin>(
        instance: *const c_void,
        input: *const RawInput,
        h: f64,
        state_out: *mut f64,
        err: *mut c_char,
        err_cap: usize,
    ) -> i32 {
        // SAFETY: a live instance, a valid input and output, by the contract.
        unsafe {
            guarded(err, err_cap, || {
                let (me, input) = unpack::<T>(instance, input)?;
                let out = slice_mut(state_out, input.state.len(), "state_out")?;
                me.commit(&input, h, out)
            })
        }
    }
}
