//! Wall shear stress from the fluid side of the lumen, evaluated from the P2 velocity gradient
//! of the fluid element each lumen face belongs to:
//!
//!   τ_w = −[τ n − ((τ n)·n) n],   τ = μ(∇v + ∇vᵀ),
//!
//! with n the unit normal out of the fluid, so that τ_w is the shear force per area the blood
//! exerts on the wall (along the flow in Poiseuille flow: 4μQ/(πR³)).

use fem::dofmap::DofMap;
use fem::element::{ElementValues, ReferenceValues};
use fem::quadrature::QuadratureRule;
use fem::shape::{tri6_point, tri6_tangents};
use nalgebra::{Matrix3, Vector3};
use pipeline::mesh::{TaggedMesh, TET_FACES};

/// Wall shear stress at the quadrature points of a face.
pub struct FaceShear {
    /// Physical points, their area weights (Σ = face area), and τ_w there.
    pub points: Vec<Vector3<f64>>,
    pub areas: Vec<f64>,
    pub shear: Vec<Vector3<f64>>,
}

/// Evaluates τ_w on lumen faces.
pub struct WallShear {
    rule: QuadratureRule,
    /// The rule's points as barycentric points of a tetrahedron, for each ordered triple of
    /// its local vertices a face can be (index 16 a + 4 b + c): the basis gradients there do
    /// not depend on the element, so they are computed once.
    reference: Vec<Option<ReferenceValues>>,
}

impl Default for WallShear {
    fn default() -> Self {
        // Degree 4: the face-area integral of a P2 field on a P2 face is exact.
        WallShear::new(QuadratureRule::tri(4))
    }
}

impl WallShear {
    /// τ_w at the points of `rule` (barycentric on the face; the weights give `areas`).
    pub fn new(rule: QuadratureRule) -> WallShear {
        let reference = (0..64)
            .map(|k| {
                let local = [k / 16, (k / 4) % 4, k % 4];
                if local[0] == local[1] || local[1] == local[2] || local[0] == local[2] {
                    return None;
                }
                let points = rule
                    .points
                    .iter()
                    .map(|l| {
                        let mut lt = [0.0; 4];
                        for j in 0..3 {
                            lt[local[j]] = l[j];
                        }
                        lt
                    })
                    .collect::<Vec<_>>();
                Some(ReferenceValues::new(QuadratureRule {
                    weights: vec![1.0; points.len()],
                    points,
                }))
            })
            .collect();
        WallShear { rule, reference }
    }

    /// τ_w on face `f` (a lumen face, whose `face_cells` entry is its fluid tetrahedron) for
    /// the velocity in the velocity block of `x`.
    pub fn face(
        &self,
        mesh: &TaggedMesh,
        dofs: &DofMap,
        x: &[f64],
        viscosity: f64,
        f: usize,
    ) -> FaceShear {
        self.face_of(
            mesh,
            |n| {
                let d = dofs.velocity_dof(n, 0).expect("fluid node");
                Vector3::new(x[d], x[d + 1], x[d + 2])
            },
            viscosity,
            f,
        )
    }

    /// τ_w on face `f` for the nodal velocity `velocity(mesh node)`.
    pub fn face_of(
        &self,
        mesh: &TaggedMesh,
        velocity: impl Fn(u32) -> Vector3<f64>,
        viscosity: f64,
        f: usize,
    ) -> FaceShear {
        let face = mesh.faces[f];
        let t = mesh.face_cells[f] as usize;
        let tet = mesh.tets[t];
        // Which local vertex of the tetrahedron each face vertex is.
        let local: [usize; 3] = std::array::from_fn(|j| {
            tet[..4]
                .iter()
                .position(|&n| n == face[j])
                .expect("a face of its cell")
        });
        debug_assert!(TET_FACES.iter().any(|k| {
            let mut a = *k;
            let mut b = local;
            a.sort_unstable();
            b.sort_unstable();
            a == b
        }));
        let reference = self.reference[16 * local[0] + 4 * local[1] + local[2]]
            .as_ref()
            .expect("distinct vertices");
        let mut ev = ElementValues::default();
        ev.reinit(reference, &mesh.tet_nodes(t))
            .expect("a valid fluid element");
        let v: [Vector3<f64>; 10] = std::array::from_fn(|a| velocity(tet[a]));
        let xf = mesh.face_nodes(f);
        let mut out = FaceShear {
            points: Vec::new(),
            areas: Vec::new(),
            shear: Vec::new(),
        };
        for (q, (l, w)) in self.rule.points.iter().zip(&self.rule.weights).enumerate() {
            let l3 = [l[0], l[1], l[2]];
            let (t1, t2) = tri6_tangents(&xf, l3);
            let n_da = t1.cross(&t2);
            let n = n_da.normalize();
            let mut grad = Matrix3::zeros();
            for a in 0..10 {
                grad += v[a] * ev.grad_p2[q][a].transpose();
            }
            let tn = viscosity * (grad + grad.transpose()) * n;
            out.points.push(tri6_point(&xf, l3));
            out.areas.push(w * n_da.norm());
            out.shear.push(-(tn - n * tn.dot(&n)));
        }
        out
    }
}
