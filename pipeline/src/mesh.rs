//! The tagged mesh: quadratic (10-node) tetrahedra over the fluid and wall regions, and the
//! quadratic (6-node) boundary and interface triangles with their surface tags.
//!
//! Node order is VTK's throughout (`VTK_QUADRATIC_TETRA`, `VTK_QUADRATIC_TRIANGLE`): vertices
//! first, then edge nodes on the edges of [`TET10_EDGES`] / [`TRI6_EDGES`]. The edge nodes are
//! the geometry's: placed on the curved surfaces by the mesher, so the element map is quadratic
//! (isoparametric P2), and the solver's P2 velocity nodes are these nodes.

use crate::quadrature::QuadratureRule;
use nalgebra::{Matrix3, Vector3};

pub type Point = [f64; 3];

/// Local vertex pairs of the six edge nodes 4..10 of a 10-node tetrahedron (VTK order).
pub const TET10_EDGES: [(usize, usize); 6] = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)];

/// Local vertex pairs of the three edge nodes 3..6 of a 6-node triangle (VTK order).
pub const TRI6_EDGES: [(usize, usize); 3] = [(0, 1), (1, 2), (2, 0)];

/// The four faces of a positively oriented tetrahedron, each with its vertices ordered so that
/// the right-hand normal points out of the element.
pub const TET_FACES: [[usize; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

/// Volume regions, with the ids written in the `region` cell array.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Region {
    Fluid = 1,
    Wall = 2,
}

impl Region {
    pub const ALL: [Region; 2] = [Region::Fluid, Region::Wall];

    pub fn id(self) -> i32 {
        self as i32
    }

    pub fn name(self) -> &'static str {
        match self {
            Region::Fluid => "fluid",
            Region::Wall => "wall",
        }
    }

    pub fn from_id(id: i32) -> Option<Region> {
        Region::ALL.into_iter().find(|r| r.id() == id)
    }
}

/// Surface tags, with the ids written in the boundary file's `tag` cell array. Rings are the
/// wall's end faces at the opening of the same name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum SurfaceTag {
    /// The fluid–wall interface Γ.
    Lumen = 1,
    /// The outside of the wall.
    Outer = 2,
    Inlet = 10,
    Outlet = 11,
    OutletIca = 12,
    OutletEca = 13,
    InletRing = 20,
    OutletRing = 21,
    OutletIcaRing = 22,
    OutletEcaRing = 23,
}

impl SurfaceTag {
    pub const ALL: [SurfaceTag; 10] = [
        SurfaceTag::Lumen,
        SurfaceTag::Outer,
        SurfaceTag::Inlet,
        SurfaceTag::Outlet,
        SurfaceTag::OutletIca,
        SurfaceTag::OutletEca,
        SurfaceTag::InletRing,
        SurfaceTag::OutletRing,
        SurfaceTag::OutletIcaRing,
        SurfaceTag::OutletEcaRing,
    ];

    pub fn id(self) -> i32 {
        self as i32
    }

    pub fn name(self) -> &'static str {
        match self {
            SurfaceTag::Lumen => "lumen",
            SurfaceTag::Outer => "outer",
            SurfaceTag::Inlet => "inlet",
            SurfaceTag::Outlet => "outlet",
            SurfaceTag::OutletIca => "outlet_ica",
            SurfaceTag::OutletEca => "outlet_eca",
            SurfaceTag::InletRing => "inlet_ring",
            SurfaceTag::OutletRing => "outlet_ring",
            SurfaceTag::OutletIcaRing => "outlet_ica_ring",
            SurfaceTag::OutletEcaRing => "outlet_eca_ring",
        }
    }

    pub fn from_id(id: i32) -> Option<SurfaceTag> {
        SurfaceTag::ALL.into_iter().find(|t| t.id() == id)
    }

    pub fn from_name(name: &str) -> Option<SurfaceTag> {
        SurfaceTag::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The opening disk of the fluid named `name`, and the wall's ring around it.
    pub fn opening(name: &str) -> Option<(SurfaceTag, SurfaceTag)> {
        let disk = SurfaceTag::from_name(name)?;
        let ring = SurfaceTag::from_name(&format!("{name}_ring"))?;
        Some((disk, ring))
    }
}

/// A conforming fluid/wall mesh with its boundary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TaggedMesh {
    pub points: Vec<Point>,
    /// 10-node tetrahedra, VTK order, positively oriented.
    pub tets: Vec<[u32; 10]>,
    pub regions: Vec<Region>,
    /// 6-node boundary and interface triangles, VTK order, normal out of `face_cells`' tet
    /// (for `lumen`: out of the fluid, into the wall).
    pub faces: Vec<[u32; 6]>,
    pub face_tags: Vec<SurfaceTag>,
    /// The tetrahedron each face belongs to: the fluid one for `lumen` faces.
    pub face_cells: Vec<u32>,
}

impl TaggedMesh {
    pub fn tet_nodes(&self, t: usize) -> [Point; 10] {
        self.tets[t].map(|i| self.points[i as usize])
    }

    pub fn face_nodes(&self, f: usize) -> [Point; 6] {
        self.faces[f].map(|i| self.points[i as usize])
    }

    /// Volume of one curved tetrahedron, ∫ det J over the reference element.
    pub fn tet_volume(&self, t: usize) -> f64 {
        let x = self.tet_nodes(t);
        TET_RULE.with(|rule| {
            rule.points
                .iter()
                .zip(&rule.weights)
                .map(|(l, w)| w * tet10_jacobian(&x, *l).determinant())
                .sum()
        })
    }

    /// Area of one curved triangle, ∫ |∂x/∂ξ × ∂x/∂η| over the reference triangle.
    pub fn face_area(&self, f: usize) -> f64 {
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

    pub fn region_volume(&self, region: Region) -> f64 {
        (0..self.tets.len())
            .filter(|&t| self.regions[t] == region)
            .map(|t| self.tet_volume(t))
            .sum()
    }

    pub fn tag_area(&self, tag: SurfaceTag) -> f64 {
        (0..self.faces.len())
            .filter(|&f| self.face_tags[f] == tag)
            .map(|f| self.face_area(f))
            .sum()
    }

    pub fn count_region(&self, region: Region) -> usize {
        self.regions.iter().filter(|&&r| r == region).count()
    }

    pub fn count_tag(&self, tag: SurfaceTag) -> usize {
        self.face_tags.iter().filter(|&&t| t == tag).count()
    }

    /// Smallest ratio det J(ξ) / det J_affine over sample points of tetrahedron `t` (vertices,
    /// edge midpoints, centroid, quadrature points): ≤ 0 means the curved element is inverted.
    pub fn min_jacobian_ratio(&self, t: usize) -> f64 {
        let x = self.tet_nodes(t);
        curved_jacobian_ratio(&x)
    }
}

/// The same 10-node tetrahedron with vertices 1 and 2 swapped (and the edge nodes that follow
/// them): the orientation flips. Edges (0,1)(1,2)(0,2)(0,3)(1,3)(2,3) become
/// (0,2)(2,1)(0,1)(0,3)(2,3)(1,3).
pub fn tet10_flipped(t: [u32; 10]) -> [u32; 10] {
    [t[0], t[2], t[1], t[3], t[6], t[5], t[4], t[7], t[9], t[8]]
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
