//! The export macro and what it expands to at run time: the tables of a library, built once
//! and handed out by the entry symbol.

use crate::guard::drop_payload;
use crate::shims::{
    shim_commit, shim_create, shim_destroy, shim_eval, shim_init_state, shim_jacobian, shim_n_state,
};
use crate::{ABI_VERSION, ForcePlugin, ForcePluginV1};
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::OnceLock;

/// Generates the C shims for the given [`ForcePlugin`] types and the one exported symbol,
/// [`ENTRY_SYMBOL`]. Call it once per library, at the crate root, with every element type:
/// `export_force_plugins!(HystereticSpring, CubicBushing);`.
///
/// Names are checked at compile time: an element name or parameter name that is empty or holds
/// a NUL byte, duplicate parameter names, duplicate element names and elements without ports
/// are errors. The crate that calls the macro needs `#![allow(unsafe_code)]` because the
/// exported function is `#[unsafe(no_mangle)]`.
///
/// [`ENTRY_SYMBOL`]: crate::ENTRY_SYMBOL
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
