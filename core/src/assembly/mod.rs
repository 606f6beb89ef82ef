//! Jacobian assembly and the linear solves of the Newton iterations.
//!
//! Subsystems add `c_m M + c_r R + c_k K` (with `K = -df/dq`, `R = -df/dv`) into a
//! [`JacobianSink`] in global dof indices. Under the `block-diagonal` policy the sink keeps only
//! entries inside the declared diagonal blocks (3x3 per particle, one dense block for the main
//! system) and solves each block on its own; under `full` it keeps every entry and solves one
//! sparse LU, reusing the symbolic factorization while the sparsity pattern is unchanged.

mod sink;
mod solver;
#[cfg(test)]
mod tests;

pub use sink::JacobianSink;
pub use solver::LinearSolver;

use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// Coefficients of the combination `c_m M + c_r R + c_k K` a Newton matrix is made of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KrmCoeffs {
    /// Factor of the mass matrix.
    pub cm: f64,
    /// Factor of the damping matrix `R = -df/dv`.
    pub cr: f64,
    /// Factor of the stiffness matrix `K = -df/dq`.
    pub ck: f64,
    /// Factor of the history stiffness `S`: the sticking springs of the contacts taken as
    /// springs on the relative tangential displacement, `S = -(dF/ds) (ds/dq)`. A linear
    /// analysis uses 1 (with the step `h = 0`); the Newton iterations use 0, because there
    /// the step's slip `h v_t` already puts `h S` into `R`.
    pub cs: f64,
}

impl KrmCoeffs {
    /// `M` alone.
    pub const MASS: KrmCoeffs = KrmCoeffs {
        cm: 1.0,
        cr: 0.0,
        ck: 0.0,
        cs: 0.0,
    };
    /// `R` alone (at `h = 0`, the dashpots alone).
    pub const DAMPING: KrmCoeffs = KrmCoeffs {
        cm: 0.0,
        cr: 1.0,
        ck: 0.0,
        cs: 0.0,
    };
    /// `K` alone, as the Newton iterations see it.
    pub const STIFFNESS: KrmCoeffs = KrmCoeffs {
        cm: 0.0,
        cr: 0.0,
        ck: 1.0,
        cs: 0.0,
    };
    /// `K + S`: the stiffness of small motions about a state, sticking springs included.
    pub const LINEAR_STIFFNESS: KrmCoeffs = KrmCoeffs {
        cm: 0.0,
        cr: 0.0,
        ck: 1.0,
        cs: 1.0,
    };
}

/// Which Jacobian the implicit methods use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JacobianPolicy {
    /// Per-block (per particle, per subsystem) diagonal blocks: cost linear in N.
    #[default]
    BlockDiagonal,
    /// Every coupling, one sparse LU.
    Full,
    /// No Jacobian: fixed-point iteration with the mass matrix only.
    None,
}

impl JacobianPolicy {
    /// All policies.
    pub const ALL: [JacobianPolicy; 3] = [
        JacobianPolicy::BlockDiagonal,
        JacobianPolicy::Full,
        JacobianPolicy::None,
    ];

    /// Name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            JacobianPolicy::BlockDiagonal => "block-diagonal",
            JacobianPolicy::Full => "full",
            JacobianPolicy::None => "none",
        }
    }
}

impl std::str::FromStr for JacobianPolicy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        JacobianPolicy::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!("unknown Jacobian policy \"{s}\"; expected block-diagonal, full or none")
            })
    }
}

/// How a block of rows or columns maps to global dofs.
#[derive(Clone, Copy, Debug)]
pub enum DofMap<'a> {
    /// Three consecutive global dofs starting here (a free body's `u, w, phi`).
    Dofs(usize),
    /// A main-system body: `(global dof, Jacobian column)` pairs of its centre of mass.
    Columns(&'a [(usize, Vec3)]),
}
