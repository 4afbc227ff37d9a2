//! The fluid element kernel: one Oseen (Picard) linearisation of the ALE Navier–Stokes
//! equations on a P2/P1 tetrahedron, with the time-integrator's coefficients applied.
//!
//! With advecting velocity β = v_k − v_m (the last iterate minus the mesh velocity), the
//! element contributes, for velocity test functions w and pressure test functions q,
//!
//!   c_m ρ (w, v) + c_f [ ρ (w̃, β·∇v) + μ (∇w, ∇v + ∇vᵀ) ] − (∇·w, p) − (q, ∇·v) = (w, f)
//!
//! where c_m = (1 − α_m)/(γ Δt) and c_f = 1 − α_f for generalized-α (method.md eq. 12; both
//! 0 and 1 for a steady solve), and w̃ = w + τ β·∇w is the streamline-upwind weight of the
//! paper's eq. (5) applied to the convection term only: τ = α h_e / (2 |β|_e), α = γ_e/6 for a
//! cell Péclet number γ_e = ρ |β|_e h_e / (2μ) below 3 and 1/2 above, with h_e the diameter of
//! the sphere of the element's volume and |β|_e the element mean of |β|.

use fem::assembler::LocalSystem;
use fem::element::{ElementValues, ReferenceValues};
use nalgebra::Vector3;

/// Fluid properties [kg/m³, Pa·s].
#[derive(Debug, Clone, Copy)]
pub struct Fluid {
    pub density: f64,
    pub viscosity: f64,
}

/// The time integrator's weights on the element's terms.
#[derive(Debug, Clone, Copy)]
pub struct Weights {
    /// c_m: weight of the mass term [1/s].
    pub mass: f64,
    /// c_f: weight of convection and viscosity.
    pub implicit: f64,
    /// Apply the streamline-upwind weight (eq. 5).
    pub upwind: bool,
}

impl Weights {
    pub const STEADY: Weights = Weights {
        mass: 0.0,
        implicit: 1.0,
        upwind: true,
    };
}

/// Streamline-upwind parameter τ = α h_e/(2|β|_e) of eq. (5) for one element.
pub fn upwind_tau(fluid: &Fluid, volume: f64, mean_speed: f64) -> f64 {
    if mean_speed <= 0.0 {
        return 0.0;
    }
    let h = (6.0 * volume / std::f64::consts::PI).cbrt();
    let peclet = fluid.density * mean_speed * h / (2.0 * fluid.viscosity);
    let alpha = if peclet < 3.0 { peclet / 6.0 } else { 0.5 };
    alpha * h / (2.0 * mean_speed)
}

/// Local dof order of a fluid element (as [`fem::dofmap::DofMap::element_dofs`]): velocity
/// node-major with 3 components, then 4 pressures.
#[inline]
fn v(node: usize, c: usize) -> usize {
    3 * node + c
}
#[inline]
fn p(vertex: usize) -> usize {
    30 + vertex
}

/// Fill `local.matrix` (34 × 34) and `local.rhs` for a fluid element whose values `ev` are
/// current, with advecting velocity `beta` at its 10 nodes and body force `force(x)`. The
/// caller sets `local.dofs`.
pub fn fluid_element(
    reference: &ReferenceValues,
    ev: &ElementValues,
    beta: &[Vector3<f64>; 10],
    fluid: &Fluid,
    w: &Weights,
    force: impl Fn(&Vector3<f64>) -> Vector3<f64>,
    local: &mut LocalSystem,
) {
    const N: usize = 34;
    local.reset(N);
    let (rho, mu) = (fluid.density, fluid.viscosity);
    let nq = reference.len();
    let b_q: Vec<Vector3<f64>> = (0..nq)
        .map(|q| (0..10).map(|a| beta[a] * reference.p2[q][a]).sum())
        .collect();
    let tau = if w.upwind {
        let volume: f64 = ev.dx.iter().sum();
        let mean = (0..nq).map(|q| b_q[q].norm() * ev.dx[q]).sum::<f64>() / volume;
        upwind_tau(fluid, volume, mean)
    } else {
        0.0
    };
    let m = &mut local.matrix;
    for q in 0..nq {
        let dx = ev.dx[q];
        let n2 = &reference.p2[q];
        let g2 = &ev.grad_p2[q];
        let n1 = fem::element::tet4_values(reference.rule.points[q]);
        let b = b_q[q];
        // β·∇N_j, once per point.
        let bg: [f64; 10] = std::array::from_fn(|j| b.dot(&g2[j]));
        let f = force(&ev.x[q]);
        for i in 0..10 {
            let wt = n2[i] + tau * bg[i]; // w̃ for the convection term
            for j in 0..10 {
                let diag = w.mass * rho * n2[i] * n2[j]
                    + w.implicit * (rho * wt * bg[j] + mu * g2[i].dot(&g2[j]));
                for a in 0..3 {
                    m[v(i, a) * N + v(j, a)] += diag * dx;
                    for c in 0..3 {
                        // μ ∂_c w_a ∂_a v_c: the transpose part of the symmetric gradient.
                        m[v(i, a) * N + v(j, c)] += w.implicit * mu * g2[i][c] * g2[j][a] * dx;
                    }
                }
            }
            for k in 0..4 {
                for a in 0..3 {
                    let div = -g2[i][a] * n1[k] * dx;
                    m[v(i, a) * N + p(k)] += div;
                    m[p(k) * N + v(i, a)] += div;
                }
            }
            for a in 0..3 {
                local.rhs[v(i, a)] += f[a] * n2[i] * dx;
            }
        }
    }
}
