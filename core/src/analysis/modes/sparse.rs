//! The sparse path: the eigenvalues of `A` nearest a shift `sigma` just below zero, by faer's
//! Krylov-Schur iteration on the shift-invert operator `(A - sigma I)^-1`, whose
//! largest-magnitude eigenvalues `theta = 1 / (lambda - sigma)` are those nearest `sigma`.
//! `A - sigma I` is factorized once, by sparse Cholesky when it is positive definite, else
//! (an unstable mode below `sigma`) by sparse LU.

use super::{Eigenpairs, ModalError};
use faer::Par;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::matrix_free::LinOp;
use faer::matrix_free::eigen::{
    PartialEigenParams, partial_self_adjoint_eigen, partial_self_adjoint_eigen_scratch,
};
use faer::prelude::Solve;
use faer::sparse::linalg::solvers::{Llt, Lu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Col, Mat, MatMut, MatRef, Side};

/// The smallest Krylov subspace faer's iteration builds (twice its minimum dimension of 32):
/// the system must be larger.
pub(crate) const KRYLOV_MIN: usize = 64;

// the factorization of A - sigma I
enum Factor {
    Llt(Llt<usize, f64>),
    Lu(Box<Lu<usize, f64>>),
}

/// The shift-invert operator `(A - sigma I)^-1`.
pub(crate) struct ShiftInvert {
    factor: Factor,
    n: usize,
    sigma: f64,
}

impl std::fmt::Debug for ShiftInvert {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShiftInvert").field("n", &self.n).finish()
    }
}

impl LinOp<f64> for ShiftInvert {
    fn apply_scratch(&self, _: usize, _: Par) -> StackReq {
        StackReq::EMPTY
    }
    fn nrows(&self) -> usize {
        self.n
    }
    fn ncols(&self) -> usize {
        self.n
    }
    fn apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, _: Par, _: &mut MemStack) {
        let mut out = out;
        out.copy_from(rhs);
        match &self.factor {
            Factor::Llt(f) => f.solve_in_place(out.as_mut()),
            Factor::Lu(f) => f.solve_in_place(out.as_mut()),
        }
    }
    fn conj_apply(&self, out: MatMut<'_, f64>, rhs: MatRef<'_, f64>, p: Par, s: &mut MemStack) {
        self.apply(out, rhs, p, s)
    }
}

impl ShiftInvert {
    /// `(a - sigma I)^-1` of the symmetric `a`, factorized.
    pub(crate) fn new(a: &SparseColMat<usize, f64>, sigma: f64) -> Result<Self, ModalError> {
        let n = a.nrows();
        let mut t: Vec<Triplet<usize, usize, f64>> = a
            .as_ref()
            .triplet_iter()
            .map(|e| Triplet::new(e.row, e.col, *e.val))
            .collect();
        t.extend((0..n).map(|i| Triplet::new(i, i, -sigma)));
        let shifted = SparseColMat::try_new_from_triplets(n, n, &t)
            .map_err(|e| ModalError::Assembly(format!("{e:?}")))?;
        let factor = match shifted.sp_cholesky(Side::Lower) {
            Ok(llt) => Factor::Llt(llt),
            Err(_) => Factor::Lu(Box::new(shifted.sp_lu().map_err(|e| {
                ModalError::Solver(format!("sparse LU of A - sigma I: {e:?}"))
            })?)),
        };
        Ok(Self { factor, n, sigma })
    }

    /// The `count` eigenpairs nearest the shift, ascending, to the relative residual
    /// `tolerance`; fewer when the iteration did not converge on all of them.
    pub(crate) fn nearest(&self, count: usize, tolerance: f64) -> Eigenpairs {
        let n = self.n;
        let count = count.min(n);
        let params = PartialEigenParams::default();
        let mut buf = MemBuffer::new(partial_self_adjoint_eigen_scratch(
            self,
            count,
            Par::Seq,
            params,
        ));
        let mut vecs = Mat::<f64>::zeros(n, count);
        let mut theta = vec![0.0; count];
        let v0 = start_vector(n);
        let info = partial_self_adjoint_eigen(
            vecs.as_mut(),
            &mut theta,
            self,
            v0.as_ref(),
            tolerance,
            Par::Seq,
            MemStack::new(&mut buf),
            params,
        );
        let found = info.n_converged_eigen.min(count);
        let mut order: Vec<(f64, usize)> = (0..found)
            .map(|j| (self.sigma + 1.0 / theta[j], j))
            .collect();
        order.sort_by(|x, y| x.0.total_cmp(&y.0));
        Eigenpairs {
            values: order.iter().map(|o| o.0).collect(),
            vectors: Mat::from_fn(n, found, |i, j| vecs[(i, order[j].1)]),
        }
    }
}

// a fixed start vector with a component along every dof (the same on every machine)
fn start_vector(n: usize) -> Col<f64> {
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    Col::from_fn(n, |_| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        0.5 + (x >> 11) as f64 / (1u64 << 53) as f64
    })
}
