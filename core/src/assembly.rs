//! Jacobian assembly and the linear solves of the Newton iterations.
//!
//! Subsystems add `c_m M + c_r R + c_k K` (with `K = -df/dq`, `R = -df/dv`) into a
//! [`JacobianSink`] in global dof indices. Under the `block-diagonal` policy the sink keeps only
//! entries inside the declared diagonal blocks (3x3 per particle, one dense block for the main
//! system) and solves each block on its own; under `full` it keeps every entry and solves one
//! sparse LU, reusing the symbolic factorization while the sparsity pattern is unchanged.

use crate::error::CoreError;
use crate::math::{Mat3, Vec3};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Pair, SparseColMat, SymbolicSparseColMat};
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

/// How a block of rows or columns maps to global dofs.
#[derive(Clone, Copy, Debug)]
pub enum DofMap<'a> {
    /// Three consecutive global dofs starting here (a free body's `u, w, phi`).
    Dofs(usize),
    /// A main-system body: `(global dof, Jacobian column)` pairs of its centre of mass.
    Columns(&'a [(usize, Vec3)]),
}

/// Collects Jacobian entries in global dof indices.
#[derive(Debug, Default)]
pub struct JacobianSink {
    full: bool,
    n: usize,
    block_of: Vec<u32>,
    block_start: Vec<usize>,
    block_size: Vec<usize>,
    value_start: Vec<usize>,
    values: Vec<f64>,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
}

impl JacobianSink {
    /// Declares the size and the diagonal blocks `(start, size)` (covering `0..n` in order).
    pub fn configure(&mut self, full: bool, n: usize, blocks: &[(usize, usize)]) {
        self.full = full;
        self.n = n;
        self.block_of.clear();
        self.block_of.resize(n, u32::MAX);
        self.block_start.clear();
        self.block_size.clear();
        self.value_start.clear();
        let mut v = 0;
        for (bi, &(start, size)) in blocks.iter().enumerate() {
            for d in start..start + size {
                self.block_of[d] = bi as u32;
            }
            self.block_start.push(start);
            self.block_size.push(size);
            self.value_start.push(v);
            v += size * size;
        }
        self.values.clear();
        self.values.resize(if full { 0 } else { v }, 0.0);
    }

    /// True under the `full` policy: off-diagonal couplings are kept.
    pub fn is_full(&self) -> bool {
        self.full
    }

    /// Number of dofs.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there are no dofs.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Forgets all entries (keeps the configuration).
    pub fn clear(&mut self) {
        self.values.iter_mut().for_each(|x| *x = 0.0);
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
    }

    /// True when `(row, col)` would be kept: always under `full`, else inside one block.
    #[inline]
    pub fn keeps(&self, row: usize, col: usize) -> bool {
        self.full || self.block_of[row] == self.block_of[col]
    }

    /// Adds one entry.
    #[inline]
    pub fn add(&mut self, row: usize, col: usize, value: f64) {
        if self.full {
            self.rows.push(row);
            self.cols.push(col);
            self.vals.push(value);
        } else {
            let b = self.block_of[row];
            if b != self.block_of[col] {
                return;
            }
            let b = b as usize;
            let s = self.block_start[b];
            let n = self.block_size[b];
            self.values[self.value_start[b] + (row - s) * n + (col - s)] += value;
        }
    }

    /// The collected matrix as a dense row-major `n x n` array (for tests and small systems).
    pub fn to_dense(&self) -> Vec<f64> {
        let n = self.n;
        let mut m = vec![0.0; n * n];
        if self.full {
            for ((&r, &c), &v) in self.rows.iter().zip(&self.cols).zip(&self.vals) {
                m[r * n + c] += v;
            }
        } else {
            for b in 0..self.block_size.len() {
                let (s, k) = (self.block_start[b], self.block_size[b]);
                for i in 0..k {
                    for j in 0..k {
                        m[(s + i) * n + s + j] = self.values[self.value_start[b] + i * k + j];
                    }
                }
            }
        }
        m
    }

    /// Adds a 3x3 block at rows `row0..row0+3`, columns `col0..col0+3`.
    #[inline]
    pub fn add_block3(&mut self, row0: usize, col0: usize, m: &Mat3) {
        for i in 0..3 {
            for j in 0..3 {
                self.add(row0 + i, col0 + j, m[(i, j)]);
            }
        }
    }

    /// Adds `G_r^T m G_c` where the maps `G` take a body's `(u, w, phi)` to global dofs.
    pub fn add_mapped(&mut self, rows: DofMap<'_>, cols: DofMap<'_>, m: &Mat3) {
        match (rows, cols) {
            (DofMap::Dofs(r), DofMap::Dofs(c)) => self.add_block3(r, c, m),
            (DofMap::Dofs(r), DofMap::Columns(cc)) => {
                for &(j, cj) in cc {
                    let mc = m * cj;
                    for i in 0..3 {
                        self.add(r + i, j, mc[i]);
                    }
                }
            }
            (DofMap::Columns(rc), DofMap::Dofs(c)) => {
                for &(i, ci) in rc {
                    let rm = ci.transpose() * m;
                    for j in 0..3 {
                        self.add(i, c + j, rm[j]);
                    }
                }
            }
            (DofMap::Columns(rc), DofMap::Columns(cc)) => {
                for &(i, ci) in rc {
                    let rm = ci.transpose() * m;
                    for &(j, cj) in cc {
                        self.add(i, j, (rm * cj)[0]);
                    }
                }
            }
        }
    }
}

/// A factorized Newton matrix.
#[derive(Default)]
pub struct LinearSolver {
    // block-diagonal: inverse or LU of each block
    inv3: Vec<Mat3>,
    dense: Vec<Option<nalgebra::LU<f64, nalgebra::Dyn, nalgebra::Dyn>>>,
    // full: the pattern and symbolic factorization reused while unchanged
    pattern: Option<(Vec<usize>, Vec<usize>)>,
    symbolic: Option<(
        SymbolicSparseColMat<usize>,
        faer::sparse::Argsort<usize>,
        SymbolicLu<usize>,
    )>,
    lu: Option<Lu<usize, f64>>,
    full: bool,
    /// Number of symbolic factorizations done so far.
    pub symbolic_count: u64,
}

impl std::fmt::Debug for LinearSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinearSolver")
            .field("full", &self.full)
            .field("symbolic_count", &self.symbolic_count)
            .finish()
    }
}

impl LinearSolver {
    /// Factorizes the matrix collected in `sink`.
    pub fn factor(&mut self, sink: &JacobianSink) -> Result<(), CoreError> {
        self.full = sink.full;
        if sink.full {
            return self.factor_full(sink);
        }
        let nb = sink.block_size.len();
        self.inv3.resize(nb, Mat3::zeros());
        self.dense.resize_with(nb, || None);
        for b in 0..nb {
            let n = sink.block_size[b];
            let v = &sink.values[sink.value_start[b]..sink.value_start[b] + n * n];
            if n == 3 {
                let m = Mat3::from_row_slice(v);
                self.inv3[b] = m.try_inverse().ok_or(CoreError::SingularJacobian {
                    dof: sink.block_start[b],
                })?;
                self.dense[b] = None;
            } else {
                let m = nalgebra::DMatrix::from_row_slice(n, n, v);
                let lu = m.lu();
                if !lu.is_invertible() {
                    return Err(CoreError::SingularJacobian {
                        dof: sink.block_start[b],
                    });
                }
                self.dense[b] = Some(lu);
            }
        }
        Ok(())
    }

    fn factor_full(&mut self, sink: &JacobianSink) -> Result<(), CoreError> {
        let n = sink.n;
        // the pattern, as sorted unique (col, row) keys
        let mut keys: Vec<(usize, usize)> = sink
            .cols
            .iter()
            .zip(&sink.rows)
            .map(|(&c, &r)| (c, r))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        let pattern = (
            keys.iter().map(|k| k.0).collect::<Vec<_>>(),
            keys.iter().map(|k| k.1).collect::<Vec<_>>(),
        );
        let same = self.pattern.as_ref() == Some(&pattern) && self.symbolic.is_some();
        if !same {
            let pairs: Vec<Pair<usize, usize>> = sink
                .rows
                .iter()
                .zip(&sink.cols)
                .map(|(&r, &c)| Pair::new(r, c))
                .collect();
            let (sym, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
                .map_err(|e| CoreError::Linear(format!("sparse pattern: {e:?}")))?;
            let slu = SymbolicLu::try_new(sym.as_ref())
                .map_err(|e| CoreError::Linear(format!("symbolic LU: {e:?}")))?;
            self.symbolic = Some((sym, argsort, slu));
            self.pattern = Some(pattern);
            self.symbolic_count += 1;
        } else {
            // the pattern is the same set of keys, but the entry order may differ: rebuild the
            // argsort (cheap) while keeping the symbolic LU
            let pairs: Vec<Pair<usize, usize>> = sink
                .rows
                .iter()
                .zip(&sink.cols)
                .map(|(&r, &c)| Pair::new(r, c))
                .collect();
            let (sym, argsort) = SymbolicSparseColMat::try_new_from_indices(n, n, &pairs)
                .map_err(|e| CoreError::Linear(format!("sparse pattern: {e:?}")))?;
            let s = self.symbolic.as_mut().unwrap();
            s.0 = sym;
            s.1 = argsort;
        }
        let (sym, argsort, slu) = self.symbolic.as_ref().unwrap();
        let mat = SparseColMat::new_from_argsort(sym.clone(), argsort, &sink.vals)
            .map_err(|e| CoreError::Linear(format!("sparse values: {e:?}")))?;
        let lu = Lu::try_new_with_symbolic(slu.clone(), mat.as_ref())
            .map_err(|e| CoreError::Linear(format!("sparse LU: {e:?}")))?;
        self.lu = Some(lu);
        Ok(())
    }

    /// Solves in place: `x := J^-1 x`, with the blocks of `sink` (same configuration as the
    /// last [`LinearSolver::factor`]).
    pub fn solve(&self, sink: &JacobianSink, x: &mut [f64]) {
        if self.full {
            use faer::prelude::Solve;
            let lu = self.lu.as_ref().expect("factor before solve");
            let mut col = faer::Mat::<f64>::from_fn(x.len(), 1, |i, _| x[i]);
            lu.solve_in_place(col.as_mut());
            for (i, xi) in x.iter_mut().enumerate() {
                *xi = col[(i, 0)];
            }
            return;
        }
        for b in 0..sink.block_size.len() {
            let s = sink.block_start[b];
            let n = sink.block_size[b];
            if n == 3 {
                let r = Vec3::new(x[s], x[s + 1], x[s + 2]);
                let y = self.inv3[b] * r;
                x[s..s + 3].copy_from_slice(y.as_slice());
            } else if let Some(lu) = &self.dense[b] {
                let mut r = nalgebra::DVector::from_column_slice(&x[s..s + n]);
                lu.solve_mut(&mut r);
                x[s..s + n].copy_from_slice(r.as_slice());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_sink_drops_off_block_entries() {
        let mut s = JacobianSink::default();
        s.configure(false, 6, &[(0, 3), (3, 3)]);
        s.add(0, 4, 1.0);
        s.add(4, 4, 2.0);
        assert!(!s.keeps(0, 4));
        assert_eq!(s.values[9 + 4], 2.0);
        assert!(s.values[..9].iter().all(|&v| v == 0.0));
    }

    #[test]
    fn full_and_block_solvers_agree_on_block_diagonal_matrix() {
        let blocks = [(0, 3), (3, 2)];
        let entries = [
            (0, 0, 4.0),
            (0, 1, 1.0),
            (1, 1, 3.0),
            (2, 2, 2.0),
            (1, 0, 0.5),
            (3, 3, 5.0),
            (4, 4, 1.0),
            (3, 4, 0.2),
        ];
        let mut sol = [Vec::new(), Vec::new()];
        for (k, full) in [false, true].into_iter().enumerate() {
            let mut s = JacobianSink::default();
            s.configure(full, 5, &blocks);
            for &(r, c, v) in &entries {
                s.add(r, c, v);
            }
            let mut ls = LinearSolver::default();
            ls.factor(&s).unwrap();
            let mut x = vec![1.0, 2.0, 3.0, 4.0, 5.0];
            ls.solve(&s, &mut x);
            sol[k] = x;
        }
        for i in 0..5 {
            assert!((sol[0][i] - sol[1][i]).abs() < 1e-12);
        }
    }

    #[test]
    fn full_solver_reuses_symbolic_factorization_for_same_pattern() {
        let mut s = JacobianSink::default();
        s.configure(true, 2, &[(0, 2)]);
        let mut ls = LinearSolver::default();
        for scale in [1.0, 2.0, 3.0] {
            s.clear();
            s.add(0, 0, 2.0 * scale);
            s.add(1, 1, 1.0);
            s.add(0, 1, 0.5);
            ls.factor(&s).unwrap();
        }
        assert_eq!(ls.symbolic_count, 1);
    }
}
