//! Flow rate and mean pressure on each opening, on the curved P2 faces:
//! Q = ∫ v·n dA (n out of the domain: positive outflow), p̄ = ∫ p dA / ∫ dA with p the P1
//! trace of the vertices' values.

use fem::quadrature::QuadratureRule;
use fem::shape::{tri6_tangents, tri6_values};
use nalgebra::Vector3;
use pipeline::mesh::{SurfaceTag, TaggedMesh};

/// (flow, mean pressure) on the faces tagged `tag` of `mesh` (at the step's positions).
pub fn opening_flow(
    mesh: &TaggedMesh,
    tag: SurfaceTag,
    velocity: &[Vector3<f64>],
    pressure: &[f64],
) -> (f64, f64) {
    // Degree 4: v·(t₁ × t₂) is a degree-4 polynomial on a P2 face, so the flux is exact.
    let rule = QuadratureRule::tri(4);
    let (mut flow, mut pa, mut area) = (0.0, 0.0, 0.0);
    for f in (0..mesh.faces.len()).filter(|&f| mesh.face_tags[f] == tag) {
        let x = mesh.face_nodes(f);
        let nodes = mesh.faces[f];
        for (l, w) in rule.points.iter().zip(&rule.weights) {
            let l3 = [l[0], l[1], l[2]];
            let (a, b) = tri6_tangents(&x, l3);
            let n_da = a.cross(&b) * *w;
            let shape = tri6_values(l3);
            let v: Vector3<f64> = (0..6).map(|i| velocity[nodes[i] as usize] * shape[i]).sum();
            let p: f64 = (0..3).map(|i| l3[i] * pressure[nodes[i] as usize]).sum();
            flow += v.dot(&n_da);
            pa += p * n_da.norm();
            area += n_da.norm();
        }
    }
    (flow, pa / area)
}
