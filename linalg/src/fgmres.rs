//! Right-preconditioned flexible GMRES(m), the Krylov method of every iterative strategy.

use crate::linear::{LinearError, LinearSolver, Operator};
use crate::vector::{axpy, dot, CHUNK};
use fem::sparsity::SparsityPattern;
use rayon::prelude::*;

/// z = P⁻¹ r.
pub trait Preconditioner {
    fn apply(&self, r: &[f64], z: &mut [f64]);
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
            v.iter().map(move |vj| {
                wc.iter()
                    .zip(&vj[range.clone()])
                    .map(|(a, b)| a * b)
                    .sum::<f64>()
            })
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
    /// The preconditioner is the one built; `pattern` and `values` only define the default
    /// operators.
    fn solve_with(
        &mut self,
        _pattern: &SparsityPattern,
        _values: &[f64],
        operator: &Operator,
        b: &[f64],
    ) -> Result<Vec<f64>, LinearError> {
        self.solve_operator(operator, b)
    }

    fn iterations(&self) -> usize {
        self.iterations
    }

    fn set_tolerance(&mut self, tolerance: f64) {
        self.tol = tolerance;
    }
}

impl<P: Preconditioner> Fgmres<P> {
    /// Solves A x = b for the operator `apply` (y = A x). Orthogonalisation by classical
    /// Gram–Schmidt with one reorthogonalisation (CGS2: as stable as modified Gram–Schmidt, two
    /// parallel sweeps instead of 2k sequential ones).
    pub fn solve_operator(&mut self, apply: &Operator, b: &[f64]) -> Result<Vec<f64>, LinearError> {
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
            apply(&x, &mut r);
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
                apply(&zk, &mut w);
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
                apply(&x, &mut r);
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
                return Err(LinearError::NotConverged {
                    residual: res,
                    iterations: self.iterations,
                });
            }
        }
    }
}
