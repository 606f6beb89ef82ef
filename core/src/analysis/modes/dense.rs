//! The dense path: every eigenpair of `A` by faer's self-adjoint eigendecomposition.

use super::{Eigenpairs, ModalError};
use faer::sparse::SparseColMat;
use faer::{Mat, Side};

/// All eigenpairs of the symmetric `a`, ascending.
pub(crate) fn eigenpairs(a: &SparseColMat<usize, f64>) -> Result<Eigenpairs, ModalError> {
    let evd = to_dense(a)
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| ModalError::Solver(format!("dense eigendecomposition: {e:?}")))?;
    let s = evd.S().column_vector();
    Ok(Eigenpairs {
        values: (0..a.nrows()).map(|i| s[i]).collect(),
        vectors: evd.U().to_owned(),
    })
}

/// A dense copy of a sparse matrix.
pub(crate) fn to_dense(a: &SparseColMat<usize, f64>) -> Mat<f64> {
    let mut dense = Mat::<f64>::zeros(a.nrows(), a.ncols());
    for e in a.as_ref().triplet_iter() {
        dense[(e.row, e.col)] += *e.val;
    }
    dense
}
