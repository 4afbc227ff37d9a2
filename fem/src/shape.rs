//! The isoparametric P2 shape functions of the tagged mesh's curved elements: the 10-node
//! tetrahedron's values, their barycentric derivatives and the map's Jacobian, the straight-sided
//! element's determinant, and the 6-node triangle's values, position and tangents. Node order is
//! VTK's, as [`pipeline::mesh`] fixes it: vertices first, then edge nodes on the edges of
//! [`TET10_EDGES`] / [`TRI6_EDGES`].
//!
//! ```
//! use fem::shape::{tet10_jacobian, tet10_values, tri6_point};
//! use pipeline::mesh::TET10_EDGES;
//!
//! // The unit tetrahedron with its edge nodes at the midpoints: the quadratic map is the
//! // identity, so its Jacobian is I at any point, and the values sum to one.
//! let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
//! let mut x = [[0.0; 3]; 10];
//! x[..4].copy_from_slice(&v);
//! for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
//!     x[4 + k] = std::array::from_fn(|c| 0.5 * (v[a][c] + v[b][c]));
//! }
//! let l = [0.1, 0.2, 0.3, 0.4];
//! assert!((tet10_jacobian(&x, l) - nalgebra::Matrix3::identity()).norm() < 1e-14);
//! assert!((tet10_values(l).iter().sum::<f64>() - 1.0).abs() < 1e-15);
//!
//! // A face's vertex 1 at barycentric (0, 1, 0).
//! let face = [x[0], x[1], x[2], x[4], x[5], x[6]];
//! assert_eq!(tri6_point(&face, [0.0, 1.0, 0.0]), nalgebra::Vector3::new(1.0, 0.0, 0.0));
//! ```

use nalgebra::{Matrix3, Vector3};
use pipeline::mesh::{Point, TET10_EDGES, TRI6_EDGES};

/// det [x1 − x0, x2 − x0, x3 − x0] of the straight-sided element: six times its volume.
pub fn affine_det(x: &[Point; 10]) -> f64 {
    let v = |i: usize| Vector3::from(x[i]) - Vector3::from(x[0]);
    Matrix3::from_columns(&[v(1), v(2), v(3)]).determinant()
}

/// Shape functions of the 10-node tetrahedron at barycentric point (L0..L3):
/// N_i = L_i(2L_i − 1) at vertices, N_ab = 4 L_a L_b on the edges of [`TET10_EDGES`].
pub fn tet10_values(l: [f64; 4]) -> [f64; 10] {
    let mut n = [0.0; 10];
    for i in 0..4 {
        n[i] = l[i] * (2.0 * l[i] - 1.0);
    }
    for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
        n[4 + k] = 4.0 * l[a] * l[b];
    }
    n
}

/// Gradients of [`tet10_values`] with respect to the barycentric coordinates (L0..L3).
pub fn tet10_dn_dl(l: [f64; 4]) -> [[f64; 4]; 10] {
    let mut d = [[0.0; 4]; 10];
    for i in 0..4 {
        d[i][i] = 4.0 * l[i] - 1.0;
    }
    for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
        d[4 + k][a] = 4.0 * l[b];
        d[4 + k][b] = 4.0 * l[a];
    }
    d
}

/// Jacobian ∂x/∂ξ of the quadratic map at barycentric point `l`, with ξ = (L1, L2, L3).
pub fn tet10_jacobian(x: &[Point; 10], l: [f64; 4]) -> Matrix3<f64> {
    let d = tet10_dn_dl(l);
    let mut j = Matrix3::zeros();
    for (n, dn) in d.iter().enumerate() {
        for c in 0..3 {
            // ∂N/∂ξ_c = ∂N/∂L_{c+1} − ∂N/∂L_0
            let g = dn[c + 1] - dn[0];
            for r in 0..3 {
                j[(r, c)] += x[n][r] * g;
            }
        }
    }
    j
}

/// Tangents ∂x/∂ξ, ∂x/∂η of the 6-node triangle at barycentric point `l` (L0, L1, L2),
/// with ξ = L1, η = L2.
pub fn tri6_tangents(x: &[Point; 6], l: [f64; 3]) -> (Vector3<f64>, Vector3<f64>) {
    let mut d = [[0.0; 3]; 6];
    for i in 0..3 {
        d[i][i] = 4.0 * l[i] - 1.0;
    }
    for (k, &(a, b)) in TRI6_EDGES.iter().enumerate() {
        d[3 + k][a] = 4.0 * l[b];
        d[3 + k][b] = 4.0 * l[a];
    }
    let mut a = Vector3::zeros();
    let mut b = Vector3::zeros();
    for n in 0..6 {
        let p = Vector3::from(x[n]);
        a += p * (d[n][1] - d[n][0]);
        b += p * (d[n][2] - d[n][0]);
    }
    (a, b)
}

/// The 6-node triangle's shape functions at barycentric point `l`: L_i(2L_i − 1) at the
/// vertices, 4 L_a L_b at the edge nodes.
pub fn tri6_values(l: [f64; 3]) -> [f64; 6] {
    let mut n = [0.0; 6];
    for i in 0..3 {
        n[i] = l[i] * (2.0 * l[i] - 1.0);
    }
    for (k, &(a, b)) in TRI6_EDGES.iter().enumerate() {
        n[3 + k] = 4.0 * l[a] * l[b];
    }
    n
}

/// Position on the 6-node triangle at barycentric point `l`.
pub fn tri6_point(x: &[Point; 6], l: [f64; 3]) -> Vector3<f64> {
    let n = tri6_values(l);
    (0..6).map(|i| Vector3::from(x[i]) * n[i]).sum()
}
