//! Centrelines of a closed lumen, from the inlet to each outlet: the minimal path through the
//! lumen's voxels whose cost per length is 1/R², R the distance to the wall, so the path keeps
//! to the middle of the vessel (the minimal-path idea of VMTK's centrelines, on a voxel grid
//! rather than the Voronoi diagram), smoothed and resampled, with the exact distance to the
//! lumen at each point as its radius (the largest inscribed sphere's). docs/geometry.md, "A
//! surface of your own".

use crate::surface::{Closed, Opening};
use nalgebra::Vector3;
use pipeline::nearest::Nearest;
use pipeline::sidecar::{Centerline, Section};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// At most this many voxels: the voxel grows past a sixth of the narrowest opening's radius
/// on a long artery.
const MAX_VOXELS: f64 = 8e6;

/// A voxel grid over the closed lumen's bounding box.
struct Grid {
    origin: Vector3<f64>,
    h: f64,
    n: [usize; 3],
}

impl Grid {
    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n[1] + j) * self.n[0] + i
    }

    fn centre(&self, c: usize) -> Vector3<f64> {
        let (i, j, k) = (
            c % self.n[0],
            (c / self.n[0]) % self.n[1],
            c / (self.n[0] * self.n[1]),
        );
        self.origin + self.h * Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5)
    }

    fn cell_of(&self, p: Vector3<f64>) -> Option<usize> {
        let q = (p - self.origin) / self.h;
        let ijk = [0, 1, 2].map(|a| q[a].floor());
        if (0..3).any(|a| ijk[a] < 0.0 || ijk[a] >= self.n[a] as f64) {
            return None;
        }
        Some(self.index(ijk[0] as usize, ijk[1] as usize, ijk[2] as usize))
    }
}

/// The centreline from the inlet (`openings[0]`) to each outlet, named by the outlet, points
/// about a voxel apart (a sixth of the narrowest opening's radius).
pub fn centerlines(closed: &Closed, openings: &[Opening]) -> Result<Vec<Centerline>, String> {
    let tri = |t: &[u32; 3]| t.map(|i| Vector3::from(closed.points[i as usize]));
    let shell: Vec<[Vector3<f64>; 3]> = closed
        .lumen
        .iter()
        .chain(closed.caps.iter().flatten())
        .map(tri)
        .collect();
    let (mut lo, mut hi) = (shell[0][0], shell[0][0]);
    for t in &shell {
        for p in t {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
    }
    let narrowest = openings
        .iter()
        .map(|o| o.radius)
        .fold(f64::INFINITY, f64::min);
    let size = hi - lo;
    let h = (narrowest / 6.0).max((size.x * size.y * size.z / MAX_VOXELS).cbrt());
    let origin = lo - Vector3::repeat(h);
    let n = [0, 1, 2].map(|a| (size[a] / h).ceil() as usize + 2);
    let grid = Grid { origin, h, n };
    let inside = voxelise(&grid, &shell);
    let dt = distance_transform(&grid, &inside);
    let start = endpoint(&grid, &inside, &openings[0], "inlet")?;
    let (previous, _) = minimal_paths(&grid, &inside, &dt, start);
    let wall: Vec<[Vector3<f64>; 3]> = closed.lumen.iter().map(tri).collect();
    let nearest = Nearest::new(&wall);
    let mut out = Vec::new();
    for o in &openings[1..] {
        let end = endpoint(&grid, &inside, o, &o.name)?;
        let mut cells = vec![end];
        while *cells.last().expect("a cell") != start {
            let c = previous[*cells.last().expect("a cell")];
            if c == usize::MAX {
                return Err(format!(
                    "no path through the lumen from the inlet to '{}' at voxels of {h:.3e} m",
                    o.name
                ));
            }
            cells.push(c);
        }
        cells.reverse();
        let mut path: Vec<Vector3<f64>> = cells.iter().map(|&c| grid.centre(c)).collect();
        // The ends at the openings' centres, then the voxels' staircase smoothed away.
        path[0] = Vector3::from(openings[0].centre);
        *path.last_mut().expect("a point") = Vector3::from(o.centre);
        for _ in 0..20 {
            let last = path.clone();
            for k in 1..path.len() - 1 {
                path[k] = 0.25 * last[k - 1] + 0.5 * last[k] + 0.25 * last[k + 1];
            }
        }
        let points = resample(&path, h);
        let radii = points
            .iter()
            .map(|&p| (nearest.point(p) - p).norm())
            .collect();
        out.push(Centerline {
            name: o.name.clone(),
            points: points.into_iter().map(Into::into).collect(),
            radii,
        });
    }
    Ok(out)
}

/// Which voxel centres are inside the closed surface: along each row of voxels in x, the
/// crossings of the row's line with the triangles, inside between pairs of them.
fn voxelise(grid: &Grid, shell: &[[Vector3<f64>; 3]]) -> Vec<bool> {
    let [nx, ny, nz] = grid.n;
    let mut crossings: Vec<Vec<f64>> = vec![Vec::new(); ny * nz];
    // Rows a hair off the voxel centres' lattice, so that none runs through an edge or vertex
    // of a regular input.
    let (dy, dz) = (1e-7 * std::f64::consts::PI, 1e-7 * std::f64::consts::E);
    let row = |j: usize, k: usize| {
        (
            grid.origin.y + grid.h * (j as f64 + 0.5 + dy),
            grid.origin.z + grid.h * (k as f64 + 0.5 + dz),
        )
    };
    for [a, b, c] in shell {
        let (ylo, yhi) = (a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y));
        let (zlo, zhi) = (a.z.min(b.z).min(c.z), a.z.max(b.z).max(c.z));
        let jr = ((ylo - grid.origin.y) / grid.h - 0.5).floor().max(0.0) as usize
            ..=(((yhi - grid.origin.y) / grid.h - 0.5).ceil().max(0.0) as usize).min(ny - 1);
        let kr = ((zlo - grid.origin.z) / grid.h - 0.5).floor().max(0.0) as usize
            ..=(((zhi - grid.origin.z) / grid.h - 0.5).ceil().max(0.0) as usize).min(nz - 1);
        for j in jr {
            for k in kr.clone() {
                let (y, z) = row(j, k);
                // Barycentric coordinates of (y, z) in the triangle's projection.
                let det = (b.y - a.y) * (c.z - a.z) - (c.y - a.y) * (b.z - a.z);
                if det == 0.0 {
                    continue;
                }
                let u = ((y - a.y) * (c.z - a.z) - (c.y - a.y) * (z - a.z)) / det;
                let w = ((b.y - a.y) * (z - a.z) - (y - a.y) * (b.z - a.z)) / det;
                if u >= 0.0 && w >= 0.0 && u + w <= 1.0 {
                    crossings[k * ny + j].push(a.x + u * (b.x - a.x) + w * (c.x - a.x));
                }
            }
        }
    }
    let mut inside = vec![false; nx * ny * nz];
    for k in 0..nz {
        for j in 0..ny {
            let xs = &mut crossings[k * ny + j];
            xs.sort_by(f64::total_cmp);
            for pair in xs.chunks_exact(2) {
                let from = ((pair[0] - grid.origin.x) / grid.h - 0.5).ceil().max(0.0) as usize;
                let to = ((pair[1] - grid.origin.x) / grid.h - 0.5).floor();
                if to < 0.0 {
                    continue;
                }
                for i in from..=(to as usize).min(nx - 1) {
                    inside[grid.index(i, j, k)] = true;
                }
            }
        }
    }
    inside
}

/// Each inside voxel's distance to the nearest outside voxel centre \[m\] (the squared
/// Euclidean distance transform of Felzenszwalb and Huttenlocher, one axis at a time).
fn distance_transform(grid: &Grid, inside: &[bool]) -> Vec<f64> {
    let [nx, ny, nz] = grid.n;
    let big = ((nx * nx + ny * ny + nz * nz) as f64) * 4.0;
    let mut d: Vec<f64> = inside.iter().map(|&i| if i { big } else { 0.0 }).collect();
    let mut line = Vec::new();
    let mut pass =
        |d: &mut Vec<f64>, len: usize, at: &dyn Fn(usize, usize) -> usize, count: usize| {
            for l in 0..count {
                line.clear();
                line.extend((0..len).map(|s| d[at(l, s)]));
                let out = edt_1d(&line);
                for (s, v) in out.into_iter().enumerate() {
                    d[at(l, s)] = v;
                }
            }
        };
    pass(&mut d, nx, &|l, s| l * nx + s, ny * nz);
    pass(
        &mut d,
        ny,
        &|l, s| (l / nx) * nx * ny + s * nx + l % nx,
        nx * nz,
    );
    pass(&mut d, nz, &|l, s| s * nx * ny + l, nx * ny);
    d.into_iter().map(|v| v.sqrt() * grid.h).collect()
}

/// The lower envelope of the parabolas (s − q)² + f(q): min over q, for each s.
fn edt_1d(f: &[f64]) -> Vec<f64> {
    let n = f.len();
    let (mut v, mut z) = (vec![0usize; n], vec![0.0f64; n + 1]);
    let mut k = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    let meet = |q: usize, p: usize| {
        ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * q as f64 - 2.0 * p as f64)
    };
    for q in 1..n {
        let mut s = meet(q, v[k]);
        while s <= z[k] {
            k -= 1;
            s = meet(q, v[k]);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    (0..n)
        .map(|s| {
            while z[k + 1] < s as f64 {
                k += 1;
            }
            let d = s as f64 - v[k] as f64;
            d * d + f[v[k]]
        })
        .collect()
}

/// The inside voxel a little inside an opening's centre (a voxel in from its plane).
fn endpoint(grid: &Grid, inside: &[bool], o: &Opening, name: &str) -> Result<usize, String> {
    let p = Vector3::from(o.centre) - 1.5 * grid.h * Vector3::from(o.normal);
    match grid.cell_of(p) {
        Some(c) if inside[c] => Ok(c),
        _ => Err(format!(
            "the point a voxel inside opening '{name}' at {:?} is not inside the lumen",
            o.centre
        )),
    }
}

/// Dijkstra's shortest paths from `start` over the inside voxels and their 26 neighbours, a
/// step's cost its length over R² (R the distance transform's, both ends' mean).
fn minimal_paths(grid: &Grid, inside: &[bool], dt: &[f64], start: usize) -> (Vec<usize>, Vec<f64>) {
    let [nx, ny, nz] = grid.n;
    let mut cost = vec![f64::INFINITY; inside.len()];
    let mut previous = vec![usize::MAX; inside.len()];
    let mut heap = BinaryHeap::new();
    cost[start] = 0.0;
    heap.push(Reverse((Ordered(0.0), start)));
    while let Some(Reverse((Ordered(c), at))) = heap.pop() {
        if c > cost[at] {
            continue;
        }
        let (i, j, k) = (at % nx, (at / nx) % ny, at / (nx * ny));
        for dk in -1i64..=1 {
            for dj in -1i64..=1 {
                for di in -1i64..=1 {
                    let (a, b, e) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                    if (di, dj, dk) == (0, 0, 0)
                        || a < 0
                        || b < 0
                        || e < 0
                        || a >= nx as i64
                        || b >= ny as i64
                        || e >= nz as i64
                    {
                        continue;
                    }
                    let to = grid.index(a as usize, b as usize, e as usize);
                    if !inside[to] {
                        continue;
                    }
                    let length = ((di * di + dj * dj + dk * dk) as f64).sqrt() * grid.h;
                    let r = 0.5 * (dt[at] + dt[to]);
                    let next = c + length / (r * r);
                    if next < cost[to] {
                        cost[to] = next;
                        previous[to] = at;
                        heap.push(Reverse((Ordered(next), to)));
                    }
                }
            }
        }
    }
    (previous, cost)
}

/// A cost the heap can order (never NaN here).
#[derive(PartialEq)]
struct Ordered(f64);

impl Eq for Ordered {}

impl PartialOrd for Ordered {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Ordered {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Points along the polyline at spacing as near `step` as divides its length, ends kept.
fn resample(path: &[Vector3<f64>], step: f64) -> Vec<Vector3<f64>> {
    let lengths: Vec<f64> = path.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let total: f64 = lengths.iter().sum();
    let count = ((total / step).round() as usize).max(1);
    let mut out = vec![path[0]];
    let (mut seg, mut before) = (0, 0.0);
    for m in 1..count {
        let s = total * m as f64 / count as f64;
        while seg < lengths.len() - 1 && before + lengths[seg] < s {
            before += lengths[seg];
            seg += 1;
        }
        let u = ((s - before) / lengths[seg]).clamp(0.0, 1.0);
        out.push(path[seg] + u * (path[seg + 1] - path[seg]));
    }
    out.push(*path.last().expect("a point"));
    out
}

/// The plane `name` across centreline `c` at arc length `distance` \[m\] from its start: its
/// point and radius there (linear between points), normal along it, `in_plane` the axis of
/// the three least aligned with the normal, made orthogonal to it.
pub fn section(c: &Centerline, name: &str, distance: f64) -> Result<Section, String> {
    let p: Vec<Vector3<f64>> = c.points.iter().map(|&x| Vector3::from(x)).collect();
    let mut before = 0.0;
    for k in 0..p.len() - 1 {
        let step = (p[k + 1] - p[k]).norm();
        if before + step >= distance && step > 0.0 {
            let u = (distance - before) / step;
            let normal = (p[k + 1] - p[k]) / step;
            return Ok(Section {
                name: name.to_string(),
                origin: (p[k] + u * (p[k + 1] - p[k])).into(),
                normal: normal.into(),
                in_plane: across(normal).into(),
                lumen_radius: c.radii[k] + u * (c.radii[k + 1] - c.radii[k]),
            });
        }
        before += step;
    }
    Err(format!(
        "section '{name}': {distance:.4e} m along the centreline to '{}' is past its end ({before:.4e} m)",
        c.name
    ))
}

/// The section through `origin` normal to `normal`, its radius that of the centreline point
/// of `lines` nearest `origin`.
pub fn plane_section(
    lines: &[Centerline],
    name: &str,
    origin: [f64; 3],
    normal: [f64; 3],
) -> Section {
    let normal = Vector3::from(normal).normalize();
    let o = Vector3::from(origin);
    let lumen_radius = lines
        .iter()
        .flat_map(|c| c.points.iter().zip(&c.radii))
        .min_by(|a, b| {
            let d = |p: &[f64; 3]| (Vector3::from(*p) - o).norm();
            d(a.0).total_cmp(&d(b.0))
        })
        .map_or(0.0, |(_, &r)| r);
    Section {
        name: name.to_string(),
        origin,
        normal: normal.into(),
        in_plane: across(normal).into(),
        lumen_radius,
    }
}

/// A unit vector normal to `normal`: the coordinate axis least along it, made normal to it.
pub fn across(normal: Vector3<f64>) -> Vector3<f64> {
    let axis = (0..3)
        .map(|a| Vector3::ith(a, 1.0))
        .min_by(|x, y| x.dot(&normal).abs().total_cmp(&y.dot(&normal).abs()))
        .expect("three axes");
    (axis - axis.dot(&normal) * normal).normalize()
}

/// The length of a centreline's polyline \[m\].
pub fn length(c: &Centerline) -> f64 {
    c.points
        .windows(2)
        .map(|w| (Vector3::from(w[1]) - Vector3::from(w[0])).norm())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::tests::tube;
    use std::f64::consts::PI;

    /// A straight tube's centreline is its axis: its length the tube's (measured 0.107% over,
    /// the voxels' staircase left by the smoothing), every
    /// point within a voxel of the axis, every radius the inscribed one within a voxel.
    #[test]
    fn a_tube_s_centreline_is_its_axis() {
        let (r, l, m) = (0.004, 0.04, 48);
        let s = tube(r, l, m, 40);
        let names = vec![
            ("inlet".to_string(), [0.0, 0.0, 0.0]),
            ("outlet".to_string(), [l, 0.0, 0.0]),
        ];
        let openings = s.openings(&names, 0.05, 1.0).unwrap();
        let closed = s.closed(&openings);
        let start = std::time::Instant::now();
        let c = centerlines(&closed, &openings).unwrap();
        println!("{:.2} s", start.elapsed().as_secs_f64());
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].name, "outlet");
        let h = r / 6.0;
        assert!((length(&c[0]) - l).abs() < 3e-3 * l, "{}", length(&c[0]));
        let inscribed = r * (PI / m as f64).cos();
        for (p, rho) in c[0].points.iter().zip(&c[0].radii) {
            assert!((p[1] * p[1] + p[2] * p[2]).sqrt() < h, "{p:?}");
            assert!(
                *rho <= inscribed * (1.0 + 1e-9) && *rho > inscribed - h,
                "{rho}"
            );
        }
    }
}
