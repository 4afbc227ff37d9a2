//! Incomplete LU with no fill, scalar or in the velocity's 3 × 3 node blocks, whole or block
//! Jacobi (the blocks factored and solved in parallel).

use crate::fgmres::Preconditioner;
use crate::linear::LinearError;
use crate::vector::CHUNK;
use fem::sparsity::{row_dot, SparsityPattern};
use rayon::prelude::*;

/// The consecutive pieces of `z` that hold the rows of each block of `blocks` (ranges of
/// nodes with `width` rows each), so that the blocks can be solved in parallel.
fn split_by_blocks<'a>(
    z: &'a mut [f64],
    blocks: &[std::ops::Range<usize>],
    width: usize,
) -> Vec<&'a mut [f64]> {
    let mut parts = Vec::with_capacity(blocks.len());
    let mut rest = z;
    for range in blocks {
        let (head, tail) = rest.split_at_mut(width * range.len());
        parts.push(head);
        rest = tail;
    }
    parts
}

/// Incomplete LU with no fill on the leading `n` × `n` block of a CSR matrix (sorted columns),
/// optionally of its block-diagonal part only (block Jacobi: the unknowns split into a fixed
/// number of contiguous ranges, each factored and solved on its own, in parallel; the result
/// does not depend on the number of threads). On a node-blocked pattern — unknowns in triples
/// (3 velocity components of a node) whose rows share one pattern made of whole triples, as
/// [`fem::dofmap::DofMap`] and [`SparsityPattern::from_elements`] give the velocity block — it
/// is the 3 × 3 block ILU(0): the same sparsity, a ninth of the index work, and the pivots
/// are the nodes' 3 × 3 blocks. Otherwise the scalar ILU(0).
pub struct Ilu0 {
    n: usize,
    kind: IluKind,
}

enum IluKind {
    Scalar(ScalarIlu),
    Node(NodeIlu),
}

impl Ilu0 {
    /// ILU(0) of the whole leading block (sequential).
    pub fn new(pattern: &SparsityPattern, values: &[f64], n: usize) -> Result<Ilu0, LinearError> {
        Ilu0::block_jacobi(pattern, values, n, 1)
    }

    /// ILU(0) of the block-diagonal part of the leading block with `blocks` contiguous ranges
    /// of nearly equal size, split at multiples of 3 (whole velocity nodes), factored and
    /// solved in parallel.
    pub fn block_jacobi(
        pattern: &SparsityPattern,
        values: &[f64],
        n: usize,
        blocks: usize,
    ) -> Result<Ilu0, LinearError> {
        let blocks = blocks.max(1);
        let nodes = n / 3;
        let bounds: Vec<usize> = (0..=blocks).map(|b| nodes * b / blocks).collect();
        let node_ranges: Vec<std::ops::Range<usize>> =
            bounds.windows(2).map(|w| w[0]..w[1]).collect();
        let kind = if 3 * nodes == n && node_blocked(pattern, n) {
            IluKind::Node(NodeIlu::new(pattern, values, nodes, node_ranges)?)
        } else {
            let mut ranges: Vec<std::ops::Range<usize>> =
                node_ranges.iter().map(|r| 3 * r.start..3 * r.end).collect();
            ranges.last_mut().expect("a block").end = n;
            IluKind::Scalar(ScalarIlu::new(pattern, values, n, ranges)?)
        };
        Ok(Ilu0 { n, kind })
    }

    /// Factor anew for new `values` on the same pattern, keeping the structure (a fresh
    /// factorisation without the symbolic set-up).
    pub fn refactor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        match &mut self.kind {
            IluKind::Scalar(f) => f.refactor(values),
            IluKind::Node(f) => f.refactor(values),
        }
    }

    /// The number of unknowns of the factored block.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// z = (LU)⁻¹ r on the block (the first `len()` entries of `z`).
    pub fn solve(&self, r: &[f64], z: &mut [f64]) {
        match &self.kind {
            IluKind::Scalar(f) => f.solve(r, &mut z[..self.n]),
            IluKind::Node(f) => f.solve(r, &mut z[..self.n]),
        }
    }
}

/// ILU(0) of a whole matrix as a preconditioner (its leading block the whole).
impl Preconditioner for Ilu0 {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        self.solve(r, z);
    }
}

/// Whether the leading `n` × `n` block of `pattern` is made of whole 3 × 3 node blocks.
fn node_blocked(pattern: &SparsityPattern, n: usize) -> bool {
    let lead = |r: usize| {
        let row = &pattern.cols[pattern.row_ptr[r]..pattern.row_ptr[r + 1]];
        &row[..row.partition_point(|&c| (c as usize) < n)]
    };
    (0..n / 3).into_par_iter().all(|node| {
        let row = lead(3 * node);
        row.len() % 3 == 0
            && row
                .chunks_exact(3)
                .all(|t| t[0] % 3 == 0 && t[1] == t[0] + 1 && t[2] == t[0] + 2)
            && lead(3 * node + 1) == row
            && lead(3 * node + 2) == row
    })
}

type Block = [[f64; 3]; 3];

fn block_mul(a: &Block, b: &Block) -> Block {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn block_inverse(a: &Block) -> Option<Block> {
    let c = |i: usize, j: usize| {
        let (i1, i2, j1, j2) = ((i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3);
        a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1]
    };
    let det = a[0][0] * c(0, 0) + a[0][1] * c(0, 1) + a[0][2] * c(0, 2);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // inverse = adjugate / det, adj[i][j] = cofactor(j, i).
    Some(std::array::from_fn(|i| {
        std::array::from_fn(|j| c(j, i) / det)
    }))
}

/// 3 × 3 block ILU(0) over nodes, in block CSR. The diagonal entries hold the inverses of the
/// pivot blocks.
struct NodeIlu {
    blocks: Vec<std::ops::Range<usize>>,
    row_ptr: Vec<usize>,
    /// Node columns relative to the start of their row's block.
    local_cols: Vec<u32>,
    lu: Vec<Block>,
    /// The factors rounded to single precision for the triangular solves, which are bound by
    /// memory traffic: half the bytes; a relative change of 1e-7 in the preconditioner, which
    /// FGMRES (flexible, and only preconditioned by it) does not see.
    solve_lu: Vec<[[f32; 3]; 3]>,
    diag: Vec<usize>,
    /// Pattern positions of the first entry of each block's three rows.
    source: Vec<[usize; 3]>,
}

impl NodeIlu {
    fn new(
        pattern: &SparsityPattern,
        values: &[f64],
        nodes: usize,
        ranges: Vec<std::ops::Range<usize>>,
    ) -> Result<NodeIlu, LinearError> {
        let mut row_ptr = Vec::with_capacity(nodes + 1);
        row_ptr.push(0);
        let (mut local_cols, mut source) = (Vec::new(), Vec::new());
        for range in &ranges {
            for node in range.clone() {
                let rows = [0, 1, 2].map(|a| pattern.row_ptr[3 * node + a]);
                let len = pattern.row_ptr[3 * node + 1] - rows[0];
                for k in (0..len).step_by(3) {
                    let c = pattern.cols[rows[0] + k] as usize / 3;
                    if range.contains(&c) && 3 * c < 3 * nodes {
                        local_cols.push((c - range.start) as u32);
                        source.push(rows.map(|r| r + k));
                    }
                }
                row_ptr.push(local_cols.len());
            }
        }
        let mut diag = vec![0; nodes];
        for range in &ranges {
            for r in range.clone() {
                let row = &local_cols[row_ptr[r]..row_ptr[r + 1]];
                diag[r] = row_ptr[r]
                    + row
                        .binary_search(&((r - range.start) as u32))
                        .map_err(|_| LinearError::Ilu {
                            what: "no diagonal block at node",
                            row: r,
                        })?;
            }
        }
        let mut ilu = NodeIlu {
            blocks: ranges,
            row_ptr,
            local_cols,
            lu: vec![[[0.0; 3]; 3]; source.len()],
            solve_lu: vec![[[0.0; 3]; 3]; source.len()],
            diag,
            source,
        };
        ilu.refactor(values)?;
        Ok(ilu)
    }

    fn refactor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        self.lu
            .par_iter_mut()
            .with_min_len(CHUNK / 9)
            .zip(self.source.par_iter().with_min_len(CHUNK / 9))
            .for_each(|(b, s)| {
                *b = std::array::from_fn(|a| std::array::from_fn(|c| values[s[a] + c]))
            });
        let (row_ptr, cols, diag) = (&self.row_ptr, &self.local_cols, &self.diag);
        let mut parts = Vec::with_capacity(self.blocks.len());
        let mut rest = &mut self.lu[..];
        for range in &self.blocks {
            let (head, tail) = rest.split_at_mut(row_ptr[range.end] - row_ptr[range.start]);
            parts.push(head);
            rest = tail;
        }
        parts
            .into_par_iter()
            .zip(self.blocks.par_iter())
            .map(|(lu, range)| factor_node_block(range.clone(), row_ptr, cols, diag, lu))
            .collect::<Result<Vec<()>, LinearError>>()?;
        self.solve_lu
            .par_iter_mut()
            .with_min_len(CHUNK / 9)
            .zip(self.lu.par_iter().with_min_len(CHUNK / 9))
            .for_each(|(s, b)| *s = b.map(|r| r.map(|v| v as f32)));
        Ok(())
    }

    fn solve(&self, r: &[f64], z: &mut [f64]) {
        split_by_blocks(z, &self.blocks, 3)
            .into_par_iter()
            .zip(self.blocks.par_iter())
            .for_each(|(z, range)| self.solve_block(range.clone(), r, z));
    }

    /// Forward and back substitution on one block of nodes; `z` holds its rows only.
    fn solve_block(&self, range: std::ops::Range<usize>, r: &[f64], z: &mut [f64]) {
        let o = range.start;
        let (lu, cols) = (&self.solve_lu, &self.local_cols);
        // Σ_k B_k z_(c_k), two partial sums per component, in double precision.
        let sum = |ks: std::ops::Range<usize>, z: &[f64]| -> [f64; 3] {
            let mut s = [[0.0; 3]; 2];
            for (t, k) in ks.enumerate() {
                let (b, c) = (lu[k].map(|r| r.map(f64::from)), 3 * cols[k] as usize);
                let x = [z[c], z[c + 1], z[c + 2]];
                for a in 0..3 {
                    s[t & 1][a] += b[a][0] * x[0] + b[a][1] * x[1] + b[a][2] * x[2];
                }
            }
            [0, 1, 2].map(|a| s[0][a] + s[1][a])
        };
        for i in range.clone() {
            let l = sum(self.row_ptr[i]..self.diag[i], z);
            for a in 0..3 {
                z[3 * (i - o) + a] = r[3 * i + a] - l[a];
            }
        }
        for i in range.rev() {
            let u = sum(self.diag[i] + 1..self.row_ptr[i + 1], z);
            let d = lu[self.diag[i]].map(|r| r.map(f64::from));
            let y: [f64; 3] = std::array::from_fn(|a| z[3 * (i - o) + a] - u[a]);
            for a in 0..3 {
                z[3 * (i - o) + a] = d[a][0] * y[0] + d[a][1] * y[1] + d[a][2] * y[2];
            }
        }
    }
}

/// Block IKJ elimination restricted to the pattern on the nodes `range` (entries `lu`, offset
/// by `row_ptr[range.start]`, columns `cols` relative to `range.start`); as [`factor_block`],
/// row i is worked on in a buffer with a sink slot. Leaves the inverse pivot blocks on the
/// diagonal.
fn factor_node_block(
    range: std::ops::Range<usize>,
    row_ptr: &[usize],
    cols: &[u32],
    diag: &[usize],
    lu: &mut [Block],
) -> Result<(), LinearError> {
    let base = row_ptr[range.start];
    let o = range.start;
    let widest = range
        .clone()
        .map(|i| row_ptr[i + 1] - row_ptr[i])
        .max()
        .unwrap_or(0);
    let sink = widest as u32;
    let mut marker = vec![sink; range.len()];
    let mut row = vec![[[0.0; 3]; 3]; widest + 1];
    for i in range {
        let (s, e) = (row_ptr[i], row_ptr[i + 1]);
        for a in s..e {
            marker[cols[a] as usize] = (a - s) as u32;
            row[a - s] = lu[a - base];
        }
        for kk in s..diag[i] {
            let k = cols[kk] as usize + o;
            let l = block_mul(&row[kk - s], &lu[diag[k] - base]);
            row[kk - s] = l;
            let (uk, ck) = (
                &lu[diag[k] + 1 - base..row_ptr[k + 1] - base],
                &cols[diag[k] + 1..row_ptr[k + 1]],
            );
            for (u, &c) in uk.iter().zip(ck) {
                let t = &mut row[marker[c as usize] as usize];
                for a in 0..3 {
                    for b in 0..3 {
                        t[a][b] -= l[a][0] * u[0][b] + l[a][1] * u[1][b] + l[a][2] * u[2][b];
                    }
                }
            }
        }
        let d = diag[i] - s;
        row[d] = block_inverse(&row[d]).ok_or(LinearError::Ilu {
            what: "singular pivot block at node",
            row: i,
        })?;
        for a in s..e {
            marker[cols[a] as usize] = sink;
            lu[a - base] = row[a - s];
        }
    }
    Ok(())
}

/// Scalar ILU(0), for patterns that are not node-blocked.
struct ScalarIlu {
    n: usize,
    /// Row ranges factored independently (one: the plain ILU(0)).
    blocks: Vec<std::ops::Range<usize>>,
    row_ptr: Vec<usize>,
    cols: Vec<u32>,
    lu: Vec<f64>,
    diag: Vec<usize>,
    /// Column indices relative to the start of their row's block (for the block solves).
    local_cols: Vec<u32>,
    /// Position in the pattern's value array of each entry of `lu`: refactoring copies, then
    /// eliminates.
    source: Vec<usize>,
}

impl ScalarIlu {
    fn new(
        pattern: &SparsityPattern,
        values: &[f64],
        n: usize,
        ranges: Vec<std::ops::Range<usize>>,
    ) -> Result<ScalarIlu, LinearError> {
        let mut row_ptr = Vec::with_capacity(n + 1);
        row_ptr.push(0);
        let mut cols = Vec::new();
        let mut source = Vec::new();
        for range in &ranges {
            for r in range.clone() {
                for k in pattern.row_ptr[r]..pattern.row_ptr[r + 1] {
                    let c = pattern.cols[k] as usize;
                    if range.contains(&c) {
                        cols.push(c as u32);
                        source.push(k);
                    }
                }
                row_ptr.push(cols.len());
            }
        }
        let mut diag = vec![0; n];
        for r in 0..n {
            let row = &cols[row_ptr[r]..row_ptr[r + 1]];
            diag[r] = row_ptr[r]
                + row
                    .binary_search(&(r as u32))
                    .map_err(|_| LinearError::Ilu {
                        what: "no diagonal in row",
                        row: r,
                    })?;
        }
        let mut local_cols = cols.clone();
        for range in &ranges {
            for c in &mut local_cols[row_ptr[range.start]..row_ptr[range.end]] {
                *c -= range.start as u32;
            }
        }
        let mut ilu = ScalarIlu {
            n,
            local_cols,
            blocks: ranges,
            row_ptr,
            cols,
            lu: vec![0.0; source.len()],
            diag,
            source,
        };
        ilu.refactor(values)?;
        Ok(ilu)
    }

    /// Factor anew for new `values` on the same pattern, keeping the structure.
    fn refactor(&mut self, values: &[f64]) -> Result<(), LinearError> {
        let (row_ptr, cols, diag) = (&self.row_ptr, &self.cols, &self.diag);
        self.lu
            .par_iter_mut()
            .with_min_len(CHUNK)
            .zip(self.source.par_iter().with_min_len(CHUNK))
            .for_each(|(l, &k)| *l = values[k]);
        let parts = split_rows(&mut self.lu, row_ptr, &self.blocks);
        parts
            .into_par_iter()
            .zip(self.blocks.par_iter())
            .map(|(lu, range)| factor_block(range.clone(), row_ptr, cols, diag, lu))
            .collect::<Result<Vec<()>, LinearError>>()?;
        Ok(())
    }

    /// z = (LU)⁻¹ r on the block.
    fn solve(&self, r: &[f64], z: &mut [f64]) {
        split_by_blocks(&mut z[..self.n], &self.blocks, 1)
            .into_par_iter()
            .zip(self.blocks.par_iter())
            .for_each(|(z, range)| self.solve_block(range.clone(), r, z));
    }

    /// Forward and back substitution on one block; `z` holds the block's rows only.
    fn solve_block(&self, range: std::ops::Range<usize>, r: &[f64], z: &mut [f64]) {
        let o = range.start;
        let (lu, cols) = (&self.lu, &self.local_cols);
        for i in range.clone() {
            let l = self.row_ptr[i]..self.diag[i];
            z[i - o] = r[i] - row_dot(&lu[l.clone()], &cols[l], z);
        }
        for i in range.rev() {
            let u = self.diag[i] + 1..self.row_ptr[i + 1];
            z[i - o] = (z[i - o] - row_dot(&lu[u.clone()], &cols[u], z)) / lu[self.diag[i]];
        }
    }
}

/// The entries of `lu` split by the row ranges `blocks` (contiguous, in order).
fn split_rows<'a>(
    mut lu: &'a mut [f64],
    row_ptr: &[usize],
    blocks: &[std::ops::Range<usize>],
) -> Vec<&'a mut [f64]> {
    let mut parts = Vec::with_capacity(blocks.len());
    for range in blocks {
        let (head, tail) = lu.split_at_mut(row_ptr[range.end] - row_ptr[range.start]);
        parts.push(head);
        lu = tail;
    }
    parts
}

/// IKJ elimination restricted to the pattern, on the rows `range` whose entries are `lu`
/// (offset by `row_ptr[range.start]`). Row i is worked on in a small buffer whose last slot is
/// a sink: a dense marker maps each column of row i to its slot and every other column to the
/// sink, so the update of row i by row k is one look-up and no branch per entry.
fn factor_block(
    range: std::ops::Range<usize>,
    row_ptr: &[usize],
    cols: &[u32],
    diag: &[usize],
    lu: &mut [f64],
) -> Result<(), LinearError> {
    let base = row_ptr[range.start];
    let widest = range
        .clone()
        .map(|i| row_ptr[i + 1] - row_ptr[i])
        .max()
        .unwrap_or(0);
    let sink = widest as u32;
    let mut marker = vec![sink; range.len()];
    let mut row = vec![0.0; widest + 1];
    let o = range.start;
    for i in range {
        let (s, e) = (row_ptr[i], row_ptr[i + 1]);
        for a in s..e {
            marker[cols[a] as usize - o] = (a - s) as u32;
            row[a - s] = lu[a - base];
        }
        for kk in s..diag[i] {
            let k = cols[kk] as usize;
            let pivot = lu[diag[k] - base];
            if pivot == 0.0 {
                return Err(LinearError::Ilu {
                    what: "zero pivot in row",
                    row: k,
                });
            }
            let lik = row[kk - s] / pivot;
            row[kk - s] = lik;
            let (uk, ck) = (
                &lu[diag[k] + 1 - base..row_ptr[k + 1] - base],
                &cols[diag[k] + 1..row_ptr[k + 1]],
            );
            for (&u, &c) in uk.iter().zip(ck) {
                row[marker[c as usize - o] as usize] -= lik * u;
            }
        }
        for a in s..e {
            marker[cols[a] as usize - o] = sink;
            lu[a - base] = row[a - s];
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dense n × n pattern with diagonally dominant, non-symmetric values, block-diagonal
    /// with `blocks` equal blocks if asked.
    fn dense(n: usize, blocks: usize) -> (SparsityPattern, Vec<f64>) {
        let size = n / blocks;
        let mut row_ptr = vec![0];
        let (mut cols, mut values) = (Vec::new(), Vec::new());
        for r in 0..n {
            let b = r / size;
            for c in b * size..(b + 1) * size {
                cols.push(c as u32);
                values.push(if r == c {
                    10.0 + r as f64
                } else {
                    ((3 * r + 7 * c) % 5) as f64 - 2.0
                });
            }
            row_ptr.push(cols.len());
        }
        (SparsityPattern { n, row_ptr, cols }, values)
    }

    /// On a dense pattern ILU(0) is the exact LU, scalar (n = 4: not node-blocked) and in
    /// 3 × 3 blocks (n = 12), whole or block Jacobi on a block-diagonal matrix.
    #[test]
    fn ilu0_is_exact_on_a_dense_pattern() {
        for (n, blocks) in [(4, 1), (8, 1), (12, 1), (12, 2)] {
            let (pattern, values) = dense(n, blocks);
            let x: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64).sin()).collect();
            let mut b = vec![0.0; n];
            pattern.mul(&values, &x, &mut b);
            let mut ilu = Ilu0::block_jacobi(&pattern, &values, n, blocks).unwrap();
            assert_eq!(
                matches!(ilu.kind, IluKind::Node(_)),
                3 * (n / 3) == n,
                "n {n}"
            );
            for _ in 0..2 {
                let mut z = vec![0.0; n];
                ilu.solve(&b, &mut z);
                for (a, e) in z.iter().zip(&x) {
                    // Node blocks solve with single-precision factors.
                    let tol = if 3 * (n / 3) == n { 1e-5 } else { 1e-12 };
                    assert!((a - e).abs() < tol, "n {n} blocks {blocks}: {a} vs {e}");
                }
                ilu.refactor(&values).unwrap();
            }
        }
    }
}
