//! The wall element kernel: a linear elastic solid (small strain) in velocity form on a P2
//! tetrahedron of the reference (diastolic) configuration, with generalized-α's second-order
//! coefficients applied (method.md eq. 13). For velocity test functions w,
//!
//! ```text
//! c_m ρ_s (w, v) + c_k a(w, v) = (w, f) + ρ_s (w, c_m vⁿ + c_a aⁿ) − a(w, ũⁿ)
//!
//!   a(w, u) = ∫ λ (∇·w)(∇·u) + 2μ_s ε(w):ε(u) dx,
//! ```
//!
//! where c_m = (1 − α_m)/(γΔt), c_a = (1 − α_m)(1 − γ)/γ − α_m, c_k = (1 − α_f)βΔt/γ and
//! ũⁿ = uⁿ + (1 − α_f)(γ − β)Δt/γ vⁿ + (1 − α_f)(γ − 2β)Δt²/(2γ) aⁿ: the displacement at
//! n+1−α_f once the Newmark update (eq. 11) has put u^{n+1} in terms of v^{n+1}. The wall has
//! no pressure: with ν → ½ the P2 displacement's locking is mild (docs/fsi.md says what was
//! measured). The fluid's traction on the lumen is never formed: the fluid and wall rows of a
//! lumen node are one row, so the two tractions cancel in the sum.

use crate::time::GeneralizedAlpha;
use fem::assembler::LocalSystem;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::shape::{tri6_tangents, tri6_values};
use nalgebra::Vector3;
use pipeline::mesh::{SurfaceTag, TaggedMesh};
use std::collections::HashMap;

/// A linear elastic solid: Lamé parameters \[Pa\] and density \[kg/m³\], and the stiffness of the
/// tissue that holds its `outer` surface [Pa/m] (0: traction-free).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solid {
    pub lambda: f64,
    pub mu: f64,
    pub density: f64,
    pub support: f64,
}

impl Solid {
    /// λ = Eν/((1 + ν)(1 − 2ν)), μ_s = E/(2(1 + ν)).
    pub fn from_engineering(youngs_modulus: f64, poisson_ratio: f64, density: f64) -> Solid {
        let (e, nu) = (youngs_modulus, poisson_ratio);
        Solid {
            lambda: e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            mu: e / (2.0 * (1.0 + nu)),
            density,
            support: 0.0,
        }
    }
}

impl Solid {
    /// The wall `w` of a simulation of `case`, its tissue support resolved (eq. 22).
    pub fn of(case: &pipeline::case::Case, w: &pipeline::case::ElasticWall) -> Solid {
        Solid {
            support: case.support_stiffness(w).value,
            ..Solid::from_engineering(w.youngs_modulus, w.poisson_ratio, w.density)
        }
    }
}

/// The time integrator's weights on the wall's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallWeights {
    /// c_m [1/s].
    pub mass: f64,
    /// c_a.
    pub history: f64,
    /// c_k \[s\]: weight of the stiffness on the new velocity.
    pub stiffness: f64,
}

impl WallWeights {
    /// A static solve: the unknown is the displacement itself, K u = f.
    pub const STATIC: WallWeights = WallWeights {
        mass: 0.0,
        history: 0.0,
        stiffness: 1.0,
    };

    /// The wall's weights of `step`: eq. (13) for a generalized-α step, static otherwise.
    pub fn of(step: &crate::time::TimeStep) -> WallWeights {
        match &step.integrator {
            Some(i) => WallWeights::generalized_alpha(&i.wall, i.dt),
            None => WallWeights::STATIC,
        }
    }

    /// The wall's weights for one step of size `dt` of the second-order family (eq. 13).
    pub fn generalized_alpha(ga: &GeneralizedAlpha, dt: f64) -> WallWeights {
        WallWeights {
            mass: ga.mass_weight(dt),
            history: ga.history_acceleration_weight(),
            stiffness: ga.stiffness_weight(dt),
        }
    }
}

/// The last step's wall velocity vⁿ and acceleration aⁿ at an element's nodes, and ũⁿ, the
/// displacement the stiffness acts on (module docs).
#[derive(Debug, Clone, Copy)]
pub struct WallHistory {
    pub velocity: [Vector3<f64>; 10],
    pub acceleration: [Vector3<f64>; 10],
    pub displacement: [Vector3<f64>; 10],
}

impl WallHistory {
    pub const ZERO: WallHistory = WallHistory {
        velocity: [Vector3::new(0.0, 0.0, 0.0); 10],
        acceleration: [Vector3::new(0.0, 0.0, 0.0); 10],
        displacement: [Vector3::new(0.0, 0.0, 0.0); 10],
    };
}

/// Fill `local.matrix` (30 × 30, velocity node-major with 3 components) and `local.rhs` for a
/// wall element whose values `ev` (reference configuration) are current. The caller sets
/// `local.dofs`.
///
/// A_(i,a)(j,c) = c_m ρ_s M_ij δ_ac + c_k [λ ∂_a N_i ∂_c N_j + μ_s (δ_ac ∇N_i·∇N_j + ∂_c N_i ∂_a N_j)],
/// b_(i,a) = Σ_j ρ_s M_ij (c_m vⁿ_j + c_a aⁿ_j)_a − Σ_(j,c) K_(i,a)(j,c) ũⁿ_(j,c).
pub fn wall_element(
    reference: &ReferenceValues,
    ev: &ElementValues,
    old: &WallHistory,
    solid: &Solid,
    w: &WallWeights,
    local: &mut LocalSystem,
) {
    const N: usize = 30;
    local.reset(N);
    let (lambda, mu) = (solid.lambda, solid.mu);
    // Per-point sums: the scalar mass and Laplacian parts (10 × 10) and the 30 × 30 products
    // of gradient components that the λ and transpose terms are made of.
    let mut mass = [[0.0; 10]; 10];
    let mut grad = [[0.0; 30]; 30];
    for q in 0..reference.len() {
        let dx = ev.dx[q];
        let n = &reference.p2[q];
        let g = &ev.grad_p2[q];
        for i in 0..10 {
            for j in 0..10 {
                mass[i][j] += n[i] * n[j] * dx;
            }
        }
        for i in 0..10 {
            for a in 0..3 {
                let gi = g[i][a] * dx;
                for j in 0..10 {
                    for c in 0..3 {
                        grad[3 * i + a][3 * j + c] += gi * g[j][c];
                    }
                }
            }
        }
    }
    let m_w = w.mass * solid.density;
    for i in 0..10 {
        for j in 0..10 {
            let laplace: f64 = (0..3).map(|b| grad[3 * i + b][3 * j + b]).sum();
            for a in 0..3 {
                for c in 0..3 {
                    // grad[(i,a)(j,c)] = ∫ ∂_a N_i ∂_c N_j; grad[(i,c)(j,a)] = ∫ ∂_c N_i ∂_a N_j.
                    let mut k =
                        lambda * grad[3 * i + a][3 * j + c] + mu * grad[3 * i + c][3 * j + a];
                    if a == c {
                        k += mu * laplace;
                    }
                    let row = 3 * i + a;
                    let col = 3 * j + c;
                    let mut value = w.stiffness * k;
                    if a == c {
                        value += m_w * mass[i][j];
                    }
                    local.matrix[row * N + col] = value;
                    local.rhs[row] -= k * old.displacement[j][c];
                    if a == c {
                        local.rhs[row] += solid.density
                            * mass[i][j]
                            * (w.mass * old.velocity[j][a] + w.history * old.acceleration[j][a]);
                    }
                }
            }
        }
    }
}

/// Add the tissue support of the wall element's `outer` faces to its system: the spring
/// traction −k_s u on `outer` enters like the stiffness, on the same displacement u^{n+1−α_f},
///
/// A_(i,a)(j,a) += c_k S_ij,   b_(i,a) −= Σ_j S_ij ũⁿ_(j,a),   S_ij = k_s ∫_outer N_i N_j dA,
///
/// with S (`support`, in the element's node numbering) built once per element.
pub fn add_support(
    support: &[[f64; 10]; 10],
    old: &WallHistory,
    w: &WallWeights,
    local: &mut LocalSystem,
) {
    const N: usize = 30;
    for i in 0..10 {
        for j in 0..10 {
            let s = support[i][j];
            if s == 0.0 {
                continue;
            }
            for a in 0..3 {
                local.matrix[(3 * i + a) * N + 3 * j + a] += w.stiffness * s;
                local.rhs[3 * i + a] -= s * old.displacement[j][a];
            }
        }
    }
}

/// S_ij = k_s ∫ N_i N_j dA over the `outer` faces of the wall cells, in each cell's node
/// numbering, keyed by the cell's position in `cells`; on the reference configuration, like
/// the wall's other terms.
pub fn support_matrices(
    mesh: &TaggedMesh,
    cells: &[usize],
    stiffness: f64,
) -> HashMap<usize, Box<[[f64; 10]; 10]>> {
    let position: HashMap<usize, usize> = cells.iter().enumerate().map(|(e, &t)| (t, e)).collect();
    let rule = QuadratureRule::tri(4);
    let mut out: HashMap<usize, Box<[[f64; 10]; 10]>> = Default::default();
    for f in (0..mesh.faces.len()).filter(|&f| mesh.face_tags[f] == SurfaceTag::OUTER) {
        let t = mesh.face_cells[f] as usize;
        let e = position[&t];
        let local: [usize; 6] = std::array::from_fn(|a| {
            mesh.tets[t]
                .iter()
                .position(|&n| n == mesh.faces[f][a])
                .expect("a face's nodes are its cell's")
        });
        let x = mesh.face_nodes(f);
        let s = out.entry(e).or_insert_with(|| Box::new([[0.0; 10]; 10]));
        for (l, w) in rule.points.iter().zip(&rule.weights) {
            let l = [l[0], l[1], l[2]];
            let (t1, t2) = tri6_tangents(&x, l);
            let da = t1.cross(&t2).norm() * w;
            let n = tri6_values(l);
            for a in 0..6 {
                for b in 0..6 {
                    s[local[a]][local[b]] += stiffness * n[a] * n[b] * da;
                }
            }
        }
    }
    out
}

// The wall alone through the system's assembly on the coarse tube (Lamé, free vibration):
// gmsh meshes it, so `just test-fast` skips the `tube_tests` modules.
#[cfg(test)]
mod tube_tests;

#[cfg(test)]
mod tests {
    use super::*;
    use fem::quadrature::QuadratureRule;
    use pipeline::mesh::TET10_EDGES;

    /// A skewed straight tetrahedron and its element values.
    fn element() -> (ReferenceValues, ElementValues, [[f64; 3]; 10]) {
        let reference = ReferenceValues::new(QuadratureRule::tet_symmetric(5));
        let v = [
            [0.0, 0.0, 0.0],
            [1.2, 0.1, 0.0],
            [0.2, 0.9, 0.1],
            [0.1, 0.3, 1.1],
        ];
        let nodes: [[f64; 3]; 10] = std::array::from_fn(|a| {
            if a < 4 {
                v[a]
            } else {
                let (i, j) = TET10_EDGES[a - 4];
                std::array::from_fn(|c| 0.5 * (v[i][c] + v[j][c]))
            }
        });
        let mut ev = ElementValues::default();
        ev.reinit(&reference, &nodes).unwrap();
        (reference, ev, nodes)
    }

    fn stiffness() -> (Vec<f64>, [[f64; 3]; 10], f64, Solid) {
        let (reference, ev, nodes) = element();
        let solid = Solid::from_engineering(2.0e5, 0.3, 1.0e3);
        let mut local = LocalSystem::default();
        let w = WallWeights {
            mass: 0.0,
            history: 0.0,
            stiffness: 1.0,
        };
        wall_element(&reference, &ev, &WallHistory::ZERO, &solid, &w, &mut local);
        let volume: f64 = ev.dx.iter().sum();
        (local.matrix, nodes, volume, solid)
    }

    fn apply(k: &[f64], u: &[f64]) -> Vec<f64> {
        (0..30)
            .map(|r| (0..30).map(|c| k[r * 30 + c] * u[c]).sum())
            .collect()
    }

    #[test]
    fn rigid_motions_carry_no_force_and_the_stiffness_is_symmetric() {
        let (k, nodes, _, _) = stiffness();
        let scale = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for r in 0..30 {
            for c in 0..30 {
                assert!((k[r * 30 + c] - k[c * 30 + r]).abs() <= 1e-12 * scale);
            }
        }
        let omega = Vector3::new(0.3, -0.7, 0.2);
        let t = Vector3::new(1.0, 2.0, -0.5);
        let u: Vec<f64> = nodes
            .iter()
            .flat_map(|x| {
                let d = t + omega.cross(&Vector3::from(*x));
                [d.x, d.y, d.z]
            })
            .collect();
        let f = apply(&k, &u);
        assert!(f.iter().all(|v| v.abs() <= 1e-10 * scale), "{f:?}");
    }

    /// A uniform strain ε (u = ε x, exact in P2) stores ½ uᵀK u = ½ V (λ tr(ε)² + 2μ ε:ε).
    #[test]
    fn uniform_strain_stores_the_lame_energy() {
        let (k, nodes, volume, solid) = stiffness();
        let e = nalgebra::Matrix3::new(1.0, 0.2, -0.1, 0.2, -0.5, 0.3, -0.1, 0.3, 0.4) * 1e-3;
        let u: Vec<f64> = nodes
            .iter()
            .flat_map(|x| {
                let d = e * Vector3::from(*x);
                [d.x, d.y, d.z]
            })
            .collect();
        let ku = apply(&k, &u);
        let energy: f64 = 0.5 * u.iter().zip(&ku).map(|(a, b)| a * b).sum::<f64>();
        let exact = 0.5 * volume * (solid.lambda * e.trace().powi(2) + 2.0 * solid.mu * e.dot(&e));
        assert!(
            (energy - exact).abs() <= 1e-12 * exact,
            "{energy} vs {exact}"
        );
    }

    /// The mass term integrates ρ_s c_m over the element for each component, and the history
    /// of a uniform velocity is its momentum.
    #[test]
    fn mass_term_integrates_the_density() {
        let (reference, ev, _) = element();
        let solid = Solid::from_engineering(2.0e5, 0.3, 1.0e3);
        let w = WallWeights {
            mass: 10.0,
            history: 0.0,
            stiffness: 0.0,
        };
        let old = WallHistory {
            velocity: [Vector3::new(1.0, 0.0, 0.0); 10],
            ..WallHistory::ZERO
        };
        let mut local = LocalSystem::default();
        wall_element(&reference, &ev, &old, &solid, &w, &mut local);
        let volume: f64 = ev.dx.iter().sum();
        let total: f64 = (0..10)
            .flat_map(|i| (0..10).map(move |j| (i, j)))
            .map(|(i, j)| local.matrix[(3 * i) * 30 + 3 * j])
            .sum();
        let expected = 10.0 * solid.density * volume;
        assert!((total - expected).abs() <= 1e-12 * expected);
        let momentum: f64 = (0..10).map(|i| local.rhs[3 * i]).sum();
        assert!((momentum - expected).abs() <= 1e-12 * expected);
    }
}
