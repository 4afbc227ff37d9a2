//! The block upper-triangular preconditioner of the saddle-point system [A G; B C]:
//!
//!   P = [Ã  G; 0  S̃],   P⁻¹ r:  z_p = S̃⁻¹ r_p,  z_u = Ã⁻¹ (r_u − G z_p),
//!
//! with Ã = ILU(0) of the velocity block and S̃ an approximation of the Schur complement
//! S = C − B A⁻¹ G ([`Schur`]): SIMPLE's C − B D⁻¹ G in the time loop, S̃⁻¹ = −μ M_p⁻¹ for a steady
//! (Stokes-dominated) operator, or the Cahouet–Chabard combination.

use crate::fgmres::Preconditioner;
use crate::ilu::Ilu0;
use crate::linear::LinearError;
use crate::lu::LuFactor;
use crate::vector::CHUNK;
use fem::sparsity::{SparsityPattern, SubMatrix};
use rayon::prelude::*;

/// SIMPLE's approximation of the Schur complement (Patankar; PETSc's `selfp`),
/// S̃ = C − B D⁻¹ G on the pressure block of [A G; B C], D the diagonal of the velocity block A,
/// assembled and factored. Why: it is built from the matrix itself, so its boundary conditions
/// are the openings' (an imposed or held velocity drops out with its row of G, a traction
/// opening's velocity stays in), and at the fluid's time steps, where ρ c_m M dominates A, it is
/// the pressure-correction Laplacian B (ρ c_m M)⁻¹ G. The Cahouet–Chabard operator's continuous
/// Laplacian left FGMRES at 68–72 iterations a solve with the velocity block exact, SIMPLE at
/// 9–20 (docs/solver.md).
pub struct SimpleSchur {
    n_velocity: usize,
    pattern: SparsityPattern,
    /// A row held at its diagonal where S̃ is singular ([`constant_null_space`]).
    pinned: Option<usize>,
    lu: LuFactor,
}

impl SimpleSchur {
    /// For the matrix (`pattern`, `values`) whose first `n_velocity` unknowns are velocity.
    pub fn new(
        pattern: &SparsityPattern,
        values: &[f64],
        n_velocity: usize,
    ) -> Result<SimpleSchur, LinearError> {
        let nv = n_velocity;
        let np = pattern.n - nv;
        let row_cols: Vec<Vec<u32>> = (0..np)
            .into_par_iter()
            .map(|i| {
                let mut cols = Vec::new();
                for k in pattern.row_ptr[nv + i]..pattern.row_ptr[nv + i + 1] {
                    let c = pattern.cols[k] as usize;
                    if c >= nv {
                        cols.push((c - nv) as u32);
                    } else {
                        let g = pressure_columns(pattern, c, nv);
                        cols.extend(pattern.cols[g].iter().map(|&j| j - nv as u32));
                    }
                }
                cols.sort_unstable();
                cols.dedup();
                cols
            })
            .collect();
        let mut row_ptr = Vec::with_capacity(np + 1);
        row_ptr.push(0);
        for r in &row_cols {
            row_ptr.push(row_ptr.last().expect("one") + r.len());
        }
        let schur_pattern = SparsityPattern {
            n: np,
            row_ptr,
            cols: row_cols.concat(),
        };
        let mut schur = simple_values(pattern, values, nv, &schur_pattern);
        let pinned = constant_null_space(&schur_pattern, &schur).then_some(0);
        pin(&schur_pattern, &mut schur, pinned);
        let lu = LuFactor::new(&schur_pattern, &schur)?;
        Ok(SimpleSchur {
            n_velocity,
            pattern: schur_pattern,
            pinned,
            lu,
        })
    }

    /// S̃ of new `values` on the same pattern, refactored on the kept ordering.
    pub fn refresh(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
    ) -> Result<(), LinearError> {
        let mut schur = simple_values(pattern, values, self.n_velocity, &self.pattern);
        pin(&self.pattern, &mut schur, self.pinned);
        self.lu.refactor(&schur)
    }
}

/// Whether S̃ 1 = 0: with every boundary velocity imposed or held, G 1 (the gradient of a
/// constant pressure) vanishes on every free row, and S̃ is singular by the constants. The flow
/// then leaves the pressure's level to something else (the wall's compliance: the split's
/// volume mode, eq. 28), and one row of S̃ held at its diagonal makes it invertible.
fn constant_null_space(pattern: &SparsityPattern, values: &[f64]) -> bool {
    let (mut sum, mut size) = (0.0f64, 0.0f64);
    for i in 0..pattern.n {
        let row = &values[pattern.row_ptr[i]..pattern.row_ptr[i + 1]];
        sum = sum.max(row.iter().sum::<f64>().abs());
        size = size.max(row.iter().map(|v| v.abs()).sum());
    }
    sum <= 1e-10 * size
}

/// Row `pinned` of S̃ reduced to its diagonal.
fn pin(pattern: &SparsityPattern, values: &mut [f64], pinned: Option<usize>) {
    if let Some(k) = pinned {
        for at in pattern.row_ptr[k]..pattern.row_ptr[k + 1] {
            if pattern.cols[at] as usize != k {
                values[at] = 0.0;
            }
        }
    }
}

/// The positions of row `row`'s pressure columns (those from `nv` on; columns are sorted).
fn pressure_columns(pattern: &SparsityPattern, row: usize, nv: usize) -> std::ops::Range<usize> {
    let (a, b) = (pattern.row_ptr[row], pattern.row_ptr[row + 1]);
    a + pattern.cols[a..b].partition_point(|&c| (c as usize) < nv)..b
}

/// The values of C − B D⁻¹ G on `schur`'s pattern.
fn simple_values(
    pattern: &SparsityPattern,
    values: &[f64],
    nv: usize,
    schur: &SparsityPattern,
) -> Vec<f64> {
    // D, once per velocity row (each appears in several pressure rows of B).
    let diagonal: Vec<f64> = (0..nv)
        .into_par_iter()
        .map(|c| pattern.position(c, c).map_or(0.0, |t| values[t]))
        .collect();
    let mut out = vec![0.0; schur.nnz()];
    let mut rows = Vec::with_capacity(schur.n);
    let mut rest = &mut out[..];
    for i in 0..schur.n {
        let (head, tail) = rest.split_at_mut(schur.row_ptr[i + 1] - schur.row_ptr[i]);
        rows.push(head);
        rest = tail;
    }
    rows.into_par_iter().enumerate().for_each(|(i, row)| {
        let cols = &schur.cols[schur.row_ptr[i]..schur.row_ptr[i + 1]];
        let mut add = |j: u32, v: f64| {
            let at = cols.binary_search(&j).expect("in the pattern");
            row[at] += v;
        };
        for k in pattern.row_ptr[nv + i]..pattern.row_ptr[nv + i + 1] {
            let c = pattern.cols[k] as usize;
            if c >= nv {
                add((c - nv) as u32, values[k]);
            } else {
                let d = diagonal[c];
                if d == 0.0 {
                    continue;
                }
                let w = values[k] / d;
                for g in pressure_columns(pattern, c, nv) {
                    add(pattern.cols[g] - nv as u32, -w * values[g]);
                }
            }
        }
    });
    out
}

/// The approximate inverse of the Schur complement S = −B A⁻¹ Bᵀ.
pub enum Schur {
    /// SIMPLE's S̃ = C − B D⁻¹ G, factored ([`SimpleSchur`]).
    Simple(Box<SimpleSchur>),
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
    /// SIMPLE's approximation for the matrix (`pattern`, `values`) whose first `n_velocity`
    /// unknowns are velocity.
    pub fn simple(
        pattern: &SparsityPattern,
        values: &[f64],
        n_velocity: usize,
    ) -> Result<Schur, LinearError> {
        Ok(Schur::Simple(Box::new(SimpleSchur::new(
            pattern, values, n_velocity,
        )?)))
    }

    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Schur::Simple(s) => s.lu.solve_into(r, z),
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

/// The block upper-triangular preconditioner above. It owns what it applies (the velocity
/// factorisation, the Schur approximation and a compact copy of Bᵀ), so one preconditioner can
/// be kept over several Picard iterations or time steps, or refreshed for new values.
pub struct BlockTriangular {
    pub n_velocity: usize,
    pub velocity: Ilu0,
    pub schur: Schur,
    /// Bᵀ (the velocity rows' pressure columns), columns relative to the pressure block: read
    /// on its own it costs a quarter of a pass over the velocity rows.
    bt: SubMatrix,
}

impl BlockTriangular {
    /// For the matrix (`pattern`, `values`) whose first `n_velocity` unknowns are the velocity
    /// block, with its factorisation `velocity` and Schur approximation `schur`.
    pub fn new(
        pattern: &SparsityPattern,
        values: &[f64],
        n_velocity: usize,
        velocity: Ilu0,
        schur: Schur,
    ) -> BlockTriangular {
        let rows: Vec<usize> = (0..n_velocity).collect();
        let cols: Vec<usize> = (n_velocity..pattern.n).collect();
        BlockTriangular {
            n_velocity,
            velocity,
            schur,
            bt: SubMatrix::new(pattern, values, &rows, &cols),
        }
    }

    /// New `values` on the same pattern (the next Picard iteration or step): refactor the
    /// velocity block, copy Bᵀ and renew SIMPLE's Schur approximation (the others are kept).
    pub fn refresh(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
    ) -> Result<(), LinearError> {
        self.velocity.refactor(values)?;
        self.bt.refresh(values);
        if let Schur::Simple(s) = &mut self.schur {
            s.refresh(pattern, values)?;
        }
        Ok(())
    }
}

impl Preconditioner for BlockTriangular {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let nv = self.n_velocity;
        let (zu, zp) = z.split_at_mut(nv);
        self.schur.apply(&r[nv..], zp);
        let z_p = &*zp;
        // r_u − Bᵀ z_p.
        let mut ru = self.bt.mul(z_p);
        ru.par_iter_mut()
            .with_min_len(CHUNK)
            .zip(&r[..nv])
            .for_each(|(x, r)| *x = r - *x);
        self.velocity.solve(&ru, zu);
    }
}
