//! Measures of the tagged mesh's curved elements, by their shape functions ([`crate::shape`])
//! and quadrature rules ([`crate::quadrature`]): volumes, areas, and the smallest Jacobian
//! ratio, which tells an inverted element. [`Measure`] gives them to [`TaggedMesh`].
//!
//! ```
//! use fem::{cube, measure::Measure};
//! use pipeline::mesh::Region;
//!
//! // The unit cube's 6 · 2³ straight tetrahedra fill it, none inverted.
//! let mesh = cube::unit_cube(2);
//! assert!((mesh.region_volume(Region::Fluid) - 1.0).abs() < 1e-13);
//! assert!((0..mesh.tets.len()).all(|t| mesh.min_jacobian_ratio(t) > 0.99));
//! ```

use crate::quadrature::QuadratureRule;
use crate::shape::{affine_det, tet10_jacobian, tri6_tangents};
use pipeline::mesh::{Point, Region, SurfaceTag, TaggedMesh, TET10_EDGES};

/// The measures of a tagged mesh's curved elements.
pub trait Measure {
    /// Volume of one curved tetrahedron, ∫ det J over the reference element.
    fn tet_volume(&self, t: usize) -> f64;

    /// Area of one curved triangle, ∫ |∂x/∂ξ × ∂x/∂η| over the reference triangle.
    fn face_area(&self, f: usize) -> f64;

    /// Total volume of the region's tetrahedra.
    fn region_volume(&self, region: Region) -> f64;

    /// Total area of the tag's faces.
    fn tag_area(&self, tag: SurfaceTag) -> f64;

    /// Smallest ratio det J(ξ) / det J_affine over sample points of tetrahedron `t` (vertices,
    /// edge midpoints, centroid, quadrature points): ≤ 0 means the curved element is inverted.
    fn min_jacobian_ratio(&self, t: usize) -> f64;
}

impl Measure for TaggedMesh {
    fn tet_volume(&self, t: usize) -> f64 {
        let x = self.tet_nodes(t);
        TET_RULE.with(|rule| {
            rule.points
                .iter()
                .zip(&rule.weights)
                .map(|(l, w)| w * tet10_jacobian(&x, *l).determinant())
                .sum()
        })
    }

    fn face_area(&self, f: usize) -> f64 {
        let x = self.face_nodes(f);
        TRI_RULE.with(|rule| {
            rule.points
                .iter()
                .zip(&rule.weights)
                .map(|(l, w)| {
                    let (a, b) = tri6_tangents(&x, [l[0], l[1], l[2]]);
                    w * a.cross(&b).norm()
                })
                .sum()
        })
    }

    fn region_volume(&self, region: Region) -> f64 {
        (0..self.tets.len())
            .filter(|&t| self.regions[t] == region)
            .map(|t| self.tet_volume(t))
            .sum()
    }

    fn tag_area(&self, tag: SurfaceTag) -> f64 {
        (0..self.faces.len())
            .filter(|&f| self.face_tags[f] == tag)
            .map(|f| self.face_area(f))
            .sum()
    }

    fn min_jacobian_ratio(&self, t: usize) -> f64 {
        let x = self.tet_nodes(t);
        curved_jacobian_ratio(&x)
    }
}

/// Smallest det J / det J_affine of a 10-node tetrahedron over its sample points.
pub fn curved_jacobian_ratio(x: &[Point; 10]) -> f64 {
    let affine = affine_det(x);
    if affine <= 0.0 {
        return if affine == 0.0 { 0.0 } else { -1.0 };
    }
    TET_SAMPLES.with(|samples| {
        samples
            .iter()
            .map(|l| tet10_jacobian(x, *l).determinant() / affine)
            .fold(f64::INFINITY, f64::min)
    })
}

thread_local! {
    /// Degree 3 is the degree of det J of a quadratic map: curved volumes are exact.
    static TET_RULE: QuadratureRule = QuadratureRule::tet(3);

    /// The area integrand |∂x/∂ξ × ∂x/∂η| is not polynomial; degree 6 is accurate far below
    /// mesh tolerances.
    static TRI_RULE: QuadratureRule = QuadratureRule::tri(6);

    /// Where inversion of a curved tetrahedron is looked for.
    static TET_SAMPLES: Vec<[f64; 4]> = {
        let mut s = Vec::new();
        for i in 0..4 {
            let mut l = [0.0; 4];
            l[i] = 1.0;
            s.push(l);
        }
        for &(a, b) in &TET10_EDGES {
            let mut l = [0.0; 4];
            l[a] = 0.5;
            l[b] = 0.5;
            s.push(l);
        }
        s.push([0.25; 4]);
        TET_RULE.with(|r| s.extend(r.points.iter().copied()));
        s
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit tetrahedron with straight edges, then with one edge node pushed outward.
    fn unit_tet() -> [Point; 10] {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let mut x = [[0.0; 3]; 10];
        x[..4].copy_from_slice(&v);
        for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
            for c in 0..3 {
                x[4 + k][c] = 0.5 * (v[a][c] + v[b][c]);
            }
        }
        x
    }

    fn mesh_of(x: [Point; 10]) -> TaggedMesh {
        TaggedMesh {
            points: x.to_vec(),
            tets: vec![[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]],
            regions: vec![Region::Fluid],
            ..Default::default()
        }
    }

    #[test]
    fn straight_volume_is_one_sixth() {
        let m = mesh_of(unit_tet());
        assert!((m.tet_volume(0) - 1.0 / 6.0).abs() < 1e-14);
        assert!((m.min_jacobian_ratio(0) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn curved_volume_is_exact_for_a_quadratic_map() {
        // The nodes of φ(x) = x + ε (x², 0, 0) applied to the unit tetrahedron: the quadratic
        // element reproduces φ, so its volume is ∫ det ∇φ = ∫ (1 + 2εx) = 1/6 + ε/12.
        let eps = 0.3;
        let x = unit_tet().map(|p| [p[0] + eps * p[0] * p[0], p[1], p[2]]);
        let m = mesh_of(x);
        assert!(
            (m.tet_volume(0) - (1.0 / 6.0 + eps / 12.0)).abs() < 1e-14,
            "{}",
            m.tet_volume(0)
        );
        assert!(m.min_jacobian_ratio(0) > 0.0);
    }

    #[test]
    fn folded_edge_is_inverted() {
        let mut x = unit_tet();
        x[4] = [0.5, 0.0, 1.2]; // the (0,1) edge node pushed through the opposite vertex
        assert!(mesh_of(x).min_jacobian_ratio(0) <= 0.0);
    }
}
