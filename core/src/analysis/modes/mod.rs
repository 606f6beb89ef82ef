//! Eigenfrequencies and modes of small motion about a state.
//!
//! The undamped problem is `K_s phi = omega^2 M phi` with `K_s = (K + K^T) / 2`, the symmetric
//! part of the linearized stiffness (friction and the geometric terms make `K` itself
//! non-symmetric; its distance from symmetric is reported). It is brought to the standard form
//! `A y = omega^2 y` by the mass (`reduce.rs`) and solved either densely (every eigenpair,
//! `dense.rs`) or by shift-invert Krylov-Schur for the eigenvalues nearest zero
//! (`sparse.rs`). Eigenvalues within a tolerance of zero, relative to the Gershgorin bound of
//! `|A|`, are zero modes (free particles, unloaded contacts, mechanisms); eigenvalues below it
//! are unstable modes (a state that is not a stable equilibrium); both are reported apart from
//! the elastic modes, of which the lowest `count` are returned, ascending. The damped modes come
//! from the state-space form of the full `M, R, K` when asked (`damped.rs`).
//!
//! Every solve runs on one thread: the results do not depend on the thread count.

mod damped;
mod dense;
mod reduce;
mod sparse;

use crate::analysis::Linearization;
use crate::error::CoreError;
use crate::simulation::Simulation;
use faer::Mat;
use serde::Serialize;

/// Why a modal analysis failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModalError {
    /// The state could not be linearized.
    #[error(transparent)]
    Core(#[from] CoreError),
    /// More modes were asked for than the system has dofs.
    #[error("{requested} modes were asked for, but the system has only {dofs} degrees of freedom")]
    TooManyModes {
        /// Modes asked for.
        requested: usize,
        /// Degrees of freedom.
        dofs: usize,
    },
    /// A diagonal block of the mass matrix is not positive definite.
    #[error("the mass matrix is not positive definite at dof {dof} (a massless body?)")]
    Mass {
        /// First dof of the block.
        dof: usize,
    },
    /// A sparse matrix could not be built.
    #[error("assembling the reduced problem: {0}")]
    Assembly(String),
    /// An eigensolver failed.
    #[error("{0}")]
    Solver(String),
}

/// Which eigensolver runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModalSolver {
    /// Dense up to [`ModalOptions::dense_limit`] dofs, sparse beyond.
    Auto,
    /// Every eigenpair of the dense matrix.
    Dense,
    /// Shift-invert Krylov-Schur for the eigenvalues nearest zero (a system too small for
    /// its Krylov subspace is solved densely, and the report says so).
    Sparse,
}

impl ModalSolver {
    /// The name on the command line and in model files: `auto`, `dense`, `sparse`.
    pub fn name(self) -> &'static str {
        match self {
            ModalSolver::Auto => "auto",
            ModalSolver::Dense => "dense",
            ModalSolver::Sparse => "sparse",
        }
    }
}

/// What a modal analysis computes.
#[derive(Clone, Debug)]
pub struct ModalOptions {
    /// Number of elastic modes wanted, lowest first.
    pub count: usize,
    /// Eigensolver.
    pub solver: ModalSolver,
    /// Largest system (kept dofs) the automatic choice solves densely.
    pub dense_limit: usize,
    /// `|omega^2|` below this fraction of the Gershgorin bound of `|A|` is a zero mode.
    pub zero_tolerance: f64,
    /// Relative residual the sparse iteration converges to.
    pub tolerance: f64,
    /// Also the damped modes from the state-space form (up to [`ModalOptions::damped_limit`]
    /// kept dofs).
    pub damped: bool,
    /// Largest system the damped modes are computed for (kept dofs).
    pub damped_limit: usize,
}

impl Default for ModalOptions {
    fn default() -> Self {
        Self {
            count: 20,
            solver: ModalSolver::Auto,
            dense_limit: 2000,
            zero_tolerance: 1e-9,
            tolerance: 1e-12,
            damped: false,
            damped_limit: 1000,
        }
    }
}

/// One elastic mode.
#[derive(Clone, Debug, Serialize)]
pub struct Mode {
    /// Eigenvalue `omega^2` (1/s^2).
    pub omega2: f64,
    /// Circular frequency `omega` (rad/s).
    pub omega: f64,
    /// Frequency `f = omega / 2 pi` (Hz).
    pub frequency: f64,
    /// Fractions of the mode's kinetic energy in horizontal, vertical and rotational motion of
    /// the bodies (they sum to 1 when every subsystem reports its split).
    pub participation: [f64; 3],
    /// Damping ratio of the nearest damped mode, when computed.
    pub damping_ratio: Option<f64>,
    /// Frequency of the nearest damped mode (Hz), when computed.
    pub damped_frequency: Option<f64>,
    /// The shape over every dof of the system (m, rad), mass-normalized: `phi^T M phi = 1`.
    #[serde(skip)]
    pub shape: Vec<f64>,
}

/// The result of a modal analysis.
#[derive(Clone, Debug, Serialize)]
pub struct ModalAnalysis {
    /// Model time of the state (s).
    pub t: f64,
    /// Degrees of freedom of the system.
    pub dofs: usize,
    /// Dofs left out as free (no stiffness at all: particles touching nothing), each a zero
    /// mode.
    pub free_dofs: usize,
    /// Zero modes, the free dofs included.
    pub zero_modes: usize,
    /// `omega^2` of the unstable modes found (1/s^2, negative), ascending. The dense path
    /// finds all of them; the sparse one those nearer zero than the highest mode reported.
    pub unstable: Vec<f64>,
    /// The lowest elastic modes, ascending.
    pub modes: Vec<Mode>,
    /// The solver that ran.
    pub solver: ModalSolver,
    /// `|K - K^T|_F / |K|_F`.
    pub asymmetry: f64,
    /// Gershgorin bound of `|A|` (1/s^2): `sqrt` of it bounds every `omega`.
    pub scale: f64,
    /// Kinetic energy of the state (J): above zero, the state is no equilibrium.
    pub kinetic_energy: f64,
}

/// Eigenpairs of the reduced problem, ascending; column `j` of `vectors` belongs to
/// `values[j]`.
pub(crate) struct Eigenpairs {
    pub values: Vec<f64>,
    pub vectors: Mat<f64>,
}

/// The modal analysis of `sim` at its current state (the run is left as it was).
pub fn analyse(sim: &mut Simulation, o: &ModalOptions) -> Result<ModalAnalysis, ModalError> {
    let lin = sim.linearize()?;
    analyse_linearization(sim, &lin, o)
}

/// The modal analysis of a linearization of `sim`'s current state.
pub fn analyse_linearization(
    sim: &mut Simulation,
    lin: &Linearization,
    o: &ModalOptions,
) -> Result<ModalAnalysis, ModalError> {
    let n = lin.len();
    if o.count > n {
        return Err(ModalError::TooManyModes {
            requested: o.count,
            dofs: n,
        });
    }
    let red = reduce::reduce(lin)?;
    let m = red.len();
    let zero = o.zero_tolerance * red.scale;
    let mut solver = match o.solver {
        ModalSolver::Auto if m <= o.dense_limit => ModalSolver::Dense,
        ModalSolver::Auto => ModalSolver::Sparse,
        s => s,
    };
    let pairs = if m == 0 {
        Eigenpairs {
            values: Vec::new(),
            vectors: Mat::zeros(0, 0),
        }
    } else if solver == ModalSolver::Dense {
        dense::eigenpairs(&red.a)?
    } else if let Some(p) = lowest_sparse(&red.a, o.count, zero, o.tolerance)? {
        p
    } else {
        // too small for a Krylov subspace: every eigenpair, densely
        solver = ModalSolver::Dense;
        dense::eigenpairs(&red.a)?
    };
    let (unstable, zero_modes, mut modes) = classify(sim, &red, &pairs, zero, o.count)?;
    if o.damped && m <= o.damped_limit && !modes.is_empty() {
        damped::attach(&red, lin, &mut modes)?;
    }
    Ok(ModalAnalysis {
        t: lin.t,
        dofs: n,
        free_dofs: red.free_dofs,
        zero_modes,
        unstable,
        modes,
        solver,
        asymmetry: lin.stiffness_asymmetry(),
        scale: red.scale,
        kinetic_energy: lin.kinetic_energy,
    })
}

// the eigenvalues sorted into unstable ones, zero modes (the free dofs included) and the
// lowest `count` elastic modes, with their shapes and participations
fn classify(
    sim: &mut Simulation,
    red: &reduce::Reduced,
    pairs: &Eigenpairs,
    zero: f64,
    count: usize,
) -> Result<(Vec<f64>, usize, Vec<Mode>), ModalError> {
    let m = red.len();
    let mut unstable = Vec::new();
    let mut zero_modes = red.free_dofs;
    let mut modes = Vec::new();
    for (j, &w2) in pairs.values.iter().enumerate() {
        if w2 < -zero {
            unstable.push(w2);
        } else if w2 <= zero {
            zero_modes += 1;
        } else if modes.len() < count {
            let y: Vec<f64> = (0..m).map(|i| pairs.vectors[(i, j)]).collect();
            let shape = red.expand(&y);
            let e = sim.motion_energies(&shape)?;
            let omega = w2.sqrt();
            modes.push(Mode {
                omega2: w2,
                omega,
                frequency: omega / std::f64::consts::TAU,
                // phi^T M phi = 1: the kinetic energy of the shape taken as velocities is 1/2
                participation: e.map(|x| 2.0 * x),
                damping_ratio: None,
                damped_frequency: None,
                shape,
            });
        }
    }
    Ok((unstable, zero_modes, modes))
}

// the eigenpairs nearest a shift just below zero, enough of them to hold `count` elastic ones
// (or all there are): the zero and unstable modes near zero come first, so the request grows
// by what they took; None when the Krylov subspace the request needs would be as large as
// the system (faer's iteration needs `max(64, 2 nev) < m`)
fn lowest_sparse(
    a: &faer::sparse::SparseColMat<usize, f64>,
    count: usize,
    zero: f64,
    tolerance: f64,
) -> Result<Option<Eigenpairs>, ModalError> {
    let m = a.nrows();
    let sigma = -1e3 * zero;
    let mut nev = (count + 8).min(m);
    if sparse::KRYLOV_MIN.max(2 * nev) >= m {
        return Ok(None);
    }
    let op = sparse::ShiftInvert::new(a, sigma)?;
    loop {
        if sparse::KRYLOV_MIN.max(2 * nev) >= m {
            return Ok(None);
        }
        let pairs = op.nearest(nev, tolerance);
        if pairs.values.len() < nev {
            return Err(ModalError::Solver(format!(
                "the sparse eigensolver converged on {} of {nev} eigenvalues",
                pairs.values.len()
            )));
        }
        let elastic = pairs.values.iter().filter(|&&v| v > zero).count();
        if elastic >= count {
            return Ok(Some(pairs));
        }
        nev = (nev + (nev - elastic) + count).min(m);
    }
}
