//! The fluid element kernel: one Oseen (Picard) linearisation of the ALE Navier–Stokes
//! equations on a P2/P1 tetrahedron, with the time-integrator's coefficients applied.
//!
//! With advecting velocity β = v_k − v_m (the last iterate minus the mesh velocity), the
//! element contributes, for velocity test functions w and pressure test functions q,
//!
//! ```text
//! c_m ρ (w, v) + c_f [ ρ (w̃, β·∇v) + μ (∇w, ∇v + ∇vᵀ) ] − (∇·w, p) − (q, ∇·v) = (w, f)
//!
//!   + ρ (w, c_m vⁿ + c_a aⁿ) − α_f [ ρ (w̃, β·∇vⁿ) + μ (∇w, ∇vⁿ + ∇vⁿᵀ) ]
//! ```
//!
//! where c_m = (1 − α_m)/(γ Δt), c_a = (1 − α_m)(1 − γ)/γ − α_m and c_f = 1 − α_f for
//! generalized-α (method.md eq. 12; c_m = c_a = α_f = 0 and c_f = 1 for a steady solve), the
//! right-hand side carries the last step's velocity vⁿ and acceleration aⁿ, and
//! w̃ = w + τ β·∇w is the streamline-upwind weight of the
//! paper's eq. (5) applied to the convection term only: τ = α h_e / (2 |β|_e), α = γ_e/6 for a
//! cell Péclet number γ_e = ρ |β|_e h_e / (2μ) below 3 and 1/2 above, with h_e the diameter of
//! the sphere of the element's volume and |β|_e the element mean of |β|.

use fem::assembler::LocalSystem;
use fem::element::{ElementValues, ReferenceValues};
use nalgebra::Vector3;
pub use pipeline::case::Stabilisation;

/// Fluid properties [kg/m³, Pa·s].
#[derive(Debug, Clone, Copy)]
pub struct Fluid {
    pub density: f64,
    pub viscosity: f64,
}

impl From<pipeline::case::FluidProperties> for Fluid {
    fn from(p: pipeline::case::FluidProperties) -> Fluid {
        Fluid {
            density: p.density,
            viscosity: p.viscosity,
        }
    }
}

/// The time integrator's weights on the element's terms.
#[derive(Debug, Clone, Copy)]
pub struct Weights {
    /// c_m: weight of the mass term [1/s].
    pub mass: f64,
    /// c_a: weight of the last step's acceleration in the mass term of the right-hand side.
    pub history: f64,
    /// c_f: weight of convection and viscosity on the new velocity.
    pub implicit: f64,
    /// α_f: weight of convection and viscosity on the last step's velocity (right-hand side).
    pub explicit: f64,
    /// The stabilisation: the streamline-upwind weight (eq. 5), SUPG (eq. 5b) or none.
    pub stabilisation: Stabilisation,
    /// 1/Δt (0 for a steady solve): SUPG's τ (eq. 5b).
    pub inverse_dt: f64,
}

impl Weights {
    /// A steady solve's: no mass term, convection and viscosity on the new velocity alone.
    pub const STEADY: Weights = Weights {
        mass: 0.0,
        history: 0.0,
        implicit: 1.0,
        explicit: 0.0,
        stabilisation: Stabilisation::Upwind,
        inverse_dt: 0.0,
    };

    /// The fluid's weights of `step`: eq. (12) for a generalized-α step, the steady ones
    /// otherwise.
    pub(crate) fn of(step: &crate::time::TimeStep) -> Self {
        match &step.integrator {
            Some(i) => Weights::generalized_alpha(&i.fluid, i.dt, step.stabilisation),
            None => Weights {
                stabilisation: step.stabilisation,
                ..Weights::STEADY
            },
        }
    }

    /// The fluid's weights for one generalized-α step of size `dt` (eq. 12).
    pub fn generalized_alpha(
        ga: &crate::time::GeneralizedAlpha,
        dt: f64,
        stabilisation: Stabilisation,
    ) -> Self {
        Weights {
            mass: ga.mass_weight(dt),
            history: ga.history_acceleration_weight(),
            implicit: ga.implicit_weight(),
            explicit: ga.alpha_f,
            stabilisation,
            inverse_dt: 1.0 / dt,
        }
    }
}

/// The last step's velocity vⁿ and acceleration aⁿ at an element's 10 nodes.
#[derive(Debug, Clone, Copy)]
pub struct History {
    pub velocity: [Vector3<f64>; 10],
    pub acceleration: [Vector3<f64>; 10],
}

impl History {
    /// At rest: the last step of a steady solve.
    pub const ZERO: History = History {
        velocity: [Vector3::new(0.0, 0.0, 0.0); 10],
        acceleration: [Vector3::new(0.0, 0.0, 0.0); 10],
    };
}

/// The element's volume V_e and |β|_e, the mean of |β| over it (by the quadrature rule) that
/// τ of eqs. (5) and (5b) takes, for the advecting velocity `beta` at its nodes.
pub fn mean_speed(
    reference: &ReferenceValues,
    ev: &ElementValues,
    beta: &[Vector3<f64>; 10],
) -> (f64, f64) {
    let volume: f64 = ev.dx.iter().sum();
    let speed = |q: usize| -> f64 {
        let b: Vector3<f64> = (0..10).map(|a| beta[a] * reference.p2[q][a]).sum();
        b.norm()
    };
    let mean = (0..reference.len())
        .map(|q| speed(q) * ev.dx[q])
        .sum::<f64>()
        / volume;
    (volume, mean)
}

/// Streamline-upwind parameter τ = α h_e/(2|β|_e) of eq. (5) for one element.
// The reference weak form's (weak_form.rs); the kernel takes τ with its derivatives.
#[cfg(test)]
pub fn upwind_tau(fluid: &Fluid, volume: f64, mean_speed: f64) -> f64 {
    upwind_tau_derivatives(fluid, volume, mean_speed).0
}

/// τ of eq. (5) and its derivatives in the element's volume V and mean speed s = |β|_e. With
/// h = (6V/π)^⅓: τ = ρh²/(24μ) below γ_e = 3 (independent of s), τ = h/(4s) above.
pub fn upwind_tau_derivatives(fluid: &Fluid, volume: f64, mean_speed: f64) -> (f64, f64, f64) {
    if mean_speed <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let h = (6.0 * volume / std::f64::consts::PI).cbrt();
    let peclet = fluid.density * mean_speed * h / (2.0 * fluid.viscosity);
    let alpha = if peclet < 3.0 { peclet / 6.0 } else { 0.5 };
    let tau = alpha * h / (2.0 * mean_speed);
    if peclet < 3.0 {
        (tau, 2.0 * tau / (3.0 * volume), 0.0)
    } else {
        (tau, tau / (3.0 * volume), -tau / mean_speed)
    }
}

/// The element's unknown of velocity component `c` at node `node`. Local dof order of a fluid
/// element (as [`fem::dofmap::DofMap::element_dofs`]): velocity node-major with 3 components,
/// then 4 pressures.
#[inline]
pub fn v(node: usize, c: usize) -> usize {
    3 * node + c
}

/// The element's unknown of the pressure at vertex `vertex`.
#[inline]
pub fn p(vertex: usize) -> usize {
    30 + vertex
}

/// Fill `local.matrix` (34 × 34) and `local.rhs` for a fluid element whose values `ev` are
/// current, with advecting velocity `beta` at its 10 nodes, the last step's state `old` and
/// body force `force(x)`. The caller sets `local.dofs`.
///
/// With `newton = Some(v_k)` (the current iterate at the nodes, β = v_k − v_m) the matrix also
/// carries the rest of the residual's derivative in v at a fixed mesh (eq. 23): convection's,
/// new and history, in its advected velocity, ρ (w̃, δv·∇(c_f v_k + α_f vⁿ)), and the upwind
/// weight's, ρ (δw̃, β·∇(c_f v_k + α_f vⁿ)) with δw̃ = δτ β·∇w + τ δv·∇w; the right-hand side
/// gains the same terms applied to v_k, so that b − A x_k is still the residual of the iterate
/// while A δ = b − A x_k is a Newton step.
///
/// The velocity block is (scalar 10 × 10) ⊗ I₃ plus the transpose part of the symmetric
/// gradient, μ c_f (∂_c w_a, ∂_a v_c); both come from per-point sums: the scalar part
/// S_ij = Σ_q dx [c_m ρ N_i N_j + c_f ρ w̃_i β·∇N_j] and the 30 × 30 Gram matrix
/// H_(i,c)(j,a) = Σ_q μ c_f dx ∂_c N_i ∂_a N_j, whose diagonal blocks' traces give the viscous
/// Laplacian: A_(i,a)(j,c) = δ_ac (S_ij + Σ_b H_(i,b)(j,b)) + H_(i,c)(j,a).
#[allow(clippy::too_many_arguments)]
pub fn fluid_element(
    reference: &ReferenceValues,
    ev: &ElementValues,
    beta: &[Vector3<f64>; 10],
    old: &History,
    newton: Option<&[Vector3<f64>; 10]>,
    fluid: &Fluid,
    w: &Weights,
    force: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    local: &mut LocalSystem,
) {
    const N: usize = 34;
    local.reset(N);
    let (rho, mu) = (fluid.density, fluid.viscosity);
    let nq = reference.len();
    let beta_at = |q: usize| -> Vector3<f64> {
        let n2 = &reference.p2[q];
        let mut b = Vector3::zeros();
        for a in 0..10 {
            b += beta[a] * n2[a];
        }
        b
    };
    let (volume, mean) = mean_speed(reference, ev, beta);
    let (tau, dtau_ds) = if w.stabilisation == Stabilisation::Upwind {
        let (tau, _, dtau_ds) = upwind_tau_derivatives(fluid, volume, mean);
        (tau, dtau_ds)
    } else {
        (0.0, 0.0)
    };
    let history = w.mass != 0.0 || w.explicit != 0.0;
    let mut scalar = [[0.0; 10]; 10];
    let mut gram = [[0.0; 30]; 30];
    // Gram updates go two points at a time into the upper triangle (half the loads and stores
    // of one full update per point): the previous point's weighted and plain gradients wait.
    let mut pending: Option<([f64; 30], [f64; 30])> = None;
    let mut div = [[0.0; 4]; 30]; // −(∂_a N_i, L_k)
    let mut rhs = [0.0; 30];
    // Newton's block: K_(i,a)(j,c) = Σ_q ρ dx [w̃_i N_j ∂_c ṽ_a + τ N_j ∂_c N_i (β·∇ṽ)_a], with
    // ṽ = c_f v_k + α_f vⁿ; the mean speed's part of δτ is added after the loop, from
    // U_(i,a) = Σ_q ρ dx (β·∇N_i)(β·∇ṽ)_a and ∂s/∂v_(j,c) = Σ_q β̂_c N_j dx / V.
    let mut newton_block = [[0.0; 30]; 30];
    let mut upwind_sum = [[0.0; 3]; 10];
    let mut ds_dv = [[0.0; 3]; 10];
    for q in 0..nq {
        let dx = ev.dx[q];
        let n2 = &reference.p2[q];
        let g2 = &ev.grad_p2[q];
        let n1 = fem::element::tet4_values(reference.rule.points[q]);
        let b = beta_at(q);
        let g: [f64; 30] = std::array::from_fn(|k| g2[k / 3][k % 3]);
        // β·∇N_j and the convection test function w̃ = N + τ β·∇N, once per point.
        let bg: [f64; 10] = std::array::from_fn(|j| b.dot(&g2[j]));
        let wt: [f64; 10] = std::array::from_fn(|i| n2[i] + tau * bg[i]);
        // c_m ρ (w, v) + c_f ρ (w̃, β·∇v): the scalar block.
        let (cm, cc) = (w.mass * rho * dx, w.implicit * rho * dx);
        for i in 0..10 {
            let (mi, ci) = (cm * n2[i], cc * wt[i]);
            for j in 0..10 {
                scalar[i][j] += mi * n2[j] + ci * bg[j];
            }
        }
        if let Some(vk) = newton {
            // ∇ṽ, (∇ṽ)_ac = ∂_c ṽ_a, and the convection β·∇ṽ it gives.
            let mut grad = nalgebra::Matrix3::zeros();
            for a in 0..10 {
                grad += (w.implicit * vk[a] + w.explicit * old.velocity[a]) * g2[a].transpose();
            }
            let conv = grad * b;
            let rdx = rho * dx;
            for i in 0..10 {
                let ci = rdx * wt[i];
                for a in 0..3 {
                    let row = &mut newton_block[v(i, a)];
                    for j in 0..10 {
                        let cij = ci * n2[j];
                        let uij = rdx * tau * n2[j] * conv[a];
                        for c in 0..3 {
                            row[v(j, c)] += cij * grad[(a, c)] + uij * g2[i][c];
                        }
                    }
                    upwind_sum[i][a] += rdx * bg[i] * conv[a];
                }
            }
            let speed = b.norm();
            if dtau_ds != 0.0 && speed > 0.0 {
                for j in 0..10 {
                    for c in 0..3 {
                        ds_dv[j][c] += b[c] / speed * n2[j] * dx / volume;
                    }
                }
            }
        }
        // μ c_f (∇w, ∇v + ∇vᵀ), through the Gram matrix of the gradients.
        let cv = w.implicit * mu * dx;
        let sg: [f64; 30] = std::array::from_fn(|k| cv * g[k]);
        match pending.take() {
            None => pending = Some((sg, g)),
            Some((sp, gp)) => {
                for r in 0..30 {
                    let (a, b) = (sp[r], sg[r]);
                    for c in r..30 {
                        gram[r][c] += a * gp[c] + b * g[c];
                    }
                }
            }
        }
        for (d, &gi) in div.iter_mut().zip(&g) {
            for k in 0..4 {
                d[k] -= gi * n1[k] * dx;
            }
        }
        // Right-hand side: body force and inertia ρ(c_m vⁿ + c_a aⁿ), and convection β·∇vⁿ and
        // the viscous stress μ(∇vⁿ + ∇vⁿᵀ) weighted by −α_f.
        let mut f = force(&ev.x[q]);
        if history {
            let (mut inertia, mut grad_old) = (Vector3::zeros(), nalgebra::Matrix3::zeros());
            for a in 0..10 {
                inertia += (w.mass * old.velocity[a] + w.history * old.acceleration[a]) * n2[a];
                grad_old += old.velocity[a] * g2[a].transpose(); // (∇v)_ij = ∂_j v_i
            }
            f += rho * inertia;
            let conv_old = rho * grad_old * b;
            let stress_old = mu * (grad_old + grad_old.transpose());
            for i in 0..10 {
                let r = (f * n2[i] - w.explicit * (conv_old * wt[i] + stress_old * g2[i])) * dx;
                for a in 0..3 {
                    rhs[v(i, a)] += r[a];
                }
            }
        } else {
            for i in 0..10 {
                let r = f * (n2[i] * dx);
                for a in 0..3 {
                    rhs[v(i, a)] += r[a];
                }
            }
        }
    }
    if let Some((sp, gp)) = pending {
        for r in 0..30 {
            for c in r..30 {
                gram[r][c] += sp[r] * gp[c];
            }
        }
    }
    for r in 0..30 {
        for c in 0..r {
            gram[r][c] = gram[c][r];
        }
    }
    let m = &mut local.matrix;
    for i in 0..10 {
        for j in 0..10 {
            let laplace: f64 = (0..3).map(|b| gram[v(i, b)][v(j, b)]).sum();
            let diag = scalar[i][j] + laplace;
            for a in 0..3 {
                let row = &mut m[v(i, a) * N..v(i, a) * N + 30];
                for c in 0..3 {
                    // μ c_f ∂_c w_a ∂_a v_c: the transpose part of the symmetric gradient.
                    row[v(j, c)] = gram[v(i, c)][v(j, a)];
                }
                row[v(j, a)] += diag;
            }
        }
    }
    if let Some(vk) = newton {
        for i in 0..10 {
            for a in 0..3 {
                for j in 0..10 {
                    for c in 0..3 {
                        newton_block[v(i, a)][v(j, c)] += dtau_ds * upwind_sum[i][a] * ds_dv[j][c];
                    }
                }
            }
        }
        let xk: [f64; 30] = std::array::from_fn(|k| vk[k / 3][k % 3]);
        for r in 0..30 {
            for c in 0..30 {
                m[r * N + c] += newton_block[r][c];
            }
            rhs[r] += (0..30).map(|c| newton_block[r][c] * xk[c]).sum::<f64>();
        }
    }
    for r in 0..30 {
        for k in 0..4 {
            m[r * N + p(k)] = div[r][k];
            m[p(k) * N + r] = div[r][k];
        }
    }
    local.rhs[..30].copy_from_slice(&rhs);
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::time::GeneralizedAlpha;
    use fem::quadrature::QuadratureRule;

    /// A straight-sided P2 tetrahedron: vertices, then edge midpoints in VTK order.
    pub(crate) fn element() -> [[f64; 3]; 10] {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.1, 0.0],
            [0.2, 0.9, 0.1],
            [0.1, 0.2, 1.1],
        ];
        let mid = |a: usize, b: usize| std::array::from_fn(|c| 0.5 * (v[a][c] + v[b][c]));
        [
            v[0],
            v[1],
            v[2],
            v[3],
            mid(0, 1),
            mid(1, 2),
            mid(0, 2),
            mid(0, 3),
            mid(1, 3),
            mid(2, 3),
        ]
    }

    fn residual(local: &LocalSystem, x: &[f64]) -> Vec<f64> {
        let n = local.rhs.len();
        (0..n)
            .map(|i| (0..n).map(|j| local.matrix[i * n + j] * x[j]).sum::<f64>() - local.rhs[i])
            .collect()
    }

    /// With vⁿ⁺¹ = vⁿ and aⁿ = 0, the generalized-α step's residual is the steady residual:
    /// c_m M v + c_f K v − (c_m M v − α_f K v) = K v, since c_f + α_f = 1. This ties the
    /// right-hand side's history terms to the matrix, upwinding included.
    #[test]
    fn a_steady_state_is_a_fixed_point_of_the_step() {
        let reference = ReferenceValues::new(QuadratureRule::tet(4));
        let mut ev = ElementValues::default();
        ev.reinit(&reference, &element()).unwrap();
        let fluid = Fluid {
            density: 1000.0,
            viscosity: 4e-3,
        };
        let beta: [Vector3<f64>; 10] =
            std::array::from_fn(|a| Vector3::new(0.3 + 0.1 * a as f64, -0.2, 0.05 * a as f64));
        let vel: [Vector3<f64>; 10] =
            std::array::from_fn(|a| Vector3::new(1.0, 0.2 * a as f64, -0.1 * (a % 3) as f64));
        let x: Vec<f64> = (0..34)
            .map(|k| {
                if k < 30 {
                    vel[k / 3][k % 3]
                } else {
                    0.5 - 0.1 * k as f64
                }
            })
            .collect();
        let ga = GeneralizedAlpha::first_order(0.5);
        let old = History {
            velocity: vel,
            acceleration: [Vector3::zeros(); 10],
        };
        let force = |p: &Vector3<f64>| Vector3::new(p[1], 1.0, -p[0]);
        let mut steady = LocalSystem::default();
        fluid_element(
            &reference,
            &ev,
            &beta,
            &History::ZERO,
            None,
            &fluid,
            &Weights::STEADY,
            force,
            &mut steady,
        );
        let mut step = LocalSystem::default();
        let w = Weights::generalized_alpha(&ga, 1e-3, Stabilisation::Upwind);
        fluid_element(
            &reference, &ev, &beta, &old, None, &fluid, &w, force, &mut step,
        );
        let (rs, rt) = (residual(&steady, &x), residual(&step, &x));
        let scale = rs.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        for (a, b) in rs.iter().zip(&rt) {
            assert!((a - b).abs() < 1e-9 * scale, "{a} vs {b}");
        }
        // The acceleration history enters as ρ c_a M aⁿ.
        let accel = History {
            velocity: [Vector3::zeros(); 10],
            acceleration: vel,
        };
        let mut with_a = LocalSystem::default();
        fluid_element(
            &reference,
            &ev,
            &beta,
            &accel,
            None,
            &fluid,
            &w,
            |_| Vector3::zeros(),
            &mut with_a,
        );
        let mut mass = LocalSystem::default();
        let unit_mass = Weights {
            mass: 1.0,
            history: 0.0,
            implicit: 0.0,
            explicit: 0.0,
            stabilisation: Stabilisation::Galerkin,
            inverse_dt: 0.0,
        };
        fluid_element(
            &reference,
            &ev,
            &beta,
            &History::ZERO,
            None,
            &fluid,
            &unit_mass,
            |_| Vector3::zeros(),
            &mut mass,
        );
        for i in 0..30 {
            let ma: f64 = (0..30).map(|j| mass.matrix[i * 34 + j] * x[j]).sum();
            let expect = w.history * ma; // the mass matrix carries ρ
            assert!((with_a.rhs[i] - expect).abs() < 1e-9 * expect.abs().max(1e-3));
        }
    }

    /// The factored kernel (scalar block ⊗ I₃ plus the Gram matrix of the gradients) agrees
    /// with the term-by-term one on a curved element, with and without history and upwinding.
    #[test]
    fn factored_kernel_matches_the_term_by_term_one() {
        let mut nodes = element();
        nodes[5][0] += 0.05; // curve an edge
        nodes[9][1] -= 0.04;
        for rule in [QuadratureRule::tet(4), QuadratureRule::tet_symmetric(5)] {
            let reference = ReferenceValues::new(rule);
            let mut ev = ElementValues::default();
            ev.reinit(&reference, &nodes).unwrap();
            let fluid = Fluid {
                density: 1000.0,
                viscosity: 4e-3,
            };
            let beta: [Vector3<f64>; 10] =
                std::array::from_fn(|a| Vector3::new(0.3 + 0.1 * a as f64, -0.2, 0.05 * a as f64));
            let old = History {
                velocity: std::array::from_fn(|a| Vector3::new(1.0, 0.2 * a as f64, -0.1)),
                acceleration: std::array::from_fn(|a| Vector3::new(0.0, 0.5, 0.1 * a as f64)),
            };
            let ga = GeneralizedAlpha::first_order(0.5);
            let force = |p: &Vector3<f64>| Vector3::new(p[1], 1.0, -p[0]);
            for w in [
                Weights::STEADY,
                Weights::generalized_alpha(&ga, 1e-3, Stabilisation::Upwind),
                Weights::generalized_alpha(&ga, 1e-2, Stabilisation::Galerkin),
            ] {
                let (mut fast, mut naive) = (LocalSystem::default(), LocalSystem::default());
                fluid_element(
                    &reference, &ev, &beta, &old, None, &fluid, &w, force, &mut fast,
                );
                crate::weak_form::fluid_element_by_terms(
                    &reference, &ev, &beta, &old, &fluid, &w, force, &mut naive,
                );
                let scale = naive.matrix.iter().fold(0.0f64, |m, a| m.max(a.abs()));
                for (a, b) in fast.matrix.iter().zip(&naive.matrix) {
                    assert!((a - b).abs() <= 1e-13 * scale, "{a} vs {b}");
                }
                let scale = naive.rhs.iter().fold(0.0f64, |m, a| m.max(a.abs()));
                for (a, b) in fast.rhs.iter().zip(&naive.rhs) {
                    assert!((a - b).abs() <= 1e-13 * scale, "{a} vs {b}");
                }
            }
        }
    }
}

#[cfg(test)]
mod newton_tests {
    use super::*;
    use fem::quadrature::QuadratureRule;

    /// The element residual R(x) = A(β) x − b(β) of the Picard form, advected by β = v − v_m;
    /// Newton's matrix must be its derivative in v, with upwinding on (τ's two branches: a slow
    /// and a fast flow), the αf history nonzero and a moving mesh. Checked against central
    /// differences in every direction.
    #[test]
    fn newton_matrix_is_the_derivative_of_the_residual() {
        let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
        let mut ev = ElementValues::default();
        let nodes = super::tests::element();
        ev.reinit(&reference, &nodes).unwrap();
        let fluid = Fluid {
            density: 1000.0,
            viscosity: 4e-3,
        };
        let w = Weights {
            mass: 50.0,
            history: -0.3,
            implicit: 0.7,
            explicit: 0.3,
            stabilisation: Stabilisation::Upwind,
            inverse_dt: 100.0,
        };
        for speed in [1e-5, 0.3] {
            newton_matches(&reference, &ev, &fluid, &w, speed);
        }
    }

    fn newton_matches(
        reference: &ReferenceValues,
        ev: &ElementValues,
        fluid: &Fluid,
        w: &Weights,
        speed: f64,
    ) {
        let old = History {
            velocity: std::array::from_fn(|a| speed * Vector3::new(0.5, 0.1 * a as f64, -0.2)),
            acceleration: std::array::from_fn(|a| Vector3::new(0.3, -0.1, 0.05 * a as f64)),
        };
        let vm: [Vector3<f64>; 10] =
            std::array::from_fn(|a| speed * Vector3::new(0.05 * a as f64, -0.1, 0.02));
        let velocity = |x: &[f64]| -> [Vector3<f64>; 10] {
            std::array::from_fn(|a| Vector3::new(x[3 * a], x[3 * a + 1], x[3 * a + 2]))
        };
        let residual = |x: &[f64]| -> Vec<f64> {
            let mut local = LocalSystem::default();
            let v = velocity(x);
            let beta: [Vector3<f64>; 10] = std::array::from_fn(|a| v[a] - vm[a]);
            fluid_element(
                reference,
                ev,
                &beta,
                &old,
                None,
                fluid,
                w,
                |_| Vector3::new(1.0, 2.0, 3.0),
                &mut local,
            );
            (0..34)
                .map(|i| {
                    (0..34)
                        .map(|j| local.matrix[i * 34 + j] * x[j])
                        .sum::<f64>()
                        - local.rhs[i]
                })
                .collect()
        };
        let x: Vec<f64> = (0..34)
            .map(|k| speed * (0.6 + (k * 7 % 11) as f64 / 11.0 - 0.4))
            .collect();
        let v = velocity(&x);
        let beta: [Vector3<f64>; 10] = std::array::from_fn(|a| v[a] - vm[a]);
        let mut jac = LocalSystem::default();
        fluid_element(
            reference,
            ev,
            &beta,
            &old,
            Some(&v),
            fluid,
            w,
            |_| Vector3::new(1.0, 2.0, 3.0),
            &mut jac,
        );
        // The Newton form keeps the residual: b' − J x = b − A x.
        let r0 = residual(&x);
        let rj: Vec<f64> = (0..34)
            .map(|i| (0..34).map(|j| jac.matrix[i * 34 + j] * x[j]).sum::<f64>() - jac.rhs[i])
            .collect();
        let scale = r0.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        for (a, b) in r0.iter().zip(&rj) {
            assert!((a - b).abs() < 1e-10 * scale, "{a} vs {b}");
        }
        let eps = 1e-6 * speed;
        let mut worst: f64 = 0.0;
        let mut largest: f64 = 0.0;
        for j in 0..34 {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += eps;
            xm[j] -= eps;
            let (rp, rm) = (residual(&xp), residual(&xm));
            for i in 0..34 {
                let fd = (rp[i] - rm[i]) / (2.0 * eps);
                worst = worst.max((fd - jac.matrix[i * 34 + j]).abs());
                largest = largest.max(fd.abs());
            }
        }
        assert!(
            worst < 1e-6 * largest,
            "speed {speed}: Jacobian off by {worst:e} (entries up to {largest:e})"
        );
    }
}
