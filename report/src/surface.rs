//! Shaded views of a field on the lumen surface: orthographic projection, the quadratic
//! triangles split into their four linear sub-triangles, a z-buffer rasteriser into an RGB
//! image, Lambert shading and a colour scale clipped at percentiles. The carotid's figures
//! (`figures::artery::indices`) place two such views per run.

use crate::plot::viridis;

/// A surface: points \[m\], linear triangles (the Tri6 cells split), a value per point.
pub struct Surface {
    pub points: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub values: Vec<f64>,
}

impl Surface {
    /// From a grid of quadratic triangles (VTK type 22: corners 0, 1, 2, then the midpoints of
    /// edges 0–1, 1–2, 2–0) and a value per point: each cell becomes its four sub-triangles,
    /// (0, 3, 5), (3, 1, 4), (5, 4, 2) and (3, 4, 5).
    pub fn from_tri6(points: Vec<[f64; 3]>, connectivity: &[u32], values: Vec<f64>) -> Surface {
        let triangles = connectivity
            .chunks_exact(6)
            .flat_map(|c| {
                [
                    [c[0], c[3], c[5]],
                    [c[3], c[1], c[4]],
                    [c[5], c[4], c[2]],
                    [c[3], c[4], c[5]],
                ]
            })
            .collect();
        Surface {
            points,
            triangles,
            values,
        }
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    if n > 0.0 {
        [a[0] / n, a[1] / n, a[2] / n]
    } else {
        a
    }
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// The principal axes of `points` (eigenvectors of their covariance), largest variance
/// first, by cyclic Jacobi rotations of the 3 × 3 matrix. The last is the normal of the plane
/// the points lie closest to: the carotid's bifurcation plane.
pub fn principal_axes(points: &[[f64; 3]]) -> [[f64; 3]; 3] {
    let n = points.len().max(1) as f64;
    let mut mean = [0.0; 3];
    for p in points {
        for (m, x) in mean.iter_mut().zip(p) {
            *m += x / n;
        }
    }
    let mut a = [[0.0; 3]; 3];
    for p in points {
        let d = sub(*p, mean);
        for (row, di) in a.iter_mut().zip(d) {
            for (x, dj) in row.iter_mut().zip(d) {
                *x += di * dj / n;
            }
        }
    }
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-30 * (a[0][0].abs() + a[1][1].abs() + a[2][2].abs()).max(1e-300) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // The rotation that zeroes a_pq: tan 2φ = 2 a_pq / (a_qq − a_pp).
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A ← Jᵀ A J: the columns p and q, then the rows.
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * rp[k] - s * rq[k]);
            a[q] = std::array::from_fn(|k| s * rp[k] + c * rq[k]);
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| a[j][j].total_cmp(&a[i][i]));
    order.map(|k| [v[0][k], v[1][k], v[2][k]])
}

/// An orthographic view: the screen's right and up directions and the direction towards the
/// viewer (right × up), and the window shown, (centre, width, height) in screen metres.
#[derive(Debug, Clone, Copy)]
pub struct View {
    pub right: [f64; 3],
    pub up: [f64; 3],
    pub centre: [f64; 2],
    pub extent: [f64; 2],
}

impl View {
    pub fn toward(&self) -> [f64; 3] {
        cross(self.right, self.up)
    }

    /// The same window seen from the other side: right reversed, up kept.
    pub fn behind(&self) -> View {
        View {
            right: scale(self.right, -1.0),
            centre: [-self.centre[0], self.centre[1]],
            ..*self
        }
    }

    /// (screen x, screen y, depth towards the viewer) of `p` \[m\].
    fn project(&self, p: [f64; 3]) -> [f64; 3] {
        [dot(p, self.right), dot(p, self.up), dot(p, self.toward())]
    }

    /// Whether `p` falls inside the window.
    pub fn shows(&self, p: [f64; 3]) -> bool {
        let q = self.project(p);
        (q[0] - self.centre[0]).abs() <= 0.5 * self.extent[0]
            && (q[1] - self.centre[1]).abs() <= 0.5 * self.extent[1]
    }
}

/// The background of a rendered view (what a coverage count leaves out).
pub const BACKGROUND: [u8; 3] = [255, 255, 255];

/// The `p`-quantile (0–1) of the finite `values`, linearly interpolated between order
/// statistics; None without any.
pub fn percentile(values: &[f64], p: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let x = p.clamp(0.0, 1.0) * (v.len() - 1) as f64;
    let i = x.floor() as usize;
    let j = (i + 1).min(v.len() - 1);
    Some(v[i] + (x - i as f64) * (v[j] - v[i]))
}

/// `surface` seen in `view` as a `width` × `height` RGB image (row-major, 3 bytes a pixel):
/// each linear triangle filled where it is nearest (z-buffer), its value interpolated
/// linearly and coloured on viridis over `limits` (clamped), times the Lambert factor
/// 0.35 + 0.65 |n · l| (two-sided; l from the viewer, a little above and to the left).
pub fn render(
    surface: &Surface,
    view: &View,
    limits: (f64, f64),
    (width, height): (u32, u32),
) -> Vec<u8> {
    let (w, h) = (width as usize, height as usize);
    let mut image: Vec<u8> = BACKGROUND.repeat(w * h);
    let mut depth = vec![f64::NEG_INFINITY; w * h];
    let px = (w as f64 / view.extent[0]).min(h as f64 / view.extent[1]);
    let screen: Vec<[f64; 3]> = surface
        .points
        .iter()
        .map(|&p| {
            let q = view.project(p);
            [
                0.5 * w as f64 + (q[0] - view.centre[0]) * px,
                0.5 * h as f64 - (q[1] - view.centre[1]) * px,
                q[2],
            ]
        })
        .collect();
    let light =
        unit([0usize, 1, 2].map(|k| view.toward()[k] + 0.35 * view.up[k] - 0.25 * view.right[k]));
    let span = (limits.1 - limits.0).max(1e-300);
    for t in &surface.triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let normal = unit(cross(
            sub(surface.points[b], surface.points[a]),
            sub(surface.points[c], surface.points[a]),
        ));
        let shade = 0.35 + 0.65 * dot(normal, light).abs();
        let (pa, pb, pc) = (screen[a], screen[b], screen[c]);
        let area = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
        if area.abs() < 1e-12 {
            continue;
        }
        let x0 = pa[0].min(pb[0]).min(pc[0]).floor().max(0.0) as usize;
        let x1 = (pa[0].max(pb[0]).max(pc[0]).ceil() as usize).min(w);
        let y0 = pa[1].min(pb[1]).min(pc[1]).floor().max(0.0) as usize;
        let y1 = (pa[1].max(pb[1]).max(pc[1]).ceil() as usize).min(h);
        let (va, vb, vc) = (surface.values[a], surface.values[b], surface.values[c]);
        for y in y0..y1 {
            for x in x0..x1 {
                // Barycentric weights of the pixel's centre.
                let (sx, sy) = (x as f64 + 0.5, y as f64 + 0.5);
                let wb = ((sx - pa[0]) * (pc[1] - pa[1]) - (sy - pa[1]) * (pc[0] - pa[0])) / area;
                let wc = ((pb[0] - pa[0]) * (sy - pa[1]) - (pb[1] - pa[1]) * (sx - pa[0])) / area;
                let wa = 1.0 - wb - wc;
                if wa < -1e-9 || wb < -1e-9 || wc < -1e-9 {
                    continue;
                }
                let z = wa * pa[2] + wb * pb[2] + wc * pc[2];
                let k = y * w + x;
                if z <= depth[k] {
                    continue;
                }
                depth[k] = z;
                let v = wa * va + wb * vb + wc * vc;
                let colour = viridis((v - limits.0) / span);
                let rgb = [colour.0, colour.1, colour.2].map(|c| (c as f64 * shade).round() as u8);
                image[3 * k..3 * k + 3].copy_from_slice(&rgb);
            }
        }
    }
    image
}

/// The share of an RGB image's pixels that are not [`BACKGROUND`] (any channel below 250).
pub fn coverage(image: &[u8]) -> f64 {
    let n = image.len() / 3;
    let covered = image
        .chunks_exact(3)
        .filter(|p| p.iter().any(|&c| c < 250))
        .count();
    covered as f64 / n.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_principal_axis_of_a_flat_cloud_is_its_normal() {
        let pts: Vec<[f64; 3]> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.37;
                [3.0 * t.sin(), 1.5 * (1.3 * t).cos(), 0.05 * (2.1 * t).sin()]
            })
            .collect();
        let axes = principal_axes(&pts);
        assert!(axes[2][2].abs() > 0.999, "{:?}", axes[2]);
        assert!(axes[0][0].abs() > 0.99, "{:?}", axes[0]);
    }

    #[test]
    fn a_square_facing_the_viewer_covers_its_share_and_hides_what_is_behind() {
        // Two unit squares in z = 0 (value 0) and z = −1 (value 1), the nearer one covering
        // the left half of a 2 × 2 window.
        let square = |x0: f64, z: f64, base: u32| {
            let p = vec![
                [x0, -1.0, z],
                [x0 + 1.0, -1.0, z],
                [x0 + 1.0, 1.0, z],
                [x0, 1.0, z],
            ];
            (
                p,
                vec![[base, base + 1, base + 2], [base, base + 2, base + 3]],
            )
        };
        let (mut points, mut triangles) = square(-1.0, 0.0, 0);
        let (p2, t2) = square(-1.0, -1.0, 4);
        points.extend(p2);
        triangles.extend(t2);
        let surface = Surface {
            points,
            triangles,
            values: vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0],
        };
        let view = View {
            right: [1.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            centre: [0.0, 0.0],
            extent: [2.0, 2.0],
        };
        let image = render(&surface, &view, (0.0, 1.0), (100, 100));
        assert!(
            (coverage(&image) - 0.5).abs() < 0.02,
            "{}",
            coverage(&image)
        );
        // The nearer square's value (0: viridis' dark purple, shaded) is what shows.
        let p = &image[3 * (50 * 100 + 25)..][..3];
        assert!(p[0] < 100 && p[1] < 20 && p[2] > 20, "{p:?}");
        // From behind the far square is nearer and its value (1: yellow) shows.
        let back = render(&surface, &view.behind(), (0.0, 1.0), (100, 100));
        let q = &back[3 * (50 * 100 + 75)..][..3];
        assert!(q[0] > 150 && q[1] > 150 && q[2] < 60, "{q:?}");
    }

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v: Vec<f64> = (0..=100).map(|k| k as f64).collect();
        assert_eq!(percentile(&v, 0.02), Some(2.0));
        assert_eq!(percentile(&v, 0.98), Some(98.0));
        assert_eq!(percentile(&[f64::NAN], 0.5), None);
    }
}
