//! The Taylor–Hood pair on curved tetrahedra: the 10-node quadratic element (velocity, and the
//! geometry: isoparametric) and the 4-node linear element (pressure), evaluated at the points of
//! a quadrature rule. [`ElementValues`] is computed once per element and rule, so a kernel's
//! weak-form terms are one line each over its arrays.

use crate::quadrature::QuadratureRule;
use crate::shape::{tet10_dn_dl, tet10_values};
use nalgebra::{Matrix3, Vector3};
use pipeline::mesh::{Point, TET10_EDGES};

/// Reference-element data that do not depend on the element: basis values and barycentric
/// gradients at each quadrature point.
#[derive(Debug, Clone)]
pub struct ReferenceValues {
    pub rule: QuadratureRule,
    /// P2 values N_i at each point.
    pub p2: Vec<[f64; 10]>,
    /// ∂N_i/∂ξ_c (ξ = L1, L2, L3) at each point.
    pub dp2: Vec<[[f64; 3]; 10]>,
}

impl ReferenceValues {
    pub fn new(rule: QuadratureRule) -> ReferenceValues {
        let p2 = rule.points.iter().map(|&l| tet10_values(l)).collect();
        let dp2 = rule
            .points
            .iter()
            .map(|&l| tet10_dn_dl(l).map(|d| [d[1] - d[0], d[2] - d[0], d[3] - d[0]]))
            .collect();
        ReferenceValues { rule, p2, dp2 }
    }

    pub fn len(&self) -> usize {
        self.rule.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rule.is_empty()
    }
}

/// P1 values at barycentric point `l`: the barycentric coordinates themselves.
pub fn tet4_values(l: [f64; 4]) -> [f64; 4] {
    l
}

/// ∂L_i/∂ξ_c of the P1 basis (constant).
pub const TET4_DXI: [[f64; 3]; 4] = [
    [-1.0, -1.0, -1.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
];

/// One element's values at the quadrature points: measure dx = w |det J|, physical gradients of
/// the P2 and P1 bases (∇N = J⁻ᵀ ∇_ξ N).
#[derive(Debug, Clone, Default)]
pub struct ElementValues {
    pub dx: Vec<f64>,
    pub grad_p2: Vec<[Vector3<f64>; 10]>,
    pub grad_p1: Vec<[Vector3<f64>; 4]>,
    /// Physical position of each quadrature point.
    pub x: Vec<Vector3<f64>>,
    /// Second derivatives ∂²N_i/∂x_c∂x_d of the P2 functions at each point, filled by
    /// [`ElementValues::reinit_with_hessians`] only (empty otherwise).
    pub hess_p2: Vec<[Matrix3<f64>; 10]>,
}

/// ∂²N_i/∂ξ_c∂ξ_d of the P2 functions (constant on the reference element), ξ = (L1, L2, L3).
fn tet10_hessians_xi() -> [Matrix3<f64>; 10] {
    // In barycentric coordinates: ∂²(L_i(2L_i − 1))/∂L_i² = 4, ∂²(4 L_a L_b)/∂L_a∂L_b = 4.
    let mut h = [[[0.0; 4]; 4]; 10];
    for (i, hi) in h.iter_mut().enumerate().take(4) {
        hi[i][i] = 4.0;
    }
    for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
        h[4 + k][a][b] = 4.0;
        h[4 + k][b][a] = 4.0;
    }
    // ∂/∂ξ_c = ∂/∂L_{c+1} − ∂/∂L_0.
    h.map(|l| Matrix3::from_fn(|c, d| l[c + 1][d + 1] - l[c + 1][0] - l[0][d + 1] + l[0][0]))
}

impl ElementValues {
    /// Fill for an element with nodes `nodes`; `None` if the map is singular or inverted at a
    /// quadrature point (the caller names the element).
    pub fn reinit(&mut self, reference: &ReferenceValues, nodes: &[Point; 10]) -> Option<()> {
        let n = reference.len();
        self.dx.clear();
        self.grad_p2.clear();
        self.grad_p1.clear();
        self.x.clear();
        for q in 0..n {
            let mut j = Matrix3::zeros();
            let mut x = Vector3::zeros();
            for (a, d) in reference.dp2[q].iter().enumerate() {
                let p = Vector3::from(nodes[a]);
                j += p * Vector3::from(*d).transpose();
                x += p * reference.p2[q][a];
            }
            let det = j.determinant();
            if det <= 0.0 || !det.is_finite() {
                return None;
            }
            let jit = j.try_inverse()?.transpose();
            self.dx.push(reference.rule.weights[q] * det);
            self.grad_p2
                .push(reference.dp2[q].map(|d| jit * Vector3::from(d)));
            self.grad_p1.push(TET4_DXI.map(|d| jit * Vector3::from(d)));
            self.x.push(x);
        }
        self.hess_p2.clear();
        Some(())
    }

    /// [`ElementValues::reinit`], and the P2 functions' second derivatives in x on the curved
    /// element: with J = ∂x/∂ξ, H_x N = J⁻ᵀ (H_ξ N − Σ_m ∂_m N H_ξ x_m) J⁻¹, where H_ξ x_m =
    /// Σ_a x_a,m H_ξ N_a (constant: the map is quadratic).
    pub fn reinit_with_hessians(
        &mut self,
        reference: &ReferenceValues,
        nodes: &[Point; 10],
    ) -> Option<()> {
        self.reinit(reference, nodes)?;
        let h_xi = tet10_hessians_xi();
        let map: [Matrix3<f64>; 3] =
            std::array::from_fn(|m| (0..10).map(|a| h_xi[a] * nodes[a][m]).sum::<Matrix3<f64>>());
        for q in 0..reference.len() {
            let mut j = Matrix3::zeros();
            for (a, d) in reference.dp2[q].iter().enumerate() {
                j += Vector3::from(nodes[a]) * Vector3::from(*d).transpose();
            }
            let ji = j.try_inverse()?;
            let g = &self.grad_p2[q];
            let h: [Matrix3<f64>; 10] = std::array::from_fn(|a| {
                let curved = h_xi[a] - (map[0] * g[a][0] + map[1] * g[a][1] + map[2] * g[a][2]);
                ji.transpose() * curved * ji
            });
            self.hess_p2.push(h);
        }
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::tet10_jacobian;

    /// The Hessians reproduce a quadratic's on a straight element, and on a curved one they
    /// are the derivatives of the gradients (central differences of the map's inverse).
    #[test]
    fn p2_hessians_are_the_second_derivatives() {
        let reference = ReferenceValues::new(QuadratureRule::tet(2));
        let straight: [Point; 10] = {
            let v = [
                [0.0, 0.0, 0.0],
                [1.0, 0.1, 0.0],
                [0.2, 0.9, 0.1],
                [0.1, 0.2, 1.1],
            ];
            let mut x = [[0.0; 3]; 10];
            x[..4].copy_from_slice(&v);
            for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
                x[4 + k] = std::array::from_fn(|c| 0.5 * (v[a][c] + v[b][c]));
            }
            x
        };
        let f = |p: &Point| 3.0 * p[0] * p[0] - 2.0 * p[0] * p[1] + p[1] * p[2] + 5.0 * p[2];
        let exact = Matrix3::new(6.0, -2.0, 0.0, -2.0, 0.0, 1.0, 0.0, 1.0, 0.0);
        let mut ev = ElementValues::default();
        ev.reinit_with_hessians(&reference, &straight).unwrap();
        for h in &ev.hess_p2 {
            let got: Matrix3<f64> = (0..10).map(|a| h[a] * f(&straight[a])).sum();
            assert!((got - exact).norm() < 1e-12, "{got}");
        }
        // Curved: an edge node pushed off its edge. ∂(∇N_a)/∂x by differences of the
        // gradients at points moved in ξ, chained through J⁻¹.
        let mut curved = straight;
        curved[5][0] += 0.08;
        curved[9][2] -= 0.05;
        ev.reinit_with_hessians(&reference, &curved).unwrap();
        let l = reference.rule.points[0];
        let eps = 1e-6;
        let grad_at = |l: [f64; 4]| -> ([Vector3<f64>; 10], Matrix3<f64>) {
            let j = tet10_jacobian(&curved, l);
            let jit = j.try_inverse().unwrap().transpose();
            let d = tet10_dn_dl(l);
            (
                std::array::from_fn(|a| {
                    jit * Vector3::new(d[a][1] - d[a][0], d[a][2] - d[a][0], d[a][3] - d[a][0])
                }),
                j,
            )
        };
        let (_, j) = grad_at(l);
        let ji = j.try_inverse().unwrap();
        for a in 0..10 {
            // Columns c: ∂(∇N_a)/∂ξ_c.
            let dxi = Matrix3::from_columns(&std::array::from_fn::<_, 3, _>(|c| {
                let (mut lp, mut lm) = (l, l);
                lp[c + 1] += eps;
                lp[0] -= eps;
                lm[c + 1] -= eps;
                lm[0] += eps;
                (grad_at(lp).0[a] - grad_at(lm).0[a]) / (2.0 * eps)
            }));
            let fd = dxi * ji;
            let err = (fd - ev.hess_p2[0][a]).norm() / (1.0 + fd.norm());
            assert!(err < 1e-6, "node {a}: {err:e}\n{fd}{}", ev.hess_p2[0][a]);
        }
    }

    #[test]
    fn p2_basis_is_nodal_and_a_partition_of_unity() {
        // Nodes of the reference element in barycentric coordinates.
        let mut nodes = vec![];
        for i in 0..4 {
            let mut l = [0.0; 4];
            l[i] = 1.0;
            nodes.push(l);
        }
        for &(a, b) in &TET10_EDGES {
            let mut l = [0.0; 4];
            l[a] = 0.5;
            l[b] = 0.5;
            nodes.push(l);
        }
        for (i, &l) in nodes.iter().enumerate() {
            let n = tet10_values(l);
            for (j, v) in n.iter().enumerate() {
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-15);
            }
        }
        let l = [0.1, 0.2, 0.3, 0.4];
        assert!((tet10_values(l).iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn gradients_reproduce_a_quadratic_on_a_curved_element() {
        // Element = φ(reference) with φ(x) = x + 0.2 (y², 0, xz); f(x) = x² + 3xy − z is
        // quadratic in the reference coordinates only if φ is affine, so check instead that
        // the interpolant of the coordinate functions has gradient I (isoparametric identity).
        let phi = |p: [f64; 3]| [p[0] + 0.2 * p[1] * p[1], p[1], p[2] + 0.2 * p[0] * p[2]];
        let mut nodes = [[0.0; 3]; 10];
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        for i in 0..4 {
            nodes[i] = phi(v[i]);
        }
        for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
            nodes[4 + k] = phi([0, 1, 2].map(|c| 0.5 * (v[a][c] + v[b][c])));
        }
        let refv = ReferenceValues::new(QuadratureRule::tet(4));
        let mut ev = ElementValues::default();
        ev.reinit(&refv, &nodes).unwrap();
        for q in 0..refv.len() {
            for r in 0..3 {
                let g: Vector3<f64> = (0..10).map(|a| ev.grad_p2[q][a] * nodes[a][r]).sum();
                for c in 0..3 {
                    assert!((g[c] - if r == c { 1.0 } else { 0.0 }).abs() < 1e-12);
                }
            }
            let s: Vector3<f64> = ev.grad_p1[q].iter().sum();
            assert!(s.norm() < 1e-12);
        }
        // ∫ dx = volume of φ(T) = ∫ det ∇φ = ∫ (1 + 0.2x)(1) ... = 1/6 + 0.2/24.
        let vol: f64 = ev.dx.iter().sum();
        assert!((vol - (1.0 / 6.0 + 0.2 / 24.0)).abs() < 1e-14, "{vol}");
    }
}
