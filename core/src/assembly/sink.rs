//! The sink that subsystems add their Jacobian blocks into.

use super::DofMap;
use crate::math::Mat3;

/// Collects Jacobian entries in global dof indices.
#[derive(Debug, Default)]
pub struct JacobianSink {
    pub(crate) full: bool,
    pub(crate) n: usize,
    pub(crate) block_of: Vec<u32>,
    pub(crate) block_start: Vec<usize>,
    pub(crate) block_size: Vec<usize>,
    pub(crate) value_start: Vec<usize>,
    pub(crate) values: Vec<f64>,
    pub(crate) rows: Vec<usize>,
    pub(crate) cols: Vec<usize>,
    pub(crate) vals: Vec<f64>,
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
