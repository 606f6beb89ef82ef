//! The linearized equations of small motion about a state, `M dq'' + R dq' + K dq = 0`, from
//! the same analytic Jacobians the implicit methods use.
//!
//! At the state `(q, v)` every subsystem detects its contacts and evaluates its forces, then
//! adds, with the step `h = 0`:
//! - `M`: the mass matrix (each subsystem's diagonal blocks; the main system's joint-space
//!   block is dense);
//! - `K = -df/dq + S`: the position derivative of every force (springs, the normal contact
//!   springs, the geometric terms of forces that turn with the bodies, e.g. gravity's preload
//!   acting through a rocking contact point) plus `S`, the sticking springs taken as springs on
//!   the relative tangential motion;
//! - `R = -df/dv`: the dashpots.
//!
//! The analysis leaves the run as it was: the subsystems are restored from a snapshot taken
//! before, so that a run continued after it gives the bits of one that never stopped.

use crate::assembly::{JacobianPolicy, JacobianSink, KrmCoeffs};
use crate::error::CoreError;
use crate::simulation::Simulation;
use crate::subsystem::{StepContext, Subsystem};
use faer::sparse::{SparseColMat, Triplet};

/// The linearized system at one state.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// Model time of the state (s).
    pub t: f64,
    /// Mass matrix `M` (kg, kg m^2 and their products per dof kind), `n x n`.
    pub mass: SparseColMat<usize, f64>,
    /// Stiffness `K` (N/m, N m/rad, ...), `n x n`: not symmetric in general (friction, the
    /// geometric terms).
    pub stiffness: SparseColMat<usize, f64>,
    /// Damping `R` (N s/m, ...), `n x n`.
    pub damping: SparseColMat<usize, f64>,
    /// Diagonal blocks of `M`, `(first dof, size)`, covering `0..n` in order; no mass couples
    /// two blocks.
    pub blocks: Vec<(usize, usize)>,
    /// Kinetic energy of the state (J): a linearization about a moving state describes no
    /// equilibrium.
    pub kinetic_energy: f64,
}

impl Linearization {
    /// Number of dofs.
    pub fn len(&self) -> usize {
        self.mass.nrows()
    }

    /// True when there are no dofs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// How far `K` is from symmetric: `|K - K^T|_F / |K|_F` (0 for a symmetric `K`).
    pub fn stiffness_asymmetry(&self) -> f64 {
        asymmetry(&self.stiffness)
    }
}

/// `|K - K^T|_F / |K|_F` of a sparse matrix, without a dense copy.
pub fn asymmetry(k: &SparseColMat<usize, f64>) -> f64 {
    let kt = k
        .transpose()
        .to_col_major()
        .expect("transpose of a sparse matrix");
    let diff = k - &kt;
    let norm = |m: &SparseColMat<usize, f64>| m.val().iter().map(|x| x * x).sum::<f64>().sqrt();
    let all = norm(k);
    if all == 0.0 { 0.0 } else { norm(&diff) / all }
}

impl Simulation {
    /// The linearized equations of small motion about the current state (see the module
    /// docs). Does not change the run.
    pub fn linearize(&mut self) -> Result<Linearization, CoreError> {
        self.linearize_with(|_| ()).map(|(lin, ())| lin)
    }

    /// [`Simulation::linearize`], with `inspect` reading the simulation while it is
    /// linearized (its contacts detected at the state, its forces evaluated there), before
    /// the run is put back as it was.
    pub fn linearize_with<R>(
        &mut self,
        inspect: impl FnOnce(&Simulation) -> R,
    ) -> Result<(Linearization, R), CoreError> {
        let saved = self.snapshot();
        let result = self.linearize_here().map(|lin| (lin, inspect(self)));
        self.restore_subsystems(&saved)?;
        result
    }

    /// `inspect` reads the simulation with its contacts detected and its forces evaluated at
    /// the current state (a restored checkpoint, which holds no contact forces, say), before
    /// the run is put back as it was. Does not change the run.
    pub fn with_forces_evaluated<R>(
        &mut self,
        inspect: impl FnOnce(&Simulation) -> R,
    ) -> Result<R, CoreError> {
        let saved = self.snapshot();
        let result = self.evaluate_here().map(|_| inspect(self));
        self.restore_subsystems(&saved)?;
        result
    }

    // contacts detected and forces evaluated at the current state, with the full Jacobian
    // policy the linearization assembles with; the context used
    fn evaluate_here(&mut self) -> Result<StepContext, CoreError> {
        self.setup();
        let mut ctx = self.ctx(self.state.t, 0.0);
        ctx.policy = JacobianPolicy::Full;
        let (q, v) = (self.state.q.clone(), self.state.v.clone());
        self.prepare_all(&ctx, &q, &v)?;
        self.detect_all(&ctx, &q, &v)?;
        let mut f = vec![0.0; q.len()];
        self.forces(&ctx, &q, &v, &mut f)?;
        Ok(ctx)
    }

    fn linearize_here(&mut self) -> Result<Linearization, CoreError> {
        let ctx = self.evaluate_here()?;
        let (q, v) = (self.state.q.clone(), self.state.v.clone());
        let n = q.len();
        let mut sink = JacobianSink::default();
        sink.configure(true, n, &[]);
        let mut matrix = |sim: &mut Self, c: KrmCoeffs| {
            sim.assemble(&ctx, &q, &v, c, &mut sink)?;
            to_sparse(n, &sink)
        };
        let mass = matrix(self, KrmCoeffs::MASS)?;
        let stiffness = matrix(self, KrmCoeffs::LINEAR_STIFFNESS)?;
        let damping = matrix(self, KrmCoeffs::DAMPING)?;
        Ok(Linearization {
            t: self.state.t,
            mass,
            stiffness,
            damping,
            blocks: self.mass_blocks(),
            kinetic_energy: self.kinetic_energy(),
        })
    }

    // the diagonal blocks every subsystem declares, in global dofs
    fn mass_blocks(&self) -> Vec<(usize, usize)> {
        let mut blocks = Vec::new();
        let mut sizes = Vec::new();
        for i in 0..self.ws.layout.len() {
            sizes.clear();
            if i == 0 {
                self.main.diagonal_blocks(&mut sizes);
            } else {
                self.subsystems[i - 1].diagonal_blocks(&mut sizes);
            }
            let mut s = self.ws.offsets[i];
            for &b in &sizes {
                blocks.push((s, b));
                s += b;
            }
        }
        blocks
    }

    /// The kinetic energy of the global velocities `v` (e.g. a mode shape) at the current
    /// configuration, split into horizontal, vertical and rotational motion of the bodies (J).
    pub fn motion_energies(&mut self, v: &[f64]) -> Result<[f64; 3], CoreError> {
        self.setup();
        let ctx = self.ctx(self.state.t, 0.0);
        let (q, qv) = (self.state.q.clone(), self.state.v.clone());
        self.prepare_all(&ctx, &q, &qv)?;
        let mut e = [0.0; 3];
        for i in 0..self.ws.layout.len() {
            let r = self.range(i);
            let x = self.coords(i);
            let part = if i == 0 {
                self.main.motion_energies(x, &v[r])
            } else {
                self.subsystems[i - 1].motion_energies(x, &v[r])
            };
            for k in 0..3 {
                e[k] += part[k];
            }
        }
        Ok(e)
    }
}

fn to_sparse(n: usize, sink: &JacobianSink) -> Result<SparseColMat<usize, f64>, CoreError> {
    let triplets: Vec<Triplet<usize, usize, f64>> = sink
        .rows
        .iter()
        .zip(&sink.cols)
        .zip(&sink.vals)
        .map(|((&r, &c), &v)| Triplet::new(r, c, v))
        .collect();
    SparseColMat::try_new_from_triplets(n, n, &triplets)
        .map_err(|e| CoreError::Linear(format!("linearized system: {e:?}")))
}
