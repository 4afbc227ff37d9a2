//! A lumen surface from segmentation (`[geometry.surface]`): STL (ASCII or binary) or VTK
//! PolyData (`.vtp`, legacy `.vtk`), scaled to metres, its vertices welded, checked (every edge
//! on one or two triangles, the triangles oriented alike, none crossing another), its openings
//! found (the boundary loops, each fitted by a plane and named by the nearest of the case's
//! points) and closed by flat caps for the mesh stage (docs/geometry.md, "A surface of your
//! own").

use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// A triangulated lumen surface, vertices welded (shared by index).
#[derive(Debug, Clone, PartialEq)]
pub struct LumenSurface {
    pub points: Vec<[f64; 3]>,
    pub triangles: Vec<[u32; 3]>,
}

/// An opening of the surface: one boundary loop and its fitted plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Opening {
    /// The case's name for it.
    pub name: String,
    /// The loop's vertices in order.
    pub loop_vertices: Vec<u32>,
    /// The centroid of the loop's enclosed (vector) area \[m\].
    pub centre: [f64; 3],
    /// Unit normal, out of the lumen.
    pub normal: [f64; 3],
    /// The radius of the circle of the loop's area, √(A/π) \[m\].
    pub radius: f64,
    /// The largest distance of a loop vertex from the plane, over the radius.
    pub planarity: f64,
}

/// Why a surface is refused: the file and the fault, in one line.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{file}: {fault}")]
pub struct SurfaceError {
    pub file: String,
    pub fault: String,
}

/// Read `path` (`.stl`, `.vtp` or `.vtk` by its extension), its coordinates times `scale` (1 for
/// metres, 1e-3 for millimetres).
pub fn read(path: &Path, scale: f64) -> Result<LumenSurface, SurfaceError> {
    let fail = |fault: String| SurfaceError {
        file: path.display().to_string(),
        fault,
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let LumenSurface { points, triangles } = match ext.as_deref() {
        Some("stl") => {
            let mut file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
            let mesh = stl_io::read_stl(&mut file)
                .map_err(|e| fail(format!("not an STL surface (ASCII or binary): {e}")))?;
            let points = mesh
                .vertices
                .iter()
                .map(|v| [v[0] as f64, v[1] as f64, v[2] as f64])
                .collect();
            let triangles = mesh
                .faces
                .iter()
                .map(|f| f.vertices.map(|i| i as u32))
                .collect();
            LumenSurface { points, triangles }
        }
        Some("vtp") | Some("vtk") => poly_data(path).map_err(fail)?,
        _ => {
            return Err(fail(
                "expected a surface as .stl, .vtp or .vtk (PolyData)".into(),
            ))
        }
    };
    let points: Vec<[f64; 3]> = points
        .into_iter()
        .map(|p: [f64; 3]| p.map(|x| x * scale))
        .collect();
    if triangles.is_empty() {
        return Err(fail("no triangles".into()));
    }
    if let Some(t) = triangles
        .iter()
        .position(|t| t.iter().any(|&i| i as usize >= points.len()))
    {
        return Err(fail(format!(
            "triangle {t} names a vertex past the {} points",
            points.len()
        )));
    }
    Ok(weld(points, triangles))
}

/// Points and triangles of a VTK PolyData file (its `polys`; polygons of more than three
/// vertices refused).
fn poly_data(path: &Path) -> Result<LumenSurface, String> {
    use vtkio::model::{DataSet, Piece, VertexNumbers};
    let vtk = vtkio::Vtk::import(path).map_err(|e| format!("not a VTK file: {e}"))?;
    let DataSet::PolyData { pieces, .. } = vtk.data else {
        return Err("not PolyData; expected a surface".into());
    };
    let (mut points, mut triangles) = (Vec::new(), Vec::new());
    for piece in pieces {
        let Piece::Inline(p) = piece else {
            return Err("a piece in another file; expected every piece inline".into());
        };
        let offset = points.len() as u32;
        let coords: Vec<f64> = p.points.cast_into().ok_or("points: expected numbers")?;
        points.extend(coords.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        let Some(polys) = p.polys else { continue };
        let cells: Vec<Vec<u64>> = match polys {
            VertexNumbers::Legacy { vertices, .. } => {
                let (mut cells, mut k) = (Vec::new(), 0);
                while k < vertices.len() {
                    let n = vertices[k] as usize;
                    let cell = vertices
                        .get(k + 1..k + 1 + n)
                        .ok_or("polys: a cell past the end")?;
                    cells.push(cell.iter().map(|&v| v as u64).collect());
                    k += 1 + n;
                }
                cells
            }
            VertexNumbers::XML {
                connectivity,
                offsets,
            } => {
                let mut start = 0usize;
                let mut cells = Vec::new();
                for end in offsets {
                    let cell = connectivity
                        .get(start..end as usize)
                        .ok_or("polys: an offset past the connectivity")?;
                    cells.push(cell.to_vec());
                    start = end as usize;
                }
                cells
            }
        };
        for cell in cells {
            let [a, b, c] = cell[..] else {
                return Err(format!(
                    "polys: a polygon of {} vertices; expected triangles",
                    cell.len()
                ));
            };
            triangles.push([a, b, c].map(|v| v as u32 + offset));
        }
    }
    Ok(LumenSurface { points, triangles })
}

/// Vertices at the same coordinates made one.
fn weld(points: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> LumenSurface {
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut welded = Vec::new();
    let map: Vec<u32> = points
        .iter()
        .map(|p| {
            *index.entry(p.map(f64::to_bits)).or_insert_with(|| {
                welded.push(*p);
                welded.len() as u32 - 1
            })
        })
        .collect();
    LumenSurface {
        points: welded,
        triangles: triangles
            .iter()
            .map(|t| t.map(|i| map[i as usize]))
            .collect(),
    }
}

impl LumenSurface {
    /// The surface's faults, the first found: an edge on more than two triangles (not
    /// manifold), two triangles across an edge oriented against each other, a degenerate
    /// triangle, or two triangles that cross without sharing a vertex.
    pub fn check(&self) -> Result<(), String> {
        for (t, tri) in self.triangles.iter().enumerate() {
            if tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0] || self.area(t) == 0.0 {
                return Err(format!("triangle {t} is degenerate (no area)"));
            }
        }
        for (edge, uses) in self.edges() {
            if uses.len() > 2 {
                return Err(format!(
                    "not manifold: the edge of vertices {} and {} is on {} triangles",
                    edge.0,
                    edge.1,
                    uses.len()
                ));
            }
            if uses.len() == 2 && uses[0].1 == uses[1].1 {
                return Err(format!(
                    "triangles {} and {} are oriented against each other across their shared edge",
                    uses[0].0, uses[1].0
                ));
            }
        }
        if let Some((a, b)) = self.crossing() {
            return Err(format!("self-intersecting: triangles {a} and {b} cross"));
        }
        Ok(())
    }

    /// Each edge (lower vertex first) with the triangles on it, and whether each runs it from
    /// the lower vertex to the higher.
    fn edges(&self) -> HashMap<(u32, u32), Vec<(usize, bool)>> {
        let mut edges: HashMap<(u32, u32), Vec<(usize, bool)>> = HashMap::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edges
                    .entry((a.min(b), a.max(b)))
                    .or_default()
                    .push((t, a < b));
            }
        }
        edges
    }

    fn vertex(&self, i: u32) -> Vector3<f64> {
        Vector3::from(self.points[i as usize])
    }

    fn area(&self, t: usize) -> f64 {
        let [a, b, c] = self.triangles[t].map(|i| self.vertex(i));
        0.5 * (b - a).cross(&(c - a)).norm()
    }

    /// A pair of triangles that cross without sharing a vertex: an edge of one through the
    /// other, the candidates from a uniform grid of cells about the mean edge long.
    fn crossing(&self) -> Option<(usize, usize)> {
        let n = self.triangles.len();
        let mut mean_edge = 0.0;
        for t in 0..n {
            let [a, b, c] = self.triangles[t].map(|i| self.vertex(i));
            mean_edge += ((b - a).norm() + (c - b).norm() + (a - c).norm()) / 3.0;
        }
        let cell = mean_edge / n as f64;
        let key = |x: &Vector3<f64>| x.map(|c| (c / cell).floor() as i64);
        let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        let bounds = |t: usize| {
            let v = self.triangles[t].map(|i| self.vertex(i));
            let lo = v[0].inf(&v[1]).inf(&v[2]);
            let hi = v[0].sup(&v[1]).sup(&v[2]);
            (key(&lo), key(&hi))
        };
        for t in 0..n {
            let (lo, hi) = bounds(t);
            for i in lo[0]..=hi[0] {
                for j in lo[1]..=hi[1] {
                    for k in lo[2]..=hi[2] {
                        grid.entry([i, j, k]).or_default().push(t);
                    }
                }
            }
        }
        let mut tested = std::collections::HashSet::new();
        for cands in grid.values() {
            for (x, &a) in cands.iter().enumerate() {
                for &b in &cands[x + 1..] {
                    let (a, b) = (a.min(b), a.max(b));
                    let shared = self.triangles[a]
                        .iter()
                        .any(|v| self.triangles[b].contains(v));
                    if shared || !tested.insert((a, b)) {
                        continue;
                    }
                    if self.edge_through(a, b) || self.edge_through(b, a) {
                        return Some((a, b));
                    }
                }
            }
        }
        None
    }

    /// Whether an edge of triangle `a` passes through triangle `b` (Möller–Trumbore, the
    /// segment's interior and the triangle's closed).
    fn edge_through(&self, a: usize, b: usize) -> bool {
        let [p0, p1, p2] = self.triangles[b].map(|i| self.vertex(i));
        let (e1, e2) = (p1 - p0, p2 - p0);
        let ta = self.triangles[a];
        (0..3).any(|k| {
            let (o, end) = (self.vertex(ta[k]), self.vertex(ta[(k + 1) % 3]));
            let d = end - o;
            let h = d.cross(&e2);
            let det = e1.dot(&h);
            if det.abs() < 1e-14 * e1.norm() * e2.norm() * d.norm() {
                return false;
            }
            let s = o - p0;
            let u = s.dot(&h) / det;
            let q = s.cross(&e1);
            let v = d.dot(&q) / det;
            let t = e2.dot(&q) / det;
            (0.0..=1.0).contains(&u) && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < 1.0
        })
    }

    /// The surface with its flat caps removed, for a closed surface whose openings are capped:
    /// a cap is a connected set of triangles whose normals lie within `flat` (radians) of its
    /// first triangle's, every triangle beside it turned by at least `rim` from that normal
    /// (a cap meets the wall at a sharp edge; a flat strip of a smooth wall does not).
    pub fn without_caps(&self, flat: f64, rim: f64) -> Result<LumenSurface, String> {
        let n = self.triangles.len();
        let normal = |t: usize| {
            let [a, b, c] = self.triangles[t].map(|i| self.vertex(i));
            (b - a).cross(&(c - a)).normalize()
        };
        let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); n];
        for uses in self.edges().values() {
            if let [(a, _), (b, _)] = uses[..] {
                neighbours[a].push(b);
                neighbours[b].push(a);
            }
        }
        let mut region = vec![usize::MAX; n];
        let mut cap = vec![false; n];
        let mut caps = 0;
        for seed in 0..n {
            if region[seed] != usize::MAX {
                continue;
            }
            let n0 = normal(seed);
            let (mut members, mut stack) = (vec![seed], vec![seed]);
            region[seed] = seed;
            while let Some(t) = stack.pop() {
                for &u in &neighbours[t] {
                    if region[u] == usize::MAX && normal(u).dot(&n0) >= flat.cos() {
                        region[u] = seed;
                        members.push(u);
                        stack.push(u);
                    }
                }
            }
            let sharp = members.iter().all(|&t| {
                neighbours[t]
                    .iter()
                    .all(|&u| region[u] == seed || normal(u).dot(&n0) <= rim.cos())
            });
            if sharp {
                caps += 1;
                for t in members {
                    cap[t] = true;
                }
            }
        }
        if caps == 0 {
            return Err(format!(
                "closed, and no flat cap: no set of triangles within {:.1}° of one normal meets the rest at {:.1}° or more",
                flat.to_degrees(),
                rim.to_degrees()
            ));
        }
        Ok(LumenSurface {
            points: self.points.clone(),
            triangles: (0..n)
                .filter(|&t| !cap[t])
                .map(|t| self.triangles[t])
                .collect(),
        })
    }

    /// The boundary loops: chains of the edges on one triangle, each in the order its
    /// triangles run it.
    pub fn boundary_loops(&self) -> Result<Vec<Vec<u32>>, String> {
        let mut next: HashMap<u32, u32> = HashMap::new();
        for ((lo, hi), uses) in self.edges() {
            if let [(t, forward)] = uses[..] {
                let (a, b) = if forward { (lo, hi) } else { (hi, lo) };
                if next.insert(a, b).is_some() {
                    return Err(format!(
                        "not manifold: vertex {a} starts two boundary edges (triangle {t}); openings must be simple loops"
                    ));
                }
            }
        }
        let mut loops = Vec::new();
        let mut starts: Vec<u32> = next.keys().copied().collect();
        starts.sort_unstable();
        let mut seen = std::collections::HashSet::new();
        for s in starts {
            if seen.contains(&s) {
                continue;
            }
            let mut chain = vec![s];
            seen.insert(s);
            let mut v = s;
            loop {
                let Some(&w) = next.get(&v) else {
                    return Err(format!("a boundary chain stops at vertex {v}"));
                };
                if w == s {
                    break;
                }
                if !seen.insert(w) {
                    return Err(format!("boundary loops meet at vertex {w}"));
                }
                chain.push(w);
                v = w;
            }
            loops.push(chain);
        }
        Ok(loops)
    }

    /// The openings named by `names` (name, a point near it): every boundary loop fitted by
    /// its plane (planar to `planarity` of its radius), each named by the one point nearer
    /// its centre than its radius times `reach`. Refused: a loop not planar, a point near no
    /// loop, a loop two points name, a loop no point names.
    pub fn openings(
        &self,
        names: &[(String, [f64; 3])],
        planarity: f64,
        reach: f64,
    ) -> Result<Vec<Opening>, String> {
        let loops = self.boundary_loops()?;
        if loops.is_empty() {
            return Err(
                "closed: no boundary loop, so no opening (flat caps are not yet detected)".into(),
            );
        }
        let fitted: Vec<Opening> = loops.into_iter().map(|l| self.fit(l)).collect();
        // The lumen's side: the closed volume (surface and caps) is positive with the
        // triangles' normals outward.
        let outward = self.enclosed_volume(&fitted) > 0.0;
        let mut named: Vec<Option<String>> = vec![None; fitted.len()];
        for (name, p) in names {
            let p = Vector3::from(*p);
            let (k, d) = fitted
                .iter()
                .enumerate()
                .map(|(k, o)| (k, (p - Vector3::from(o.centre)).norm() / o.radius))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("a loop");
            if d > reach {
                return Err(format!(
                    "'{name}': no opening near {:?}; the nearest is centred at {:?}, {:.3} of its radius away",
                    p.as_slice(),
                    fitted[k].centre,
                    d
                ));
            }
            if let Some(other) = &named[k] {
                return Err(format!(
                    "'{name}' and '{other}' name the same opening, centred at {:?}",
                    fitted[k].centre
                ));
            }
            named[k] = Some(name.clone());
        }
        let mut out = Vec::new();
        for (mut o, name) in fitted.into_iter().zip(named) {
            let Some(name) = name else {
                return Err(format!(
                    "the opening centred at {:?} (radius {:.4e} m) is named by no point",
                    o.centre, o.radius
                ));
            };
            if o.planarity > planarity {
                return Err(format!(
                    "opening '{name}' is not planar: a vertex is {:.3} of its radius off its plane (at most {planarity})",
                    o.planarity
                ));
            }
            if !outward {
                o.normal = o.normal.map(|c| -c);
            }
            o.name = name;
            out.push(o);
        }
        Ok(out)
    }

    /// A loop's plane: its vector area A = ½ Σ pᵢ × pᵢ₊₁ (its normal −A/|A|: the loop runs
    /// against the caps' orientation), the area's centroid, √(|A|/π), and the worst vertex's
    /// distance from the plane.
    fn fit(&self, l: Vec<u32>) -> Opening {
        let p: Vec<Vector3<f64>> = l.iter().map(|&i| self.vertex(i)).collect();
        let mean = p.iter().sum::<Vector3<f64>>() / p.len() as f64;
        let (mut area, mut centre) = (Vector3::zeros(), Vector3::zeros());
        for k in 0..p.len() {
            let (a, b) = (p[k] - mean, p[(k + 1) % p.len()] - mean);
            let tri = 0.5 * a.cross(&b);
            area += tri;
            centre += tri.norm() * (a + b) / 3.0;
        }
        let normal = -area.normalize();
        let centre = mean + centre / area.norm();
        let radius = (area.norm() / std::f64::consts::PI).sqrt();
        let off = p
            .iter()
            .map(|x| (x - centre).dot(&normal).abs())
            .fold(0.0, f64::max);
        Opening {
            name: String::new(),
            loop_vertices: l,
            centre: centre.into(),
            normal: normal.into(),
            radius,
            planarity: off / radius,
        }
    }

    /// The signed volume of the surface closed by its openings' planar caps (divergence
    /// theorem, ⅓ ∮ x·n dA, the caps' part |A| (c·n)/3 from each fitted plane).
    fn enclosed_volume(&self, openings: &[Opening]) -> f64 {
        let surface: f64 = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertex(i));
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        let caps: f64 = openings
            .iter()
            .map(|o| {
                let area = std::f64::consts::PI * o.radius * o.radius;
                area * Vector3::from(o.centre).dot(&Vector3::from(o.normal)) / 3.0
            })
            .sum();
        surface + caps
    }
}

/// An opening's loop vertices moved onto its fitted plane.
fn onto_plane(points: &mut [[f64; 3]], o: &Opening) {
    let (c, n) = (Vector3::from(o.centre), Vector3::from(o.normal));
    for &v in &o.loop_vertices {
        let x = Vector3::from(points[v as usize]);
        points[v as usize] = (x - (x - c).dot(&n) * n).into();
    }
}

/// A lumen closed over its openings, as the mesh stage takes it: every triangle's normal out of
/// the lumen.
#[derive(Debug, Clone, PartialEq)]
pub struct Closed {
    pub points: Vec<[f64; 3]>,
    pub lumen: Vec<[u32; 3]>,
    /// Each opening's flat cap, in the openings' order.
    pub caps: Vec<Vec<[u32; 3]>>,
}

impl LumenSurface {
    /// The surface with each of `openings` extended straight along its normal by `lengths[k]`
    /// \[m\] (0 for none): the loop, moved onto its fitted plane, swept in layers about an edge
    /// of the loop long, and the openings moved to the extensions' ends.
    pub fn extended(&self, openings: &[Opening], lengths: &[f64]) -> (LumenSurface, Vec<Opening>) {
        let mut out = self.clone();
        let mut moved = Vec::new();
        for (o, &length) in openings.iter().zip(lengths) {
            let mut o = o.clone();
            if length <= 0.0 {
                moved.push(o);
                continue;
            }
            let (c, n) = (Vector3::from(o.centre), Vector3::from(o.normal));
            let l = o.loop_vertices.clone();
            onto_plane(&mut out.points, &o);
            let edge = (0..l.len())
                .map(|k| (out.vertex(l[k]) - out.vertex(l[(k + 1) % l.len()])).norm())
                .sum::<f64>()
                / l.len() as f64;
            let layers = (length / edge).ceil().max(1.0) as usize;
            let mut last = l.clone();
            for j in 1..=layers {
                let shift = length * j as f64 / layers as f64 * n;
                let next: Vec<u32> = l
                    .iter()
                    .map(|&v| {
                        out.points.push((out.vertex(v) + shift).into());
                        (out.points.len() - 1) as u32
                    })
                    .collect();
                // The loop runs as its wall triangles run it; the strip beyond runs it back.
                for k in 0..l.len() {
                    let (a, b) = (last[k], last[(k + 1) % l.len()]);
                    let (a2, b2) = (next[k], next[(k + 1) % l.len()]);
                    out.triangles.push([b, a, a2]);
                    out.triangles.push([b, a2, b2]);
                }
                last = next;
            }
            o.centre = (c + length * n).into();
            o.loop_vertices = last;
            o.planarity = 0.0;
            moved.push(o);
        }
        (out, moved)
    }

    /// The lumen closed by a flat cap over each of `openings` (found on this surface): the
    /// loop's vertices moved onto the opening's fitted plane (by at most its planarity × radius),
    /// so that cap and wall meet in one plane the mesh stage can tag, and the cap a fan from
    /// the loop's centre. The triangles are turned so that the normals point out of the lumen.
    pub fn closed(&self, openings: &[Opening]) -> Closed {
        let outward = self.enclosed_volume(openings) > 0.0;
        let mut points = self.points.clone();
        let lumen = self
            .triangles
            .iter()
            .map(|&[a, b, c]| if outward { [a, b, c] } else { [a, c, b] })
            .collect();
        let mut caps = Vec::new();
        for o in openings {
            onto_plane(&mut points, o);
            let centre = points.len() as u32;
            points.push(o.centre);
            let l = &o.loop_vertices;
            // The loop runs as its wall triangles run it; the cap runs it the other way.
            let cap = (0..l.len())
                .map(|k| {
                    let (a, b) = (l[k], l[(k + 1) % l.len()]);
                    if outward {
                        [centre, b, a]
                    } else {
                        [centre, a, b]
                    }
                })
                .collect();
            caps.push(cap);
        }
        Closed {
            points,
            lumen,
            caps,
        }
    }
}

impl Closed {
    fn triangle(&self, t: &[u32; 3]) -> [Vector3<f64>; 3] {
        t.map(|i| Vector3::from(self.points[i as usize]))
    }

    /// The enclosed volume, ⅓ ∮ x·n dA over the lumen and the caps.
    pub fn volume(&self) -> f64 {
        self.lumen
            .iter()
            .chain(self.caps.iter().flatten())
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// The lumen's (wall's) area, the caps' left out.
    pub fn lumen_area(&self) -> f64 {
        self.lumen
            .iter()
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// A tube along +x of radius `r` and length `l`, `m` vertices around and `n` rings, its
    /// triangles' normals outward.
    pub(crate) fn tube(r: f64, l: f64, m: usize, n: usize) -> LumenSurface {
        let mut points = Vec::new();
        for j in 0..n {
            for i in 0..m {
                let phi = 2.0 * PI * i as f64 / m as f64;
                points.push([l * j as f64 / (n - 1) as f64, r * phi.cos(), r * phi.sin()]);
            }
        }
        let at = |i: usize, j: usize| (j * m + i % m) as u32;
        let mut triangles = Vec::new();
        for j in 0..n - 1 {
            for i in 0..m {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        LumenSurface { points, triangles }
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .unwrap()
            .join("target/test-out/surface");
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    fn write_binary_stl(s: &LumenSurface, path: &Path) {
        let triangles: Vec<stl_io::Triangle> = s
            .triangles
            .iter()
            .map(|t| stl_io::Triangle {
                normal: stl_io::Normal::new([0.0; 3]),
                vertices: t.map(|i| stl_io::Vertex::new(s.points[i as usize].map(|x| x as f32))),
            })
            .collect();
        let mut file = std::fs::File::create(path).unwrap();
        stl_io::write_stl(&mut file, triangles.iter()).unwrap();
    }

    fn write_ascii_stl(s: &LumenSurface, path: &Path) {
        let mut text = String::from("solid tube\n");
        for t in &s.triangles {
            text.push_str("facet normal 0 0 0\nouter loop\n");
            for &i in t {
                let p = s.points[i as usize].map(|x| x as f32);
                text.push_str(&format!("vertex {:e} {:e} {:e}\n", p[0], p[1], p[2]));
            }
            text.push_str("endloop\nendfacet\n");
        }
        text.push_str("endsolid tube\n");
        std::fs::write(path, text).unwrap();
    }

    fn write_vtp(s: &LumenSurface, path: &Path) {
        use vtkio::model::*;
        let piece = PolyDataPiece {
            points: IOBuffer::F64(s.points.iter().flatten().copied().collect()),
            verts: None,
            lines: None,
            polys: Some(VertexNumbers::XML {
                connectivity: s.triangles.iter().flatten().map(|&i| i as u64).collect(),
                offsets: (1..=s.triangles.len() as u64).map(|k| 3 * k).collect(),
            }),
            strips: None,
            data: Attributes::new(),
        };
        let vtk = Vtk {
            version: Version::new((1, 0)),
            title: String::new(),
            byte_order: ByteOrder::LittleEndian,
            data: DataSet::inline(piece),
            file_path: None,
        };
        vtk.export(path).unwrap();
    }

    fn names(l: f64) -> Vec<(String, [f64; 3])> {
        vec![
            ("inlet".into(), [0.0, 0.0, 0.0]),
            ("outlet".into(), [l, 0.001, 0.0]),
        ]
    }

    /// Binary and ASCII STL in millimetres and VTP in metres read to the same welded tube,
    /// which passes the checks and has two openings at its ends: centres on the axis, normals
    /// out of the lumen, radius that of the polygon's area, flat. With every triangle turned
    /// over, the normals still point out of the lumen.
    #[test]
    fn a_tube_in_three_formats_has_its_two_openings() {
        let (r, l) = (0.004, 0.04);
        let mm = tube(r * 1e3, l * 1e3, 24, 30);
        let binary = scratch("tube-binary.stl");
        let ascii = scratch("tube-ascii.stl");
        let vtp = scratch("tube.vtp");
        write_binary_stl(&mm, &binary);
        write_ascii_stl(&mm, &ascii);
        write_vtp(&tube(r, l, 24, 30), &vtp);
        let polygon = (0.5 * 24.0 * (2.0 * PI / 24.0).sin() / PI).sqrt() * r;
        for (path, scale) in [(&binary, 1e-3), (&ascii, 1e-3), (&vtp, 1.0)] {
            let s = read(path, scale).unwrap();
            assert_eq!((s.points.len(), s.triangles.len()), (24 * 30, 2 * 24 * 29));
            s.check().unwrap();
            let o = s.openings(&names(l), 1e-3, 1.0).unwrap();
            let inlet = o.iter().find(|o| o.name == "inlet").unwrap();
            let outlet = o.iter().find(|o| o.name == "outlet").unwrap();
            // f32 coordinates: 1e-7 relative.
            let close = |a: f64, b: f64| (a - b).abs() < 1e-6 * r.max(b.abs());
            assert!(
                close(inlet.centre[0], 0.0) && close(outlet.centre[0], l),
                "{o:?}"
            );
            assert!(
                inlet.normal[0] < -0.999_999 && outlet.normal[0] > 0.999_999,
                "{o:?}"
            );
            assert!(
                (inlet.radius / polygon - 1.0).abs() < 1e-6,
                "{}",
                inlet.radius
            );
            assert!(inlet.planarity < 1e-5, "{}", inlet.planarity);
            assert_eq!(inlet.loop_vertices.len(), 24);
        }
        let mut flipped = tube(r, l, 24, 30);
        for t in &mut flipped.triangles {
            t.swap(1, 2);
        }
        let o = flipped.openings(&names(l), 1e-3, 1.0).unwrap();
        assert!(o.iter().find(|o| o.name == "inlet").unwrap().normal[0] < -0.999_999);
    }

    /// The tube closed by a fan of triangles at each end: its two flat caps are found and
    /// removed, leaving the open tube and its two openings; the open tube has no cap to find.
    #[test]
    fn flat_caps_are_removed_to_open_a_closed_surface() {
        let (r, l, m) = (0.004, 0.04, 24);
        let open = tube(r, l, m, 30);
        let mut closed = open.clone();
        for (ring, x) in [(0, 0.0), (29, l)] {
            let centre = closed.points.len() as u32;
            closed.points.push([x, 0.0, 0.0]);
            for i in 0..m {
                let (a, b) = ((ring * m + i) as u32, (ring * m + (i + 1) % m) as u32);
                // Outward: −x at the inlet, +x at the outlet.
                closed.triangles.push(if ring == 0 {
                    [centre, b, a]
                } else {
                    [centre, a, b]
                });
            }
        }
        closed.check().unwrap();
        assert!(closed
            .openings(&names(l), 1e-3, 1.0)
            .unwrap_err()
            .starts_with("closed"));
        let (flat, rim) = (5f64.to_radians(), 45f64.to_radians());
        let opened = closed.without_caps(flat, rim).unwrap();
        assert_eq!(opened.triangles, open.triangles);
        let o = opened.openings(&names(l), 1e-3, 1.0).unwrap();
        assert_eq!(o.len(), 2);
        let e = open.without_caps(flat, rim).unwrap_err();
        assert!(e.contains("no flat cap"), "{e}");
    }

    /// One fault each, each one line naming it.
    #[test]
    fn bad_surfaces_are_refused_naming_the_fault() {
        let (r, l) = (0.004, 0.04);
        let good = tube(r, l, 16, 10);
        let mut non_manifold = good.clone();
        // An edge inside the surface (ring 3's), given a third triangle.
        let [a, b, _] = good.triangles[2 * 16 * 3];
        non_manifold.points.push([0.002, 0.01, 0.0]);
        non_manifold
            .triangles
            .push([a, b, good.points.len() as u32]);
        let e = non_manifold.check().unwrap_err();
        assert!(e.starts_with("not manifold"), "{e}");

        let mut turned = good.clone();
        turned.triangles[40].swap(1, 2);
        assert!(turned
            .check()
            .unwrap_err()
            .contains("oriented against each other"));

        let mut crossed = good.clone();
        let n = crossed.points.len() as u32;
        crossed
            .points
            .extend([[0.02, 0.0, -0.01], [0.02, 0.0, 0.01], [0.021, 0.01, 0.0]]);
        crossed.triangles.push([n, n + 1, n + 2]);
        assert!(crossed
            .check()
            .unwrap_err()
            .starts_with("self-intersecting"));

        let mut warped = good.clone();
        warped.points[3][0] += 0.3 * r;
        let e = warped.openings(&names(l), 0.05, 1.0).unwrap_err();
        assert!(e.contains("'inlet' is not planar"), "{e}");

        let twice = vec![
            ("inlet".into(), [0.0, 0.0, 0.0]),
            ("also".into(), [0.0, 0.001, 0.0]),
        ];
        let e = good.openings(&twice, 0.05, 1.0).unwrap_err();
        assert!(e.contains("name the same opening"), "{e}");

        let far = vec![
            ("inlet".into(), [0.0, 0.0, 0.0]),
            ("outlet".into(), [0.02, 0.0, 0.0]),
        ];
        let e = good.openings(&far, 0.05, 1.0).unwrap_err();
        assert!(e.contains("'outlet': no opening near"), "{e}");

        let one = vec![("inlet".into(), [0.0, 0.0, 0.0])];
        let e = good.openings(&one, 0.05, 1.0).unwrap_err();
        assert!(e.contains("is named by no point"), "{e}");

        std::fs::write(scratch("empty.stl"), "solid x\nendsolid x\n").unwrap();
        let e = read(&scratch("empty.stl"), 1.0).unwrap_err().to_string();
        assert!(e.contains("empty.stl: "), "{e}");
        let e = read(&scratch("tube.obj"), 1.0).unwrap_err().to_string();
        assert!(
            e.contains("expected a surface as .stl, .vtp or .vtk"),
            "{e}"
        );
    }

    /// The checks and openings of a 100,000-triangle tube (issue 32's target: a surface of
    /// 100k triangles prepared in under 30 s); prints the time.
    #[test]
    #[ignore]
    fn a_100k_triangle_surface_is_checked() {
        let s = tube(0.004, 0.04, 200, 251);
        let start = std::time::Instant::now();
        s.check().unwrap();
        let checked = start.elapsed().as_secs_f64();
        let o = s.openings(&names(0.04), 1e-3, 1.0).unwrap();
        println!(
            "{} triangles: checked in {checked:.2} s, {} openings in {:.2} s more",
            s.triangles.len(),
            o.len(),
            start.elapsed().as_secs_f64() - checked
        );
    }

    /// Flow extensions of one and two diameters make the tube 3 diameters longer: a valid
    /// surface, its openings at the new ends with the same normals and radii, the closed volume
    /// the longer prism's, its centreline the longer axis.
    #[test]
    fn flow_extensions_lengthen_the_tube() {
        let (r, l, m) = (0.004, 0.04, 36);
        let s = tube(r, l, m, 30);
        let openings = s.openings(&names(l), 0.05, 1.0).unwrap();
        let d = 2.0 * openings[0].radius;
        let (e, moved) = s.extended(&openings, &[d, 2.0 * d]);
        e.check().unwrap();
        let ends = vec![
            ("inlet".to_string(), [-d, 0.0, 0.0]),
            ("outlet".to_string(), [l + 2.0 * d, 0.0, 0.0]),
        ];
        assert_eq!(e.openings(&ends, 0.05, 1.0).unwrap().len(), 2);
        assert!(
            (moved[0].centre[0] + d).abs() < 1e-12,
            "{:?}",
            moved[0].centre
        );
        assert!((moved[1].centre[0] - l - 2.0 * d).abs() < 1e-12);
        for (a, b) in openings.iter().zip(&moved) {
            assert_eq!(a.normal, b.normal);
            let found = e.fit(b.loop_vertices.clone());
            assert!((found.radius - a.radius).abs() < 1e-12 * r);
        }
        let closed = e.closed(&moved);
        let prism = 0.5 * m as f64 * r * r * (2.0 * PI / m as f64).sin();
        let total = l + 3.0 * d;
        assert!((closed.volume() - prism * total).abs() < 1e-9 * prism * total);
        let c = crate::centerline::centerlines(&closed, &moved).unwrap();
        let length = crate::centerline::length(&c[0]);
        assert!(
            (length - total).abs() < 3e-3 * total,
            "{length} against {total}"
        );
    }
}
