//! The validation of tables, on hand-made tables in memory, without loading a library.

use super::*;
use mbs_plugin_api::RawInput;
use std::ffi::c_void;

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
#[test]
fn every_rejection_keeps_its_reason() {
    static EMPTY: [u8; 1] = [0];
    static SAME: Params = Params([c"a".as_ptr(), c"a".as_ptr()]);
    let size = size_of::<ForcePluginV1>();
    let with = |change: fn(&mut NullableTable)| {
        let mut t = good(c"one");
        change(&mut t);
        reason(parse(&[t]).expect_err("rejected"))
    };
    assert_eq!(
        reason(parse(&[]).expect_err("empty")),
        "the entry point reports 0 elements (expected 1 to 4096)"
    );
    assert_eq!(
        with(|t| t.struct_size += 1),
        format!("table size {} is not a multiple of its alignment", size + 1)
    );
    let mut second = good(c"two");
    second.struct_size += 8;
    assert_eq!(
        reason(parse(&[good(c"one"), second]).expect_err("stride")),
        format!("table 1 is {} bytes but table 0 is {size}", size + 8)
    );
    assert_eq!(
        with(|t| t.name = std::ptr::null()),
        "the name of table 0 is a null pointer"
    );
    assert_eq!(
        with(|t| t.name = EMPTY.as_ptr().cast()),
        "the name of table 0 is empty"
    );
    assert_eq!(
        with(|t| t.n_params = 2000),
        "element `one`: 2000 parameters is too many"
    );
    assert_eq!(
        with(|t| t.param_names = std::ptr::null()),
        "element `one`: param_names is null"
    );
    assert_eq!(
        with(|t| t.param_names = SAME.0.as_ptr()),
        "element `one`: parameter `a` is declared twice"
    );
    assert_eq!(
        with(|t| t.n_ports = 0),
        "element `one`: 0 ports (expected 1 to 64)"
    );
    assert_eq!(
        with(|t| t.port_kinds = std::ptr::null()),
        "element `one`: port_kinds is null"
    );
    assert_eq!(
        with(|t| {
            t.n_ports = 1;
            t.port_kinds = BAD_PORTS.as_ptr();
        }),
        "element `one`: port 0 has unknown kind 7 (expected 0 body or 1 joint coordinate)"
    );
    assert_eq!(with(|t| t.create = None), "element `one`: create is null");
    assert_eq!(
        with(|t| t.init_state = None),
        "element `one`: init_state is null"
    );
    assert_eq!(
        reason(parse(&[good(c"same"), good(c"same")]).expect_err("duplicate")),
        "element `same`: the name is used by two tables"
    );
}
