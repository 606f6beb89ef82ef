//! Test fixture: exports the plugin entry symbol, but its one table claims ABI version 999, as a
//! library built for a future host would. The host must refuse it before calling anything.
//!
//! The table is written by hand (no macro), the way a C plugin would write it.

// a hand-written C table needs `#[unsafe(no_mangle)]` and `extern "C"` functions
#![allow(unsafe_code)]

use mbs_plugin_api::{ForcePluginV1, RawInput, STATUS_ERROR};
use std::ffi::{c_char, c_void};

// every function refuses: the host must never get this far
unsafe extern "C" fn create(
    _: *const f64,
    _: usize,
    _: *mut *mut c_void,
    _: *mut c_char,
    _: usize,
) -> i32 {
    STATUS_ERROR
}
unsafe extern "C" fn destroy(_: *mut c_void) {}
unsafe extern "C" fn n_state(_: *const c_void, _: *mut usize, _: *mut c_char, _: usize) -> i32 {
    STATUS_ERROR
}
unsafe extern "C" fn init_state(
    _: *const c_void,
    _: *mut f64,
    _: usize,
    _: *mut c_char,
    _: usize,
) -> i32 {
    STATUS_ERROR
}
unsafe extern "C" fn eval(
    _: *const c_void,
    _: *const RawInput,
    _: *mut f64,
    _: *mut c_char,
    _: usize,
) -> i32 {
    STATUS_ERROR
}

static PORTS: [u8; 1] = [1];

static TABLES: [ForcePluginV1; 1] = [ForcePluginV1 {
    abi_version: 999,
    struct_size: size_of::<ForcePluginV1>(),
    name: c"future_element".as_ptr(),
    n_params: 0,
    param_names: std::ptr::null(),
    n_ports: 1,
    port_kinds: PORTS.as_ptr(),
    create,
    destroy,
    n_state,
    init_state,
    eval,
    jacobian: None,
    commit: None,
}];

/// The entry point, with a table of the wrong ABI version.
///
/// # Safety
///
/// `out_len` must be null or valid for a write of one `usize`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn mbs_force_plugins_v1(out_len: *mut usize) -> *const ForcePluginV1 {
    if !out_len.is_null() {
        // SAFETY: non-null and valid by the caller's promise.
        unsafe { out_len.write(TABLES.len()) };
    }
    TABLES.as_ptr()
}
