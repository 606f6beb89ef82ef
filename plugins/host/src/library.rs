//! One loaded plugin library: the validated copy of its tables and the code they point into.

use crate::error::PluginError;
use crate::force::{Call, ErrorBuffer, PluginForce};
use mbs_core::PortKind;
use mbs_plugin_api::{
    ABI_VERSION, CommitFn, CreateFn, DestroyFn, ENTRY_SYMBOL, EntryFn, EvalFn, ForcePluginV1,
    InitStateFn, JacobianFn, NStateFn,
};
use std::ffi::{c_char, c_void};
use std::mem::{align_of, offset_of, size_of};
use std::path::{Path, PathBuf};
use std::ptr::NonNull;
use std::sync::Arc;

// sanity bounds on what a table may declare, so that garbage fails cleanly
const MAX_ELEMENTS: usize = 4096;
const MAX_PARAMS: usize = 1024;
const MAX_PORTS: usize = 64;
const MAX_NAME_LEN: usize = 256;
const MAX_STATE: usize = 1 << 20;

/// What the host knows about one element of a library, read from its table.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementInfo {
    name: String,
    params: Vec<String>,
    ports: Vec<PortKind>,
    has_jacobian: bool,
    has_commit: bool,
}

impl ElementInfo {
    /// The element's name, unique within its library.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The parameter names, in the order the plugin receives the values.
    pub fn params(&self) -> &[String] {
        &self.params
    }

    /// The kind of attachment of each port, in order.
    pub fn ports(&self) -> &[PortKind] {
        &self.ports
    }

    /// Number of port coordinates: 3 per body port, 1 per joint-coordinate port.
    pub fn n_coords(&self) -> usize {
        self.ports
            .iter()
            .map(|p| match p {
                PortKind::Body => 3,
                PortKind::Dof => 1,
            })
            .sum()
    }

    /// True when the plugin provides analytic Jacobians.
    pub fn has_jacobian(&self) -> bool {
        self.has_jacobian
    }

    /// True when the plugin updates its internal state at accepted steps.
    pub fn has_commit(&self) -> bool {
        self.has_commit
    }
}

// the functions of one table, checked non-null where the ABI requires it
#[derive(Clone, Copy, Debug)]
pub(crate) struct Entry {
    pub(crate) create: CreateFn,
    pub(crate) destroy: DestroyFn,
    pub(crate) n_state: NStateFn,
    pub(crate) init_state: InitStateFn,
    pub(crate) eval: EvalFn,
    pub(crate) jacobian: Option<JacobianFn>,
    pub(crate) commit: Option<CommitFn>,
}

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
    let symbol = ENTRY_SYMBOL.to_string_lossy().into_owned();
    let invalid = |reason: String| PluginError::InvalidTable {
        path: path.to_owned(),
        symbol: symbol.clone(),
        reason,
    };
    if tables.is_null() {
        return Err(invalid("the entry point returned a null table".to_owned()));
    }
    if len == 0 || len > MAX_ELEMENTS {
        return Err(invalid(format!(
            "the entry point reports {len} elements (expected 1 to {MAX_ELEMENTS})"
        )));
    }
    if !tables
        .cast::<u8>()
        .addr()
        .is_multiple_of(align_of::<ForcePluginV1>())
    {
        return Err(invalid("the table array is misaligned".to_owned()));
    }
    let base = tables.cast::<u8>();
    let mut stride = size_of::<ForcePluginV1>();
    let mut out: Vec<(ElementInfo, Entry)> = Vec::with_capacity(len);
    for index in 0..len {
        // SAFETY: within the array of `len` tables the caller vouched for; `stride` is the
        // plugin's own table size, checked below for the first table before it is used.
        let at = unsafe { base.add(index * stride) };
        // the first two fields keep their place in every ABI version: read them alone first
        // SAFETY: aligned (checked above, stride is a multiple of the alignment) and readable.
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
                path: path.to_owned(),
                symbol: symbol.clone(),
                index,
                found: abi_version,
                expected: ABI_VERSION,
            });
        }
        if struct_size < size_of::<ForcePluginV1>() {
            return Err(PluginError::TableTooSmall {
                path: path.to_owned(),
                symbol: symbol.clone(),
                index,
                found: struct_size,
                expected: size_of::<ForcePluginV1>(),
            });
        }
        if index == 0 {
            if !struct_size.is_multiple_of(align_of::<ForcePluginV1>()) {
                return Err(invalid(format!(
                    "table size {struct_size} is not a multiple of its alignment"
                )));
            }
            stride = struct_size;
        } else if struct_size != stride {
            return Err(invalid(format!(
                "table {index} is {struct_size} bytes but table 0 is {stride}"
            )));
        }
        // SAFETY: at least `size_of::<ForcePluginV1>()` readable, aligned bytes (checked), read
        // through the nullable mirror.
        let raw = unsafe { at.cast::<NullableTable>().read() };
        // SAFETY: the table's string pointers are readable by the caller's promise.
        let name = unsafe { read_name(raw.name, &format!("the name of table {index}")) }
            .map_err(&invalid)?;
        let with_name = |reason: String| invalid(format!("element `{name}`: {reason}"));
        if raw.n_params > MAX_PARAMS {
            return Err(with_name(format!(
                "{} parameters is too many",
                raw.n_params
            )));
        }
        if raw.n_params > 0 && raw.param_names.is_null() {
            return Err(with_name("param_names is null".to_owned()));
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
            .map_err(&with_name)?;
            if params.contains(&p) {
                return Err(with_name(format!("parameter `{p}` is declared twice")));
            }
            params.push(p);
        }
        if raw.n_ports == 0 || raw.n_ports > MAX_PORTS {
            return Err(with_name(format!(
                "{} ports (expected 1 to {MAX_PORTS})",
                raw.n_ports
            )));
        }
        if raw.port_kinds.is_null() {
            return Err(with_name("port_kinds is null".to_owned()));
        }
        let mut ports = Vec::with_capacity(raw.n_ports);
        for i in 0..raw.n_ports {
            // SAFETY: `n_ports` readable bytes.
            let byte = unsafe { raw.port_kinds.add(i).read() };
            ports.push(match mbs_plugin_api::PortKind::from_u8(byte) {
                Some(mbs_plugin_api::PortKind::Body) => PortKind::Body,
                Some(mbs_plugin_api::PortKind::Dof) => PortKind::Dof,
                None => {
                    return Err(with_name(format!(
                        "port {i} has unknown kind {byte} (expected 0 body or 1 joint coordinate)"
                    )));
                }
            });
        }
        let entry = Entry {
            create: raw
                .create
                .ok_or_else(|| with_name("create is null".to_owned()))?,
            destroy: raw
                .destroy
                .ok_or_else(|| with_name("destroy is null".to_owned()))?,
            n_state: raw
                .n_state
                .ok_or_else(|| with_name("n_state is null".to_owned()))?,
            init_state: raw
                .init_state
                .ok_or_else(|| with_name("init_state is null".to_owned()))?,
            eval: raw
                .eval
                .ok_or_else(|| with_name("eval is null".to_owned()))?,
            jacobian: raw.jacobian,
            commit: raw.commit,
        };
        if out.iter().any(|(info, _)| info.name == name) {
            return Err(with_name("the name is used by two tables".to_owned()));
        }
        out.push((
            ElementInfo {
                name,
                params,
                ports,
                has_jacobian: raw.jacobian.is_some(),
                has_commit: raw.commit.is_some(),
            },
            entry,
        ));
    }
    Ok(out)
}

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

    /// Creates an instance of `element` with parameters given by name.
    ///
    /// Every declared parameter must be given exactly once and no other. The values go to the
    /// plugin in its declared order.
    pub fn create<S: AsRef<str>>(
        self: &Arc<Self>,
        element: &str,
        params: &[(S, f64)],
    ) -> Result<PluginForce, PluginError> {
        let Some(index) = self.elements.iter().position(|e| e.name == element) else {
            return Err(PluginError::UnknownElement {
                path: self.path.clone(),
                element: element.to_owned(),
                available: self.elements.iter().map(|e| e.name.clone()).collect(),
            });
        };
        let info = &self.elements[index];
        let values = self.order_params(info, params)?;
        let entry = self.entries[index];

        let mut instance: *mut c_void = std::ptr::null_mut();
        let mut err = ErrorBuffer::new();
        // SAFETY: `n_params` values, a valid out pointer and error buffer.
        let status = unsafe {
            (entry.create)(
                values.as_ptr(),
                values.len(),
                &mut instance,
                err.as_mut_ptr(),
                err.capacity(),
            )
        };
        let created = match Call::from_status(status, &err) {
            Call::Ok => NonNull::new(instance).ok_or_else(|| PluginError::CreateFailed {
                path: self.path.clone(),
                element: element.to_owned(),
                message: "create reported success but returned a null instance".to_owned(),
            }),
            Call::Failed(message) => Err(PluginError::CreateFailed {
                path: self.path.clone(),
                element: element.to_owned(),
                message,
            }),
            Call::Panicked(message) => Err(PluginError::Panicked {
                path: self.path.clone(),
                element: element.to_owned(),
                function: "create",
                message,
            }),
        }?;
        // from here on the instance is owned: dropping `force` destroys it
        let mut force = PluginForce::new(Arc::clone(self), index, created);

        let mut n_state = 0usize;
        let mut err = ErrorBuffer::new();
        // SAFETY: a live instance, a valid out pointer and error buffer.
        let status = unsafe {
            (entry.n_state)(
                created.as_ptr(),
                &mut n_state,
                err.as_mut_ptr(),
                err.capacity(),
            )
        };
        self.creation_step(element, "n_state", Call::from_status(status, &err))?;
        if n_state > MAX_STATE {
            return Err(PluginError::CallFailed {
                path: self.path.clone(),
                element: element.to_owned(),
                function: "n_state",
                message: format!("{n_state} state values is more than {MAX_STATE}"),
            });
        }

        let mut state = vec![0.0; n_state];
        let mut err = ErrorBuffer::new();
        // SAFETY: a live instance, `n_state` writable values and an error buffer.
        let status = unsafe {
            (entry.init_state)(
                created.as_ptr(),
                state.as_mut_ptr(),
                n_state,
                err.as_mut_ptr(),
                err.capacity(),
            )
        };
        self.creation_step(element, "init_state", Call::from_status(status, &err))?;
        force.set_initial_state(state);
        Ok(force)
    }

    // the parameter values in declared order, from (name, value) pairs
    fn order_params<S: AsRef<str>>(
        &self,
        info: &ElementInfo,
        params: &[(S, f64)],
    ) -> Result<Vec<f64>, PluginError> {
        let mut values: Vec<Option<f64>> = vec![None; info.params.len()];
        for (name, value) in params {
            let name = name.as_ref();
            let Some(i) = info.params.iter().position(|p| p == name) else {
                return Err(PluginError::UnknownParameter {
                    path: self.path.clone(),
                    element: info.name.clone(),
                    parameter: name.to_owned(),
                    expected: info.params.clone(),
                });
            };
            if values[i].replace(*value).is_some() {
                return Err(PluginError::DuplicateParameter {
                    path: self.path.clone(),
                    element: info.name.clone(),
                    parameter: name.to_owned(),
                    expected: info.params.clone(),
                });
            }
        }
        values
            .iter()
            .zip(&info.params)
            .map(|(v, name)| {
                v.ok_or_else(|| PluginError::MissingParameter {
                    path: self.path.clone(),
                    element: info.name.clone(),
                    parameter: name.clone(),
                    expected: info.params.clone(),
                })
            })
            .collect()
    }

    fn creation_step(
        &self,
        element: &str,
        function: &'static str,
        call: Call,
    ) -> Result<(), PluginError> {
        match call {
            Call::Ok => Ok(()),
            Call::Failed(message) => Err(PluginError::CallFailed {
                path: self.path.clone(),
                element: element.to_owned(),
                function,
                message,
            }),
            Call::Panicked(message) => Err(PluginError::Panicked {
                path: self.path.clone(),
                element: element.to_owned(),
                function,
                message,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mbs_plugin_api::RawInput;

    // functions that are never called: parsing only checks they are present
    unsafe extern "C" fn create(
        _: *const f64,
        _: usize,
        _: *mut *mut c_void,
        _: *mut c_char,
        _: usize,
    ) -> i32 {
        1
    }
    unsafe extern "C" fn destroy(_: *mut c_void) {}
    unsafe extern "C" fn n_state(_: *const c_void, _: *mut usize, _: *mut c_char, _: usize) -> i32 {
        1
    }
    unsafe extern "C" fn init_state(
        _: *const c_void,
        _: *mut f64,
        _: usize,
        _: *mut c_char,
        _: usize,
    ) -> i32 {
        1
    }
    unsafe extern "C" fn eval(
        _: *const c_void,
        _: *const RawInput,
        _: *mut f64,
        _: *mut c_char,
        _: usize,
    ) -> i32 {
        1
    }

    static PORTS: [u8; 2] = [0, 1];
    static BAD_PORTS: [u8; 1] = [7];

    struct Params([*const c_char; 2]);
    // SAFETY: pointers to static strings.
    unsafe impl Sync for Params {}
    static PARAMS: Params = Params([c"a".as_ptr(), c"b".as_ptr()]);

    fn good(name: &'static std::ffi::CStr) -> NullableTable {
        NullableTable {
            abi_version: ABI_VERSION,
            struct_size: size_of::<ForcePluginV1>(),
            name: name.as_ptr(),
            n_params: 2,
            param_names: PARAMS.0.as_ptr(),
            n_ports: 2,
            port_kinds: PORTS.as_ptr(),
            create: Some(create),
            destroy: Some(destroy),
            n_state: Some(n_state),
            init_state: Some(init_state),
            eval: Some(eval),
            jacobian: None,
            commit: None,
        }
    }

    fn parse(tables: &[NullableTable]) -> Result<Vec<ElementInfo>, PluginError> {
        // SAFETY: `NullableTable` has the layout of `ForcePluginV1` (checked at compile time)
        // and the tables point to static data.
        unsafe {
            parse_tables(
                Path::new("/lib/test.so"),
                tables.as_ptr().cast(),
                tables.len(),
            )
        }
        .map(|v| v.into_iter().map(|(info, _)| info).collect())
    }

    fn reason(err: PluginError) -> String {
        match err {
            PluginError::InvalidTable { reason, .. } => reason,
            other => panic!("expected InvalidTable, got {other:?}"),
        }
    }

    #[test]
    fn well_formed_table_is_read_with_names_params_and_ports() {
        let infos = parse(&[good(c"one"), good(c"two")]).expect("valid");
        assert_eq!(infos.len(), 2);
        assert_eq!(infos[1].name(), "two");
        assert_eq!(infos[0].params(), ["a", "b"]);
        assert_eq!(infos[0].ports(), [PortKind::Body, PortKind::Dof]);
        assert_eq!(infos[0].n_coords(), 4);
        assert!(!infos[0].has_jacobian() && !infos[0].has_commit());
    }

    #[test]
    fn table_smaller_than_v1_is_rejected_with_both_sizes() {
        let mut t = good(c"one");
        t.struct_size = 16;
        let err = parse(&[t]).expect_err("too small");
        assert!(
            matches!(err, PluginError::TableTooSmall { found: 16, expected, .. } if expected == size_of::<ForcePluginV1>()),
            "{err:?}"
        );
    }

    #[test]
    fn abi_version_is_checked_before_anything_else() {
        let mut t = good(c"one");
        t.abi_version = 2;
        t.struct_size = 0;
        t.name = std::ptr::null();
        let err = parse(&[t]).expect_err("wrong version");
        assert!(
            matches!(
                err,
                PluginError::AbiMismatch {
                    found: 2,
                    expected: 1,
                    index: 0,
                    ..
                }
            ),
            "{err:?}"
        );
    }

    #[test]
    fn null_required_function_is_rejected_by_name() {
        let mut t = good(c"one");
        t.eval = None;
        let r = reason(parse(&[t]).expect_err("null eval"));
        assert!(r.contains("`one`") && r.contains("eval is null"), "{r}");
    }

    #[test]
    fn unknown_port_kind_is_rejected() {
        let mut t = good(c"one");
        t.n_ports = 1;
        t.port_kinds = BAD_PORTS.as_ptr();
        let r = reason(parse(&[t]).expect_err("bad port"));
        assert!(r.contains("unknown kind 7"), "{r}");
    }

    #[test]
    fn unterminated_name_is_rejected_within_the_bound() {
        static LONG: [u8; MAX_NAME_LEN + 8] = [b'x'; MAX_NAME_LEN + 8];
        let mut t = good(c"one");
        t.name = LONG.as_ptr().cast();
        let r = reason(parse(&[t]).expect_err("unterminated"));
        assert!(r.contains("not NUL-terminated"), "{r}");
    }

    #[test]
    fn null_table_and_duplicate_names_are_rejected() {
        // SAFETY: a null table is allowed input.
        let err = unsafe { parse_tables(Path::new("/lib/x.so"), std::ptr::null(), 3) };
        assert!(reason(err.expect_err("null")).contains("null table"));
        let r = reason(parse(&[good(c"same"), good(c"same")]).expect_err("duplicate"));
        assert!(r.contains("two tables"), "{r}");
    }

    #[test]
    fn tables_larger_than_v1_are_read_with_their_own_stride() {
        // a future minor version appending a field: the host must step by `struct_size`
        #[repr(C)]
        struct Grown {
            v1: NullableTable,
            appended: u64,
        }
        let grow = |name| {
            let mut v1 = good(name);
            v1.struct_size = size_of::<Grown>();
            Grown {
                v1,
                appended: u64::MAX,
            }
        };
        let tables = [grow(c"first"), grow(c"second")];
        // SAFETY: `Grown` starts with a v1 table and its tables point to static data.
        let infos = unsafe { parse_tables(Path::new("/lib/g.so"), tables.as_ptr().cast(), 2) }
            .expect("grown tables are accepted");
        assert_eq!(infos[1].0.name(), "second");
        assert_eq!(tables[0].appended, u64::MAX);
    }
}
