//! The nearest point of a triangulated surface: the mesh stage moves a surface case's edge
//! nodes onto its input, the geometry stage measures the lumen's distance from its centreline.

use nalgebra::Vector3;
use std::collections::HashMap;

/// The nearest point of a triangulated surface, the candidates from a uniform grid.
pub struct Nearest<'a> {
    triangles: &'a [[Vector3<f64>; 3]],
    grid: HashMap<[i64; 3], Vec<u32>>,
    cell: f64,
}

impl<'a> Nearest<'a> {
    pub fn new(triangles: &'a [[Vector3<f64>; 3]]) -> Nearest<'a> {
        let edge: f64 = triangles
            .iter()
            .map(|[a, b, c]| ((b - a).norm() + (c - b).norm() + (a - c).norm()) / 3.0)
            .sum::<f64>()
            / triangles.len().max(1) as f64;
        let cell = 2.0 * edge;
        let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        let key = |x: &Vector3<f64>| -> [i64; 3] { x.map(|c| (c / cell).floor() as i64).into() };
        for (i, [a, b, c]) in triangles.iter().enumerate() {
            let (l, h) = (key(&a.inf(b).inf(c)), key(&a.sup(b).sup(c)));
            for x in l[0]..=h[0] {
                for y in l[1]..=h[1] {
                    for z in l[2]..=h[2] {
                        grid.entry([x, y, z]).or_default().push(i as u32);
                    }
                }
            }
        }
        Nearest {
            triangles,
            grid,
            cell,
        }
    }

    /// The nearest point to `p` among the triangles in the cells within a widening shell of
    /// cells round p's, until a found point is nearer than the shell's inner distance.
    pub fn point(&self, p: Vector3<f64>) -> Vector3<f64> {
        let c: [i64; 3] = p.map(|x| (x / self.cell).floor() as i64).into();
        let (mut best, mut dist) = (p, f64::INFINITY);
        for ring in 0..64i64 {
            for x in -ring..=ring {
                for y in -ring..=ring {
                    for z in -ring..=ring {
                        if x.abs().max(y.abs()).max(z.abs()) != ring {
                            continue;
                        }
                        let Some(list) = self.grid.get(&[c[0] + x, c[1] + y, c[2] + z]) else {
                            continue;
                        };
                        for &t in list {
                            let q = closest_on_triangle(p, &self.triangles[t as usize]);
                            let d = (q - p).norm();
                            if d < dist {
                                (best, dist) = (q, d);
                            }
                        }
                    }
                }
            }
            if dist <= ring as f64 * self.cell {
                break;
            }
        }
        best
    }
}

/// The point of triangle abc nearest p (by the Voronoi regions of its vertices, edges and face).
pub fn closest_on_triangle(p: Vector3<f64>, [a, b, c]: &[Vector3<f64>; 3]) -> Vector3<f64> {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}
