//! The force-element trait, its ports and inputs, and the finite-difference oracle.

use crate::model::{BodyId, DofId};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// What a port of a force element is attached to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Port {
    /// A main-system body (3 coordinates).
    Body(BodyId),
    /// The base (3 coordinates, fixed at zero; forces on it are discarded).
    Ground,
    /// A joint coordinate (1 coordinate).
    Dof(DofId),
}

impl Port {
    /// Number of coordinates of the port.
    pub fn size(&self) -> usize {
        match self {
            Port::Body(_) | Port::Ground => 3,
            Port::Dof(_) => 1,
        }
    }
}

/// The kind of attachment an element expects at a port.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PortKind {
    /// A body or the base.
    Body,
    /// A joint coordinate.
    Dof,
}

/// Inputs of one evaluation.
#[derive(Clone, Copy, Debug)]
pub struct ForceInput<'a> {
    /// Time (s).
    pub t: f64,
    /// Port coordinates, concatenated in port order (m, rad).
    pub x: &'a [f64],
    /// Their rates (m/s, rad/s).
    pub xd: &'a [f64],
    /// The element's committed internal state (n_state).
    pub state: &'a [f64],
}

/// An error raised by a force element (the caller adds the element's name).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ForceError {
    /// What went wrong.
    pub message: String,
}

impl ForceError {
    /// An error with a message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }
}

/// A force element. Implementations are stateless functions of their inputs; internal state
/// that evolves is declared by [`ForceElement::n_state`], lives in the simulation state and is
/// advanced only when a step is accepted ([`ForceElement::commit`]).
pub trait ForceElement: Send + Sync {
    /// The element's kind, e.g. `"spring_damper"` or a plugin's name.
    fn kind(&self) -> &str;

    /// The kind of attachment each port expects.
    fn port_kinds(&self) -> Vec<PortKind>;

    /// Number of internal state values (default none).
    fn n_state(&self) -> usize {
        0
    }

    /// Writes the initial internal state (n_state).
    fn init_state(&self, _state: &mut [f64]) {}

    /// `(t, x, x', state) => f`: generalized forces on the ports, `f.len() == x.len()`.
    fn eval(&self, input: &ForceInput<'_>, f: &mut [f64]) -> Result<(), ForceError>;

    /// `K = -df/dx`, `R = -df/dx'`, row-major `n x n`. Default: central finite differences.
    fn jacobian(
        &self,
        input: &ForceInput<'_>,
        k: &mut [f64],
        r: &mut [f64],
    ) -> Result<(), ForceError> {
        finite_difference_jacobian(self, input, k, r)
    }

    /// Potential energy stored in the element (J), when it has one; used for energy checks.
    fn potential_energy(&self, _input: &ForceInput<'_>) -> Option<f64> {
        None
    }

    /// True when [`ForceElement::jacobian`] is analytic rather than the default.
    fn has_analytic_jacobian(&self) -> bool {
        false
    }

    /// At an accepted step of length `h` (s) ending at `input`, writes the new internal state.
    fn commit(
        &self,
        input: &ForceInput<'_>,
        _h: f64,
        state_out: &mut [f64],
    ) -> Result<(), ForceError> {
        state_out.copy_from_slice(input.state);
        Ok(())
    }
}

/// A named force element with its attachments, as stored in the model (the element is shared:
/// an extended model keeps its elements).
#[derive(Clone)]
pub struct ForceSlot {
    /// Unique name.
    pub name: String,
    /// Attachments, one per [`ForceElement::port_kinds`] entry.
    pub ports: Vec<Port>,
    /// The element.
    pub element: Arc<dyn ForceElement>,
}

/// Central finite-difference Jacobians of an element, with steps relative to each coordinate.
pub fn finite_difference_jacobian<F: ForceElement + ?Sized>(
    elem: &F,
    input: &ForceInput<'_>,
    k: &mut [f64],
    r: &mut [f64],
) -> Result<(), ForceError> {
    let n = input.x.len();
    let mut xp = input.x.to_vec();
    let mut xdp = input.xd.to_vec();
    let mut fp = vec![0.0; n];
    let mut fm = vec![0.0; n];
    for j in 0..n {
        for (which, out) in [(0, &mut *k), (1, &mut *r)] {
            let base = if which == 0 { input.x[j] } else { input.xd[j] };
            let step = 1e-6 * (1.0 + base.abs());
            let set = |xp: &mut Vec<f64>, xdp: &mut Vec<f64>, v: f64| {
                if which == 0 { xp[j] = v } else { xdp[j] = v }
            };
            set(&mut xp, &mut xdp, base + step);
            elem.eval(
                &ForceInput {
                    x: &xp,
                    xd: &xdp,
                    ..*input
                },
                &mut fp,
            )?;
            set(&mut xp, &mut xdp, base - step);
            elem.eval(
                &ForceInput {
                    x: &xp,
                    xd: &xdp,
                    ..*input
                },
                &mut fm,
            )?;
            set(&mut xp, &mut xdp, base);
            for i in 0..n {
                out[i * n + j] = -(fp[i] - fm[i]) / (2.0 * step);
            }
        }
    }
    Ok(())
}
