//! Structured meshes of the unit cube [0, 1]³ for convergence tests: n³ cubes, each split into
//! six tetrahedra along its main diagonal (Kuhn), which conform across cubes; edge nodes at
//! the edge midpoints.

use crate::shape::affine_det;
use pipeline::mesh::{tet10_flipped, Point, Region, TaggedMesh, TET10_EDGES};
use std::collections::HashMap;

/// The unit cube as one fluid region, without boundary faces.
pub fn unit_cube(n: usize) -> TaggedMesh {
    let m = n + 1;
    let vid = |i: usize, j: usize, k: usize| (i + m * (j + m * k)) as u32;
    let mut points: Vec<Point> = Vec::with_capacity(m * m * m);
    for k in 0..m {
        for j in 0..m {
            for i in 0..m {
                points.push([
                    i as f64 / n as f64,
                    j as f64 / n as f64,
                    k as f64 / n as f64,
                ]);
            }
        }
    }
    let mut edge_node: HashMap<(u32, u32), u32> = HashMap::new();
    let mut tets = Vec::with_capacity(6 * n * n * n);
    const PERMS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                for perm in PERMS {
                    let mut c = [i, j, k];
                    let mut v = [vid(c[0], c[1], c[2]); 4];
                    for (s, &axis) in perm.iter().enumerate() {
                        c[axis] += 1;
                        v[s + 1] = vid(c[0], c[1], c[2]);
                    }
                    let mut t = [0u32; 10];
                    t[..4].copy_from_slice(&v);
                    for (e, &(a, b)) in TET10_EDGES.iter().enumerate() {
                        let key = (v[a].min(v[b]), v[a].max(v[b]));
                        t[4 + e] = *edge_node.entry(key).or_insert_with(|| {
                            let (p, q) = (points[key.0 as usize], points[key.1 as usize]);
                            points.push([
                                0.5 * (p[0] + q[0]),
                                0.5 * (p[1] + q[1]),
                                0.5 * (p[2] + q[2]),
                            ]);
                            (points.len() - 1) as u32
                        });
                    }
                    if affine_det(&t.map(|i| points[i as usize])) < 0.0 {
                        t = tet10_flipped(t);
                    }
                    tets.push(t);
                }
            }
        }
    }
    let regions = vec![Region::Fluid; tets.len()];
    TaggedMesh {
        points,
        tets,
        regions,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::Measure;

    #[test]
    fn cube_is_conforming_and_fills_the_unit_volume() {
        let m = unit_cube(3);
        assert_eq!(m.tets.len(), 6 * 27);
        assert_eq!(m.points.len(), 7 * 7 * 7);
        let v: f64 = (0..m.tets.len()).map(|t| m.tet_volume(t)).sum();
        assert!((v - 1.0).abs() < 1e-13);
        assert!((0..m.tets.len()).all(|t| m.min_jacobian_ratio(t) > 0.99));
    }
}
