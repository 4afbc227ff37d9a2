//! The lumen surface and the wall shear stress recovered to its P2 nodes.
//!
//! τ_w is evaluated from the fluid element's P2 velocity gradient at points of each lumen face
//! ([`crate::wss::WallShear`]); the face values are discontinuous from face to face, and two
//! recoveries to the nodes are offered:
//! - [`Recovery::Projection`]: the L2 projection on the curved P2 surface, M w = b with
//!   M_ij = ∫ N_i N_j dA and b_i = ∫ N_i τ_w dA (degree-6 face rule), solved by conjugate
//!   gradients on each component;
//! - [`Recovery::NodalAverage`]: τ_w at each face's nodes from its own element, averaged over
//!   the faces sharing the node with their areas as weights.
//!
//! The projection is the default: it is the more accurate in Poiseuille flow (docs/extract.md).

use crate::wss::WallShear;
use fem::measure::Measure;
use fem::quadrature::QuadratureRule;
use fem::shape::{tri6_tangents, tri6_values};
use nalgebra::Vector3;
use pipeline::mesh::{SurfaceTag, TaggedMesh};
use pipeline::vtu::{Field, Grid, VTK_QUADRATIC_TRIANGLE};

/// Relative residual of the projection's CG solves.
const PROJECTION_TOLERANCE: f64 = 1e-12;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Recovery {
    #[default]
    Projection,
    NodalAverage,
}

/// The lumen faces and their nodes, numbered compactly.
#[derive(Debug, Clone)]
pub struct Lumen {
    /// Mesh face index of each lumen face.
    pub faces: Vec<usize>,
    /// Mesh node of each surface node.
    pub nodes: Vec<u32>,
    /// Each face's six surface nodes.
    pub connectivity: Vec<[u32; 6]>,
}

impl Lumen {
    pub fn new(mesh: &TaggedMesh) -> Lumen {
        let mut index = vec![u32::MAX; mesh.points.len()];
        let mut nodes = Vec::new();
        let mut faces = Vec::new();
        let mut connectivity = Vec::new();
        for (f, &tag) in mesh.face_tags.iter().enumerate() {
            if tag != SurfaceTag::LUMEN {
                continue;
            }
            faces.push(f);
            connectivity.push(mesh.faces[f].map(|n| {
                if index[n as usize] == u32::MAX {
                    index[n as usize] = nodes.len() as u32;
                    nodes.push(n);
                }
                index[n as usize]
            }));
        }
        Lumen {
            faces,
            nodes,
            connectivity,
        }
    }

    /// The surface as quadratic triangles at `positions` (mesh-indexed), with point arrays
    /// `node` (the mesh node) and those given.
    pub fn grid(&self, positions: &[[f64; 3]], point_data: Vec<Field>) -> Grid {
        let mut data = point_data;
        data.push(Field::ids("node", self.nodes.iter().map(|&n| n as i64)));
        Grid {
            points: self.nodes.iter().map(|&n| positions[n as usize]).collect(),
            nodes_per_cell: 6,
            cell_type: VTK_QUADRATIC_TRIANGLE,
            connectivity: self.connectivity.iter().flatten().copied().collect(),
            point_data: data,
            cell_data: vec![],
        }
    }

    /// ∫ over the faces selected by `keep` of a recovered nodal field `w` (P2 on each face),
    /// and their area: for area-weighted means.
    pub fn integrate(
        &self,
        mesh: &TaggedMesh,
        w: &[f64],
        keep: impl Fn(usize) -> bool,
    ) -> (f64, f64) {
        let rule = QuadratureRule::tri(6);
        let (mut integral, mut area) = (0.0, 0.0);
        for (k, &f) in self.faces.iter().enumerate() {
            if !keep(f) {
                continue;
            }
            let x = mesh.face_nodes(f);
            for (l, wq) in rule.points.iter().zip(&rule.weights) {
                let l3 = [l[0], l[1], l[2]];
                let (a, b) = tri6_tangents(&x, l3);
                let da = wq * a.cross(&b).norm();
                let n = tri6_values(l3);
                let value: f64 = (0..6)
                    .map(|i| n[i] * w[self.connectivity[k][i] as usize])
                    .sum();
                integral += value * da;
                area += da;
            }
        }
        (integral, area)
    }
}

/// Recovers τ_w to the lumen nodes.
pub struct WallShearRecovery {
    pub lumen: Lumen,
    pub method: Recovery,
    quadrature: WallShear,
    at_nodes: WallShear,
    rule: QuadratureRule,
}

impl WallShearRecovery {
    pub fn new(mesh: &TaggedMesh, method: Recovery) -> WallShearRecovery {
        let rule = QuadratureRule::tri(6);
        // The six nodes of the triangle in VTK order (edges (0,1), (1,2), (2,0)).
        let nodes = QuadratureRule {
            points: vec![
                [1.0, 0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, 1.0, 0.0],
                [0.5, 0.5, 0.0, 0.0],
                [0.0, 0.5, 0.5, 0.0],
                [0.5, 0.0, 0.5, 0.0],
            ],
            weights: vec![1.0; 6],
        };
        WallShearRecovery {
            lumen: Lumen::new(mesh),
            method,
            quadrature: WallShear::new(rule.clone()),
            at_nodes: WallShear::new(nodes),
            rule,
        }
    }

    /// τ_w at each lumen node for the nodal `velocity` on `mesh` (at the step's positions).
    pub fn recover(
        &self,
        mesh: &TaggedMesh,
        velocity: &[Vector3<f64>],
        viscosity: f64,
    ) -> Vec<Vector3<f64>> {
        let v = |n: u32| velocity[n as usize];
        let n = self.lumen.nodes.len();
        match self.method {
            Recovery::NodalAverage => {
                let mut sum = vec![Vector3::zeros(); n];
                let mut weight = vec![0.0; n];
                for (k, &f) in self.lumen.faces.iter().enumerate() {
                    let area = mesh.face_area(f);
                    let s = self.at_nodes.face_of(mesh, v, viscosity, f);
                    for (i, tau) in s.shear.iter().enumerate() {
                        let a = self.lumen.connectivity[k][i] as usize;
                        sum[a] += tau * area;
                        weight[a] += area;
                    }
                }
                sum.iter().zip(&weight).map(|(s, w)| s / *w).collect()
            }
            Recovery::Projection => {
                let mut mass = SurfaceMatrix::new(&self.lumen.connectivity, n);
                let mut rhs = vec![Vector3::zeros(); n];
                for (k, &f) in self.lumen.faces.iter().enumerate() {
                    let s = self.quadrature.face_of(mesh, v, viscosity, f);
                    let c = &self.lumen.connectivity[k];
                    for (q, l) in self.rule.points.iter().enumerate() {
                        let shape = tri6_values([l[0], l[1], l[2]]);
                        let da = s.areas[q];
                        for i in 0..6 {
                            rhs[c[i] as usize] += s.shear[q] * (shape[i] * da);
                            for j in 0..6 {
                                mass.add(c[i], c[j], shape[i] * shape[j] * da);
                            }
                        }
                    }
                }
                let mut out = vec![Vector3::zeros(); n];
                for comp in 0..3 {
                    let b: Vec<f64> = rhs.iter().map(|r| r[comp]).collect();
                    let x = mass.solve_cg(&b);
                    for (o, xi) in out.iter_mut().zip(x) {
                        o[comp] = xi;
                    }
                }
                out
            }
        }
    }
}

/// A symmetric sparse matrix on the surface nodes (CSR over the faces' node pairs).
struct SurfaceMatrix {
    starts: Vec<usize>,
    columns: Vec<u32>,
    values: Vec<f64>,
}

impl SurfaceMatrix {
    fn new(connectivity: &[[u32; 6]], n: usize) -> SurfaceMatrix {
        let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
        for c in connectivity {
            for &i in c {
                neighbours[i as usize].extend_from_slice(c);
            }
        }
        let mut starts = vec![0];
        let mut columns = Vec::new();
        for row in &mut neighbours {
            row.sort_unstable();
            row.dedup();
            columns.extend_from_slice(row);
            starts.push(columns.len());
        }
        let values = vec![0.0; columns.len()];
        SurfaceMatrix {
            starts,
            columns,
            values,
        }
    }

    fn add(&mut self, i: u32, j: u32, v: f64) {
        let row = &self.columns[self.starts[i as usize]..self.starts[i as usize + 1]];
        let k = row.binary_search(&j).expect("a face's node pair");
        self.values[self.starts[i as usize] + k] += v;
    }

    fn mul(&self, x: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate() {
            *yi = (self.starts[i]..self.starts[i + 1])
                .map(|k| self.values[k] * x[self.columns[k] as usize])
                .sum();
        }
    }

    /// Jacobi-preconditioned conjugate gradients: the mass matrix is SPD and its Jacobi-scaled
    /// condition number does not grow with refinement, so a few tens of iterations suffice.
    fn solve_cg(&self, b: &[f64]) -> Vec<f64> {
        let n = b.len();
        let diag: Vec<f64> = (0..n)
            .map(|i| {
                let row = &self.columns[self.starts[i]..self.starts[i + 1]];
                self.values[self.starts[i] + row.binary_search(&(i as u32)).expect("diagonal")]
            })
            .collect();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let b_norm = dot(b, b).sqrt();
        let mut x = vec![0.0; n];
        if b_norm == 0.0 {
            return x;
        }
        let mut r = b.to_vec();
        let mut z: Vec<f64> = r.iter().zip(&diag).map(|(r, d)| r / d).collect();
        let mut p = z.clone();
        let mut rz = dot(&r, &z);
        let mut ap = vec![0.0; n];
        for _ in 0..10 * n.max(10) {
            self.mul(&p, &mut ap);
            let alpha = rz / dot(&p, &ap);
            for i in 0..n {
                x[i] += alpha * p[i];
                r[i] -= alpha * ap[i];
            }
            if dot(&r, &r).sqrt() <= PROJECTION_TOLERANCE * b_norm {
                break;
            }
            for i in 0..n {
                z[i] = r[i] / diag[i];
            }
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            for i in 0..n {
                p[i] = z[i] + beta * p[i];
            }
        }
        x
    }
}
