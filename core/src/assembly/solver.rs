//! The solves of the Newton iterations: per block, or one sparse LU whose symbolic
//! factorization is reused while the pattern is unchanged (faer).

use super::JacobianSink;
use crate::error::CoreError;
use crate::math::{Mat3, Vec3};
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{Pair, SparseColMat, SymbolicSparseColMat};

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
