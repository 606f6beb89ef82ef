//! Creating an element: parameters resolved by name, then `create`, `n_state` and
//! `init_state` called with every failure named.

use super::{ElementInfo, PluginLibrary};
use crate::error::PluginError;
use crate::force::{Call, ErrorBuffer, PluginForce};
use std::ffi::c_void;
use std::ptr::NonNull;
use std::sync::Arc;

// sanity bound on the state an instance may declare, so that garbage fails cleanly
const MAX_STATE: usize = 1 << 20;

impl PluginLibrary {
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
