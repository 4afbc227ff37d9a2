//! Point location in the fluid's curved tetrahedra: a uniform grid of buckets over the
//! elements' bounding boxes, built once per geometry, and Newton inversion of the quadratic
//! map x(ξ) = Σ_a N_a(ξ) x_a in the candidates.

use fem::shape::{tet10_jacobian, tet10_values};
use nalgebra::{Matrix3, Vector3};
use pipeline::mesh::{Point, Region, TaggedMesh};

/// How far outside [0, 1] a barycentric coordinate may be and the point still count as in
/// the element: points on the wall (and on shared faces) are found.
const BARYCENTRIC_TOLERANCE: f64 = 1e-9;
/// Newton iterations of the inversion (quadratic convergence: 5 suffice in practice).
const NEWTON_ITERATIONS: usize = 30;
/// A curved element can bulge past the box of its nodes by a fraction of its size.
const BOX_MARGIN: f64 = 0.1;

/// Where a point is: the mesh tetrahedron and the barycentric coordinates in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Location {
    pub tet: usize,
    pub bary: [f64; 4],
}

impl Location {
    /// P2 interpolation of a nodal vector field: Σ N_a(ξ) v_a.
    pub fn p2(&self, mesh: &TaggedMesh, values: &[Vector3<f64>]) -> Vector3<f64> {
        let n = tet10_values(self.bary);
        mesh.tets[self.tet]
            .iter()
            .zip(n)
            .map(|(&a, w)| values[a as usize] * w)
            .sum()
    }

    /// P1 interpolation from the vertices: Σ L_i p_i.
    pub fn p1(&self, mesh: &TaggedMesh, values: &[f64]) -> f64 {
        (0..4)
            .map(|i| self.bary[i] * values[mesh.tets[self.tet][i] as usize])
            .sum()
    }
}

/// Buckets of fluid tetrahedra on a uniform grid.
pub struct Locator {
    nodes: Vec<[Point; 10]>,
    ids: Vec<usize>,
    origin: Vector3<f64>,
    cell: f64,
    dims: [usize; 3],
    /// CSR: the elements of bucket k are `items[starts[k]..starts[k + 1]]`.
    starts: Vec<usize>,
    items: Vec<u32>,
}

impl Locator {
    /// The fluid tetrahedra of `mesh` at `positions` (mesh-indexed).
    pub fn new(mesh: &TaggedMesh, positions: &[Point]) -> Locator {
        let ids: Vec<usize> = (0..mesh.tets.len())
            .filter(|&t| mesh.regions[t] == Region::Fluid)
            .collect();
        let nodes: Vec<[Point; 10]> = ids
            .iter()
            .map(|&t| mesh.tets[t].map(|a| positions[a as usize]))
            .collect();
        let boxes: Vec<(Vector3<f64>, Vector3<f64>)> = nodes
            .iter()
            .map(|x| {
                let mut lo = Vector3::repeat(f64::INFINITY);
                let mut hi = Vector3::repeat(f64::NEG_INFINITY);
                for p in x {
                    let p = Vector3::from(*p);
                    lo = lo.inf(&p);
                    hi = hi.sup(&p);
                }
                let m = (hi - lo) * BOX_MARGIN;
                (lo - m, hi + m)
            })
            .collect();
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for (a, b) in &boxes {
            lo = lo.inf(a);
            hi = hi.sup(b);
        }
        // About one element per bucket on average.
        let extent = hi - lo;
        let volume = extent.x * extent.y * extent.z;
        let cell = (volume / ids.len().max(1) as f64).cbrt().max(1e-12);
        let dims = [0, 1, 2].map(|c| ((extent[c] / cell).ceil() as usize).max(1));
        let n_cells = dims[0] * dims[1] * dims[2];
        let range = |b: &(Vector3<f64>, Vector3<f64>)| {
            let r = |c: usize| {
                let i0 = (((b.0[c] - lo[c]) / cell).floor() as usize).min(dims[c] - 1);
                let i1 = (((b.1[c] - lo[c]) / cell).floor() as usize).min(dims[c] - 1);
                i0..=i1
            };
            (r(0), r(1), r(2))
        };
        let mut counts = vec![0usize; n_cells + 1];
        for b in &boxes {
            let (ri, rj, rk) = range(b);
            for i in ri {
                for j in rj.clone() {
                    for k in rk.clone() {
                        counts[(i * dims[1] + j) * dims[2] + k + 1] += 1;
                    }
                }
            }
        }
        for k in 0..n_cells {
            counts[k + 1] += counts[k];
        }
        let starts = counts.clone();
        let mut fill = counts;
        let mut items = vec![0u32; starts[n_cells]];
        for (e, b) in boxes.iter().enumerate() {
            let (ri, rj, rk) = range(b);
            for i in ri {
                for j in rj.clone() {
                    for k in rk.clone() {
                        let c = (i * dims[1] + j) * dims[2] + k;
                        items[fill[c]] = e as u32;
                        fill[c] += 1;
                    }
                }
            }
        }
        Locator {
            nodes,
            ids,
            origin: lo,
            cell,
            dims,
            starts,
            items,
        }
    }

    /// The fluid element containing `p`, or `None` if `p` is outside the fluid.
    pub fn locate(&self, p: Point) -> Option<Location> {
        let x = Vector3::from(p);
        let mut index = [0usize; 3];
        for c in 0..3 {
            let f = ((x[c] - self.origin[c]) / self.cell).floor();
            if !(0.0..self.dims[c] as f64).contains(&f) {
                return None;
            }
            index[c] = f as usize;
        }
        let k = (index[0] * self.dims[1] + index[1]) * self.dims[2] + index[2];
        self.items[self.starts[k]..self.starts[k + 1]]
            .iter()
            .find_map(|&e| {
                invert(&self.nodes[e as usize], x).map(|bary| Location {
                    tet: self.ids[e as usize],
                    bary,
                })
            })
    }
}

/// The barycentric coordinates of `p` in the curved element `x`, if it is inside: Newton on
/// Σ N_a(ξ) x_a = p from the straight element's answer.
pub fn invert(x: &[Point; 10], p: Vector3<f64>) -> Option<[f64; 4]> {
    let v = |i: usize| Vector3::from(x[i]);
    let affine = Matrix3::from_columns(&[v(1) - v(0), v(2) - v(0), v(3) - v(0)]);
    let mut xi = affine.try_inverse()? * (p - v(0));
    let bary = |xi: &Vector3<f64>| [1.0 - xi.sum(), xi[0], xi[1], xi[2]];
    // Far outside the straight element: not in the curved one either.
    if bary(&xi).iter().any(|&l| l < -0.5) {
        return None;
    }
    let size = (v(1) - v(0)).norm() + (v(2) - v(0)).norm() + (v(3) - v(0)).norm();
    for _ in 0..NEWTON_ITERATIONS {
        let l = bary(&xi);
        let n = tet10_values(l);
        let r: Vector3<f64> = (0..10)
            .map(|a| Vector3::from(x[a]) * n[a])
            .sum::<Vector3<f64>>()
            - p;
        let step = tet10_jacobian(x, l).try_inverse()? * r;
        xi -= step;
        if r.norm() < 1e-14 * size || step.norm() < 1e-15 {
            break;
        }
    }
    let l = bary(&xi);
    l.iter().all(|&c| c >= -BARYCENTRIC_TOLERANCE).then_some(l)
}
