//! Validation of the tables a plugin exports: every field is checked, in a fixed order, before
//! the host calls anything, and read through a mirror that tolerates null functions.

use super::{ElementInfo, Entry};
use crate::error::PluginError;
use mbs_core::PortKind;
use mbs_plugin_api::{
    ABI_VERSION, CommitFn, CreateFn, DestroyFn, ENTRY_SYMBOL, EvalFn, ForcePluginV1, InitStateFn,
    JacobianFn, NStateFn,
};
use std::ffi::c_char;
use std::mem::{align_of, offset_of, size_of};
use std::path::Path;

// sanity bounds on what a table may declare, so that garbage fails cleanly
const MAX_ELEMENTS: usize = 4096;
const MAX_PARAMS: usize = 1024;
const MAX_PORTS: usize = 64;
const MAX_NAME_LEN: usize = 256;

// `ForcePluginV1` with every function nullable: reading a plugin's table through it never
// materializes a null non-nullable function pointer, whatever the plugin wrote
#[repr(C)]
struct NullableTable {
    abi_version: u32,
    struct_size: usize,
    name: *const c_char,
    n_params: usize,
    param_names: *const *const c_char,
    n_ports: usize,
    port_kinds: *const u8,
    create: Option<CreateFn>,
    destroy: Option<DestroyFn>,
    n_state: Option<NStateFn>,
    init_state: Option<InitStateFn>,
    eval: Option<EvalFn>,
    jacobian: Option<JacobianFn>,
    commit: Option<CommitFn>,
}

const _: () = {
    assert!(size_of::<NullableTable>() == size_of::<ForcePluginV1>());
    assert!(align_of::<NullableTable>() == align_of::<ForcePluginV1>());
    assert!(offset_of!(NullableTable, struct_size) == offset_of!(ForcePluginV1, struct_size));
    assert!(offset_of!(NullableTable, port_kinds) == offset_of!(ForcePluginV1, port_kinds));
    assert!(offset_of!(NullableTable, create) == offset_of!(ForcePluginV1, create));
    assert!(offset_of!(NullableTable, eval) == offset_of!(ForcePluginV1, eval));
    assert!(offset_of!(NullableTable, commit) == offset_of!(ForcePluginV1, commit));
};

/// A NUL-terminated UTF-8 string from a plugin, read at most [`MAX_NAME_LEN`] bytes far.
///
/// # Safety
///
/// Unless null, `ptr` must be readable up to its NUL or [`MAX_NAME_LEN`] bytes.
unsafe fn read_name(ptr: *const c_char, what: &str) -> Result<String, String> {
    if ptr.is_null() {
        return Err(format!("{what} is a null pointer"));
    }
    let bytes = ptr.cast::<u8>();
    let mut len = 0;
    // SAFETY: each read is before the NUL or within the bound the caller vouched for.
    while unsafe { bytes.add(len).read() } != 0 {
        len += 1;
        if len == MAX_NAME_LEN {
            return Err(format!(
                "{what} is not NUL-terminated within {MAX_NAME_LEN} bytes"
            ));
        }
    }
    // SAFETY: the `len` bytes just read.
    let slice = unsafe { std::slice::from_raw_parts(bytes, len) };
    let name = std::str::from_utf8(slice).map_err(|e| format!("{what} is not UTF-8: {e}"))?;
    if name.is_empty() {
        return Err(format!("{what} is empty"));
    }
    Ok(name.to_owned())
}

/// Validates and copies the tables an entry point returned.
///
/// # Safety
///
/// Unless null, `tables` must point to `len` tables laid out as the ABI describes, whose
/// pointers are readable as the ABI describes.
pub(crate) unsafe fn parse_tables(
    path: &Path,
    tables: *const ForcePluginV1,
    len: usize,
) -> Result<Vec<(ElementInfo, Entry)>, PluginError> {
    let origin = Origin {
        path,
        symbol: ENTRY_SYMBOL.to_string_lossy().into_owned(),
    };
    check_array(&origin, tables, len)?;
    let base = tables.cast::<u8>();
    let mut stride = size_of::<ForcePluginV1>();
    let mut out: Vec<(ElementInfo, Entry)> = Vec::with_capacity(len);
    for index in 0..len {
        // SAFETY: within the array of `len` tables the caller vouched for; `stride` is the
        // plugin's own table size, checked below for the first table before it is used.
        let at = unsafe { base.add(index * stride) };
        // SAFETY: aligned (checked above, stride is a multiple of the alignment) and readable.
        let struct_size = unsafe { read_header(&origin, at, index) }?;
        stride = checked_stride(&origin, index, struct_size, stride)?;
        // SAFETY: at least `size_of::<ForcePluginV1>()` readable, aligned bytes (checked), read
        // through the nullable mirror.
        let raw = unsafe { at.cast::<NullableTable>().read() };
        // SAFETY: the table's pointers are readable by the caller's promise.
        let (info, entry) = unsafe { read_element(&origin, &raw, index) }?;
        if out.iter().any(|(known, _)| known.name == info.name) {
            return Err(origin.in_element(&info.name, "the name is used by two tables".to_owned()));
        }
        out.push((info, entry));
    }
    Ok(out)
}

// the library and symbol the tables came from, which every error names
struct Origin<'a> {
    path: &'a Path,
    symbol: String,
}

impl Origin<'_> {
    // a table that breaks the ABI, for that reason
    fn invalid(&self, reason: String) -> PluginError {
        PluginError::InvalidTable {
            path: self.path.to_owned(),
            symbol: self.symbol.clone(),
            reason,
        }
    }

    // as `invalid`, for a reason about the element of that name
    fn in_element(&self, name: &str, reason: String) -> PluginError {
        self.invalid(format!("element `{name}`: {reason}"))
    }
}

// the array as a whole: not null, a sane number of tables, aligned
fn check_array(
    origin: &Origin<'_>,
    tables: *const ForcePluginV1,
    len: usize,
) -> Result<(), PluginError> {
    if tables.is_null() {
        return Err(origin.invalid("the entry point returned a null table".to_owned()));
    }
    if len == 0 || len > MAX_ELEMENTS {
        return Err(origin.invalid(format!(
            "the entry point reports {len} elements (expected 1 to {MAX_ELEMENTS})"
        )));
    }
    if !tables
        .cast::<u8>()
        .addr()
        .is_multiple_of(align_of::<ForcePluginV1>())
    {
        return Err(origin.invalid("the table array is misaligned".to_owned()));
    }
    Ok(())
}

/// The `struct_size` of the table at `at`, once its `abi_version` is this host's and its size
/// is at least this host's [`ForcePluginV1`]. The first two fields keep their place in every
/// ABI version, so they are read alone, before anything else.
///
/// # Safety
///
/// `at` must be aligned for a [`ForcePluginV1`] and readable for its first two fields.
unsafe fn read_header(
    origin: &Origin<'_>,
    at: *const u8,
    index: usize,
) -> Result<usize, PluginError> {
    // SAFETY: aligned and readable by the caller's promise.
    let (abi_version, struct_size) = unsafe {
        (
            at.cast::<u32>().read(),
            at.add(offset_of!(ForcePluginV1, struct_size))
                .cast::<usize>()
                .read(),
        )
    };
    if abi_version != ABI_VERSION {
        return Err(PluginError::AbiMismatch {
            path: origin.path.to_owned(),
            symbol: origin.symbol.clone(),
            index,
            found: abi_version,
            expected: ABI_VERSION,
        });
    }
    if struct_size < size_of::<ForcePluginV1>() {
        return Err(PluginError::TableTooSmall {
            path: origin.path.to_owned(),
            symbol: origin.symbol.clone(),
            index,
            found: struct_size,
            expected: size_of::<ForcePluginV1>(),
        });
    }
    Ok(struct_size)
}

// the stride of the array: table 0's size, a multiple of the alignment, which every later
// table must repeat
fn checked_stride(
    origin: &Origin<'_>,
    index: usize,
    struct_size: usize,
    stride: usize,
) -> Result<usize, PluginError> {
    if index == 0 {
        if !struct_size.is_multiple_of(align_of::<ForcePluginV1>()) {
            return Err(origin.invalid(format!(
                "table size {struct_size} is not a multiple of its alignment"
            )));
        }
        Ok(struct_size)
    } else if struct_size != stride {
        Err(origin.invalid(format!(
            "table {index} is {struct_size} bytes but table 0 is {stride}"
        )))
    } else {
        Ok(stride)
    }
}

/// The description and functions of one table: its name, parameters, ports and functions, in
/// that order.
///
/// # Safety
///
/// The pointers of `raw` must be readable as the ABI describes.
unsafe fn read_element(
    origin: &Origin<'_>,
    raw: &NullableTable,
    index: usize,
) -> Result<(ElementInfo, Entry), PluginError> {
    // SAFETY: the table's string pointers are readable by the caller's promise.
    let name = unsafe { read_name(raw.name, &format!("the name of table {index}")) }
        .map_err(|reason| origin.invalid(reason))?;
    // SAFETY: as above, for the parameter names.
    let params = unsafe { read_params(origin, &name, raw) }?;
    // SAFETY: as above, for the port kinds.
    let ports = unsafe { read_ports(origin, &name, raw) }?;
    let entry = read_entry(origin, &name, raw)?;
    let info = ElementInfo {
        name,
        params,
        ports,
        has_jacobian: raw.jacobian.is_some(),
        has_commit: raw.commit.is_some(),
    };
    Ok((info, entry))
}

/// The parameter names of the element `name`, each valid and declared once.
///
/// # Safety
///
/// Unless null, `raw.param_names` must point to `raw.n_params` readable names.
unsafe fn read_params(
    origin: &Origin<'_>,
    name: &str,
    raw: &NullableTable,
) -> Result<Vec<String>, PluginError> {
    if raw.n_params > MAX_PARAMS {
        return Err(origin.in_element(name, format!("{} parameters is too many", raw.n_params)));
    }
    if raw.n_params > 0 && raw.param_names.is_null() {
        return Err(origin.in_element(name, "param_names is null".to_owned()));
    }
    let mut params: Vec<String> = Vec::with_capacity(raw.n_params);
    for i in 0..raw.n_params {
        // SAFETY: `n_params` readable pointers, each to a readable name.
        let p = unsafe {
            read_name(
                raw.param_names.add(i).read(),
                &format!("parameter name {i}"),
            )
        }
        .map_err(|reason| origin.in_element(name, reason))?;
        if params.contains(&p) {
            return Err(origin.in_element(name, format!("parameter `{p}` is declared twice")));
        }
        params.push(p);
    }
    Ok(params)
}

/// The port kinds of the element `name`, each a known one.
///
/// # Safety
///
/// Unless null, `raw.port_kinds` must point to `raw.n_ports` readable bytes.
unsafe fn read_ports(
    origin: &Origin<'_>,
    name: &str,
    raw: &NullableTable,
) -> Result<Vec<PortKind>, PluginError> {
    if raw.n_ports == 0 || raw.n_ports > MAX_PORTS {
        return Err(origin.in_element(
            name,
            format!("{} ports (expected 1 to {MAX_PORTS})", raw.n_ports),
        ));
    }
    if raw.port_kinds.is_null() {
        return Err(origin.in_element(name, "port_kinds is null".to_owned()));
    }
    let mut ports = Vec::with_capacity(raw.n_ports);
    for i in 0..raw.n_ports {
        // SAFETY: `n_ports` readable bytes.
        let byte = unsafe { raw.port_kinds.add(i).read() };
        ports.push(match mbs_plugin_api::PortKind::from_u8(byte) {
            Some(mbs_plugin_api::PortKind::Body) => PortKind::Body,
            Some(mbs_plugin_api::PortKind::Dof) => PortKind::Dof,
            None => {
                return Err(origin.in_element(
                    name,
                    format!(
                        "port {i} has unknown kind {byte} (expected 0 body or 1 joint coordinate)"
                    ),
                ));
            }
        });
    }
    Ok(ports)
}

// the functions of the element `name`, the required ones checked non-null
fn read_entry(origin: &Origin<'_>, name: &str, raw: &NullableTable) -> Result<Entry, PluginError> {
    let missing = |function: &str| origin.in_element(name, format!("{function} is null"));
    Ok(Entry {
        create: raw.create.ok_or_else(|| missing("create"))?,
        destroy: raw.destroy.ok_or_else(|| missing("destroy"))?,
        n_state: raw.n_state.ok_or_else(|| missing("n_state"))?,
        init_state: raw.init_state.ok_or_else(|| missing("init_state"))?,
        eval: raw.eval.ok_or_else(|| missing("eval"))?,
        jacobian: raw.jacobian,
        commit: raw.commit,
    })
}

#[cfg(test)]
mod tests;
