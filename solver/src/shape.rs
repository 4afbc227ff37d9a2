//! The fluid residual's derivative in the mesh (eq. 26): how a fluid element's residual
//! R = A x − b of eq. (12) changes when its nodes move, the mesh velocity moving with them.
//!
//! A displacement δX of the nodes (a P2 field Y, G = ∇Y at a point) changes the element's
//! measure, its gradients and, through v_m = (d − dⁿ)/Δt (17), the advecting velocity:
//!
//! ```text
//! δ(dx) = tr G dx,   δ∇N = −Gᵀ∇N,   δ∇v = −∇v G,   δβ = −Y/Δt,
//! δτ = ∂τ/∂V δV + ∂τ/∂s δs   (V the element's volume, s its mean speed |β|_e, eq. 5),
//! ```
//!
//! with the nodal values (velocity, pressure, the last step's velocity and acceleration)
//! carried by the nodes. [`fluid_shape_derivative`] applies these to every term of the
//! residual the kernel [`crate::fluid::fluid_element`] assembles (with no body force), so that
//! Newton's matrix can carry the geometry's dependence on the wall (eq. 27).

use crate::fluid::{upwind_tau_derivatives, Fluid, History, Weights};
use fem::element::{ElementValues, ReferenceValues};
use nalgebra::{Matrix3, Vector3};

/// ∂R_(r)/∂X_(n,k), rows r the element's 34 unknowns (velocity node-major, then the four
/// pressures), columns 3n + k the position of node n in direction k, for an element whose
/// values `ev` are where the mesh is, advected by `beta` = v_k − v_m at the nodes, at the
/// iterate `velocity` and `pressure`, with the last step's state `old`. `inverse_dt` is the
/// mesh velocity's 1/Δt (0 when the mesh velocity does not follow the nodes: a steady solve).
#[allow(clippy::too_many_arguments)]
pub fn fluid_shape_derivative(
    reference: &ReferenceValues,
    ev: &ElementValues,
    beta: &[Vector3<f64>; 10],
    velocity: &[Vector3<f64>; 10],
    pressure: &[f64; 4],
    old: &History,
    fluid: &Fluid,
    w: &Weights,
    inverse_dt: f64,
    out: &mut [[f64; 30]; 34],
) {
    let (rho, mu) = (fluid.density, fluid.viscosity);
    let nq = reference.len();
    *out = [[0.0; 30]; 34];
    let beta_q: Vec<Vector3<f64>> = (0..nq)
        .map(|q| (0..10).map(|a| beta[a] * reference.p2[q][a]).sum())
        .collect();
    // τ and the element sums it depends on, with their derivatives in X_(n,k):
    // δV = Σ_q ∂_k N_n dx, δ(Σ|β| dx) = Σ_q (|β| ∂_k N_n − β̂_k N_n / Δt) dx.
    let volume: f64 = ev.dx.iter().sum();
    let (mut tau, mut dtau_dv, mut dtau_ds, mut mean) = (0.0, 0.0, 0.0, 0.0);
    if w.stabilisation == crate::fluid::Stabilisation::Upwind {
        mean = (0..nq).map(|q| beta_q[q].norm() * ev.dx[q]).sum::<f64>() / volume;
        (tau, dtau_dv, dtau_ds) = upwind_tau_derivatives(fluid, volume, mean);
    }
    let mut dtau = [[0.0; 3]; 10];
    if tau != 0.0 {
        let (mut d_volume, mut d_sum) = ([[0.0; 3]; 10], [[0.0; 3]; 10]);
        for q in 0..nq {
            let (dx, g, n) = (ev.dx[q], &ev.grad_p2[q], &reference.p2[q]);
            let speed = beta_q[q].norm();
            for a in 0..10 {
                for k in 0..3 {
                    d_volume[a][k] += g[a][k] * dx;
                    let unit = if speed > 0.0 {
                        beta_q[q][k] / speed
                    } else {
                        0.0
                    };
                    d_sum[a][k] += (speed * g[a][k] - unit * n[a] * inverse_dt) * dx;
                }
            }
        }
        for a in 0..10 {
            for k in 0..3 {
                let d_mean = (d_sum[a][k] - mean * d_volume[a][k]) / volume;
                dtau[a][k] = dtau_dv * d_volume[a][k] + dtau_ds * d_mean;
            }
        }
    }
    // U_(i,a) = Σ_q ρ dx (β·∇N_i)(β·∇ṽ)_a, which δτ multiplies.
    let mut upwind_sum = [[0.0; 3]; 10];
    for q in 0..nq {
        let dx = ev.dx[q];
        let n = &reference.p2[q];
        let g = &ev.grad_p2[q];
        let l = fem::element::tet4_values(reference.rule.points[q]);
        let b = beta_q[q];
        let (mut grad_v, mut grad_old) = (Matrix3::zeros(), Matrix3::zeros());
        let (mut value, mut value_old, mut accel_old) =
            (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        for a in 0..10 {
            grad_v += velocity[a] * g[a].transpose(); // (∇v)_ac = ∂_c v_a
            grad_old += old.velocity[a] * g[a].transpose();
            value += velocity[a] * n[a];
            value_old += old.velocity[a] * n[a];
            accel_old += old.acceleration[a] * n[a];
        }
        let p: f64 = (0..4).map(|k| pressure[k] * l[k]).sum();
        // ∇ṽ with ṽ = c_f v + α_f vⁿ: what convection and viscosity act on, old and new.
        let c = w.implicit * grad_v + w.explicit * grad_old;
        let cb = c * b;
        let stress = mu * (c + c.transpose());
        let inertia = rho * (w.mass * (value - value_old) - w.history * accel_old);
        let bg: [f64; 10] = std::array::from_fn(|i| b.dot(&g[i]));
        let wt: [f64; 10] = std::array::from_fn(|i| n[i] + tau * bg[i]);
        let sg: [Vector3<f64>; 10] = std::array::from_fn(|i| stress * g[i]);
        let ctg: [Vector3<f64>; 10] = std::array::from_fn(|i| c.transpose() * g[i]);
        // The integrand of R_(i,a), multiplied by δ(dx)/dx = tr G.
        let f: [Vector3<f64>; 10] =
            std::array::from_fn(|i| inertia * n[i] + rho * wt[i] * cb + sg[i] - p * g[i]);
        let div_v = grad_v.trace();
        let gvt: [Vector3<f64>; 10] = std::array::from_fn(|m| grad_v.transpose() * g[m]);
        for i in 0..10 {
            for a in 0..3 {
                upwind_sum[i][a] += rho * dx * bg[i] * cb[a];
            }
        }
        for m in 0..10 {
            let gm = g[m];
            for k in 0..3 {
                let col = 3 * m + k;
                // δβ·∇ + β·δ∇ on the node's motion: −(N_m/Δt + β·∇N_m) e_k-directed.
                let moved = inverse_dt * n[m] + bg[m];
                let ck = c.column(k);
                for i in 0..10 {
                    let gi = g[i];
                    let gik = gi[k];
                    // The terms of R_(i,a), each as a scalar times a vector in a:
                    // δ(dx): tr G f_i; δw̃ (τ fixed): ρ δw̃_i (β·∇ṽ), δw̃_i = −τ ∂_k N_i (N_m/Δt + β·∇N_m);
                    // δ(β·∇ṽ) and δ stress: −(ρ w̃_i (N_m/Δt + β·∇N_m) + μ ∇N_m·∇N_i) ∂_k ṽ;
                    // −p δ(∂_a N_i) and δ stress: (p ∂_k N_i − μ (∇ṽᵀ∇N_i)_k) ∂_a N_m;
                    // stress · δ∇N_i: −∂_k N_i (S ∇N_m).
                    let s_f = gm[k] * dx;
                    let s_cb = -rho * tau * gik * moved * dx;
                    let s_c = -(rho * wt[i] * moved + mu * gm.dot(&gi)) * dx;
                    let s_g = (p * gik - mu * ctg[i][k]) * dx;
                    let s_s = -gik * dx;
                    let row = 3 * i;
                    for a in 0..3 {
                        out[row + a][col] += s_f * f[i][a]
                            + s_cb * cb[a]
                            + s_c * ck[a]
                            + s_g * gm[a]
                            + s_s * sg[m][a];
                    }
                }
                // Continuity −(L, ∇·v): δ = −L (tr G ∇·v − tr(∇v G)).
                for (kp, lk) in l.iter().enumerate() {
                    out[30 + kp][col] -= lk * (gm[k] * div_v - gvt[m][k]) * dx;
                }
            }
        }
    }
    for i in 0..10 {
        for a in 0..3 {
            for m in 0..10 {
                for k in 0..3 {
                    out[3 * i + a][3 * m + k] += upwind_sum[i][a] * dtau[m][k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::fluid_element;
    use crate::time::GeneralizedAlpha;
    use fem::assembler::LocalSystem;
    use fem::quadrature::QuadratureRule;

    /// The kernels' straight test element with two edges curved.
    fn nodes() -> [[f64; 3]; 10] {
        let mut x = crate::fluid::tests::element();
        x[5][0] += 0.04;
        x[8][2] -= 0.03;
        x
    }

    /// The element residual A(β) x − b(β) at node positions `x` and mesh velocity `vm`.
    fn residual(
        reference: &ReferenceValues,
        x: &[[f64; 3]; 10],
        state: &[f64; 34],
        vm: &[Vector3<f64>; 10],
        old: &History,
        fluid: &Fluid,
        w: &Weights,
    ) -> Vec<f64> {
        let mut ev = ElementValues::default();
        ev.reinit(reference, x).unwrap();
        let v: [Vector3<f64>; 10] =
            std::array::from_fn(|a| Vector3::new(state[3 * a], state[3 * a + 1], state[3 * a + 2]));
        let beta: [Vector3<f64>; 10] = std::array::from_fn(|a| v[a] - vm[a]);
        let mut local = LocalSystem::default();
        fluid_element(
            reference,
            &ev,
            &beta,
            old,
            None,
            fluid,
            w,
            |_| Vector3::zeros(),
            &mut local,
        );
        (0..34)
            .map(|i| {
                (0..34)
                    .map(|j| local.matrix[i * 34 + j] * state[j])
                    .sum::<f64>()
                    - local.rhs[i]
            })
            .collect()
    }

    fn case(speed: f64) -> ([f64; 34], [Vector3<f64>; 10], History) {
        let state: [f64; 34] = std::array::from_fn(|k| {
            if k < 30 {
                speed * (0.6 + 0.3 * ((k * 7 % 11) as f64 / 11.0 - 0.4))
            } else {
                5e3 + 800.0 * (k as f64 - 31.5)
            }
        });
        let vm: [Vector3<f64>; 10] =
            std::array::from_fn(|a| speed * Vector3::new(0.05 * a as f64, -0.1, 0.02));
        let old = History {
            velocity: std::array::from_fn(|a| speed * Vector3::new(0.5, 0.1 * a as f64, -0.2)),
            acceleration: std::array::from_fn(|a| Vector3::new(0.3, -0.1, 0.05 * a as f64)),
        };
        (state, vm, old)
    }

    /// The shape derivative is the residual's: central differences that move node (n, k) by ε
    /// and its mesh velocity by ε/Δt, with upwinding on (both of τ's branches: a slow and a fast
    /// flow) and the αf history nonzero.
    #[test]
    fn shape_derivative_matches_finite_differences() {
        let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
        let fluid = Fluid {
            density: 1000.0,
            viscosity: 4e-3,
        };
        let dt = 1e-2;
        let ga = GeneralizedAlpha::first_order(0.5);
        let w = Weights::generalized_alpha(&ga, dt, crate::fluid::Stabilisation::Upwind);
        let x0 = nodes();
        for speed in [1e-5, 0.5] {
            let (state, vm, old) = case(speed);
            let v: [Vector3<f64>; 10] = std::array::from_fn(|a| {
                Vector3::new(state[3 * a], state[3 * a + 1], state[3 * a + 2])
            });
            let beta: [Vector3<f64>; 10] = std::array::from_fn(|a| v[a] - vm[a]);
            let pressure: [f64; 4] = std::array::from_fn(|k| state[30 + k]);
            let mut ev = ElementValues::default();
            ev.reinit(&reference, &x0).unwrap();
            let mut exact = [[0.0; 30]; 34];
            fluid_shape_derivative(
                &reference,
                &ev,
                &beta,
                &v,
                &pressure,
                &old,
                &fluid,
                &w,
                1.0 / dt,
                &mut exact,
            );
            let eps = 1e-6;
            let (mut worst, mut largest) = (0.0f64, 0.0f64);
            for m in 0..10 {
                for k in 0..3 {
                    let shifted = |s: f64| {
                        let mut x = x0;
                        x[m][k] += s;
                        let mut vm = vm;
                        vm[m][k] += s / dt;
                        residual(&reference, &x, &state, &vm, &old, &fluid, &w)
                    };
                    let (rp, rm) = (shifted(eps), shifted(-eps));
                    for r in 0..34 {
                        let fd = (rp[r] - rm[r]) / (2.0 * eps);
                        worst = worst.max((fd - exact[r][3 * m + k]).abs());
                        largest = largest.max(fd.abs());
                    }
                }
            }
            assert!(
                worst < 1e-6 * largest,
                "speed {speed}: off by {worst:e} (entries up to {largest:e})"
            );
        }
    }
}
