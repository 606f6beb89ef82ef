//! Panic containment: runs a shim's body with panics caught and writes the failure into the
//! host's error buffer.

use crate::{STATUS_ERROR, STATUS_OK, STATUS_PANIC};
use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};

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

// drops a panic payload; a panic from its destructor is discarded
pub(crate) fn drop_payload(payload: Box<dyn std::any::Any + Send>) {
    if let Err(again) = catch_unwind(AssertUnwindSafe(move || drop(payload))) {
        std::mem::forget(again);
    }
}

/// Runs `body` with panics caught and maps the outcome to a status and a message.
///
/// # Safety
///
/// `err` must be null or valid for writes of `cap` bytes.
pub(crate) unsafe fn guarded(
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
