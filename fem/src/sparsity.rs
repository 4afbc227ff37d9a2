//! The sparsity pattern (CSR, sorted columns) of a system assembled from elements: built once
//! per mesh and DOF map; each assembly refills the values in place.

use rayon::prelude::*;

#[derive(Debug, Clone, PartialEq)]
pub struct SparsityPattern {
    pub n: usize,
    pub row_ptr: Vec<usize>,
    pub cols: Vec<u32>,
}

impl SparsityPattern {
    /// The union over elements of their dense local couplings; `element_dofs(e, out)` lists the
    /// unknowns of element e.
    pub fn from_elements(
        n: usize,
        n_elements: usize,
        element_dofs: impl Fn(usize, &mut Vec<usize>) + Sync,
    ) -> SparsityPattern {
        // One pass over the elements collects each row's columns, then rows are sorted and
        // deduplicated in parallel (done once per mesh, cheap next to the assemblies it serves).
        let mut rows_of: Vec<Vec<u32>> = vec![Vec::new(); n];
        let mut dofs = Vec::new();
        for e in 0..n_elements {
            element_dofs(e, &mut dofs);
            for &r in &dofs {
                rows_of[r].extend(dofs.iter().map(|&c| c as u32));
            }
        }
        rows_of.par_iter_mut().for_each(|r| {
            r.sort_unstable();
            r.dedup();
        });
        let mut row_ptr = Vec::with_capacity(n + 1);
        row_ptr.push(0);
        for r in &rows_of {
            row_ptr.push(row_ptr.last().expect("start") + r.len());
        }
        let cols = rows_of.into_iter().flatten().collect();
        SparsityPattern { n, row_ptr, cols }
    }

    pub fn nnz(&self) -> usize {
        self.cols.len()
    }

    /// Position of (row, col) in the value array.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (a, b) = (self.row_ptr[row], self.row_ptr[row + 1]);
        self.cols[a..b]
            .binary_search(&(col as u32))
            .ok()
            .map(|k| a + k)
    }

    /// Impose unknown `row` = `value` by replacing its equation with the identity row (the
    /// Dirichlet condition of a non-symmetric system; the column is left as it is).
    pub fn fix_row(&self, values: &mut [f64], rhs: &mut [f64], row: usize, value: f64) {
        let (s, e) = (self.row_ptr[row], self.row_ptr[row + 1]);
        for (v, &c) in values[s..e].iter_mut().zip(&self.cols[s..e]) {
            *v = if c as usize == row { 1.0 } else { 0.0 };
        }
        rhs[row] = value;
    }

    /// y = A x for values `a` on this pattern (rows in parallel, each summed in a fixed order:
    /// the same bits on every run).
    pub fn mul(&self, a: &[f64], x: &[f64], y: &mut [f64]) {
        y.par_iter_mut()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(r, yr)| {
                let (s, e) = (self.row_ptr[r], self.row_ptr[r + 1]);
                *yr = row_dot(&a[s..e], &self.cols[s..e], x);
            });
    }
}

/// Rows `rows` and columns `cols` (both ascending) of a CSR matrix as a CSR block of its own,
/// columns renumbered in `cols`' order, with where each entry comes from.
pub struct SubMatrix {
    pub pattern: SparsityPattern,
    pub values: Vec<f64>,
    source: Vec<usize>,
}

impl SubMatrix {
    /// The block of (`pattern`, `values`) on `rows` × `cols`.
    pub fn new(
        pattern: &SparsityPattern,
        values: &[f64],
        rows: &[usize],
        cols: &[usize],
    ) -> SubMatrix {
        let mut local = vec![u32::MAX; pattern.n];
        for (k, &c) in cols.iter().enumerate() {
            local[c] = k as u32;
        }
        let mut row_ptr = Vec::with_capacity(rows.len() + 1);
        row_ptr.push(0);
        let (mut block_cols, mut source) = (Vec::new(), Vec::new());
        for &r in rows {
            for k in pattern.row_ptr[r]..pattern.row_ptr[r + 1] {
                let c = local[pattern.cols[k] as usize];
                if c != u32::MAX {
                    block_cols.push(c);
                    source.push(k);
                }
            }
            row_ptr.push(block_cols.len());
        }
        let pattern = SparsityPattern {
            n: rows.len(),
            row_ptr,
            cols: block_cols,
        };
        let values = source.iter().map(|&k| values[k]).collect();
        SubMatrix {
            pattern,
            values,
            source,
        }
    }

    /// The block's entries of new `values` on the same pattern.
    pub fn refresh(&mut self, values: &[f64]) {
        let source = &self.source;
        self.values
            .par_iter_mut()
            .with_min_len(4096)
            .zip(source.par_iter().with_min_len(4096))
            .for_each(|(v, &k)| *v = values[k]);
    }

    /// y = B x (x on the block's columns, y on its rows).
    pub fn mul(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.pattern.n];
        self.pattern.mul(&self.values, x, &mut y);
        y
    }
}

/// Σ a_k x\[c_k\] with four partial sums: a single running sum is bound by the latency of its
/// chain of additions, not by memory.
#[inline]
pub fn row_dot(a: &[f64], c: &[u32], x: &[f64]) -> f64 {
    let mut s = [0.0; 4];
    let (a4, c4) = (a.chunks_exact(4), c.chunks_exact(4));
    let (ra, rc) = (a4.remainder(), c4.remainder());
    for (a, c) in a4.zip(c4) {
        for l in 0..4 {
            s[l] += a[l] * x[c[l] as usize];
        }
    }
    for (a, c) in ra.iter().zip(rc) {
        s[0] += a * x[*c as usize];
    }
    (s[0] + s[1]) + (s[2] + s[3])
}
