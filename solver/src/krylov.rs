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

/// z = P⁻¹ r.
pub trait Preconditioner {
    fn apply(&self, r: &[f64], z: &mut [f64]);
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Incomplete LU with no fill on the leading `n` × `n` block of a CSR matrix (sorted columns).
pub struct Ilu0 {
    n: usize,
    row_ptr: Vec<usize>,
    cols: Vec<u32>,
    lu: Vec<f64>,
    diag: Vec<usize>,
}

impl Ilu0 {
    pub fn new(pattern: &SparsityPattern, values: &[f64], n: usize) -> Result<Ilu0, LinearError> {
        let mut row_ptr = vec![0];
        let mut cols = Vec::new();
        let mut lu = Vec::new();
        for r in 0..n {
            for k in pattern.row_ptr[r]..pattern.row_ptr[r + 1] {
                if (pattern.cols[k] as usize) < n {
                    cols.push(pattern.cols[k]);
                    lu.push(values[k]);
                }
            }
            row_ptr.push(cols.len());
        }
        let mut diag = vec![0; n];
        for r in 0..n {
            let row = &cols[row_ptr[r]..row_ptr[r + 1]];
            diag[r] = row_ptr[r]
                + row
                    .binary_search(&(r as u32))
                    .map_err(|_| LinearError::Failed(format!("ILU(0): no diagonal in row {r}")))?;
        }
        // IKJ elimination restricted to the pattern.
        for i in 0..n {
            for kk in row_ptr[i]..diag[i] {
                let k = cols[kk] as usize;
                let pivot = lu[diag[k]];
                if pivot == 0.0 {
                    return Err(LinearError::Failed(format!(
                        "ILU(0): zero pivot in row {k}"
                    )));
                }
                lu[kk] /= pivot;
                let lik = lu[kk];
                // Subtract lik × row k (its upper part) where row i has the entry.
                let (mut a, a_end) = (kk + 1, row_ptr[i + 1]);
                for kj in diag[k] + 1..row_ptr[k + 1] {
                    let j = cols[kj];
                    while a < a_end && cols[a] < j {
                        a += 1;
                    }
                    if a < a_end && cols[a] == j {
                        lu[a] -= lik * lu[kj];
                    }
                }
            }
        }
        Ok(Ilu0 {
            n,
            row_ptr,
            cols,
            lu,
            diag,
        })
    }

    /// z = (LU)⁻¹ r on the block.
    pub fn solve(&self, r: &[f64], z: &mut [f64]) {
        for i in 0..self.n {
            let mut s = r[i];
            for k in self.row_ptr[i]..self.diag[i] {
                s -= self.lu[k] * z[self.cols[k] as usize];
            }
            z[i] = s;
        }
        for i in (0..self.n).rev() {
            let mut s = z[i];
            for k in self.diag[i] + 1..self.row_ptr[i + 1] {
                s -= self.lu[k] * z[self.cols[k] as usize];
            }
            z[i] = s / self.lu[self.diag[i]];
        }
    }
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
        let mut ru = r[..nv].to_vec();
        for (row, x) in ru.iter_mut().enumerate() {
            for k in self.pattern.row_ptr[row]..self.pattern.row_ptr[row + 1] {
                let c = self.pattern.cols[k] as usize;
                if c >= nv {
                    *x -= self.values[k] * z_p[c - nv];
                }
            }
        }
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

impl<P: Preconditioner> LinearSolver for Fgmres<P> {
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
        self.iterations = 0;
        loop {
            pattern.mul(values, &x, &mut r);
            for i in 0..n {
                r[i] = b[i] - r[i];
            }
            let beta = dot(&r, &r).sqrt();
            if beta <= self.tol * b_norm {
                return Ok(x);
            }
            let mut v: Vec<Vec<f64>> = vec![r.iter().map(|x| x / beta).collect()];
            let mut z: Vec<Vec<f64>> = Vec::new();
            let mut h = vec![vec![0.0; m]; m + 1];
            let (mut cs, mut sn) = (vec![0.0; m], vec![0.0; m]);
            let mut g = vec![0.0; m + 1];
            g[0] = beta;
            let mut k_used = 0;
            for k in 0..m {
                let mut zk = vec![0.0; n];
                self.preconditioner.apply(&v[k], &mut zk);
                let mut w = vec![0.0; n];
                pattern.mul(values, &zk, &mut w);
                z.push(zk);
                for j in 0..=k {
                    h[j][k] = dot(&w, &v[j]);
                    for i in 0..n {
                        w[i] -= h[j][k] * v[j][i];
                    }
                }
                h[k + 1][k] = dot(&w, &w).sqrt();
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
                if h[k + 1][k] != 0.0 {
                    v.push(w.iter().map(|x| x / h[k + 1][k]).collect());
                }
                if g[k + 1].abs() <= self.tol * b_norm || self.iterations >= self.max_iterations {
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
                for i in 0..n {
                    x[i] += yj * z[j][i];
                }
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
