//! The `#[repr(C)]` side of ABI version 1: the version, the entry symbol, the status codes,
//! the function types and the tables that cross the boundary.

use std::ffi::{c_char, c_void};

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
    /// `n_ports` bytes, each a [`PortKind`](crate::PortKind) (0 body or base, 1 joint
    /// coordinate).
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
