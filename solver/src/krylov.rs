//! Krylov solution of the saddle-point system [A Bᵀ; B 0] with a block preconditioner:
//! right-preconditioned flexible GMRES(m), and the block upper-triangular preconditioner
//!
//!   P = [Ã  Bᵀ; 0  S̃],   P⁻¹ r:  z_p = S̃⁻¹ r_p,  z_u = Ã⁻¹ (r_u − Bᵀ z_p),
//!
//! with Ã = ILU(0) of the velocity block and, for the Schur complement S = −B A⁻¹ Bᵀ of the
//! Stokes-dominated operator, S̃⁻¹ = −μ M_p⁻¹ (M_p the lumped P1 pressure mass), or for small
//! time steps the Cahouet–Chabard combination −(μ M_p⁻¹ + ρ c_m L_p⁻¹) ([`Schur`]).

use crate::linear::{LinearError, LinearSolver, LuFactor};
use fem::sparsity::SparsityPattern;
use rayon::prelude::*;

/// z = P⁻¹ r.
pub trait Preconditioner {
    fn apply(&self, r: &[f64], z: &mut [f64]);
}

/// Vector length of one parallel task in the reductions and vector updates: the chunks are
/// fixed, and their partial sums added in chunk order, so every reduction gives the same bits
/// on every run whatever the number of threads.
const CHUNK: usize = 4096;

/// Deterministic parallel dot product (fixed chunks, partial sums added in order).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>())
        .collect();
    partial.iter().sum()
}

/// Incomplete LU with no fill on the leading `n` × `n` block of a CSR matrix (sorted columns),
/// optionally of its block-diagonal part only (block Jacobi: the unknowns split into a fixed
/// number of contiguous ranges, each factored and solved on its own, in parallel).
pub struct Ilu0 {
    n: usize,
    /// Row ranges factored independently (one: the plain ILU(0)).
    blocks: Vec<std::ops::Range<usize>>,
    row_ptr: Vec<usize>,
    cols: Vec<u32>,
    lu: Vec<f64>,
    diag: Vec<usize>,
    /// Position in the pattern's value array of each entry of `lu`: refactoring copies, then
    /// eliminates.
    source: Vec<usize>,
}

impl Ilu0 {
    /// ILU(0) of the whole leading block (sequential).
    pub fn new(pattern: &SparsityPattern, values: &[f64], n: usize) -> Result<Ilu0, LinearError> {
        Ilu0::block_jacobi(pattern, values, n, 1)
    }

    /// ILU(0) of the block-diagonal part of the leading block with `blocks` contiguous row
    /// ranges of nearly equal size, split at multiples of 3 (whole velocity nodes). Factors and
    /// solves the blocks in parallel; the result does not depend on the number of threads.
    pub fn block_jacobi(
        pattern: &SparsityPattern,
        values: &[f64],
        n: usize,
        blocks: usize,
    ) -> Result<Ilu0, LinearError> {
        let blocks = blocks.max(1);
        let bounds: Vec<usize> = (0..=blocks).map(|b| (n * b / blocks) / 3 * 3).collect();
        let mut ranges: Vec<std::ops::Range<usize>> =
            bounds.windows(2).map(|w| w[0]..w[1]).collect();
        ranges.last_mut().expect("a block").end = n;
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
                    .map_err(|_| LinearError::Failed(format!("ILU(0): no diagonal in row {r}")))?;
        }
        let mut ilu = Ilu0 {
            n,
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
    pub fn refactor(&mut self, values: &[f64]) -> Result<(), LinearError> {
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

    /// The number of unknowns of the factored block.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// z = (LU)⁻¹ r on the block.
    pub fn solve(&self, r: &[f64], z: &mut [f64]) {
        let mut parts = Vec::with_capacity(self.blocks.len());
        let mut rest = &mut z[..self.n];
        for range in &self.blocks {
            let (head, tail) = rest.split_at_mut(range.len());
            parts.push(head);
            rest = tail;
        }
        parts
            .into_par_iter()
            .zip(self.blocks.par_iter())
            .for_each(|(z, range)| self.solve_block(range.clone(), r, z));
    }

    /// Forward and back substitution on one block; `z` holds the block's rows only.
    fn solve_block(&self, range: std::ops::Range<usize>, r: &[f64], z: &mut [f64]) {
        let o = range.start;
        let (lu, cols) = (&self.lu, &self.cols);
        for i in range.clone() {
            let mut s = r[i];
            for k in self.row_ptr[i]..self.diag[i] {
                s -= lu[k] * z[cols[k] as usize - o];
            }
            z[i - o] = s;
        }
        for i in range.rev() {
            let mut s = z[i - o];
            for k in self.diag[i] + 1..self.row_ptr[i + 1] {
                s -= lu[k] * z[cols[k] as usize - o];
            }
            z[i - o] = s / lu[self.diag[i]];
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
/// (offset by `row_ptr[range.start]`): the positions of row i's entries are marked in a dense
/// array, so each update of row i by row k is one look-up.
fn factor_block(
    range: std::ops::Range<usize>,
    row_ptr: &[usize],
    cols: &[u32],
    diag: &[usize],
    lu: &mut [f64],
) -> Result<(), LinearError> {
    let base = row_ptr[range.start];
    const NONE: usize = usize::MAX;
    let mut marker = vec![NONE; range.len()];
    let o = range.start;
    for i in range {
        let (s, e) = (row_ptr[i], row_ptr[i + 1]);
        for a in s..e {
            marker[cols[a] as usize - o] = a - base;
        }
        for kk in s..diag[i] {
            let k = cols[kk] as usize;
            let pivot = lu[diag[k] - base];
            if pivot == 0.0 {
                return Err(LinearError::Failed(format!(
                    "ILU(0): zero pivot in row {k}"
                )));
            }
            let lik = lu[kk - base] / pivot;
            lu[kk - base] = lik;
            for kj in diag[k] + 1..row_ptr[k + 1] {
                let m = marker[cols[kj] as usize - o];
                if m != NONE {
                    lu[m] -= lik * lu[kj - base];
                }
            }
        }
        for a in s..e {
            marker[cols[a] as usize - o] = NONE;
        }
    }
    Ok(())
}

/// The approximate inverse of the Schur complement S = −B A⁻¹ Bᵀ.
pub enum Schur {
    /// S̃⁻¹ r = d ∘ r: with d = −μ/(M_p)_ii, the steady (Stokes) approximation.
    Diagonal(Vec<f64>),
    /// Cahouet–Chabard, for A dominated by ρ c_m M at small time steps as well as by μ K:
    /// S̃⁻¹ r = −(μ M_p⁻¹ r + ρ c_m L_p⁻¹ r), M_p the lumped pressure mass (given here as
    /// μ/(M_p)_ii), L_p the P1 pressure Laplacian with p = 0 on the traction openings, factored.
    CahouetChabard {
        mass: Vec<f64>,
        laplacian: Box<LuFactor>,
        rho_cm: f64,
    },
}

impl Schur {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Schur::Diagonal(d) => {
                for ((z, r), d) in z.iter_mut().zip(r).zip(d) {
                    *z = d * r;
                }
            }
            Schur::CahouetChabard {
                mass,
                laplacian,
                rho_cm,
            } => {
                let l = laplacian.solve(r);
                for i in 0..r.len() {
                    z[i] = -(mass[i] * r[i] + rho_cm * l[i]);
                }
            }
        }
    }
}

/// The block upper-triangular preconditioner above.
pub struct BlockTriangular<'a> {
    pub pattern: &'a SparsityPattern,
    pub values: &'a [f64],
    pub n_velocity: usize,
    pub velocity: Ilu0,
    pub schur: Schur,
}

impl Preconditioner for BlockTriangular<'_> {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let nv = self.n_velocity;
        let (zu, zp) = z.split_at_mut(nv);
        self.schur.apply(&r[nv..], zp);
        let z_p = &*zp;
        // r_u − Bᵀ z_p: the pressure columns (≥ nv) end each sorted row.
        let (row_ptr, cols, values) = (&self.pattern.row_ptr, &self.pattern.cols, self.values);
        let mut ru = vec![0.0; nv];
        ru.par_iter_mut()
            .with_min_len(CHUNK)
            .enumerate()
            .for_each(|(row, x)| {
                let mut s = r[row];
                let mut k = row_ptr[row + 1];
                while k > row_ptr[row] && cols[k - 1] as usize >= nv {
                    k -= 1;
                    s -= values[k] * z_p[cols[k] as usize - nv];
                }
                *x = s;
            });
        self.velocity.solve(&ru, zu);
    }
}

/// Right-preconditioned flexible GMRES(m) to a relative residual `tol`.
pub struct Fgmres<P> {
    pub preconditioner: P,
    pub restart: usize,
    pub tol: f64,
    pub max_iterations: usize,
    /// Iterations of the last solve.
    pub iterations: usize,
}

/// x ← x + a y, in parallel over fixed chunks.
fn axpy(a: f64, y: &[f64], x: &mut [f64]) {
    x.par_chunks_mut(CHUNK)
        .zip(y.par_chunks(CHUNK))
        .for_each(|(x, y)| x.iter_mut().zip(y).for_each(|(x, y)| *x += a * y));
}

/// One classical Gram–Schmidt pass of w against the basis `v`: h_j = (w, v_j) for all j in one
/// sweep over the vectors (partial sums per fixed chunk, added in chunk order), then
/// w ← w − Σ h_j v_j; adds the coefficients to `h`.
fn gram_schmidt_pass(v: &[Vec<f64>], w: &mut [f64], h: &mut [f64]) {
    let k = v.len();
    let n = w.len();
    let n_chunks = n.div_ceil(CHUNK);
    let partial: Vec<f64> = (0..n_chunks)
        .into_par_iter()
        .flat_map_iter(|c| {
            let range = c * CHUNK..((c + 1) * CHUNK).min(n);
            let wc = &w[range.clone()];
            v.iter()
                .map(move |vj| wc.iter().zip(&vj[range.clone()]).map(|(a, b)| a * b).sum::<f64>())
        })
        .collect();
    let mut coef = vec![0.0; k];
    for c in 0..n_chunks {
        for j in 0..k {
            coef[j] += partial[c * k + j];
        }
    }
    w.par_chunks_mut(CHUNK).enumerate().for_each(|(c, wc)| {
        let o = c * CHUNK;
        for (j, vj) in v.iter().enumerate() {
            let vj = &vj[o..o + wc.len()];
            for (x, y) in wc.iter_mut().zip(vj) {
                *x -= coef[j] * y;
            }
        }
    });
    for (h, c) in h.iter_mut().zip(&coef) {
        *h += c;
    }
}

impl<P: Preconditioner> LinearSolver for Fgmres<P> {
    /// Orthogonalisation by classical Gram–Schmidt with one reorthogonalisation (CGS2: as
    /// stable as modified Gram–Schmidt, two parallel sweeps instead of 2k sequential ones).
    fn solve(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        b: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        let n = b.len();
        let m = self.restart;
        let mut x = vec![0.0; n];
        let b_norm = dot(b, b).sqrt();
        if b_norm == 0.0 {
            return Ok(x);
        }
        let mut r = vec![0.0; n];
        let mut v: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
        let mut z: Vec<Vec<f64>> = Vec::with_capacity(m);
        let mut spare: Vec<Vec<f64>> = Vec::new();
        let mut h = vec![vec![0.0; m]; m + 1];
        let (mut cs, mut sn) = (vec![0.0; m], vec![0.0; m]);
        let mut g = vec![0.0; m + 1];
        let mut hk = vec![0.0; m + 1];
        self.iterations = 0;
        loop {
            pattern.mul(values, &x, &mut r);
            r.par_iter_mut()
                .zip(b.par_iter())
                .with_min_len(CHUNK)
                .for_each(|(r, b)| *r = b - *r);
            let beta = dot(&r, &r).sqrt();
            if beta <= self.tol * b_norm {
                return Ok(x);
            }
            spare.append(&mut v);
            spare.append(&mut z);
            let take = |spare: &mut Vec<Vec<f64>>| spare.pop().unwrap_or_else(|| vec![0.0; n]);
            let mut v0 = take(&mut spare);
            v0.par_iter_mut()
                .zip(r.par_iter())
                .with_min_len(CHUNK)
                .for_each(|(v, r)| *v = r / beta);
            v.push(v0);
            g.iter_mut().for_each(|g| *g = 0.0);
            g[0] = beta;
            let mut k_used = 0;
            for k in 0..m {
                let mut zk = take(&mut spare);
                self.preconditioner.apply(&v[k], &mut zk);
                let mut w = take(&mut spare);
                pattern.mul(values, &zk, &mut w);
                z.push(zk);
                hk[..=k + 1].iter_mut().for_each(|h| *h = 0.0);
                gram_schmidt_pass(&v, &mut w, &mut hk[..=k]);
                gram_schmidt_pass(&v, &mut w, &mut hk[..=k]);
                hk[k + 1] = dot(&w, &w).sqrt();
                for j in 0..=k + 1 {
                    h[j][k] = hk[j];
                }
                for j in 0..k {
                    let t = cs[j] * h[j][k] + sn[j] * h[j + 1][k];
                    h[j + 1][k] = -sn[j] * h[j][k] + cs[j] * h[j + 1][k];
                    h[j][k] = t;
                }
                let d = (h[k][k].powi(2) + h[k + 1][k].powi(2)).sqrt();
                cs[k] = h[k][k] / d;
                sn[k] = h[k + 1][k] / d;
                h[k][k] = d;
                g[k + 1] = -sn[k] * g[k];
                g[k] *= cs[k];
                k_used = k + 1;
                self.iterations += 1;
                if hk[k + 1] != 0.0 {
                    let s = 1.0 / hk[k + 1];
                    w.par_iter_mut().with_min_len(CHUNK).for_each(|x| *x *= s);
                    v.push(w);
                } else {
                    spare.push(w);
                }
                if g[k + 1].abs() <= self.tol * b_norm
                    || self.iterations >= self.max_iterations
                    || hk[k + 1] == 0.0
                {
                    break;
                }
            }
            // Back substitution for the Krylov coefficients, then x += Z y.
            let mut y = vec![0.0; k_used];
            for i in (0..k_used).rev() {
                let s: f64 = (i + 1..k_used).map(|j| h[i][j] * y[j]).sum();
                y[i] = (g[i] - s) / h[i][i];
            }
            for (j, yj) in y.iter().enumerate() {
                axpy(*yj, &z[j], &mut x);
            }
            if self.iterations >= self.max_iterations {
                pattern.mul(values, &x, &mut r);
                let res = b
                    .iter()
                    .zip(&r)
                    .map(|(b, r)| (b - r).powi(2))
                    .sum::<f64>()
                    .sqrt()
                    / b_norm;
                if res <= self.tol {
                    return Ok(x);
                }
                return Err(LinearError::Failed(format!(
                    "FGMRES: relative residual {res:.3e} after {} iterations",
                    self.iterations
                )));
            }
        }
    }
}
