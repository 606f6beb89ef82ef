//! Compile-time checks of the names and ports an exported element declares.

use crate::ForcePlugin;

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
