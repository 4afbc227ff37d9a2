//! The consistent streamline-upwind/Petrov–Galerkin term (method.md eq. 5b), added to a fluid
//! element's system after [`crate::fluid::fluid_element`] (which then carries no upwinding):
//!
//! ```text
//! Σ_e ( τ β·∇w, r ),   r = ρ (c_m v − c_m vⁿ − c_a aⁿ) + ρ (∇ṽ) β + ∇p − μ (Δṽ + ∇(∇·ṽ)) − f,
//! ṽ = c_f v + α_f vⁿ,   τ = [ (2/Δt)² + (2|β|_e/h)² + (C_I ν/h²)² ]^(−1/2),
//! ```
//!
//! r the momentum equation's strong residual at the generalized-α stage (it vanishes for the
//! exact solution, so the term is consistent), h half the diameter of the element's
//! equal-volume sphere (the P2 element's nodal spacing), C_I = 12, ν = μ/ρ, |β|_e the element
//! mean of |β| as in eq. (5). The second derivatives are those of the curved element
//! ([`fem::element::ElementValues::reinit_with_hessians`]).
//!
//! With Newton's iterate (v_k, p_k) the matrix also carries the term's derivative in v through
//! β: the test function's, τ (δv·∇w, r); the residual's convection, τ (β·∇w, ρ (∇ṽ) δv); and τ's,
//! through |β|_e. Its derivative in the mesh's motion is left out (Newton on a moving mesh is
//! then inexact in this term alone).

use crate::fluid::{p, v, Fluid, History, Weights};
use fem::assembler::LocalSystem;
use fem::element::{ElementValues, ReferenceValues};
use nalgebra::{Matrix3, Vector3};

/// C_I of τ (eq. 5b).
const C_I: f64 = 12.0;

/// τ of eq. (5b) and dτ/ds for an element of volume `volume` with mean speed `s`, for steps
/// of 1/`inverse_dt` (0: steady).
pub fn supg_tau(fluid: &Fluid, volume: f64, s: f64, inverse_dt: f64) -> (f64, f64) {
    let h = 0.5 * (6.0 * volume / std::f64::consts::PI).cbrt();
    let nu = fluid.viscosity / fluid.density;
    let (a, b, c) = (2.0 * inverse_dt, 2.0 * s / h, C_I * nu / (h * h));
    let tau = 1.0 / (a * a + b * b + c * c).sqrt();
    (tau, -tau.powi(3) * (2.0 / h).powi(2) * s)
}

/// Add eq. (5b) to `local` (34 × 34, as [`crate::fluid::fluid_element`] filled it) for an
/// element whose values `ev` carry the P2 Hessians; `newton` the iterate's velocity at the
/// nodes and pressure at the vertices.
#[allow(clippy::too_many_arguments)]
pub fn add_supg(
    reference: &ReferenceValues,
    ev: &ElementValues,
    beta: &[Vector3<f64>; 10],
    old: &History,
    newton: Option<(&[Vector3<f64>; 10], &[f64; 4])>,
    fluid: &Fluid,
    w: &Weights,
    force: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    local: &mut LocalSystem,
) {
    const N: usize = 34;
    assert_eq!(ev.hess_p2.len(), reference.len(), "SUPG needs the Hessians");
    let (rho, mu) = (fluid.density, fluid.viscosity);
    let nq = reference.len();
    let beta_at =
        |q: usize| -> Vector3<f64> { (0..10).map(|a| beta[a] * reference.p2[q][a]).sum() };
    let (volume, mean) = crate::fluid::mean_speed(reference, ev, beta);
    let (tau, dtau_ds) = supg_tau(fluid, volume, mean, w.inverse_dt);
    let (cm, cf, af) = (w.mass, w.implicit, w.explicit);
    let mut matrix = [[0.0; N]; 30];
    let mut rhs = [0.0; 30];
    // Newton: U_(i,a) = Σ_q dx (β·∇N_i) r_a and ∂s/∂v_(j,c), for τ's derivative.
    let mut upwind_sum = [[0.0; 3]; 10];
    let mut ds_dv = [[0.0; 3]; 10];
    // Newton's terms in the velocity columns, apart from the Oseen operator.
    let mut newton_block = [[0.0; 30]; 30];
    for q in 0..nq {
        let dx = ev.dx[q];
        let n2 = &reference.p2[q];
        let g2 = &ev.grad_p2[q];
        let h2 = &ev.hess_p2[q];
        let g1 = &ev.grad_p1[q];
        let b = beta_at(q);
        let bg: [f64; 10] = std::array::from_fn(|j| b.dot(&g2[j]));
        let lap: [f64; 10] = std::array::from_fn(|j| h2[j].trace());
        // The step's operator on the unknown (j, c), row component a:
        // δ_ac (ρ c_m N_j + ρ c_f β·∇N_j − μ c_f ΔN_j) − μ c_f ∂_a∂_c N_j.
        let op = |a: usize, j: usize, c: usize| -> f64 {
            let diagonal = if a == c {
                rho * cm * n2[j] + rho * cf * bg[j] - mu * cf * lap[j]
            } else {
                0.0
            };
            diagonal - mu * cf * h2[j][(a, c)]
        };
        // What is known: ρ (c_m vⁿ + c_a aⁿ) − α_f [ρ (∇vⁿ) β − μ (Δvⁿ + ∇(∇·vⁿ))] + f.
        let (mut inertia, mut grad_old, mut viscous_old) =
            (Vector3::zeros(), Matrix3::zeros(), Vector3::zeros());
        for m in 0..10 {
            let vo = old.velocity[m];
            inertia += (cm * vo + w.history * old.acceleration[m]) * n2[m];
            grad_old += vo * g2[m].transpose();
            viscous_old += vo * lap[m] + h2[m] * vo;
        }
        let known = rho * inertia - af * (rho * grad_old * b - mu * viscous_old) + force(&ev.x[q]);
        for i in 0..10 {
            let wi = tau * bg[i] * dx;
            for a in 0..3 {
                let row = &mut matrix[v(i, a)];
                for j in 0..10 {
                    for c in 0..3 {
                        row[v(j, c)] += wi * op(a, j, c);
                    }
                }
                for k in 0..4 {
                    row[p(k)] += wi * g1[k][a];
                }
                rhs[v(i, a)] += wi * known[a];
            }
        }
        if let Some((vk, pk)) = newton {
            // The residual at the iterate, and ∇ṽ with ṽ = c_f v_k + α_f vⁿ.
            let mut grad_tilde = Matrix3::zeros();
            let mut r = -known;
            for m in 0..10 {
                grad_tilde += (cf * vk[m] + af * old.velocity[m]) * g2[m].transpose();
                for a in 0..3 {
                    for c in 0..3 {
                        r[a] += op(a, m, c) * vk[m][c];
                    }
                }
            }
            for k in 0..4 {
                r += g1[k] * pk[k];
            }
            for i in 0..10 {
                for a in 0..3 {
                    let row = &mut newton_block[v(i, a)];
                    for j in 0..10 {
                        for c in 0..3 {
                            let test = tau * n2[j] * g2[i][c] * r[a];
                            let convection = tau * bg[i] * rho * n2[j] * grad_tilde[(a, c)];
                            row[v(j, c)] += (test + convection) * dx;
                        }
                    }
                    upwind_sum[i][a] += dx * bg[i] * r[a];
                }
            }
            let speed = b.norm();
            if speed > 0.0 {
                for j in 0..10 {
                    for c in 0..3 {
                        ds_dv[j][c] += b[c] / speed * n2[j] * dx / volume;
                    }
                }
            }
        }
    }
    if let Some((vk, _)) = newton {
        // τ's derivative; b gains Newton's terms at v_k so that b − A x_k stays the residual.
        let xk: [f64; 30] = std::array::from_fn(|k| vk[k / 3][k % 3]);
        for r in 0..30 {
            for c in 0..30 {
                let (i, a, j, k) = (r / 3, r % 3, c / 3, c % 3);
                newton_block[r][c] += dtau_ds * upwind_sum[i][a] * ds_dv[j][k];
            }
            for c in 0..30 {
                matrix[r][c] += newton_block[r][c];
            }
            rhs[r] += (0..30).map(|c| newton_block[r][c] * xk[c]).sum::<f64>();
        }
    }
    for (r, row) in matrix.iter().enumerate() {
        for (c, value) in row.iter().enumerate() {
            local.matrix[r * N + c] += value;
        }
        local.rhs[r] += rhs[r];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::{fluid_element, Stabilisation};
    use crate::time::GeneralizedAlpha;
    use fem::quadrature::QuadratureRule;

    fn curved() -> [[f64; 3]; 10] {
        let mut nodes = crate::fluid::tests::element();
        nodes[5][0] += 0.05;
        nodes[9][1] -= 0.04;
        nodes
    }

    fn fluid() -> Fluid {
        Fluid {
            density: 1000.0,
            viscosity: 4e-3,
        }
    }

    /// The factored term agrees with the term-by-term one on a curved element, steady and
    /// transient with history.
    #[test]
    fn supg_matches_the_term_by_term_form() {
        let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
        let mut ev = ElementValues::default();
        ev.reinit_with_hessians(&reference, &curved()).unwrap();
        let beta: [Vector3<f64>; 10] =
            std::array::from_fn(|a| Vector3::new(0.3 + 0.1 * a as f64, -0.2, 0.05 * a as f64));
        let old = History {
            velocity: std::array::from_fn(|a| Vector3::new(1.0, 0.2 * a as f64, -0.1)),
            acceleration: std::array::from_fn(|a| Vector3::new(0.0, 0.5, 0.1 * a as f64)),
        };
        let force = |x: &Vector3<f64>| Vector3::new(x[1], 1.0, -x[0]);
        let ga = GeneralizedAlpha::first_order(0.5);
        let steady = Weights {
            stabilisation: Stabilisation::Supg,
            ..Weights::STEADY
        };
        for w in [
            steady,
            Weights::generalized_alpha(&ga, 1e-3, Stabilisation::Supg),
        ] {
            let (mut fast, mut naive) = (LocalSystem::default(), LocalSystem::default());
            fast.reset(34);
            naive.reset(34);
            add_supg(
                &reference,
                &ev,
                &beta,
                &old,
                None,
                &fluid(),
                &w,
                force,
                &mut fast,
            );
            crate::weak_form::supg_by_terms(
                &reference,
                &ev,
                &beta,
                &old,
                &fluid(),
                &w,
                force,
                &mut naive,
            );
            let scale = naive.matrix.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            assert!(scale > 0.0);
            for (a, b) in fast.matrix.iter().zip(&naive.matrix) {
                assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
            }
            let scale = naive.rhs.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            for (a, b) in fast.rhs.iter().zip(&naive.rhs) {
                assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
            }
        }
    }

    /// With SUPG, Newton's matrix is the derivative of the element residual in v and p
    /// (central differences in every direction), slow and fast flow, with history and a
    /// moving mesh's velocity in β.
    #[test]
    fn supg_newton_matrix_is_the_derivative_of_the_residual() {
        let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
        let mut ev = ElementValues::default();
        ev.reinit_with_hessians(&reference, &curved()).unwrap();
        let w = Weights {
            mass: 50.0,
            history: -0.3,
            implicit: 0.7,
            explicit: 0.3,
            stabilisation: Stabilisation::Supg,
            inverse_dt: 100.0,
        };
        for speed in [1e-4, 0.3] {
            let old = History {
                velocity: std::array::from_fn(|a| speed * Vector3::new(0.5, 0.1 * a as f64, -0.2)),
                acceleration: std::array::from_fn(|a| Vector3::new(0.3, -0.1, 0.05 * a as f64)),
            };
            let vm: [Vector3<f64>; 10] =
                std::array::from_fn(|a| speed * Vector3::new(0.05 * a as f64, -0.1, 0.02));
            let force = |_: &Vector3<f64>| Vector3::new(1.0, 2.0, 3.0);
            let split = |x: &[f64]| -> ([Vector3<f64>; 10], [f64; 4]) {
                (
                    std::array::from_fn(|a| Vector3::new(x[3 * a], x[3 * a + 1], x[3 * a + 2])),
                    std::array::from_fn(|k| x[30 + k]),
                )
            };
            let system = |x: &[f64], newton: bool| -> LocalSystem {
                let (v, p) = split(x);
                let beta: [Vector3<f64>; 10] = std::array::from_fn(|a| v[a] - vm[a]);
                let mut local = LocalSystem::default();
                let it = newton.then_some(&v);
                fluid_element(
                    &reference,
                    &ev,
                    &beta,
                    &old,
                    it,
                    &fluid(),
                    &w,
                    force,
                    &mut local,
                );
                let it = newton.then_some((&v, &p));
                add_supg(
                    &reference,
                    &ev,
                    &beta,
                    &old,
                    it,
                    &fluid(),
                    &w,
                    force,
                    &mut local,
                );
                local
            };
            let apply = |l: &LocalSystem, x: &[f64]| -> Vec<f64> {
                (0..34)
                    .map(|i| (0..34).map(|j| l.matrix[i * 34 + j] * x[j]).sum::<f64>() - l.rhs[i])
                    .collect()
            };
            let residual = |x: &[f64]| apply(&system(x, false), x);
            let x: Vec<f64> = (0..34)
                .map(|k| {
                    speed * (0.6 + (k * 7 % 11) as f64 / 11.0 - 0.4)
                        + if k >= 30 { 3.0 * k as f64 } else { 0.0 }
                })
                .collect();
            let jac = system(&x, true);
            let (r0, rj) = (residual(&x), apply(&jac, &x));
            let scale = r0.iter().fold(0.0f64, |m, r| m.max(r.abs()));
            for (a, b) in r0.iter().zip(&rj) {
                assert!((a - b).abs() < 1e-10 * scale, "{a} vs {b}");
            }
            let (mut worst, mut largest) = (0.0f64, 0.0f64);
            for j in 0..34 {
                let eps = 1e-6 * x[j].abs().max(speed);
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
}
