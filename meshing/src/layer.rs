//! The wall of a surface case (`[geometry.surface]`), in two gmsh runs with the wall built
//! between them: gmsh remeshes the geometry stage's closed lumen at the profile's sizes (its
//! patches reparametrised by `ClassifySurfaces`), the wall's outer surface is the remeshed
//! lumen moved outward by the wall's thickness, its end rings join the two in each opening's
//! plane, and gmsh meshes the fluid and the wall volumes inside these shells
//! (docs/geometry.md, "A surface of your own").

use crate::sizes::Sizes;
use nalgebra::Vector3;
use pipeline::Sidecar;
use std::collections::HashMap;

/// Sweeps of neighbour averaging of the wall's offset directions.
pub const OFFSET_SMOOTHING: usize = 5;

/// The closed lumen remeshed, and the wall's surfaces around it, over shared points.
#[derive(Debug, Clone, Default)]
pub struct Shells {
    pub points: Vec<[f64; 3]>,
    /// Normals out of the fluid.
    pub lumen: Vec<[u32; 3]>,
    /// Each opening's disk, in the sidecar's order.
    pub caps: Vec<Vec<[u32; 3]>>,
    pub outer: Vec<[u32; 3]>,
    /// Each opening's wall ring, in the sidecar's order.
    pub rings: Vec<Vec<[u32; 3]>>,
    /// The lumen's diameter along its inward normal at each point (0 off the lumen) \[m\].
    pub diameter: Vec<f64>,
}

/// The first gmsh run's script: the closed lumen (`surface`, the geometry stage's
/// `geometry.msh`) reparametrised patch by patch and remeshed at `sizes`, the background
/// `field` giving the refinement zones ([`crate::size_field`]).
pub fn remesh_script(surface: &str, sizes: &Sizes, field: &str) -> String {
    let size = sizes.size;
    format!(
        "// Written by the mesh stage: the lumen remeshed.\n\
         Merge \"{surface}\";\n\
         // Patches split where the surface turns by more than 40°, along the caps' rims, and\n\
         // until each can be parametrised, so that gmsh can remesh it.\n\
         ClassifySurfaces{{40 * Pi / 180, 1, 1, Pi}};\n\
         CreateGeometry;\n\
         Mesh.MeshSizeMax = {size:e};\nMesh.MeshSizeMin = {min:e};\n\
         Mesh.MeshSizeFromPoints = 0;\nMesh.MeshSizeExtendFromBoundary = 0;\n\
         Mesh.Algorithm = 6;\nMesh.SaveAll = 1;\nGeneral.NumThreads = 1;\n{field}",
        min = 0.25 * sizes.finest()
    )
}

/// The second gmsh run's script: the fluid inside the lumen and the caps, the wall between the
/// lumen, its outer surface and the rings, meshed at `sizes` (`field` as for
/// [`remesh_script`]) with quadratic elements
/// (edge nodes at the straight edges' midpoints: the shells are flat triangles).
pub fn volume_script(shells: &str, openings: usize, sizes: &Sizes, field: &str) -> String {
    let size = sizes.size;
    let caps: Vec<String> = (0..openings).map(|k| (2 + k).to_string()).collect();
    let rings: Vec<String> = (0..openings)
        .map(|k| (3 + openings + k).to_string())
        .collect();
    format!(
        "// Written by the mesh stage: the fluid and the wall inside the shells.\n\
         Merge \"{shells}\";\n\
         Surface Loop(1) = {{1, {caps}}};\nVolume(1) = {{1}};\n\
         Surface Loop(2) = {{1, {outer}, {rings}}};\nVolume(2) = {{2}};\n\
         Mesh.MeshSizeMax = {size:e};\nMesh.MeshSizeMin = {min:e};\n\
         Mesh.MeshSizeFromPoints = 0;\n\
         Mesh.Algorithm3D = 1;\nMesh.Optimize = 1;\n\
         Mesh.ElementOrder = 2;\nMesh.HighOrderOptimize = 0;\n\
         Mesh.SaveAll = 1;\nGeneral.NumThreads = 1;\n{field}",
        caps = caps.join(", "),
        outer = 2 + openings,
        rings = rings.join(", "),
        min = 0.25 * sizes.finest()
    )
}

impl Shells {
    /// The patches as [`pipeline::gmsh::write_triangles`] takes them: the lumen 1, the caps
    /// 2 … n + 1, the outer surface n + 2, the rings n + 3 … 2n + 2 (what [`volume_script`]
    /// bounds its volumes with).
    pub fn patches(&self) -> Vec<(i32, &[[u32; 3]])> {
        let n = self.caps.len() as i32;
        let mut out = vec![(1, self.lumen.as_slice())];
        for (k, c) in self.caps.iter().enumerate() {
            out.push((2 + k as i32, c.as_slice()));
        }
        out.push((n + 2, self.outer.as_slice()));
        for (k, r) in self.rings.iter().enumerate() {
            out.push((n + 3 + k as i32, r.as_slice()));
        }
        out
    }
}

/// Triangles by their corners.
pub type Facets = Vec<[Vector3<f64>; 3]>;

fn v(p: [f64; 3]) -> Vector3<f64> {
    Vector3::from(p)
}

/// The shells around the remeshed closed lumen (`points`, and each triangle with its gmsh
/// surface): a surface whose every point lies in an opening's plane (to 1e-6 of the reference
/// diameter) within its `outer_radius` is that opening's cap, the rest is the lumen. The wall's
/// outer surface is each lumen point x moved to x + h(d) m: m its normal (area-weighted, out of
/// the fluid) averaged over its neighbours [`OFFSET_SMOOTHING`] times, on a cap's rim turned
/// into the cap's plane so that the ring stays in it; d the lumen's diameter there along its
/// inward normal; h the case's `thickness` rule.
pub fn shells(
    points: &[[f64; 3]],
    triangles: &[([u32; 3], i32)],
    sidecar: &Sidecar,
    thickness: &dyn Fn(f64) -> f64,
) -> Result<Shells, String> {
    let tol = 1e-6 * sidecar.reference_diameter;
    let n_open = sidecar.openings.len();
    // Which opening's cap each gmsh surface is, if any.
    let mut surfaces: Vec<i32> = triangles.iter().map(|t| t.1).collect();
    surfaces.sort_unstable();
    surfaces.dedup();
    let on_cap = |k: usize, p: [f64; 3]| {
        let o = &sidecar.openings[k];
        let d = v(p) - v(o.center);
        d.dot(&v(o.normal)).abs() < tol && d.norm() < o.outer_radius
    };
    let mut cap_of: HashMap<i32, usize> = HashMap::new();
    for &s in &surfaces {
        let mine: Vec<&[u32; 3]> = triangles
            .iter()
            .filter(|t| t.1 == s)
            .map(|t| &t.0)
            .collect();
        if let Some(k) = (0..n_open).find(|&k| {
            mine.iter()
                .all(|t| t.iter().all(|&i| on_cap(k, points[i as usize])))
        }) {
            cap_of.insert(s, k);
        }
    }
    for (k, o) in sidecar.openings.iter().enumerate() {
        if !cap_of.values().any(|&c| c == k) {
            return Err(format!(
                "the remeshed lumen has no cap in the plane of opening '{}'",
                o.name
            ));
        }
    }
    // Only the points the triangles use, renumbered.
    let mut index = vec![u32::MAX; points.len()];
    let mut kept = Vec::new();
    let mut all: Vec<([u32; 3], Option<usize>)> = Vec::with_capacity(triangles.len());
    for (t, s) in triangles {
        let t = t.map(|i| {
            if index[i as usize] == u32::MAX {
                index[i as usize] = kept.len() as u32;
                kept.push(points[i as usize]);
            }
            index[i as usize]
        });
        all.push((t, cap_of.get(s).copied()));
    }
    orient_outward(&kept, &mut all)?;
    let mut out = Shells {
        points: kept,
        caps: vec![Vec::new(); n_open],
        rings: vec![Vec::new(); n_open],
        ..Shells::default()
    };
    for (t, cap) in &all {
        match cap {
            Some(k) => out.caps[*k].push(*t),
            None => out.lumen.push(*t),
        }
    }
    let n = out.points.len();
    let mut rim: Vec<Option<usize>> = vec![None; n];
    for (k, cap) in out.caps.iter().enumerate() {
        for t in cap {
            for &i in t {
                rim[i as usize] = Some(k);
            }
        }
    }
    let mut normal = vec![Vector3::zeros(); n];
    for t in &out.lumen {
        let [a, b, c] = t.map(|i| v(out.points[i as usize]));
        let area_normal = 0.5 * (b - a).cross(&(c - a));
        for &i in t {
            normal[i as usize] += area_normal;
        }
    }
    for (i, m) in normal.iter_mut().enumerate() {
        if let Some(k) = rim[i] {
            let nk = v(sidecar.openings[k].normal);
            *m -= m.dot(&nk) * nk;
        }
        if m.norm() > 0.0 {
            *m = m.normalize();
        }
    }
    out.diameter = diameter(&out, &normal, &rim, &sidecar.openings)?;
    // The offset's directions: the normals averaged over their neighbours, so that where the
    // lumen turns sharply (a branch's root) neighbouring points do not move across each other.
    let mut around: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &out.lumen {
        for k in 0..3 {
            around[t[k] as usize].push(t[(k + 1) % 3]);
        }
    }
    let mut offset = normal.clone();
    for _ in 0..OFFSET_SMOOTHING {
        let last = offset.clone();
        for i in 0..n {
            if around[i].is_empty() {
                continue;
            }
            let mut m = last[i]
                + around[i]
                    .iter()
                    .map(|&j| last[j as usize])
                    .sum::<Vector3<f64>>();
            if let Some(k) = rim[i] {
                let nk = v(sidecar.openings[k].normal);
                m -= m.dot(&nk) * nk;
            }
            if m.norm() > 0.0 {
                offset[i] = m.normalize();
            }
        }
    }
    let normal = offset;
    let mut outer_index = vec![u32::MAX; n];
    let on_lumen: Vec<bool> = {
        let mut on = vec![false; n];
        for t in &out.lumen {
            for &i in t {
                on[i as usize] = true;
            }
        }
        on
    };
    for i in 0..n {
        if on_lumen[i] {
            outer_index[i] = out.points.len() as u32;
            let h = thickness(out.diameter[i]);
            out.points.push((v(out.points[i]) + h * normal[i]).into());
        }
    }
    // Normals out of the wall: the outer surface faces as the lumen (out of the fluid).
    out.outer = out
        .lumen
        .iter()
        .map(|t| t.map(|i| outer_index[i as usize]))
        .collect();
    // A rim edge a → b, as its lumen triangle runs it (the wall runs it b → a), with its image
    // a' → b' makes the quad (a, b, b', a') of the ring.
    let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &out.lumen {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    for t in out.lumen.clone() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if uses[&(a.min(b), a.max(b))] != 1 {
                continue;
            }
            let ring = match (rim[a as usize], rim[b as usize]) {
                (Some(ka), Some(kb)) if ka == kb => ka,
                _ => {
                    return Err(format!(
                        "the remeshed lumen's edge at {:?} is open but on no cap",
                        out.points[a as usize]
                    ))
                }
            };
            let (a2, b2) = (outer_index[a as usize], outer_index[b as usize]);
            out.rings[ring].push([a, b, b2]);
            out.rings[ring].push([a, b2, a2]);
        }
    }
    Ok(out)
}

/// Turn the closed surface's triangles alike across every shared edge, then all of them so
/// that the enclosed volume ⅓ ∮ x·n dA is positive (normals out of the fluid).
fn orient_outward(
    points: &[[f64; 3]],
    tris: &mut [([u32; 3], Option<usize>)],
) -> Result<(), String> {
    let mut on_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, (t, _)) in tris.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            on_edge.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    if let Some(((a, _), u)) = on_edge.iter().find(|(_, u)| u.len() != 2) {
        return Err(format!(
            "the remeshed lumen is not closed: an edge at {:?} is on {} triangles",
            points[*a as usize],
            u.len()
        ));
    }
    let runs = |t: &[u32; 3], a: u32, b: u32| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    let mut done = vec![false; tris.len()];
    for seed in 0..tris.len() {
        if done[seed] {
            continue;
        }
        done[seed] = true;
        let mut stack = vec![seed];
        while let Some(i) = stack.pop() {
            let t = tris[i].0;
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                for &j in &on_edge[&(a.min(b), a.max(b))] {
                    if j == i || done[j] {
                        continue;
                    }
                    if runs(&tris[j].0, a, b) {
                        tris[j].0.swap(1, 2);
                    }
                    done[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    let volume: f64 = tris
        .iter()
        .map(|(t, _)| {
            let [a, b, c] = t.map(|i| v(points[i as usize]));
            a.dot(&b.cross(&c))
        })
        .sum();
    if volume < 0.0 {
        for (t, _) in tris.iter_mut() {
            t.swap(1, 2);
        }
    }
    Ok(())
}

/// The lumen's diameter at each of its points: the distance along the inward normal to the
/// nearest other triangle of the closed surface (Möller–Trumbore against the triangles of a
/// uniform grid's cells along the ray), averaged over each point's neighbours three times so
/// that a ray into a branch's mouth does not make a spike.
fn diameter(
    s: &Shells,
    normal: &[Vector3<f64>],
    rim: &[Option<usize>],
    openings: &[pipeline::sidecar::Opening],
) -> Result<Vec<f64>, String> {
    let all: Vec<[u32; 3]> = s
        .lumen
        .iter()
        .chain(s.caps.iter().flatten())
        .copied()
        .collect();
    let tri = |t: &[u32; 3]| t.map(|i| v(s.points[i as usize]));
    let (mut lo, mut hi) = (v(s.points[0]), v(s.points[0]));
    let mut edge = 0.0;
    for t in &all {
        let [a, b, c] = tri(t);
        edge += ((b - a).norm() + (c - b).norm() + (a - c).norm()) / 3.0;
        for p in [a, b, c] {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
    }
    let cell = 2.0 * edge / all.len() as f64;
    let key = |x: &Vector3<f64>| -> [i64; 3] { x.map(|c| (c / cell).floor() as i64).into() };
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, t) in all.iter().enumerate() {
        let [a, b, c] = tri(t);
        // Padded by half a cell: the ray, sampled every half cell, is within a quarter of a
        // cell of a sample, so a triangle it meets is listed in that sample's cell.
        let pad = Vector3::repeat(0.5 * cell);
        let (l, h) = (
            key(&(a.inf(&b).inf(&c) - pad)),
            key(&(a.sup(&b).sup(&c) + pad)),
        );
        for x in l[0]..=h[0] {
            for y in l[1]..=h[1] {
                for z in l[2]..=h[2] {
                    grid.entry([x, y, z]).or_default().push(i as u32);
                }
            }
        }
    }
    let reach = (hi - lo).norm();
    let n = s.points.len();
    let mut on_lumen = vec![false; n];
    for t in &s.lumen {
        for &i in t {
            on_lumen[i as usize] = true;
        }
    }
    let hit = |o: Vector3<f64>, d: Vector3<f64>, t: &[u32; 3]| -> Option<f64> {
        let [p0, p1, p2] = tri(t);
        let (e1, e2) = (p1 - p0, p2 - p0);
        let h = d.cross(&e2);
        let det = e1.dot(&h);
        if det.abs() < 1e-14 * e1.norm() * e2.norm() {
            return None;
        }
        let q = o - p0;
        let a = q.dot(&h) / det;
        let w = q.cross(&e1);
        let b = d.dot(&w) / det;
        let r = e2.dot(&w) / det;
        ((0.0..=1.0).contains(&a) && b >= 0.0 && a + b <= 1.0 && r > 1e-3 * cell).then_some(r)
    };
    let mut d = vec![0.0; n];
    let mut stamp = vec![usize::MAX; all.len()];
    for i in 0..n {
        if !on_lumen[i] {
            continue;
        }
        // From a cap's rim the ray runs along the cap: start it a little inside the lumen, so
        // that it meets the far wall's triangles inside rather than on their edges.
        let inward = rim[i].map_or(Vector3::zeros(), |k| -1e-3 * cell * v(openings[k].normal));
        let (o, dir) = (v(s.points[i]) + inward, -normal[i]);
        let mut best = f64::INFINITY;
        let mut walked = 0.0;
        while walked < reach && walked < best + cell {
            let p = o + walked * dir;
            if let Some(list) = grid.get(&key(&p)) {
                for &t in list {
                    let t = t as usize;
                    if stamp[t] == i || all[t].contains(&(i as u32)) {
                        continue;
                    }
                    stamp[t] = i;
                    if let Some(r) = hit(o, dir, &all[t]) {
                        best = best.min(r);
                    }
                }
            }
            walked += 0.5 * cell;
        }
        if !best.is_finite() {
            return Err(format!(
                "the ray into the lumen from {:?} meets no wall: the remeshed lumen is not closed",
                s.points[i]
            ));
        }
        d[i] = best;
    }
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &s.lumen {
        for k in 0..3 {
            neighbours[t[k] as usize].push(t[(k + 1) % 3]);
        }
    }
    for _ in 0..3 {
        let last = d.clone();
        for i in 0..n {
            if on_lumen[i] && !neighbours[i].is_empty() {
                let sum: f64 = neighbours[i].iter().map(|&j| last[j as usize]).sum();
                d[i] = 0.5 * last[i] + 0.5 * sum / neighbours[i].len() as f64;
            }
        }
    }
    Ok(d)
}

/// gmsh's 10-node tetrahedron: its edge nodes 4…9 on these vertex pairs.
const GMSH_TET10_EDGES: [(usize, usize); 6] = [(0, 1), (1, 2), (2, 0), (3, 0), (3, 2), (3, 1)];

/// Move the edge nodes of the meshed lumen (the edges of the shells' lumen triangles, found by
/// their end points' coordinates to a picometre: gmsh writes 16 digits, not always the double
/// it read) from the straight edges' midpoints to the
/// nearest point of `surface` (the geometry stage's lumen, the input), so the quadratic lumen
/// follows the input as the parametric kinds' follows their CAD surface; on a cap's rim, to
/// that point's projection on the cap's plane. The matching edge node of the outer surface
/// moves by the same displacement, so the wall keeps its thickness. Returns how many lumen edge
/// nodes moved.
pub fn snap_lumen(
    msh: &mut crate::msh::MshTets,
    shells: &Shells,
    surface: &[[Vector3<f64>; 3]],
    sidecar: &Sidecar,
) -> usize {
    let bits = |p: &[f64; 3]| p.map(|x| (x * 1e12).round() as i64);
    let mut shell_point: HashMap<[i64; 3], u32> = HashMap::new();
    for t in shells.lumen.iter().chain(&shells.outer) {
        for &i in t {
            shell_point.insert(bits(&shells.points[i as usize]), i);
        }
    }
    let mut outer_of: HashMap<u32, u32> = HashMap::new();
    for (l, o) in shells.lumen.iter().zip(&shells.outer) {
        for k in 0..3 {
            outer_of.insert(l[k], o[k]);
        }
    }
    let mut rim: HashMap<u32, usize> = HashMap::new();
    for (k, cap) in shells.caps.iter().enumerate() {
        for &i in cap.iter().flatten() {
            rim.insert(i, k);
        }
    }
    let lumen_edges: std::collections::HashSet<(u32, u32)> = shells
        .lumen
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]))))
        .collect();
    let shell: Vec<Option<u32>> = msh
        .points
        .iter()
        .map(|p| shell_point.get(&bits(p)).copied())
        .collect();
    // Each meshed edge node by the shells' edge it sits on.
    let mut node_of: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &msh.tets {
        for (k, &(a, b)) in GMSH_TET10_EDGES.iter().enumerate() {
            if let (Some(i), Some(j)) = (shell[t[a] as usize], shell[t[b] as usize]) {
                node_of.insert((i.min(j), i.max(j)), t[4 + k]);
            }
        }
    }
    let nearest = pipeline::nearest::Nearest::new(surface);
    let mut moved = 0;
    let mut shift: HashMap<u32, Vector3<f64>> = HashMap::new();
    for &(i, j) in &lumen_edges {
        let Some(&node) = node_of.get(&(i, j)) else {
            continue;
        };
        let x = v(msh.points[node as usize]);
        let mut y = nearest.point(x);
        if let (Some(&ki), Some(&kj)) = (rim.get(&i), rim.get(&j)) {
            if ki == kj {
                let o = &sidecar.openings[ki];
                let n = v(o.normal);
                y -= (y - v(o.center)).dot(&n) * n;
            }
        }
        msh.points[node as usize] = y.into();
        moved += 1;
        shift.insert(node, y - x);
        let (oi, oj) = (outer_of[&i], outer_of[&j]);
        if let Some(&outer) = node_of.get(&(oi.min(oj), oi.max(oj))) {
            msh.points[outer as usize] = (v(msh.points[outer as usize]) + (y - x)).into();
            shift.insert(outer, y - x);
        }
    }
    smooth_inside(msh, &shift);
    moved
}

/// Carry the lumen's and the outer surface's edge-node shifts into the other edge nodes, each
/// the mean of the shifts of the edge nodes it shares a tetrahedron with (ten Jacobi sweeps;
/// the surfaces' own stay fixed), so a thin wall element curves with its faces rather than
/// inverting.
fn smooth_inside(msh: &mut crate::msh::MshTets, shifted: &HashMap<u32, Vector3<f64>>) {
    // The boundary's other edge nodes (the caps', the rings') stay where they are.
    let mut faces: HashMap<[u32; 3], (usize, [u32; 3])> = HashMap::new();
    for t in &msh.tets {
        for skip in 0..4 {
            let corners: Vec<usize> = (0..4).filter(|&c| c != skip).collect();
            let mut key = [t[corners[0]], t[corners[1]], t[corners[2]]];
            key.sort_unstable();
            let edge = |a: usize, b: usize| {
                let k = GMSH_TET10_EDGES
                    .iter()
                    .position(|&(p, q)| (p, q) == (a, b) || (p, q) == (b, a))
                    .expect("an edge");
                t[4 + k]
            };
            let nodes = [
                edge(corners[0], corners[1]),
                edge(corners[1], corners[2]),
                edge(corners[0], corners[2]),
            ];
            faces.entry(key).or_insert((0, nodes)).0 += 1;
        }
    }
    let mut fixed = shifted.clone();
    for (count, nodes) in faces.values() {
        if *count == 1 {
            for &n in nodes {
                fixed.entry(n).or_insert_with(Vector3::zeros);
            }
        }
    }
    let fixed = &fixed;
    let mut neighbours: HashMap<u32, Vec<u32>> = HashMap::new();
    for t in &msh.tets {
        for &a in &t[4..] {
            if fixed.contains_key(&a) {
                continue;
            }
            let list = neighbours.entry(a).or_default();
            list.extend(t[4..].iter().copied().filter(|&b| b != a));
        }
    }
    let mut shift: HashMap<u32, Vector3<f64>> =
        neighbours.keys().map(|&a| (a, Vector3::zeros())).collect();
    for _ in 0..10 {
        let last = shift.clone();
        for (a, list) in &neighbours {
            let sum: Vector3<f64> = list
                .iter()
                .map(|b| {
                    fixed
                        .get(b)
                        .or_else(|| last.get(b))
                        .copied()
                        .unwrap_or_default()
                })
                .sum();
            shift.insert(*a, sum / list.len() as f64);
        }
    }
    for (a, d) in shift {
        let p = v(msh.points[a as usize]) + d;
        msh.points[a as usize] = p.into();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pipeline::sidecar::{Nominal, Opening};
    use std::f64::consts::PI;

    /// A closed tube along +x as gmsh would hand it back: radius `r`, length `l`, `m` (even)
    /// vertices around and `n` rings, its wall surface 1 and its end disks 2 and 3 (fans from
    /// their centres), the triangles turned every which way.
    fn closed_tube(r: f64, l: f64, m: usize, n: usize) -> pipeline::gmsh::Triangles {
        let mut points = Vec::new();
        for k in 0..=n {
            for j in 0..m {
                let a = 2.0 * PI * j as f64 / m as f64;
                points.push([l * k as f64 / n as f64, r * a.cos(), r * a.sin()]);
            }
        }
        let id = |k: usize, j: usize| (k * m + j % m) as u32;
        let mut tris = Vec::new();
        for k in 0..n {
            for j in 0..m {
                let (a, b, c, d) = (id(k, j), id(k, j + 1), id(k + 1, j), id(k + 1, j + 1));
                tris.push(([a, c, b], 1));
                tris.push(([b, d, c], 1));
            }
        }
        let c0 = points.len() as u32;
        points.push([0.0; 3]);
        points.push([l, 0.0, 0.0]);
        for j in 0..m {
            tris.push(([c0, id(0, j), id(0, j + 1)], 2));
            tris.push(([c0 + 1, id(n, j + 1), id(n, j)], 3));
        }
        for (i, t) in tris.iter_mut().enumerate() {
            if i % 3 == 0 {
                t.0.swap(1, 2);
            }
        }
        (points, tris)
    }

    fn sidecar(r: f64, l: f64, names: [&str; 2]) -> Sidecar {
        let opening = |name: &str, x: f64, nx: f64| Opening {
            name: name.into(),
            center: [x, 0.0, 0.0],
            normal: [nx, 0.0, 0.0],
            lumen_radius: r,
            outer_radius: 2.0 * r,
        };
        Sidecar {
            kind: "surface".into(),
            reference_diameter: 2.0 * r,
            openings: vec![opening(names[0], 0.0, -1.0), opening(names[1], l, 1.0)],
            centerlines: vec![],
            apex: None,
            sections: vec![],
            refinements: vec![],
            sites: vec![],
            nominal: Nominal::default(),
        }
    }

    /// On a tube of an even number of vertices around, the ray into the lumen from a vertex
    /// meets the opposite one: the diameter is 2r exactly. The wall of ratio 0.1 is then
    /// 0.2 r thick everywhere, radially outward (in the end planes at the rims); each ring has
    /// two triangles a rim edge, in its opening's plane; the caps are found in the openings'
    /// order whatever their gmsh numbers; and the fluid and the wall are closed and turned out
    /// of the fluid (the lumen's enclosed volume is the prism's).
    #[test]
    fn a_tube_gets_a_wall_of_its_ratio_and_rings_in_its_end_planes() {
        let (r, l, m, n) = (0.004, 0.03, 24, 12);
        let (points, mut tris) = closed_tube(r, l, m, n);
        // The outlet's cap comes first in gmsh's numbering.
        for t in tris.iter_mut() {
            t.1 = [0, 1, 3, 2][t.1 as usize];
        }
        let sidecar = sidecar(r, l, ["inlet", "distal"]);
        let s = shells(&points, &tris, &sidecar, &|d| 0.1 * d).unwrap();
        assert_eq!(s.caps.iter().map(Vec::len).collect::<Vec<_>>(), [m, m]);
        assert!(s.caps[0]
            .iter()
            .flatten()
            .all(|&i| s.points[i as usize][0] == 0.0));
        assert!(s.caps[1]
            .iter()
            .flatten()
            .all(|&i| s.points[i as usize][0] == l));
        assert_eq!(s.lumen.len(), 2 * m * n);
        assert_eq!(
            s.rings.iter().map(Vec::len).collect::<Vec<_>>(),
            [2 * m, 2 * m]
        );
        let on_lumen: Vec<u32> = {
            let mut v: Vec<u32> = s.lumen.iter().flatten().copied().collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        assert_eq!(on_lumen.len(), m * (n + 1));
        // Rays from the rims start a little inside, where the far wall's facets are nearer
        // than their vertices: no closer than the facets' middles, r cos(π/m).
        let chord = r * (1.0 - (PI / m as f64).cos());
        for &i in &on_lumen {
            let d = s.diameter[i as usize];
            assert!(d <= 2.0 * r * (1.0 + 1e-12) && d >= 2.0 * r - chord, "{d}");
        }
        // Every outer point 0.1 d from its lumen point, outward (the normals of a rim's
        // three triangles lean a little round the tube), at the same x.
        let radius = |p: [f64; 3]| (p[1] * p[1] + p[2] * p[2]).sqrt();
        for t in s.lumen.iter().zip(&s.outer) {
            for (&a, &b) in t.0.iter().zip(t.1.iter()) {
                let (p, q) = (s.points[a as usize], s.points[b as usize]);
                let h = 0.1 * s.diameter[a as usize];
                assert!(((v(q) - v(p)).norm() - h).abs() < 1e-12 * r);
                assert!((q[0] - p[0]).abs() < 1e-12 * r);
                assert!(radius(q) - radius(p) > 0.99 * h, "{p:?} {q:?}");
            }
        }
        for (k, x) in [(0, 0.0), (1, l)] {
            assert!(s.rings[k]
                .iter()
                .flatten()
                .all(|&i| s.points[i as usize][0] == x));
        }
        let volume = |tris: &[[u32; 3]]| -> f64 {
            tris.iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| v(s.points[i as usize]));
                    a.dot(&b.cross(&c)) / 6.0
                })
                .sum()
        };
        let prism = 0.5 * m as f64 * r * r * (2.0 * PI / m as f64).sin() * l;
        let fluid = volume(&s.lumen) + volume(&s.caps[0]) + volume(&s.caps[1]);
        assert!(
            (fluid - prism).abs() < 1e-12 * prism,
            "{fluid} against {prism}"
        );
        // The wall: the outer surface and the rings, with the lumen turned into the wall.
        let turned: Vec<[u32; 3]> = s.lumen.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let wall = volume(&s.outer) + volume(&s.rings[0]) + volume(&s.rings[1]) + volume(&turned);
        let (lo, hi) = (0.99 * 0.1 * (2.0 * r - chord) / r, 0.2);
        let annulus = |h: f64| ((1.0 + h) * (1.0 + h) - 1.0) * prism;
        assert!(
            wall > annulus(lo) && wall <= annulus(hi) * (1.0 + 1e-12),
            "{wall}"
        );
    }

    /// A remeshed lumen with no cap in an opening's plane, or an open edge, is refused in one
    /// line.
    #[test]
    fn a_lumen_without_its_caps_is_refused() {
        let (r, l) = (0.004, 0.03);
        let (points, tris) = closed_tube(r, l, 8, 4);
        let sidecar = sidecar(r, l, ["inlet", "outlet"]);
        let no_outlet: Vec<_> = tris.iter().copied().filter(|t| t.1 != 3).collect();
        let e = shells(&points, &no_outlet, &sidecar, &|d| 0.1 * d).unwrap_err();
        assert_eq!(
            e,
            "the remeshed lumen has no cap in the plane of opening 'outlet'"
        );
        let mut moved = sidecar.clone();
        moved.openings[1].center[0] = 0.5 * l;
        let e = shells(&points, &tris, &moved, &|d| 0.1 * d).unwrap_err();
        assert!(e.contains("no cap in the plane of opening 'outlet'"), "{e}");
    }
}
