//! `PluginForce`: a plugin instance seen as an `mbs_core::ForceElement`.

use crate::library::{ElementInfo, Entry, PluginLibrary};
use mbs_core::force::finite_difference_jacobian;
use mbs_core::{ForceElement, ForceError, ForceInput, PortKind};
use mbs_plugin_api::{RawInput, STATUS_ERROR, STATUS_OK, STATUS_PANIC};
use std::ffi::{c_char, c_void};
use std::ptr::NonNull;
use std::sync::Arc;

// room for a plugin's error message; longer ones arrive truncated
const ERROR_CAPACITY: usize = 512;

/// The host-owned buffer a plugin writes an error message into, one per call.
pub(crate) struct ErrorBuffer([u8; ERROR_CAPACITY]);

impl ErrorBuffer {
    pub(crate) fn new() -> Self {
        Self([0; ERROR_CAPACITY])
    }

    pub(crate) fn as_mut_ptr(&mut self) -> *mut c_char {
        self.0.as_mut_ptr().cast()
    }

    pub(crate) fn capacity(&self) -> usize {
        ERROR_CAPACITY
    }

    // the message up to the first NUL (or the whole buffer, if the plugin wrote none)
    fn message(&self) -> String {
        let end = self.0.iter().position(|&b| b == 0).unwrap_or(self.0.len());
        let text = String::from_utf8_lossy(&self.0[..end]).into_owned();
        if text.is_empty() {
            "(the plugin gave no message)".to_owned()
        } else {
            text
        }
    }
}

/// The outcome of one plugin call.
pub(crate) enum Call {
    Ok,
    Failed(String),
    Panicked(String),
}

impl Call {
    pub(crate) fn from_status(status: i32, err: &ErrorBuffer) -> Self {
        match status {
            STATUS_OK => Call::Ok,
            STATUS_ERROR => Call::Failed(err.message()),
            STATUS_PANIC => Call::Panicked(err.message()),
            other => Call::Failed(format!(
                "unknown status {other} (message: {})",
                err.message()
            )),
        }
    }
}

/// One instance of a plugin element, adapted to [`ForceElement`].
///
/// It holds its library in an `Arc`, so the plugin's code stays loaded for as long as the
/// element lives, even after the [`crate::PluginRegistry`] that loaded it is gone. Dropping it
/// calls the plugin's `destroy`.
///
/// Errors and caught panics in `eval`, `jacobian` and `commit` become [`ForceError`]s that name
/// the element, the library path and the function, and say whether it was a panic.
pub struct PluginForce {
    instance: NonNull<c_void>,
    index: usize,
    initial_state: Vec<f64>,
    library: Arc<PluginLibrary>,
}

// SAFETY: the ABI contract makes every instance `Send + Sync`: the plugin's functions may be
// called on it from any thread, concurrently (the safe plugin trait requires `Send + Sync`).
unsafe impl Send for PluginForce {}
// SAFETY: as above.
unsafe impl Sync for PluginForce {}

impl std::fmt::Debug for PluginForce {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PluginForce")
            .field("element", &self.info().name())
            .field("library", &self.library.path())
            .finish_non_exhaustive()
    }
}

impl Drop for PluginForce {
    fn drop(&mut self) {
        // SAFETY: the instance came from this entry's `create`, is destroyed only here, and
        // the library is still loaded (`self.library` is dropped after this body).
        unsafe { (self.entry().destroy)(self.instance.as_ptr()) };
    }
}

impl PluginForce {
    pub(crate) fn new(
        library: Arc<PluginLibrary>,
        index: usize,
        instance: NonNull<c_void>,
    ) -> Self {
        Self {
            instance,
            index,
            initial_state: Vec::new(),
            library,
        }
    }

    pub(crate) fn set_initial_state(&mut self, initial_state: Vec<f64>) {
        self.initial_state = initial_state;
    }

    /// The library the element comes from.
    pub fn library(&self) -> &Arc<PluginLibrary> {
        &self.library
    }

    /// The element's description from its table.
    pub fn info(&self) -> &ElementInfo {
        self.library.info(self.index)
    }

    fn entry(&self) -> &Entry {
        self.library.entry(self.index)
    }

    fn error(&self, function: &str, call: Call) -> Result<(), ForceError> {
        let (what, message) = match call {
            Call::Ok => return Ok(()),
            Call::Failed(m) => ("failed", m),
            Call::Panicked(m) => ("panicked (the panic was caught in the plugin)", m),
        };
        Err(ForceError::new(format!(
            "plugin element `{}` ({}) {what} in `{function}`: {message}",
            self.info().name(),
            self.library.path().display()
        )))
    }

    // the raw view of an input, after checking its lengths against the element
    fn raw_input(
        &self,
        function: &str,
        input: &ForceInput<'_>,
        outputs: &[(&str, usize, usize)],
    ) -> Result<RawInput, ForceError> {
        let n = self.info().n_coords();
        let mut checks = vec![("x", input.x.len(), n), ("xd", input.xd.len(), n)];
        checks.push(("state", input.state.len(), self.initial_state.len()));
        checks.extend_from_slice(outputs);
        for (what, got, want) in checks {
            if got != want {
                return Err(ForceError::new(format!(
                    "plugin element `{}` ({}) `{function}`: `{what}` has {got} values, expected {want}",
                    self.info().name(),
                    self.library.path().display()
                )));
            }
        }
        Ok(RawInput {
            t: input.t,
            n,
            x: input.x.as_ptr(),
            xd: input.xd.as_ptr(),
            n_state: input.state.len(),
            state: input.state.as_ptr(),
        })
    }
}

impl ForceElement for PluginForce {
    fn kind(&self) -> &str {
        self.info().name()
    }

    fn port_kinds(&self) -> Vec<PortKind> {
        self.info().ports().to_vec()
    }

    fn n_state(&self) -> usize {
        self.initial_state.len()
    }

    fn init_state(&self, state: &mut [f64]) {
        assert_eq!(
            state.len(),
            self.initial_state.len(),
            "plugin element `{}`: init_state needs {} values",
            self.info().name(),
            self.initial_state.len()
        );
        state.copy_from_slice(&self.initial_state);
    }

    fn eval(&self, input: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError> {
        let n = self.info().n_coords();
        let raw = self.raw_input("eval", input, &[("f", f.len(), n)])?;
        let mut err = ErrorBuffer::new();
        // SAFETY: a live instance; every array has the length the element declares (checked).
        let status = unsafe {
            (self.entry().eval)(
                self.instance.as_ptr(),
                &raw,
                f.as_mut_ptr(),
                err.as_mut_ptr(),
                err.capacity(),
            )
        };
        self.error("eval", Call::from_status(status, &err))
    }

    fn jacobian(
        &self,
        input: &ForceInput<'_>,
        k: &mut [f64],
        r: &mut [f64],
    ) -> Result<(), ForceError> {
        let Some(jacobian) = self.entry().jacobian else {
            return finite_difference_jacobian(self, input, k, r);
        };
        let n = self.info().n_coords();
        let raw = self.raw_input(
            "jacobian",
            input,
            &[("k", k.len(), n * n), ("r", r.len(), n * n)],
        )?;
        let mut err = ErrorBuffer::new();
        // SAFETY: a live instance; every array has the length the element declares (checked).
        let status = unsafe {
            jacobian(
                self.instance.as_ptr(),
                &raw,
                k.as_mut_ptr(),
                r.as_mut_ptr(),
                err.as_mut_ptr(),
                err.capacity(),
            )
        };
        self.error("jacobian", Call::from_status(status, &err))
    }

    fn has_analytic_jacobian(&self) -> bool {
        self.entry().jacobian.is_some()
    }

    fn commit(
        &self,
        input: &ForceInput<'_>,
        h: f64,
        state_out: &mut [f64],
    ) -> Result<(), ForceError> {
        let raw = self.raw_input(
            "commit",
            input,
            &[("state_out", state_out.len(), self.initial_state.len())],
        )?;
        let Some(commit) = self.entry().commit else {
            state_out.copy_from_slice(input.state);
            return Ok(());
        };
        let mut err = ErrorBuffer::new();
        // SAFETY: a live instance; every array has the length the element declares (checked),
        // and `state_out` is a distinct buffer from `input.state`.
        let status = unsafe {
            commit(
                self.instance.as_ptr(),
                &raw,
                h,
                state_out.as_mut_ptr(),
                err.as_mut_ptr(),
                err.capacity(),
            )
        };
        self.error("commit", Call::from_status(status, &err))
    }
}
