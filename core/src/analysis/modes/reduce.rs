//! The mass-symmetric form of the undamped problem.
//!
//! `K_s phi = omega^2 M phi` with `K_s = (K + K^T) / 2` becomes the standard symmetric problem
//! `A y = omega^2 y`, `A = L^-1 K_s L^-T`, `phi = L^-T y`, with `M = L L^T` factorized block by
//! block (a particle's block is diagonal, `L = sqrt(m)`; the main system's joint-space block is
//! dense and gets its Cholesky factor). Dofs of a diagonal block whose row of `K_s` is empty
//! (a particle touching nothing) are left out: each is a zero mode, counted apart.

use super::ModalError;
use crate::analysis::Linearization;
use faer::sparse::{SparseColMat, Triplet};

/// `A` and the maps back to the model's dofs.
pub(crate) struct Reduced {
    /// `A = L^-1 K_s L^-T` over the kept dofs, symmetric, `m x m`.
    pub a: SparseColMat<usize, f64>,
    /// For each of the `n` dofs, the column of `L^-1` restricted to the kept dofs:
    /// `(kept index, weight)` pairs (`phi_i = sum w y_a`); empty for a dof left out.
    pub columns: Vec<Vec<(usize, f64)>>,
    /// Dofs left out as free (zero modes).
    pub free_dofs: usize,
    /// Gershgorin bound of `|A|` (1/s^2): the scale the zero test is relative to.
    pub scale: f64,
}

impl Reduced {
    /// Number of kept dofs.
    pub fn len(&self) -> usize {
        self.a.nrows()
    }

    /// The model's dofs of the vector `y` of the reduced problem: `phi = L^-T y`.
    pub fn expand(&self, y: &[f64]) -> Vec<f64> {
        self.columns
            .iter()
            .map(|col| col.iter().map(|&(a, w)| w * y[a]).sum())
            .collect()
    }

    /// `L^-1 X L^-T` over the kept dofs of any `n x n` matrix `X` (not symmetrized).
    pub fn transform(
        &self,
        x: &SparseColMat<usize, f64>,
    ) -> Result<SparseColMat<usize, f64>, ModalError> {
        let mut t = Vec::new();
        for e in x.as_ref().triplet_iter() {
            push_mapped(&self.columns, e.row, e.col, *e.val, &mut t);
        }
        let m = self.len();
        SparseColMat::try_new_from_triplets(m, m, &t)
            .map_err(|e| ModalError::Assembly(format!("{e:?}")))
    }
}

fn push_mapped(
    columns: &[Vec<(usize, f64)>],
    i: usize,
    j: usize,
    v: f64,
    out: &mut Vec<Triplet<usize, usize, f64>>,
) {
    for &(a, wa) in &columns[i] {
        for &(b, wb) in &columns[j] {
            out.push(Triplet::new(a, b, wa * v * wb));
        }
    }
}

/// The reduced problem of `lin`.
pub(crate) fn reduce(lin: &Linearization) -> Result<Reduced, ModalError> {
    let n = lin.len();
    let k = lin.stiffness.as_ref();
    // which dofs the symmetric stiffness touches
    let mut stiff = vec![false; n];
    for e in k.triplet_iter() {
        if *e.val != 0.0 {
            stiff[e.row] = true;
            stiff[e.col] = true;
        }
    }
    let mass = lin.mass.to_dense_blocks(&lin.blocks);
    let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    let mut kept = 0;
    let mut free_dofs = 0;
    for (&(start, size), block) in lin.blocks.iter().zip(&mass) {
        let diagonal = (0..size).all(|i| (0..size).all(|j| i == j || block[(i, j)] == 0.0));
        if diagonal {
            for i in 0..size {
                let m = block[(i, i)];
                if !(m > 0.0) || !m.is_finite() {
                    return Err(ModalError::Mass { dof: start + i });
                }
                if stiff[start + i] {
                    columns[start + i].push((kept, 1.0 / m.sqrt()));
                    kept += 1;
                } else {
                    free_dofs += 1;
                }
            }
            continue;
        }
        let l = block
            .clone()
            .cholesky()
            .ok_or(ModalError::Mass { dof: start })?
            .l();
        let linv = l.try_inverse().ok_or(ModalError::Mass { dof: start })?;
        // column i of L^-1 holds rows a >= i (lower triangular)
        for i in 0..size {
            for a in i..size {
                let w = linv[(a, i)];
                if w != 0.0 {
                    columns[start + i].push((kept + a, w));
                }
            }
        }
        kept += size;
    }
    let mut t = Vec::with_capacity(2 * k.compute_nnz());
    for e in k.triplet_iter() {
        let half = 0.5 * *e.val;
        push_mapped(&columns, e.row, e.col, half, &mut t);
        push_mapped(&columns, e.col, e.row, half, &mut t);
    }
    let a = SparseColMat::try_new_from_triplets(kept, kept, &t)
        .map_err(|e| ModalError::Assembly(format!("{e:?}")))?;
    let mut rows = vec![0.0; kept];
    for e in a.as_ref().triplet_iter() {
        rows[e.row] += e.val.abs();
    }
    let scale = rows.iter().fold(0.0f64, |m, &x| m.max(x));
    Ok(Reduced {
        a,
        columns,
        free_dofs,
        scale,
    })
}

/// Dense copies of the diagonal blocks of a sparse matrix.
trait DenseBlocks {
    fn to_dense_blocks(&self, blocks: &[(usize, usize)]) -> Vec<nalgebra::DMatrix<f64>>;
}

impl DenseBlocks for SparseColMat<usize, f64> {
    fn to_dense_blocks(&self, blocks: &[(usize, usize)]) -> Vec<nalgebra::DMatrix<f64>> {
        let mut owner = vec![usize::MAX; self.nrows()];
        let mut out = Vec::with_capacity(blocks.len());
        for (b, &(start, size)) in blocks.iter().enumerate() {
            owner[start..start + size].fill(b);
            out.push(nalgebra::DMatrix::zeros(size, size));
        }
        for e in self.as_ref().triplet_iter() {
            let b = owner[e.row];
            if b != usize::MAX && owner[e.col] == b {
                let s = blocks[b].0;
                out[b][(e.row - s, e.col - s)] += *e.val;
            }
        }
        out
    }
}
