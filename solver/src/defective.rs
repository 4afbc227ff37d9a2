//! Defective conditions, imposed as held modes: a pressure-loaded opening whose velocity keeps
//! a profile, and the pressure level where every opening's velocity is given (eq. 20). The
//! linear solves hold a mode's unknowns fixed; a scalar equation per mode moves its amplitude.

use crate::boundary::Conditions;
use crate::coupling::MeshCoupling;
use crate::system::{FlowSystem, Imposed};
use fem::sparsity::SparsityPattern;
use linalg::{coupled_product, LinearSolver};

/// A direction of the solution that the linear solves hold fixed and a scalar equation of its
/// own moves: x gains a·`vector`, and a is set by Σ_d w_d (b − A x)_d = 0 over `equation`'s
/// rows as assembled. Two kinds:
/// - a pressure-loaded opening whose velocity keeps a profile: v_Γ = a ψ on its unknowns (ψ of
///   unit length), tested by ψ, so its momentum rows reduce to ψᵀ(b − A x)_Γ = 0: the
///   pressure's work on the profile, −p ∫ ψ·n dA, is balanced by the flow's, and the pressure
///   is imposed as the profile's weighted mean (a defective condition, Formaggia et al. 2002);
/// - the pressure level, when every opening's velocity is held and the wall is rigid: the
///   linear solves pin one vertex, and its continuity row, left out of them, sets the level.
pub struct HeldMode {
    pub vector: Vec<(usize, f64)>,
    pub equation: Vec<(usize, f64)>,
    pub held: Vec<usize>,
    /// Whether the start of a step is projected onto the mode (a profile) or not (the level).
    pub projects: bool,
    /// A profile's resistance R in series and its outward flux per unit amplitude,
    /// q = Σ N_d ψ_d: the opening's pressure p + R q a adds −R q² a to the mode's equation.
    pub resistance: f64,
    pub flux: f64,
}

impl HeldMode {
    /// The amplitude of `x` on the mode's unknowns: a = Σ w_d x_d.
    pub fn amplitude(&self, x: &[f64]) -> f64 {
        self.vector.iter().map(|&(d, w)| w * x[d]).sum()
    }

    /// x += a · vector.
    pub fn add(&self, x: &mut [f64], a: f64) {
        for &(d, w) in &self.vector {
            x[d] += a * w;
        }
    }

    /// Σ w_d (A z)_d over the mode's equation, with its kept rows.
    fn product(&self, pattern: &SparsityPattern, rows: &ModeRows, z: &[f64]) -> f64 {
        let p = pattern;
        let mut at = 0;
        let mut sum = 0.0;
        for &(d, w) in &self.equation {
            let (a, b) = (p.row_ptr[d], p.row_ptr[d + 1]);
            sum += w * fem::sparsity::row_dot(&rows.rows[at..at + b - a], &p.cols[a..b], z);
            at += b - a;
        }
        sum
    }
}

/// A held mode's rows of the matrix as assembled (before they are replaced by identity rows)
/// and its residual g = Σ w_d (b − A x)_d.
pub struct ModeRows {
    pub residual: f64,
    rows: Vec<f64>,
}

/// The held modes of a run, profiled openings first, then the pressure level.
pub struct HeldModes {
    pub modes: Vec<HeldMode>,
    /// On several ranks, the sum over the ranks of their shares of the modes' equations (each
    /// mode's `equation` then holds the rank's own rows only: [`HeldModes::distribute`]).
    sum: Option<fn(&mut [f64])>,
}

impl HeldModes {
    /// The held modes of `conditions` on `system`: each pressure-loaded opening with a
    /// velocity profile, and the pressure level when `rigid` and no opening leaves its velocity
    /// free.
    pub fn new(system: &FlowSystem, conditions: &Conditions, rigid: bool) -> HeldModes {
        let dofs = &system.dofs;
        let mut modes: Vec<HeldMode> = conditions
            .pressure
            .iter()
            .filter_map(|o| o.profile.as_ref().map(|profile| (o, profile)))
            .map(|(o, profile)| {
                let mut vector = Vec::new();
                for (&node, v) in profile.nodes.iter().zip(profile.unit_flow_shape()) {
                    for c in 0..3 {
                        vector.push((dofs.velocity_dof(node, c).expect("fluid node"), v[c]));
                    }
                }
                let norm = vector.iter().map(|(_, s)| s * s).sum::<f64>().sqrt();
                vector.iter_mut().for_each(|(_, s)| *s /= norm);
                let flux = if o.resistance > 0.0 {
                    let mut psi = vec![0.0; dofs.n_velocity()];
                    vector.iter().for_each(|&(d, s)| psi[d] = s);
                    conditions
                        .normal_integrals(system.mesh, dofs, &o.faces)
                        .iter()
                        .map(|&(d, n)| n * psi[d])
                        .sum()
                } else {
                    0.0
                };
                HeldMode {
                    held: vector.iter().map(|&(d, _)| d).collect(),
                    equation: vector.clone(),
                    vector,
                    projects: true,
                    resistance: o.resistance,
                    flux,
                }
            })
            .collect();
        if rigid && !modes.is_empty() && conditions.free_traction_faces().is_empty() {
            let vertex = conditions
                .profiled_level_vertex(system.mesh)
                .expect("a profiled opening");
            let pin = dofs.pressure_dof(vertex).expect("a fluid vertex");
            let nv = dofs.n_velocity();
            modes.push(HeldMode {
                vector: (nv..system.n_dofs()).map(|d| (d, 1.0)).collect(),
                equation: vec![(pin, 1.0)],
                held: vec![pin],
                projects: false,
                resistance: 0.0,
                flux: 0.0,
            });
        }
        HeldModes { modes, sum: None }
    }

    /// Held modes built by hand (tests), for one process.
    #[cfg(test)]
    pub fn from_modes(modes: Vec<HeldMode>) -> HeldModes {
        HeldModes { modes, sum: None }
    }

    pub fn is_empty(&self) -> bool {
        self.modes.is_empty()
    }

    /// One rank's share of a distributed system: each mode's equation keeps the rows this
    /// rank owns (the others' rows are not assembled here), and `sum` adds the ranks' shares.
    #[cfg(feature = "mpi")]
    pub fn distribute(&mut self, owned: &[bool], sum: fn(&mut [f64])) {
        for m in &mut self.modes {
            m.equation.retain(|&(d, _)| owned[d]);
        }
        self.sum = Some(sum);
    }

    /// Σ over the ranks of each rank's `shares` (on one process, the shares).
    fn total(&self, shares: &mut [f64]) {
        if let Some(sum) = self.sum {
            sum(shares);
        }
    }

    /// Start a step's iterate `x` on the modes: a profile's start is the projection of the
    /// last step's solution `old` onto it; the modes' unknowns join the imposed values at
    /// their start, since the linear solves hold them and only the amplitudes move them.
    pub fn start(&self, x: &mut [f64], old: &[f64], imposed: &mut Imposed) {
        for m in &self.modes {
            if m.projects {
                for &(d, _) in &m.vector {
                    x[d] = 0.0;
                }
                m.add(x, m.amplitude(old));
            }
            for &d in &m.held {
                imposed.values.push((d, x[d]));
                imposed.fixed[d] = true;
            }
        }
    }

    /// What the modes' equations need of the assembled rows (right-hand side with its loads),
    /// kept before the imposed rows replace them, at the iterate `x`.
    pub fn keep_rows(
        &self,
        pattern: &SparsityPattern,
        values: &[f64],
        rhs: &[f64],
        x: &[f64],
    ) -> Vec<ModeRows> {
        let p = pattern;
        let mut kept: Vec<ModeRows> = self
            .modes
            .iter()
            .map(|m| {
                let mut rows = Vec::new();
                let mut residual = 0.0;
                for &(d, w) in &m.equation {
                    let (a, b) = (p.row_ptr[d], p.row_ptr[d + 1]);
                    let ax = fem::sparsity::row_dot(&values[a..b], &p.cols[a..b], x);
                    residual += w * (rhs[d] - ax);
                    rows.extend_from_slice(&values[a..b]);
                }
                ModeRows { residual, rows }
            })
            .collect();
        let mut residuals: Vec<f64> = kept.iter().map(|k| k.residual).collect();
        self.total(&mut residuals);
        for ((k, m), r) in kept.iter_mut().zip(&self.modes).zip(residuals) {
            k.residual = r - m.resistance * m.flux * m.flux * m.amplitude(x);
        }
        kept
    }

    /// The response (eq. 21) z_j = m_j + y_j of the imposed system D to a unit amplitude of held mode
    /// j (vector m_j): D y_j = −D m_j on the free rows, 0 on the held ones, to the relative
    /// residual `tolerance`; and the linear iterations spent. It is m_j brought to D by
    /// [`HeldModes::update_responses`].
    pub fn responses(
        &self,
        pattern: &SparsityPattern,
        values: &[f64],
        coupling: Option<&MeshCoupling>,
        fixed: &[bool],
        linear: &mut dyn LinearSolver,
        tolerance: f64,
    ) -> Result<(Vec<Vec<f64>>, usize), String> {
        let mut out: Vec<Vec<f64>> = self
            .modes
            .iter()
            .map(|m| {
                let mut mode = vec![0.0; fixed.len()];
                m.add(&mut mode, 1.0);
                mode
            })
            .collect();
        let its = self.update_responses(
            pattern, values, coupling, fixed, linear, tolerance, &mut out,
        )?;
        Ok((out, its))
    }

    /// Responses made the present matrix's: z_j += δ_j with D δ_j = −D z_j on the free rows (0
    /// on the held ones), to the relative residual `tolerance` of that defect;
    /// and the linear iterations spent. Why: each iteration's matrix differs from the last (a
    /// new iterate, and on a moving mesh a new geometry), and a response of the first one left
    /// ‖D z_j‖ at ~5e-5 on the coarse flexible carotid, so that the correction it carried fell
    /// short of J δ = r by 2e-3 to 9e-3 (docs/fsi.md): Newton then converges only linearly.
    #[allow(clippy::too_many_arguments)]
    pub fn update_responses(
        &self,
        pattern: &SparsityPattern,
        values: &[f64],
        coupling: Option<&MeshCoupling>,
        fixed: &[bool],
        linear: &mut dyn LinearSolver,
        tolerance: f64,
        responses: &mut [Vec<f64>],
    ) -> Result<usize, String> {
        linear.set_tolerance(tolerance);
        let mut its = 0;
        for z in responses.iter_mut() {
            let mut b = vec![0.0; z.len()];
            match coupling {
                Some(c) => coupled_product(pattern, values, c, z, &mut b),
                None => pattern.mul(values, z, &mut b),
            }
            for (bi, &f) in b.iter_mut().zip(fixed) {
                *bi = if f { 0.0 } else { -*bi };
            }
            let delta = match coupling {
                Some(c) => linear.solve_coupled(pattern, values, c, &b),
                None => linear.solve(pattern, values, &b),
            }
            .map_err(|e| e.to_string())?;
            its += linear.iterations();
            for (zi, d) in z.iter_mut().zip(&delta) {
                *zi += d;
            }
        }
        Ok(its)
    }

    /// The amplitudes' update δa (eq. 21) that makes the held modes' equations hold for
    /// x + dx + Σ δa_j z_j to first order: S δa = g − c, S_ij = e_i(J z_j), c_i = e_i(J dx),
    /// e_i the equation of mode i on the rows as assembled, J = A plus the mesh motion's
    /// `coupling` (eq. 27) when Newton runs on a moving mesh.
    pub fn amplitude_update(
        &self,
        pattern: &SparsityPattern,
        kept: &[ModeRows],
        coupling: Option<&MeshCoupling>,
        responses: &[Vec<f64>],
        dx: &[f64],
    ) -> Result<Vec<f64>, String> {
        let m = self.modes.len();
        // e_i(C E S y) for each response and dx: the coupling's rows as assembled.
        let coupled = |y: &[f64]| -> Vec<f64> {
            match coupling {
                Some(c) => {
                    let t = c.product(y);
                    self.modes
                        .iter()
                        .map(|mode| mode.equation.iter().map(|&(d, w)| w * t[d]).sum())
                        .collect()
                }
                None => vec![0.0; m],
            }
        };
        let coupled_z: Vec<Vec<f64>> = responses.iter().map(|z| coupled(z)).collect();
        let coupled_dx = coupled(dx);
        // A resistance's term R q² a, whose rows the held equations leave out of A, acts on
        // the mode's own amplitude: z_j has amplitude δ_ij on mode i.
        // This rank's shares of e_i(J z_j) (m × m, column-major) and of e_i(J dx), summed.
        let mut shares = vec![0.0; m * m + m];
        for i in 0..m {
            let mode = &self.modes[i];
            for j in 0..m {
                shares[j * m + i] =
                    mode.product(pattern, &kept[i], &responses[j]) + coupled_z[j][i];
            }
            shares[m * m + i] = mode.product(pattern, &kept[i], dx) + coupled_dx[i];
        }
        self.total(&mut shares);
        let s = nalgebra::DMatrix::from_fn(m, m, |i, j| {
            let mode = &self.modes[i];
            let series = if i == j {
                mode.resistance * mode.flux * mode.flux
            } else {
                0.0
            };
            shares[j * m + i] + series
        });
        let rhs = nalgebra::DVector::from_fn(m, |i, _| kept[i].residual - shares[m * m + i]);
        s.lu()
            .solve(&rhs)
            .map(|v| v.iter().copied().collect())
            .ok_or_else(|| {
                "the held modes' equations (profiled openings, pressure level) are singular"
                    .to_string()
            })
    }

    /// dx += Σ δa_j z_j.
    pub fn add_responses(responses: &[Vec<f64>], amplitudes: &[f64], dx: &mut [f64]) {
        for (z, a) in responses.iter().zip(amplitudes) {
            for (d, zi) in dx.iter_mut().zip(z) {
                *d += a * zi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::cube;
    use linalg::DirectLu;
    use nalgebra::Vector3;
    use pipeline::case::Stabilisation;

    /// One held mode on a small non-symmetric system: after the correction of eq. (21) the
    /// free rows hold, the mode's equation holds with its series resistance, and the held
    /// unknowns lie on the mode, so the eight equations of the eight unknowns are met.
    #[test]
    fn a_corrected_increment_meets_the_held_equation_and_the_free_rows() {
        let n = 8;
        // A chain of couplings (i, i+1), the last two unknowns the mode's.
        let pattern = SparsityPattern::from_elements(n, n - 1, |e, out| {
            out.clear();
            out.extend([e, e + 1]);
        });
        let mut values = vec![0.0; pattern.nnz()];
        for r in 0..n {
            for k in pattern.row_ptr[r]..pattern.row_ptr[r + 1] {
                let c = pattern.cols[k] as usize;
                values[k] = if c == r {
                    4.0 + 0.1 * r as f64
                } else if c > r {
                    -1.0
                } else {
                    -0.7
                };
            }
        }
        let b: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.3 * i as f64 - 0.05 * (i * i) as f64)
            .collect();
        let (w, resistance, flux) = ([(6, 0.6), (7, 0.8)], 0.5, 1.3);
        let modes = HeldModes::from_modes(vec![HeldMode {
            vector: w.to_vec(),
            equation: w.to_vec(),
            held: vec![6, 7],
            projects: true,
            resistance,
            flux,
        }]);

        let x0 = vec![0.0; n];
        let kept = modes.keep_rows(&pattern, &values, &b, &x0);
        let fixed: Vec<bool> = (0..n).map(|i| i >= 6).collect();
        let (mut imposed, mut r) = (values.clone(), b.clone());
        for i in 6..n {
            pattern.fix_row(&mut imposed, &mut r, i, 0.0);
        }
        let mut lu = DirectLu::default();
        let mut dx = lu.solve(&pattern, &imposed, &r).unwrap();
        let (responses, _) = modes
            .responses(&pattern, &imposed, None, &fixed, &mut lu, 1e-12)
            .unwrap();
        let da = modes
            .amplitude_update(&pattern, &kept, None, &responses, &dx)
            .unwrap();
        HeldModes::add_responses(&responses, &da, &mut dx);

        let mut ax = vec![0.0; n];
        pattern.mul(&values, &dx, &mut ax);
        let free = (0..6).map(|i| (b[i] - ax[i]).abs()).fold(0.0, f64::max);
        let a = modes.modes[0].amplitude(&dx);
        let equation: f64 = w.iter().map(|&(d, wd)| wd * (b[d] - ax[d])).sum::<f64>()
            - resistance * flux * flux * a;
        let off_mode = (dx[6] - 0.6 * a).abs().max((dx[7] - 0.8 * a).abs());
        assert!(free < 1e-13, "free rows {free:e}");
        assert!(equation.abs() < 1e-13, "the held equation {equation:e}");
        assert!(off_mode < 1e-13, "off the mode by {off_mode:e}");
        assert!(a.abs() > 0.1, "a trivial amplitude {a}");
    }

    /// A held mode (eq. 20–21) on the unit cube's steady Oseen system about rest
    /// (`test_support::cube`, driven by its boundary): the velocity on a set of unknowns keeps
    /// the shape m, its amplitude set by mᵀ(b − A x) = 0 over those rows. One correction from
    /// the conditions (x₀ the boundary's velocity, 0 inside, as a step starts) gives x = a m on
    /// the mode's unknowns, b − A x = 0 on every other free row and the mode's own equation
    /// satisfied, each to round-off.
    #[test]
    fn held_mode_correction_satisfies_its_equation() {
        let mesh = fem::cube::unit_cube(3);
        let system = FlowSystem::new(&mesh, cube::FLUID, None);
        let (dofs, pattern) = (&system.dofs, &system.pattern);
        let imposed = cube::imposed(&system);
        let (assembled, rhs) = cube::steady_system(
            &system,
            &imposed,
            &vec![0.0; dofs.n_dofs()],
            Stabilisation::Upwind,
            false,
        );
        // The mode: the x-velocity of the interior nodes on the plane x = 0.5, shaped as the
        // manufactured one (as an opening's profile: the x-momentum rows either side still set
        // the pressure).
        let boundary: std::collections::HashSet<u32> =
            cube::boundary_nodes(&mesh).into_iter().collect();
        let mut vector: Vec<(usize, f64)> = (0..mesh.points.len() as u32)
            .filter(|n| !boundary.contains(n) && (mesh.points[*n as usize][0] - 0.5).abs() < 1e-9)
            .filter_map(|n| {
                dofs.velocity_dof(n, 0)
                    .map(|d| (d, cube::u_exact(&Vector3::from(mesh.points[n as usize]))[0]))
            })
            .collect();
        let norm = vector.iter().map(|(_, w)| w * w).sum::<f64>().sqrt();
        vector.iter_mut().for_each(|(_, w)| *w /= norm);
        let modes = HeldModes::from_modes(vec![HeldMode {
            held: vector.iter().map(|&(d, _)| d).collect(),
            equation: vector.clone(),
            vector: vector.clone(),
            projects: true,
            resistance: 0.0,
            flux: 0.0,
        }]);
        let mut x0 = vec![0.0; dofs.n_dofs()];
        for &(d, v) in &imposed.values {
            x0[d] = v;
        }
        let kept = modes.keep_rows(pattern, &assembled, &rhs, &x0);
        // The system the linear solves see: the mode's unknowns held at their start.
        let (mut values, mut b) = (assembled.clone(), rhs.clone());
        let mut fixed: Vec<bool> = (0..dofs.n_dofs())
            .map(|row| {
                let (s, e) = (pattern.row_ptr[row], pattern.row_ptr[row + 1]);
                (s..e).all(|k| {
                    values[k]
                        == if pattern.cols[k] as usize == row {
                            1.0
                        } else {
                            0.0
                        }
                })
            })
            .collect();
        for &(d, _) in &vector {
            pattern.fix_row(&mut values, &mut b, d, 0.0);
            fixed[d] = true;
        }
        let mut r = vec![0.0; dofs.n_dofs()];
        pattern.mul(&values, &x0, &mut r);
        for d in 0..r.len() {
            r[d] = if fixed[d] { 0.0 } else { b[d] - r[d] };
        }
        let mut lu = DirectLu::default();
        let mut dx = lu.solve(pattern, &values, &r).unwrap();
        let (responses, _) = modes
            .responses(pattern, &values, None, &fixed, &mut lu, 1e-12)
            .unwrap();
        let da = modes
            .amplitude_update(pattern, &kept, None, &responses, &dx)
            .unwrap();
        HeldModes::add_responses(&responses, &da, &mut dx);
        let x: Vec<f64> = x0.iter().zip(&dx).map(|(x, d)| x + d).collect();
        // On the mode's unknowns, x is a multiple of its shape.
        let a = modes.modes[0].amplitude(&x);
        let off_shape = vector
            .iter()
            .map(|&(d, w)| (x[d] - a * w).abs())
            .fold(0.0, f64::max);
        // The assembled residual: zero on the free rows, orthogonal to the mode on its rows.
        let mut ax = vec![0.0; dofs.n_dofs()];
        pattern.mul(&assembled, &x, &mut ax);
        let res: Vec<f64> = rhs.iter().zip(&ax).map(|(b, ax)| b - ax).collect();
        let scale = rhs.iter().map(|b| b * b).sum::<f64>().sqrt();
        let held: std::collections::HashSet<usize> = vector.iter().map(|&(d, _)| d).collect();
        let free = (0..res.len())
            .filter(|d| !fixed[*d] && !held.contains(d))
            .map(|d| res[d].abs())
            .fold(0.0, f64::max);
        let equation: f64 = vector.iter().map(|&(d, w)| w * res[d]).sum();
        println!("held mode: amplitude {a:.4e}, off-shape {off_shape:.1e}, free rows {free:.1e}, mode equation {equation:.1e} (‖b‖ {scale:.1e})");
        assert!(a.abs() > 1e-6 * scale, "the mode moved: amplitude {a:e}");
        assert!(off_shape <= 1e-12 * a.abs());
        assert!(free <= 1e-10 * scale, "free rows {free:e}");
        assert!(
            equation.abs() <= 1e-10 * scale,
            "mode equation {equation:e}"
        );
    }
}
