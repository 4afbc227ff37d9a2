//! The reference the tube-wave validation is measured against.
//!
//! A pressure step at the inlet of a fluid-filled thick-walled elastic tube does not travel as
//! one wave at the long-wave (Moens–Korteweg or Lamé) speed: its front holds short waves, which
//! the fluid's and the wall's radial inertia slow down, so the time at which the wall reaches
//! half its peak at a station near the inlet lags far behind z/c₀. This module computes that
//! front from the linear equations of the same tube with none of the solver's machinery, so the
//! finite-element wave can be compared with the exact behaviour of its own problem:
//!
//! - the wall: axisymmetric linear elastodynamics in displacement, ρ_s ü = ∇·σ(u), full axial
//!   and radial inertia, bilinear (Q1) elements on an (x, r) grid, both end rings clamped, the
//!   outer surface free, loaded by the fluid pressure on the lumen;
//! - the fluid: inviscid and incompressible, linearised about rest, so ρ ∂v/∂t = −∇p with
//!   ∇²p = 0, p = P(t) at x = 0, p = 0 at x = L, and ∂p/∂r = −ρ ü_r on the lumen r = a. Its
//!   pressure on the lumen is exact as a sine series:
//!
//!   p(a, x) = P(t)(1 − x/L) − ρ Σₙ (2/L) [I₀(kₙa) / (kₙ I₁(kₙa))] sin(kₙx) ∫₀ᴸ ü_r sin(kₙx') dx',
//!   kₙ = nπ/L,
//!
//!   which puts the fluid's added mass on the lumen's radial unknowns as a dense matrix;
//! - Newmark's average-acceleration rule (β = 1/4, γ = 1/2), which neither damps nor adds
//!   energy.
//!
//! Viscosity is left out: its Stokes layer (√(2ν/ω) ≈ 50 µm at the front's frequencies) changes
//! the flow rate by well under 1%.

use crate::wave_speed::{self, Axial};
use nalgebra::{DMatrix, DVector};

/// The tube: lumen radius a, wall thickness h, length L, the wall's Young's modulus E,
/// Poisson's ratio ν and density ρ_s, the fluid's density ρ.
#[derive(Debug, Clone, Copy)]
pub struct Tube {
    pub radius: f64,
    pub thickness: f64,
    pub length: f64,
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
    pub wall_density: f64,
    pub fluid_density: f64,
}

impl Tube {
    /// The long-wave speed with the wall axially unloaded (σ_z = 0):
    /// c₀ = √(a / (2ρ ∂a/∂p)), ∂a/∂p = a ((1 − ν)a² + (1 + ν)b²) / (E (b² − a²)) (Lamé), which
    /// is [`wave_speed::thick_wall`] with [`Axial::Unloaded`].
    pub fn long_wave_speed(&self) -> f64 {
        wave_speed::thick_wall(
            2.0 * self.radius,
            self.thickness,
            self.youngs_modulus,
            self.poisson_ratio,
            self.fluid_density,
            Axial::Unloaded,
        )
    }
}

/// Grid and step: element length along the tube, elements through the wall, time step.
#[derive(Debug, Clone, Copy)]
pub struct Resolution {
    pub axial: f64,
    pub layers: usize,
    pub dt: f64,
}

impl Resolution {
    /// 0.5 mm elements, four through the wall, 10 µs: the front's half-peak speed over 1–4 cm
    /// of the paper's tube is within 0.3% of that at 0.25 mm, eight layers (docs/fsi.md).
    pub const DEFAULT: Resolution = Resolution {
        axial: 5e-4,
        layers: 4,
        dt: 1e-5,
    };
}

/// The response: sample times, the outer wall's radial displacement at each station, and the
/// lumen's volume change 2πa ∫ u_r(a, x) dx.
#[derive(Debug, Clone)]
pub struct Response {
    pub time: Vec<f64>,
    pub outer: Vec<Vec<f64>>,
    pub volume_change: Vec<f64>,
}

/// The response of the tube at rest to the inlet pressure `pressure(t)` \[Pa\], sampled every
/// `every` steps up to `t_end`, the outer wall's radial displacement read at axial `stations`
/// (linear between grid nodes).
pub fn response(
    tube: &Tube,
    pressure: &dyn Fn(f64) -> f64,
    stations: &[f64],
    t_end: f64,
    every: usize,
    res: Resolution,
) -> Result<Response, String> {
    let grid = Grid::new(tube, res)?;
    if let Some(z) = stations
        .iter()
        .find(|&&z| !(0.0..=tube.length).contains(&z))
    {
        return Err(format!(
            "station {z} m lies outside the tube (0 to {} m)",
            tube.length
        ));
    }
    let (mass, stiffness) = grid.wall_matrices(tube);
    let added = grid.added_mass(tube);
    let load = grid.unit_load(tube);
    let (beta, gamma, dt) = (0.25, 0.5, res.dt);
    let a = 1.0 / (beta * dt * dt);
    let step = Split::factor(&grid, &mass, a, Some(&stiffness), &added)?;
    let mut u = DVector::zeros(grid.n_free);
    let mut v = DVector::zeros(grid.n_free);
    let mut acc = Split::factor(&grid, &mass, 1.0, None, &added)?.solve(&(&load * pressure(0.0)));
    // (M + M_a) w, M sparse, M_a dense on the lumen's radial unknowns.
    let total_mass = |w: &DVector<f64>| -> DVector<f64> {
        let mut out = mass.mul(w);
        let nf = grid.n_free - grid.n_interior;
        let wf = w.rows(grid.n_interior, nf);
        let mut of = out.rows_mut(grid.n_interior, nf);
        of += &added * wf;
        out
    };
    let mut out = Response {
        time: Vec::new(),
        outer: vec![Vec::new(); stations.len()],
        volume_change: Vec::new(),
    };
    let steps = (t_end / dt).round() as usize;
    for k in 0..=steps {
        if k % every.max(1) == 0 || k == steps {
            out.time.push(k as f64 * dt);
            for (s, &z) in out.outer.iter_mut().zip(stations) {
                s.push(grid.outer_radial(&u, z));
            }
            out.volume_change.push(grid.volume_change(tube, &u));
        }
        if k == steps {
            break;
        }
        let predicted = &u + &v * dt + &acc * (dt * dt * (0.5 - beta));
        let rhs = &load * pressure((k + 1) as f64 * dt) + total_mass(&predicted) * a;
        let next = step.solve(&rhs);
        let next_acc = (&next - &predicted) * a;
        v += (&acc * (1.0 - gamma) + &next_acc * gamma) * dt;
        acc = next_acc;
        u = next;
    }
    Ok(out)
}

/// When u(t) first reaches half of its peak over the samples (linear between samples); `None`
/// if it never moves.
pub fn half_peak_arrival(times: &[f64], u: &[f64]) -> Option<f64> {
    let peak = u.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if peak <= 0.0 || !peak.is_finite() {
        return None;
    }
    let half = 0.5 * peak;
    if u[0] >= half {
        return Some(times[0]);
    }
    (1..u.len()).find(|&k| u[k] >= half).map(|k| {
        let f = (half - u[k - 1]) / (u[k] - u[k - 1]);
        times[k - 1] + f * (times[k] - times[k - 1])
    })
}

/// The least-squares speed dz/dt through (arrival time, z) pairs: c = cov(t, z) / var(t).
pub fn fitted_speed(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let tm = points.iter().map(|p| p.0).sum::<f64>() / n;
    let zm = points.iter().map(|p| p.1).sum::<f64>() / n;
    let cov: f64 = points.iter().map(|p| (p.0 - tm) * (p.1 - zm)).sum();
    let var: f64 = points.iter().map(|p| (p.0 - tm).powi(2)).sum();
    (var > 0.0).then(|| cov / var)
}

/// I₀(z) / I₁(z) for z > 0, from Abramowitz & Stegun 9.8.1–9.8.4 (relative error below 1e-7),
/// the large-argument forms scaled by e⁻ᶻ√z so that the ratio does not overflow.
pub fn bessel_i0_over_i1(z: f64) -> f64 {
    if z <= 3.75 {
        let t = (z / 3.75).powi(2);
        let i0 = 1.0
            + t * (3.5156229
                + t * (3.0899424
                    + t * (1.2067492 + t * (0.2659732 + t * (0.0360768 + t * 0.0045813)))));
        let i1_over_z = 0.5
            + t * (0.87890594
                + t * (0.51498869
                    + t * (0.15084934 + t * (0.02658733 + t * (0.00301532 + t * 0.00032411)))));
        i0 / (z * i1_over_z)
    } else {
        let u = 3.75 / z;
        let poly = |c: [f64; 9]| c.iter().rev().fold(0.0, |acc, &ck| acc * u + ck);
        poly([
            0.39894228,
            0.01328592,
            0.00225319,
            -0.00157565,
            0.00916281,
            -0.02057706,
            0.02635537,
            -0.01647633,
            0.00392377,
        ]) / poly([
            0.39894228,
            -0.03988024,
            -0.00362018,
            0.00163801,
            -0.01031555,
            0.02282967,
            -0.02895312,
            0.01787654,
            -0.00420059,
        ])
    }
}

/// The wall's (x, r) grid: nodes (i, j) at x = i Δx, r = a + j h / layers, numbered x-major;
/// unknowns u_x, u_r per node, the end rings (i = 0, nx) clamped and left out. The lumen's
/// radial unknowns, which the fluid's added mass couples all to all, are numbered last, so
/// that the others keep the grid's narrow band.
struct Grid {
    nx: usize,
    layers: usize,
    dx: f64,
    dr: f64,
    radius: f64,
    /// Free-unknown index of (node, component), `usize::MAX` where clamped.
    free: Vec<usize>,
    n_free: usize,
    /// Unknowns before the lumen's radial ones.
    n_interior: usize,
}

impl Grid {
    fn new(tube: &Tube, res: Resolution) -> Result<Grid, String> {
        let nx = (tube.length / res.axial).round() as usize;
        if nx < 4 || res.layers == 0 || res.dt.is_nan() || res.dt <= 0.0 {
            return Err(format!(
                "resolution {res:?} is too coarse for a {} m tube",
                tube.length
            ));
        }
        let nodes = (nx + 1) * (res.layers + 1);
        let mut free = vec![usize::MAX; 2 * nodes];
        let mut n_free = 0;
        for i in 1..nx {
            for j in 0..=res.layers {
                for c in 0..2 {
                    if !(j == 0 && c == 1) {
                        free[2 * (i * (res.layers + 1) + j) + c] = n_free;
                        n_free += 1;
                    }
                }
            }
        }
        let n_interior = n_free;
        for i in 1..nx {
            free[2 * (i * (res.layers + 1)) + 1] = n_free;
            n_free += 1;
        }
        Ok(Grid {
            nx,
            layers: res.layers,
            dx: tube.length / nx as f64,
            dr: tube.thickness / res.layers as f64,
            radius: tube.radius,
            free,
            n_free,
            n_interior,
        })
    }

    fn node(&self, i: usize, j: usize) -> usize {
        i * (self.layers + 1) + j
    }

    /// Mass M = ∫ ρ_s N·N r dA and stiffness K = ∫ Bᵀ D B r dA (the 2π is dropped throughout),
    /// B the axisymmetric strains (ε_xx, ε_rr, ε_θθ = u_r/r, γ_xr), 3×3 Gauss points.
    fn wall_matrices(&self, tube: &Tube) -> (Sparse, Sparse) {
        let (e, nu) = (tube.youngs_modulus, tube.poisson_ratio);
        let lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let mu = e / (2.0 * (1.0 + nu));
        let d = [
            [lam + 2.0 * mu, lam, lam, 0.0],
            [lam, lam + 2.0 * mu, lam, 0.0],
            [lam, lam, lam + 2.0 * mu, 0.0],
            [0.0, 0.0, 0.0, mu],
        ];
        let gauss = [
            (-(0.6f64).sqrt(), 5.0 / 9.0),
            (0.0, 8.0 / 9.0),
            ((0.6f64).sqrt(), 5.0 / 9.0),
        ];
        let mut m = Sparse::new(self.n_free);
        let mut k = Sparse::new(self.n_free);
        for i in 0..self.nx {
            for j in 0..self.layers {
                let nodes = [
                    self.node(i, j),
                    self.node(i + 1, j),
                    self.node(i + 1, j + 1),
                    self.node(i, j + 1),
                ];
                let r0 = self.radius + j as f64 * self.dr;
                let mut ke = [[0.0; 8]; 8];
                let mut me = [[0.0; 8]; 8];
                for &(xi, wx) in &gauss {
                    for &(eta, wr) in &gauss {
                        // Corners (−,−), (+,−), (+,+), (−,+) in (ξ, η).
                        let sx = [-1.0, 1.0, 1.0, -1.0];
                        let sr = [-1.0, -1.0, 1.0, 1.0];
                        let n: [f64; 4] = std::array::from_fn(|a| {
                            0.25 * (1.0 + sx[a] * xi) * (1.0 + sr[a] * eta)
                        });
                        let dndx: [f64; 4] = std::array::from_fn(|a| {
                            0.25 * sx[a] * (1.0 + sr[a] * eta) * 2.0 / self.dx
                        });
                        let dndr: [f64; 4] = std::array::from_fn(|a| {
                            0.25 * sr[a] * (1.0 + sx[a] * xi) * 2.0 / self.dr
                        });
                        let r = r0 + 0.5 * (1.0 + eta) * self.dr;
                        let w = wx * wr * 0.25 * self.dx * self.dr * r;
                        let mut b = [[0.0; 8]; 4];
                        for a in 0..4 {
                            b[0][2 * a] = dndx[a];
                            b[1][2 * a + 1] = dndr[a];
                            b[2][2 * a + 1] = n[a] / r;
                            b[3][2 * a] = dndr[a];
                            b[3][2 * a + 1] = dndx[a];
                        }
                        for p in 0..8 {
                            let db: [f64; 4] =
                                std::array::from_fn(|s| (0..4).map(|t| d[s][t] * b[t][p]).sum());
                            for q in 0..8 {
                                ke[q][p] += w * (0..4).map(|s| b[s][q] * db[s]).sum::<f64>();
                            }
                        }
                        for a in 0..4 {
                            for c in 0..4 {
                                let mass = tube.wall_density * n[a] * n[c] * w;
                                me[2 * a][2 * c] += mass;
                                me[2 * a + 1][2 * c + 1] += mass;
                            }
                        }
                    }
                }
                let dofs: [usize; 8] = std::array::from_fn(|p| self.free[2 * nodes[p / 2] + p % 2]);
                for p in 0..8 {
                    if dofs[p] == usize::MAX {
                        continue;
                    }
                    for q in 0..8 {
                        if dofs[q] != usize::MAX {
                            k.add(dofs[p], dofs[q], ke[p][q]);
                            m.add(dofs[p], dofs[q], me[p][q]);
                        }
                    }
                }
            }
        }
        (m, k)
    }

    /// The fluid's added mass on the lumen's radial unknowns: ρ a (2/L) Σₙ Rₙ Sₙ Sₙᵀ with
    /// Rₙ = I₀(kₙa)/(kₙ I₁(kₙa)) and Sₙ(i) = ∫ ψᵢ sin(kₙx) dx = 2 sin(kₙxᵢ)(1 − cos(kₙΔx))/(kₙ²Δx)
    /// for the hat function ψᵢ of lumen node i; 8 modes per grid interval.
    fn added_mass(&self, tube: &Tube) -> DMatrix<f64> {
        let length = self.nx as f64 * self.dx;
        // Lumen node i = 1 … nx − 1 is the (i − 1)-th of the last unknowns.
        let xs: Vec<f64> = (1..self.nx).map(|i| i as f64 * self.dx).collect();
        let mut ma = DMatrix::zeros(xs.len(), xs.len());
        let modes = 8 * self.nx;
        let mut s = DVector::zeros(xs.len());
        for n in 1..=modes {
            let k = n as f64 * std::f64::consts::PI / length;
            let weight = tube.fluid_density * self.radius * 2.0 / length
                * bessel_i0_over_i1(k * self.radius)
                / k;
            let hat = 2.0 * (1.0 - (k * self.dx).cos()) / (k * k * self.dx);
            for (sp, &x) in s.iter_mut().zip(&xs) {
                *sp = hat * (k * x).sin();
            }
            ma.ger(weight, &s, &s, 1.0);
        }
        ma
    }

    /// The lumen's load per unit inlet pressure: a ∫ (1 − x/L) ψᵢ dx = a Δx (1 − xᵢ/L) on the
    /// radial unknowns (the fluid's pressure with no acceleration).
    fn unit_load(&self, tube: &Tube) -> DVector<f64> {
        let mut f = DVector::zeros(self.n_free);
        for i in 1..self.nx {
            let x = i as f64 * self.dx;
            f[self.free[2 * self.node(i, 0) + 1]] = tube.radius * self.dx * (1.0 - x / tube.length);
        }
        f
    }

    fn radial(&self, u: &DVector<f64>, i: usize, j: usize) -> f64 {
        match self.free[2 * self.node(i, j) + 1] {
            usize::MAX => 0.0,
            d => u[d],
        }
    }

    fn outer_radial(&self, u: &DVector<f64>, z: f64) -> f64 {
        let s = (z / self.dx).clamp(0.0, self.nx as f64);
        let i = (s.floor() as usize).min(self.nx - 1);
        let f = s - i as f64;
        (1.0 - f) * self.radial(u, i, self.layers) + f * self.radial(u, i + 1, self.layers)
    }

    fn volume_change(&self, tube: &Tube, u: &DVector<f64>) -> f64 {
        2.0 * std::f64::consts::PI
            * tube.radius
            * self.dx
            * (1..self.nx).map(|i| self.radial(u, i, 0)).sum::<f64>()
    }
}

/// A sparse matrix by rows, entries summed as they are added.
struct Sparse {
    rows: Vec<Vec<(usize, f64)>>,
}

impl Sparse {
    fn new(n: usize) -> Sparse {
        Sparse {
            rows: vec![Vec::new(); n],
        }
    }

    fn add(&mut self, i: usize, j: usize, v: f64) {
        match self.rows[i].iter_mut().find(|e| e.0 == j) {
            Some(e) => e.1 += v,
            None => self.rows[i].push((j, v)),
        }
    }

    fn mul(&self, w: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            self.rows.len(),
            self.rows
                .iter()
                .map(|r| r.iter().map(|&(j, v)| v * w[j]).sum::<f64>()),
        )
    }
}

/// The Cholesky factor of a symmetric positive definite band matrix: `band[i][k]` is
/// L[i][i − bw + k]. Costs n bw² to factor and n bw to solve.
struct Banded {
    bw: usize,
    band: Vec<Vec<f64>>,
}

impl Banded {
    /// Factor the rows' lower band (`rows[i]` holds (j, a_ij) with j ≤ i and i − j ≤ bw).
    fn factor(n: usize, bw: usize, entries: &[(usize, usize, f64)]) -> Result<Banded, String> {
        let mut band = vec![vec![0.0; bw + 1]; n];
        for &(i, j, v) in entries {
            band[i][bw + j - i] += v;
        }
        for i in 0..n {
            for j in i.saturating_sub(bw)..=i {
                let lo = i.saturating_sub(bw).max(j.saturating_sub(bw));
                let mut s = band[i][bw + j - i];
                for k in lo..j {
                    s -= band[i][bw + k - i] * band[j][bw + k - j];
                }
                if i == j {
                    if s <= 0.0 {
                        return Err(format!(
                            "the wall's matrix is not positive definite (row {i})"
                        ));
                    }
                    band[i][bw] = s.sqrt();
                } else {
                    band[i][bw + j - i] = s / band[j][bw];
                }
            }
        }
        Ok(Banded { bw, band })
    }

    /// Solve L Lᵀ x = b in place.
    fn solve(&self, x: &mut [f64]) {
        let (n, bw) = (x.len(), self.bw);
        for i in 0..n {
            let lo = i.saturating_sub(bw);
            let row = &self.band[i][bw + lo - i..bw];
            let s: f64 = row.iter().zip(&x[lo..i]).map(|(l, v)| l * v).sum();
            x[i] = (x[i] - s) / self.band[i][bw];
        }
        for i in (0..n).rev() {
            let hi = (i + bw + 1).min(n);
            let s: f64 = (i + 1..hi)
                .zip(&x[i + 1..hi])
                .map(|(k, v)| self.band[k][bw + i - k] * v)
                .sum();
            x[i] = (x[i] - s) / self.band[i][bw];
        }
    }
}

/// The solve with A = a M + K + a M_a (K optional), split between the banded unknowns I and
/// the lumen's radial ones F, where the added mass M_a is dense: with X = A_II⁻¹ A_IF and the
/// Schur complement S = A_FF − A_IFᵀ X, x_F = S⁻¹ (b_F − A_IFᵀ A_II⁻¹ b_I) and
/// x_I = A_II⁻¹ b_I − X x_F.
struct Split {
    n_interior: usize,
    interior: Banded,
    coupling: DMatrix<f64>,
    x: DMatrix<f64>,
    schur: nalgebra::linalg::LU<f64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl Split {
    fn factor(
        grid: &Grid,
        mass: &Sparse,
        a: f64,
        stiffness: Option<&Sparse>,
        added: &DMatrix<f64>,
    ) -> Result<Split, String> {
        let (ni, nf) = (grid.n_interior, grid.n_free - grid.n_interior);
        let mut lower = Vec::new();
        let mut coupling = DMatrix::zeros(ni, nf);
        let mut ff = added * a;
        let mut bw = 0;
        let mut put = |i: usize, j: usize, v: f64| {
            if i < ni && j < ni {
                if j <= i {
                    bw = bw.max(i - j);
                    lower.push((i, j, v));
                }
            } else if i < ni {
                coupling[(i, j - ni)] += v;
            } else if j >= ni {
                ff[(i - ni, j - ni)] += v;
            }
        };
        for (i, row) in mass.rows.iter().enumerate() {
            for &(j, v) in row {
                put(i, j, a * v);
            }
        }
        if let Some(k) = stiffness {
            for (i, row) in k.rows.iter().enumerate() {
                for &(j, v) in row {
                    put(i, j, v);
                }
            }
        }
        let interior = Banded::factor(ni, bw, &lower)?;
        let mut x = coupling.clone();
        for mut col in x.column_iter_mut() {
            interior.solve(col.as_mut_slice());
        }
        let schur = (ff - coupling.transpose() * &x).lu();
        Ok(Split {
            n_interior: ni,
            interior,
            coupling,
            x,
            schur,
        })
    }

    fn solve(&self, b: &DVector<f64>) -> DVector<f64> {
        let ni = self.n_interior;
        let mut y: Vec<f64> = b.rows(0, ni).iter().cloned().collect();
        self.interior.solve(&mut y);
        let y = DVector::from_vec(y);
        let rhs_f = b.rows(ni, b.len() - ni) - self.coupling.transpose() * &y;
        let xf = self
            .schur
            .solve(&rhs_f)
            .expect("the Schur complement is regular");
        let xi = y - &self.x * &xf;
        let mut out = DVector::zeros(b.len());
        out.rows_mut(0, ni).copy_from(&xi);
        out.rows_mut(ni, b.len() - ni).copy_from(&xf);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: Tube = Tube {
        radius: 0.01,
        thickness: 0.002,
        length: 0.07,
        youngs_modulus: 1e6,
        poisson_ratio: 0.3,
        wall_density: 1000.0,
        fluid_density: 1000.0,
    };

    #[test]
    fn bessel_ratio_matches_tabulated_values() {
        // I₀, I₁ on both sides of the approximations' switch at 3.75 (Abramowitz & Stegun,
        // Table 9.8; 3.75 from scipy.special).
        for (z, i0, i1) in [
            (1.0, 1.266_065_878, 0.565_159_104),
            (3.75, 9.118_945_861, 7.780_015_230),
            (5.0, 27.239_871_82, 24.335_642_14),
            (10.0, 2_815.716_628, 2_670.988_304),
        ] {
            let r = bessel_i0_over_i1(z);
            assert!(
                (r / (i0 / i1) - 1.0).abs() < 1e-6,
                "z = {z}: {r} against {}",
                i0 / i1
            );
        }
    }

    /// A pressure raised over 1 s (some twenty of the 0.2 m tube's lowest periods) leaves the wall
    /// in equilibrium with it: with both rings clamped the middle of a long tube cannot stretch
    /// (ε_z = 0, plane strain), so its outer radius grows by the Lamé
    /// u_r(b) = (1 + ν) p a² / (E (b² − a²)) · 2(1 − ν) b, the pressure there P (1 − x/L).
    #[test]
    fn a_slow_ramp_gives_the_lame_displacement() {
        let tube = Tube {
            length: 0.2,
            ..PAPER
        };
        let p = 1000.0;
        let t_ramp = 1.0;
        let ramp = |t: f64| p * (0.5 - 0.5 * (std::f64::consts::PI * (t / t_ramp).min(1.0)).cos());
        let res = Resolution {
            axial: 2e-3,
            layers: 2,
            dt: 1e-3,
        };
        let x = 0.5 * tube.length;
        let r = response(&tube, &ramp, &[x], t_ramp, 100, res).unwrap();
        let (a, b, e, nu) = (0.01f64, 0.012f64, 1e6, 0.3);
        let local = p * (1.0 - x / tube.length);
        let lame = (1.0 + nu) * local * a * a / (e * (b * b - a * a)) * 2.0 * (1.0 - nu) * b;
        let got = *r.outer[0].last().unwrap();
        assert!(
            (got / lame - 1.0).abs() < 0.01,
            "outer radial displacement {got:e} m against Lamé {lame:e} m"
        );
    }

    /// The front's half-peak speed over 1–4 cm: the default resolution within 1% of the finest,
    /// the next finer within 0.5% (prints all four levels).
    #[test]
    fn front_speed_is_resolved() {
        let stations = [0.01, 0.02, 0.03, 0.04];
        let speed = |res: Resolution| {
            let r = response(&PAPER, &|_| 1333.2, &stations, 7e-3, 1, res).unwrap();
            let pairs: Vec<(f64, f64)> = r
                .outer
                .iter()
                .zip(stations)
                .map(|(u, z)| (half_peak_arrival(&r.time, u).unwrap(), z))
                .collect();
            fitted_speed(&pairs).unwrap()
        };
        let coarse = speed(Resolution {
            axial: 1e-3,
            layers: 2,
            dt: 2e-5,
        });
        let default = speed(Resolution::DEFAULT);
        let finer = speed(Resolution {
            axial: 3.5e-4,
            layers: 6,
            dt: 7e-6,
        });
        let finest = speed(Resolution {
            axial: 2.5e-4,
            layers: 8,
            dt: 5e-6,
        });
        println!(
            "half-peak speed over 1–4 cm: {coarse:.3} m/s (1 mm, 2 layers, 20 µs), {default:.3} m/s (0.5 mm, 4, 10 µs), {finer:.3} m/s (0.35 mm, 6, 7 µs), {finest:.3} m/s (0.25 mm, 8, 5 µs); long-wave {:.3} m/s",
            PAPER.long_wave_speed()
        );
        assert!((default / finest - 1.0).abs() < 0.01);
        assert!((finer / finest - 1.0).abs() < 0.005);
    }

    #[test]
    fn arrival_and_fit_of_a_travelling_front() {
        let c = 7.5;
        let times: Vec<f64> = (0..=700).map(|k| k as f64 * 1e-5).collect();
        let pairs: Vec<(f64, f64)> = [0.01, 0.02, 0.03]
            .iter()
            .map(|&z| {
                let u: Vec<f64> = times
                    .iter()
                    .map(|&t| ((t - z / c) / 1e-3).clamp(0.0, 1.0))
                    .collect();
                (half_peak_arrival(&times, &u).unwrap(), z)
            })
            .collect();
        assert!((fitted_speed(&pairs).unwrap() / c - 1.0).abs() < 1e-3);
        assert_eq!(half_peak_arrival(&times, &vec![0.0; times.len()]), None);
    }
}
