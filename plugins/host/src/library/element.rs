//! What the host keeps of one element of a library: its description and its functions.

use mbs_core::PortKind;
use mbs_plugin_api::{CommitFn, CreateFn, DestroyFn, EvalFn, InitStateFn, JacobianFn, NStateFn};

/// What the host knows about one element of a library, read from its table.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementInfo {
    pub(super) name: String,
    pub(super) params: Vec<String>,
    pub(super) ports: Vec<PortKind>,
    pub(super) has_jacobian: bool,
    pub(super) has_commit: bool,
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
