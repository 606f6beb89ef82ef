//! Test fixture: a valid dynamic library that exports one unrelated function and not the plugin
//! entry symbol, so loading it as a plugin must fail with a missing-symbol error.

// `#[unsafe(no_mangle)]` keeps the one unrelated export visible
#![allow(unsafe_code)]

/// An unrelated exported function; always returns 42.
#[unsafe(no_mangle)]
pub extern "C" fn fixture_unrelated_export() -> u32 {
    42
}
