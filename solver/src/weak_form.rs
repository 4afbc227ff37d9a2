//! The fluid's weak form, eq. (3) with the generalized-α weights of eq. (12) and the
//! streamline-upwind test function of eq. (5), written term by term per pair of basis
//! functions: slow and plain, the reference the factored kernel
//! [`fluid_element`](crate::fluid::fluid_element) is tested against.
//!
//! For the velocity basis functions N_i (P2, times a unit vector e_a) and the pressure basis
//! functions ψ_k (P1), at each quadrature point with advecting velocity β:
//!
//! ```text
//! inertia        c_m ρ (N_i, N_j) δ_ac                         (12)
//! convection     c_f ρ (w̃_i, β·∇N_j) δ_ac, w̃_i = N_i + τ β·∇N_i   (3), (5)
//! viscosity      c_f μ [(∇N_i, ∇N_j) δ_ac + ∂_c N_i ∂_a N_j]      (3), symmetric gradient
//! pressure       −(∂_a N_i, ψ_k), and its transpose: continuity  (3)
//! right side     (N_i, f + ρ (c_m vⁿ + c_a aⁿ))
//!                − α_f [ρ (w̃_i, β·∇vⁿ) + μ (∇N_i, ∇vⁿ + ∇vⁿᵀ)]  (12)
//! ```

use crate::fluid::{p, upwind_tau, v, Fluid, History, Weights};
use fem::assembler::LocalSystem;
use fem::element::{ElementValues, ReferenceValues};
use nalgebra::{Matrix3, Vector3};

/// The element matrix and right-hand side of the fluid's step, eq. (3) with (5) and (12), one
/// weak-form term per line; `beta` is the advecting velocity at the nodes, `old` the last
/// step's velocity and acceleration, `force` the body force density at a point.
#[allow(clippy::too_many_arguments)]
pub fn fluid_element_by_terms(
    reference: &ReferenceValues,
    ev: &ElementValues,
    beta: &[Vector3<f64>; 10],
    old: &History,
    fluid: &Fluid,
    w: &Weights,
    force: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    local: &mut LocalSystem,
) {
    local.reset(34);
    let (rho, mu) = (fluid.density, fluid.viscosity);
    let nq = reference.len();
    let beta_q: Vec<Vector3<f64>> = (0..nq)
        .map(|q| (0..10).map(|a| beta[a] * reference.p2[q][a]).sum())
        .collect();
    // τ of eq. (5), from the element's volume and mean |β|.
    let tau = if w.stabilisation == crate::fluid::Stabilisation::Upwind {
        let volume: f64 = ev.dx.iter().sum();
        let mean = (0..nq).map(|q| beta_q[q].norm() * ev.dx[q]).sum::<f64>() / volume;
        upwind_tau(fluid, volume, mean)
    } else {
        0.0
    };
    for q in 0..nq {
        let dx = ev.dx[q];
        let n = &reference.p2[q];
        let grad = &ev.grad_p2[q];
        let psi = fem::element::tet4_values(reference.rule.points[q]);
        let b = beta_q[q];
        let b_grad: [f64; 10] = std::array::from_fn(|j| b.dot(&grad[j]));
        // The last step at this point: vⁿ, aⁿ and (∇vⁿ)_ac = ∂_c vⁿ_a.
        let (mut v_old, mut a_old, mut grad_old) =
            (Vector3::zeros(), Vector3::zeros(), Matrix3::zeros());
        for a in 0..10 {
            v_old += old.velocity[a] * n[a];
            a_old += old.acceleration[a] * n[a];
            grad_old += old.velocity[a] * grad[a].transpose();
        }
        let f = force(&ev.x[q]);
        for i in 0..10 {
            let w_tilde = n[i] + tau * b_grad[i];
            for j in 0..10 {
                let inertia = w.mass * rho * n[i] * n[j]; // (12)
                let convection = w.implicit * rho * w_tilde * b_grad[j]; // (3), (5)
                let viscosity = w.implicit * mu * grad[i].dot(&grad[j]); // (3)
                for a in 0..3 {
                    *local.entry(v(i, a), v(j, a)) += (inertia + convection + viscosity) * dx;
                    for c in 0..3 {
                        let transpose = w.implicit * mu * grad[i][c] * grad[j][a]; // (3): ∇vᵀ
                        *local.entry(v(i, a), v(j, c)) += transpose * dx;
                    }
                }
            }
            for k in 0..4 {
                for a in 0..3 {
                    let divergence = -grad[i][a] * psi[k]; // (3)
                    *local.entry(v(i, a), p(k)) += divergence * dx; // pressure gradient
                    *local.entry(p(k), v(i, a)) += divergence * dx; // continuity
                }
            }
            let body = f * n[i]; // (3)
            let inertia = rho * (w.mass * v_old + w.history * a_old) * n[i]; // (12)
            let convection = -w.explicit * rho * (grad_old * b) * w_tilde; // (12), (5)
            let viscosity = -w.explicit * mu * (grad_old + grad_old.transpose()) * grad[i]; // (12)
            for a in 0..3 {
                local.rhs[v(i, a)] += (body + inertia + convection + viscosity)[a] * dx;
            }
        }
    }
}

/// Eq. (5b) added to `local`, one term per line per pair of basis functions: the residual
/// r(N_j e_c) of each unknown and r's known part, tested with τ β·∇N_i; the reference
/// [`add_supg`](crate::supg::add_supg) is tested against (Oseen form: τ and β fixed).
#[allow(clippy::too_many_arguments)]
pub fn supg_by_terms(
    reference: &ReferenceValues,
    ev: &ElementValues,
    beta: &[Vector3<f64>; 10],
    old: &History,
    fluid: &Fluid,
    w: &Weights,
    force: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    local: &mut LocalSystem,
) {
    let (rho, mu) = (fluid.density, fluid.viscosity);
    let nq = reference.len();
    let beta_q: Vec<Vector3<f64>> = (0..nq)
        .map(|q| (0..10).map(|a| beta[a] * reference.p2[q][a]).sum())
        .collect();
    let volume: f64 = ev.dx.iter().sum();
    let mean = (0..nq).map(|q| beta_q[q].norm() * ev.dx[q]).sum::<f64>() / volume;
    let tau = crate::supg::supg_tau(fluid, volume, mean, w.inverse_dt).0;
    for q in 0..nq {
        let dx = ev.dx[q];
        let n = &reference.p2[q];
        let grad = &ev.grad_p2[q];
        let hess = &ev.hess_p2[q];
        let b = beta_q[q];
        for i in 0..10 {
            let test = tau * b.dot(&grad[i]) * dx; // τ β·∇N_i
            for a in 0..3 {
                for j in 0..10 {
                    for c in 0..3 {
                        let e_ac = if a == c { 1.0 } else { 0.0 };
                        let inertia = rho * w.mass * n[j] * e_ac; // ρ c_m v
                        let convection = rho * w.implicit * b.dot(&grad[j]) * e_ac; // ρ c_f (∇v) β
                        let laplacian = -mu * w.implicit * hess[j].trace() * e_ac; // −μ c_f Δv
                        let grad_div = -mu * w.implicit * hess[j][(a, c)]; // −μ c_f ∇(∇·v)
                        *local.entry(v(i, a), v(j, c)) +=
                            test * (inertia + convection + laplacian + grad_div);
                    }
                }
                for k in 0..4 {
                    *local.entry(v(i, a), p(k)) += test * ev.grad_p1[q][k][a]; // ∇p
                }
                let mut known = force(&ev.x[q])[a];
                for m in 0..10 {
                    let (vo, ao) = (old.velocity[m], old.acceleration[m]);
                    known += rho * (w.mass * vo[a] + w.history * ao[a]) * n[m]; // ρ(c_m vⁿ + c_a aⁿ)
                    known -= w.explicit * rho * b.dot(&grad[m]) * vo[a]; // −α_f ρ (∇vⁿ) β
                    known += w.explicit * mu * hess[m].trace() * vo[a]; // α_f μ Δvⁿ
                    known += w.explicit * mu * (hess[m] * vo)[a]; // α_f μ ∇(∇·vⁿ)
                }
                local.rhs[v(i, a)] += test * known;
            }
        }
    }
}
