//! Libraries that are not (usable) plugins are refused with errors that name the path, and the
//! symbol or element where relevant.

mod common;

use mbs_plugin_host::{ENTRY_SYMBOL, PluginError, PluginRegistry};
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).expect("the fixture exists")
}

#[test]
fn wrong_abi_version_is_rejected_naming_the_path() {
    let path = common::library("fixture-wrong-abi");
    let err = PluginRegistry::new()
        .load(&path)
        .expect_err("ABI 999 is refused");
    let msg = err.to_string();
    match err {
        PluginError::AbiMismatch {
            path: p,
            found,
            expected,
            ..
        } => {
            assert_eq!(p, canonical(&path));
            assert_eq!((found, expected), (999, 1));
        }
        other => panic!("expected AbiMismatch, got {other:?}"),
    }
    assert!(
        msg.contains(&canonical(&path).display().to_string()),
        "{msg}"
    );
    assert!(msg.contains("999"), "{msg}");
}

#[test]
fn library_without_entry_symbol_is_rejected_naming_path_and_symbol() {
    let path = common::library("fixture-no-symbol");
    let err = PluginRegistry::new()
        .load(&path)
        .expect_err("no entry symbol");
    let msg = err.to_string();
    match err {
        PluginError::MissingSymbol {
            path: p, symbol, ..
        } => {
            assert_eq!(p, canonical(&path));
            assert_eq!(symbol, ENTRY_SYMBOL.to_str().expect("ascii"));
        }
        other => panic!("expected MissingSymbol, got {other:?}"),
    }
    assert!(msg.contains("mbs_force_plugins_v1"), "{msg}");
    assert!(
        msg.contains(&canonical(&path).display().to_string()),
        "{msg}"
    );
}

#[test]
fn missing_file_is_rejected_naming_the_path() {
    let path = common::plugin_dir().join("libno_such_plugin.so");
    let registry = PluginRegistry::new();
    let err = registry.load(&path).expect_err("missing");
    assert!(
        matches!(err, PluginError::FileMissing { path: ref p } if *p == path),
        "{err:?}"
    );
    assert!(err.to_string().contains(&path.display().to_string()));
    // the same through create_force with a path
    let err = registry
        .create_force(&path, "anything", &common::params(&[]))
        .err()
        .expect("missing");
    assert!(matches!(err, PluginError::FileMissing { .. }), "{err:?}");
}

#[test]
fn file_that_is_not_a_library_fails_with_the_loader_message() {
    let dir = std::env::temp_dir().join(format!("mbs-plugin-host-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("libnot_a_library.so");
    std::fs::write(&path, "this is text, not ELF").expect("written");
    let err = PluginRegistry::new()
        .load(&path)
        .expect_err("not a library");
    let msg = err.to_string();
    let _ = std::fs::remove_dir_all(&dir);
    match err {
        PluginError::LoadFailed { path: p, message } => {
            assert_eq!(p.file_name(), path.file_name());
            assert!(!message.is_empty());
        }
        other => panic!("expected LoadFailed, got {other:?}"),
    }
    assert!(msg.contains("libnot_a_library.so"), "{msg}");
}

#[test]
fn unknown_element_lists_the_available_ones() {
    let path = common::library("hysteretic-spring");
    let err = PluginRegistry::new()
        .create_force(&path, "hysteretic_sprung", &common::params(&[]))
        .err()
        .expect("unknown element");
    let msg = err.to_string();
    match err {
        PluginError::UnknownElement {
            path: p,
            element,
            available,
        } => {
            assert_eq!(p, canonical(&path));
            assert_eq!(element, "hysteretic_sprung");
            assert_eq!(available, ["hysteretic_spring", "cubic_bushing"]);
        }
        other => panic!("expected UnknownElement, got {other:?}"),
    }
    assert!(msg.contains("`cubic_bushing`"), "{msg}");
}

#[test]
fn registry_loads_each_canonical_path_once() {
    let path = common::library("hysteretic-spring");
    let detour = common::plugin_dir()
        .join(".")
        .join("deps")
        .join("..")
        .join(path.file_name().expect("a file name"));
    let registry = PluginRegistry::new();
    let a = registry.load(&path).expect("loads");
    let b = registry.load(&detour).expect("loads through the detour");
    assert!(Arc::ptr_eq(&a, &b));
    assert_eq!(registry.libraries().len(), 1);
    assert_eq!(a.path(), canonical(&path));
}
