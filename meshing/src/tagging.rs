//! From gmsh's quadratic tetrahedra to the tagged mesh: node order, orientation, regions,
//! curved-element validity, and the boundary and interface faces with their surface tags.

use crate::msh::MshTets;
use fem::measure::curved_jacobian_ratio;
use fem::shape::affine_det;
use pipeline::mesh::{
    tet10_flipped, Point, Region, SurfaceTag, TaggedMesh, TET10_EDGES, TET_FACES,
};
use pipeline::Sidecar;
use rayon::prelude::*;
use std::collections::HashMap;

/// Curved elements whose det J falls below this fraction of the straight element's anywhere
/// are straightened: a nearly singular isoparametric map spoils the P2 solution near it.
pub const MIN_JACOBIAN_RATIO: f64 = 1e-3;

#[derive(Debug, thiserror::Error)]
pub enum TaggingError {
    #[error("mesh: {0}")]
    Invalid(String),
}

fn invalid<T>(m: impl Into<String>) -> Result<T, TaggingError> {
    Err(TaggingError::Invalid(m.into()))
}

fn sub(a: Point, b: Point) -> Point {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: Point, b: Point) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: Point, b: Point) -> Point {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn mid(a: Point, b: Point) -> Point {
    [
        0.5 * (a[0] + b[0]),
        0.5 * (a[1] + b[1]),
        0.5 * (a[2] + b[2]),
    ]
}
fn norm2(a: Point) -> f64 {
    dot(a, a)
}

/// gmsh's 10-node tetrahedron lists its edge nodes on (0,1) (1,2) (2,0) (3,0) (3,2) (3,1); VTK's
/// on (0,1) (1,2) (0,2) (0,3) (1,3) (2,3): the last two are swapped.
fn to_vtk_order(t: &[u32; 10]) -> [u32; 10] {
    [t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], t[9], t[8]]
}

/// Whether each edge node of a (VTK-ordered) tetrahedron is nearer its own edge's midpoint
/// than any other edge's. Counted over the mesh, this checks the node-order table above
/// against the file: a few curved elements may fail it, a wrong table fails nearly all.
fn edge_nodes_in_place(t: &[u32; 10], points: &[Point]) -> bool {
    let v = [0, 1, 2, 3].map(|i| points[t[i] as usize]);
    (0..6).all(|k| {
        let p = points[t[4 + k] as usize];
        let nearest = TET10_EDGES
            .iter()
            .enumerate()
            .map(|(j, &(a, b))| (j, norm2(sub(p, mid(v[a], v[b])))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(j, _)| j);
        nearest == Some(k)
    })
}

/// Barycentric coordinates of `p` in the straight tetrahedron with vertices `v`.
fn barycentric(v: &[Point; 4], p: Point) -> [f64; 4] {
    let (a, b, c, d) = (
        sub(v[1], v[0]),
        sub(v[2], v[0]),
        sub(v[3], v[0]),
        sub(p, v[0]),
    );
    let det = dot(a, cross(b, c));
    let l1 = dot(d, cross(b, c)) / det;
    let l2 = dot(a, cross(d, c)) / det;
    let l3 = dot(a, cross(b, d)) / det;
    [1.0 - l1 - l2 - l3, l1, l2, l3]
}

/// Radius-ratio quality of the straight element, 3 r_in / r_circ: 1 for the regular
/// tetrahedron, 0 for a degenerate one (gmsh's "gamma").
pub fn radius_ratio(v: &[Point; 4]) -> f64 {
    let (a, b, c) = (sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
    let six_v = dot(a, cross(b, c)).abs();
    if six_v == 0.0 {
        return 0.0;
    }
    let area = |p: Point, q: Point, r: Point| 0.5 * norm2(cross(sub(q, p), sub(r, p))).sqrt();
    let s = area(v[0], v[1], v[2])
        + area(v[0], v[1], v[3])
        + area(v[0], v[2], v[3])
        + area(v[1], v[2], v[3]);
    let r_in = 0.5 * six_v / s; // 3V/S with V = six_v/6
    let (bc, ca, ab) = (cross(b, c), cross(c, a), cross(a, b));
    let num = [0, 1, 2].map(|i| norm2(a) * bc[i] + norm2(b) * ca[i] + norm2(c) * ab[i]);
    let r_circ = norm2(num).sqrt() / (2.0 * six_v); // |…| / (12 V)
    3.0 * r_in / r_circ
}

/// The outcome of tagging, beside the mesh itself.
#[derive(Debug, Clone, Default)]
pub struct TaggingStats {
    /// Edge nodes moved back to their edge's midpoint to keep curved elements valid.
    pub straightened_edges: usize,
    /// Fluid tetrahedra with every vertex on the lumen handed to the wall (see `wall_caps`).
    pub caps_to_wall: usize,
}

/// Fluid tetrahedra whose four vertices all lie on the lumen and which share a face with the
/// wall: the flat "caps" Delaunay meshing leaves where the lumen surface curves faster than
/// its triangles (at the carotid's fillets). A moving mesh cannot keep them: their shape is set
/// by the wall's displacement alone, and a cap a few tens of µm thick inverts as soon as the
/// wall's curvature changes by that much. Handed to the wall, they are ordinary solid elements;
/// the lumen moves inward by the cap's thickness, far below the element size. Repeated until
/// none is left, since a handed-over cap can expose another; caps touching an opening stay.
fn wall_caps(tets: &[[u32; 10]], regions: &mut [Region], n_points: usize) -> usize {
    let mut moved = 0;
    loop {
        let mut in_fluid = vec![false; n_points];
        let mut in_wall = vec![false; n_points];
        for (t, r) in tets.iter().zip(regions.iter()) {
            let side = if *r == Region::Fluid {
                &mut in_fluid
            } else {
                &mut in_wall
            };
            for &v in &t[..4] {
                side[v as usize] = true;
            }
        }
        let mut owners: HashMap<[u32; 3], Vec<u32>> = HashMap::new();
        for (t, tet) in tets.iter().enumerate() {
            for lf in TET_FACES {
                let mut k = [tet[lf[0]], tet[lf[1]], tet[lf[2]]];
                k.sort_unstable();
                owners.entry(k).or_default().push(t as u32);
            }
        }
        let caps: Vec<usize> = (0..tets.len())
            .filter(|&t| regions[t] == Region::Fluid)
            .filter(|&t| {
                tets[t][..4]
                    .iter()
                    .all(|&v| in_fluid[v as usize] && in_wall[v as usize])
            })
            .filter(|&t| {
                let mut touches_wall = false;
                for lf in TET_FACES {
                    let mut k = [tets[t][lf[0]], tets[t][lf[1]], tets[t][lf[2]]];
                    k.sort_unstable();
                    match owners[&k].as_slice() {
                        [_] => return false, // on an opening
                        pair => {
                            touches_wall |=
                                pair.iter().any(|&o| regions[o as usize] == Region::Wall)
                        }
                    }
                }
                touches_wall
            })
            .collect();
        if caps.is_empty() {
            return moved;
        }
        moved += caps.len();
        for t in caps {
            regions[t] = Region::Wall;
        }
    }
}

/// Build the tagged mesh from gmsh's tetrahedra and the geometry's sidecar.
pub fn tag(msh: MshTets, sidecar: &Sidecar) -> Result<(TaggedMesh, TaggingStats), TaggingError> {
    let MshTets {
        mut points,
        tets,
        volumes,
    } = msh;
    if sidecar.openings.len() > SurfaceTag::MAX_OPENINGS {
        return invalid(format!(
            "the geometry sidecar has {} openings, expected at most {}",
            sidecar.openings.len(),
            SurfaceTag::MAX_OPENINGS
        ));
    }
    let mut tets: Vec<[u32; 10]> = tets.iter().map(to_vtk_order).collect();
    let misplaced = tets
        .par_iter()
        .filter(|t| !edge_nodes_in_place(t, &points))
        .count();
    if misplaced * 10 > tets.len() {
        return invalid(format!(
            "{misplaced} of {} tetrahedra have edge nodes off their edges: unexpected gmsh node order",
            tets.len()
        ));
    }
    for t in tets.iter_mut() {
        let x = t.map(|i| points[i as usize]);
        let det = affine_det(&x);
        if det == 0.0 {
            return invalid(format!(
                "degenerate tetrahedron with vertices {:?}",
                &t[..4]
            ));
        }
        if det < 0.0 {
            *t = tet10_flipped(*t);
        }
    }

    // Regions: the CAD volume holding a point just inside the inlet is the fluid.
    let mut entities: Vec<i32> = volumes.clone();
    entities.sort_unstable();
    entities.dedup();
    if entities.len() != 2 {
        return invalid(format!(
            "expected two volumes (fluid and wall), gmsh produced {}",
            entities.len()
        ));
    }
    let Some(inlet) = sidecar.openings.first() else {
        return invalid("the geometry sidecar has no openings, expected the inlet first");
    };
    let probe = [0, 1, 2].map(|i| inlet.center[i] - 0.5 * inlet.lumen_radius * inlet.normal[i]);
    let holder = tets
        .par_iter()
        .position_any(|t| {
            let v = [0, 1, 2, 3].map(|i| points[t[i] as usize]);
            barycentric(&v, probe).iter().all(|&l| l >= -1e-9)
        })
        .ok_or_else(|| {
            TaggingError::Invalid(format!(
                "no element holds the point {probe:?} inside the inlet"
            ))
        })?;
    let fluid_entity = volumes[holder];
    let mut regions: Vec<Region> = volumes
        .iter()
        .map(|&v| {
            if v == fluid_entity {
                Region::Fluid
            } else {
                Region::Wall
            }
        })
        .collect();

    let mut stats = TaggingStats {
        caps_to_wall: wall_caps(&tets, &mut regions, points.len()),
        ..TaggingStats::default()
    };

    // Curved validity: where an element's map is (nearly) singular, straighten its most curved
    // edge (the edge node farthest from the edge's midpoint, relative to the edge's length) and
    // look again; straightening one edge at a time keeps as much of the curved boundary as can be.
    for _pass in 0..64 {
        let bad: Vec<usize> = (0..tets.len())
            .into_par_iter()
            .filter(|&t| {
                curved_jacobian_ratio(&tets[t].map(|i| points[i as usize])) < MIN_JACOBIAN_RATIO
            })
            .collect();
        if bad.is_empty() {
            break;
        }
        for t in bad {
            let tet = tets[t];
            let offset = |k: usize| {
                let (a, b) = TET10_EDGES[k];
                let (pa, pb) = (points[tet[a] as usize], points[tet[b] as usize]);
                norm2(sub(points[tet[4 + k] as usize], mid(pa, pb))) / norm2(sub(pa, pb))
            };
            let k = (0..6)
                .max_by(|&i, &j| offset(i).total_cmp(&offset(j)))
                .expect("six edges");
            if offset(k) > 0.0 {
                let (a, b) = TET10_EDGES[k];
                points[tet[4 + k] as usize] = mid(points[tet[a] as usize], points[tet[b] as usize]);
                stats.straightened_edges += 1;
            }
        }
    }

    // Faces, keyed by sorted vertex triple; sorted for a deterministic result.
    let mut keyed: Vec<([u32; 3], u32, u8)> = tets
        .par_iter()
        .enumerate()
        .flat_map_iter(|(t, tet)| {
            TET_FACES.iter().enumerate().map(move |(f, lf)| {
                let mut k = [tet[lf[0]], tet[lf[1]], tet[lf[2]]];
                k.sort_unstable();
                (k, t as u32, f as u8)
            })
        })
        .collect();
    keyed.par_sort_unstable();

    let tol = 1e-6 * sidecar.reference_diameter;
    let classify_boundary = |key: &[u32; 3], region: Region| -> Result<SurfaceTag, TaggingError> {
        for (k, o) in sidecar.openings.iter().enumerate() {
            let on_plane = key.iter().all(|&i| {
                let d = sub(points[i as usize], o.center);
                dot(d, o.normal).abs() < tol
                    && norm2(d).sqrt() < o.outer_radius * (1.0 + 1e-6) + tol
            });
            if on_plane {
                return Ok(if region == Region::Fluid {
                    SurfaceTag::disk(k)
                } else {
                    SurfaceTag::ring(k)
                });
            }
        }
        match region {
            Region::Wall => Ok(SurfaceTag::OUTER),
            Region::Fluid => invalid(format!(
                "a fluid boundary face at {:?} lies on no opening: the fluid is not enclosed by the wall",
                points[key[0] as usize]
            )),
        }
    };

    let mut faces = Vec::new();
    let mut face_tags = Vec::new();
    let mut face_cells = Vec::new();
    let face_nodes = |t: u32, f: u8| -> [u32; 6] {
        let tet = &tets[t as usize];
        let [a, b, c] = TET_FACES[f as usize];
        let edge = |i: usize, j: usize| {
            let k = TET10_EDGES
                .iter()
                .position(|&(p, q)| (p, q) == (i, j) || (p, q) == (j, i))
                .expect("face edge");
            tet[4 + k]
        };
        [tet[a], tet[b], tet[c], edge(a, b), edge(b, c), edge(c, a)]
    };
    let mut i = 0;
    while i < keyed.len() {
        let mut j = i + 1;
        while j < keyed.len() && keyed[j].0 == keyed[i].0 {
            j += 1;
        }
        match j - i {
            1 => {
                let (key, t, f) = keyed[i];
                face_tags.push(classify_boundary(&key, regions[t as usize])?);
                faces.push(face_nodes(t, f));
                face_cells.push(t);
            }
            2 => {
                let (a, b) = (keyed[i], keyed[i + 1]);
                let (ra, rb) = (regions[a.1 as usize], regions[b.1 as usize]);
                if ra != rb {
                    let (t, f) = if ra == Region::Fluid {
                        (a.1, a.2)
                    } else {
                        (b.1, b.2)
                    };
                    faces.push(face_nodes(t, f));
                    face_tags.push(SurfaceTag::LUMEN);
                    face_cells.push(t);
                }
            }
            n => {
                return invalid(format!(
                    "a face is shared by {n} tetrahedra: the mesh is not manifold"
                ))
            }
        }
        i = j;
    }

    let mesh = TaggedMesh {
        points,
        tets,
        regions,
        faces,
        face_tags,
        face_cells,
    };
    Ok((mesh, stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// Where the four-opening sidecar of [`four_openings`] says it was read from.
    const SIDECAR: &str = "out/segmented/geometry.json";

    /// The openings of [`four_openings`]: a name, the plane's center and outward normal.
    const OPENINGS: [(&str, Point, Point); 4] = [
        ("inlet", [0.0, 0.5, 0.5], [-1.0, 0.0, 0.0]),
        ("lca", [1.0, 0.5, 0.5], [1.0, 0.0, 0.0]),
        ("branch_2", [0.5, 1.0, 0.5], [0.0, 1.0, 0.0]),
        ("rca", [0.5, 0.5, 1.0], [0.0, 0.0, 1.0]),
    ];

    /// A fluid unit cube (volume 1) on two wall cubes (volume 2), below it in y and in z, each
    /// cut into Kuhn's six straight 10-node tetrahedra (conforming across the cubes), in
    /// gmsh's node order; and a sidecar whose four openings are the fluid cube's other four
    /// sides (an inlet, then three outlets with a user's names), their rings reaching over the
    /// wall cubes' faces in those planes.
    fn four_openings() -> (MshTets, Sidecar) {
        let mut points: Vec<Point> = Vec::new();
        let mut index: HashMap<[i64; 3], u32> = HashMap::new();
        // Points on the half-integer lattice, keyed by twice their coordinates.
        let mut node = |p: [i64; 3]| -> u32 {
            *index.entry(p).or_insert_with(|| {
                points.push(p.map(|c| c as f64 / 2.0));
                points.len() as u32 - 1
            })
        };
        let mut msh = MshTets::default();
        for (corner, volume) in [([0, 0, 0], 1), ([0, -1, 0], 2), ([0, 0, -1], 2)] {
            for axes in [
                [0, 1, 2],
                [0, 2, 1],
                [1, 0, 2],
                [1, 2, 0],
                [2, 0, 1],
                [2, 1, 0],
            ] {
                let mut v = [[0i64; 3]; 4];
                v[0] = corner.map(|c: i64| 2 * c);
                for (i, &a) in axes.iter().enumerate() {
                    v[i + 1] = v[i];
                    v[i + 1][a] += 2;
                }
                let m = |i: usize, j: usize| [0, 1, 2].map(|c| (v[i][c] + v[j][c]) / 2);
                // gmsh: edge nodes on (0,1) (1,2) (2,0) (3,0) (3,2) (3,1).
                let all = [
                    v[0],
                    v[1],
                    v[2],
                    v[3],
                    m(0, 1),
                    m(1, 2),
                    m(2, 0),
                    m(3, 0),
                    m(3, 2),
                    m(3, 1),
                ];
                msh.tets.push(all.map(&mut node));
                msh.volumes.push(volume);
            }
        }
        msh.points = points;
        let openings: Vec<String> = OPENINGS
            .iter()
            .map(|(name, c, n)| {
                format!(
                    r#"{{"name": "{name}", "center": {c:?}, "normal": {n:?},
                        "lumen_radius": 0.5, "outer_radius": 1.6}}"#
                )
            })
            .collect();
        let text = format!(
            r#"{{"kind": "surface", "reference_diameter": 1.0, "openings": [{}],
                "centerlines": [], "apex": null, "sections": [], "refinements": [],
                "nominal": {{}}}}"#,
            openings.join(", ")
        );
        (msh, Sidecar::parse(&text, Path::new(SIDECAR)).unwrap())
    }

    /// An inlet and three outlets named by a user, in a sidecar: each fluid face on opening
    /// k's plane is its disk 100 + k and each wall face there its ring 200 + k, which name back
    /// to the opening (`NAME_ring`); the fluid–wall faces are `lumen`, the wall's other faces
    /// `outer`; the mesh report counts them by name in the sidecar's order. A fifth name is
    /// refused in one line naming the sidecar and the name.
    #[test]
    fn a_sidecars_openings_number_the_disks_and_rings_and_name_them_back() {
        let (msh, sidecar) = four_openings();
        let (mesh, stats) = tag(msh, &sidecar).unwrap();
        assert_eq!((stats.caps_to_wall, stats.straightened_edges), (0, 0));
        for (k, (name, ..)) in OPENINGS.iter().enumerate() {
            let (disk, ring) = sidecar.opening_tags(name, Path::new(SIDECAR)).unwrap();
            assert_eq!((disk.id(), ring.id()), (100 + k as i32, 200 + k as i32));
        }
        // Each face's name, from its vertices and its tetrahedron's region alone.
        for f in 0..mesh.faces.len() {
            let x = mesh.face_nodes(f);
            let region = mesh.regions[mesh.face_cells[f] as usize];
            let on = OPENINGS
                .iter()
                .find(|(_, c, n)| x.iter().all(|p| dot(sub(*p, *c), *n).abs() < 1e-12));
            let want = match (on, region) {
                (Some((name, ..)), Region::Fluid) => name.to_string(),
                (Some((name, ..)), Region::Wall) => format!("{name}_ring"),
                (None, Region::Fluid) => "lumen".into(),
                (None, Region::Wall) => "outer".into(),
            };
            let tag = mesh.face_tags[f];
            assert_eq!(
                sidecar.surface_name(tag),
                Some(want),
                "face {f}, tag {}",
                tag.id()
            );
        }

        let case = pipeline::Case::parse(
            "[geometry.tube]\ndiameter = 1.0\nlength = 1.0\n",
            Path::new("cases/segmented.toml"),
            "segmented",
        )
        .unwrap();
        let profile = pipeline::case::Profile::Coarse;
        let sizes = crate::sizes(&case, profile, None);
        let run = pipeline::gmsh::GmshRun {
            seconds: 0.0,
            log: String::new(),
            warnings: Vec::new(),
        };
        let report = crate::report::MeshReport::new(
            &case, profile, &sizes, &sidecar, &mesh, &stats, &run, 0.0,
        );
        let counted: Vec<(&str, i32, usize)> = report
            .surfaces
            .iter()
            .map(|s| (s.name.as_str(), s.id, s.faces))
            .collect();
        assert_eq!(
            counted,
            [
                ("lumen", 1, 4),
                ("outer", 2, 8),
                ("inlet", 100, 2),
                ("inlet_ring", 200, 4),
                ("lca", 101, 2),
                ("lca_ring", 201, 4),
                ("branch_2", 102, 2),
                ("branch_2_ring", 202, 2),
                ("rca", 103, 2),
                ("rca_ring", 203, 2),
            ]
        );
        let summary = report.summary();
        assert!(
            summary.lines().any(|l| l.split_whitespace().take(3).eq([
                "branch_2_ring",
                "2",
                "faces"
            ])),
            "{summary}"
        );

        let e = sidecar
            .opening_tags("branch_5", Path::new(SIDECAR))
            .unwrap_err();
        assert_eq!(
            e,
            "out/segmented/geometry.json: openings: no opening 'branch_5', expected one of \
             inlet, lca, branch_2, rca (rerun the geometry stage if the case has changed)"
        );
    }

    fn tet(v: [u32; 4]) -> [u32; 10] {
        [v[0], v[1], v[2], v[3], 0, 0, 0, 0, 0, 0]
    }

    /// A fluid cap (0,1,2,3) sitting on two wall tetrahedra, between two fluid tetrahedra that
    /// each have a vertex off the lumen.
    fn cap_mesh() -> (Vec<[u32; 10]>, Vec<Region>) {
        let tets = vec![
            tet([0, 1, 2, 3]),
            tet([0, 1, 2, 4]),
            tet([0, 1, 3, 5]),
            tet([0, 2, 3, 6]),
            tet([1, 2, 3, 7]),
        ];
        use Region::{Fluid, Wall};
        (tets, vec![Fluid, Wall, Wall, Fluid, Fluid])
    }

    #[test]
    fn a_cap_on_the_lumen_goes_to_the_wall_and_nothing_else_does() {
        let (tets, mut regions) = cap_mesh();
        assert_eq!(wall_caps(&tets, &mut regions, 8), 1);
        assert_eq!(regions[0], Region::Wall);
        assert_eq!(&regions[3..], &[Region::Fluid, Region::Fluid]);
    }

    #[test]
    fn a_cap_on_an_opening_stays_fluid() {
        let (mut tets, mut regions) = cap_mesh();
        tets.pop();
        regions.pop();
        assert_eq!(wall_caps(&tets, &mut regions, 8), 0);
        assert_eq!(regions[0], Region::Fluid);
    }

    #[test]
    fn regular_tetrahedron_has_quality_one() {
        let s = 1.0 / 2f64.sqrt();
        let v = [
            [1.0, 0.0, -s],
            [-1.0, 0.0, -s],
            [0.0, 1.0, s],
            [0.0, -1.0, s],
        ];
        assert!((radius_ratio(&v) - 1.0).abs() < 1e-12);
        let flat = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.3, 0.3, 1e-6],
        ];
        assert!(radius_ratio(&flat) < 1e-4);
    }

    #[test]
    fn flipping_keeps_edge_nodes_on_their_edges() {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let mut points: Vec<Point> = v.to_vec();
        for &(a, b) in &TET10_EDGES {
            points.push(mid(v[a], v[b]));
        }
        let t = tet10_flipped([0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
        let x = t.map(|i| points[i as usize]);
        assert!(affine_det(&x) < 0.0);
        for (k, &(a, b)) in TET10_EDGES.iter().enumerate() {
            assert_eq!(x[4 + k], mid(x[a], x[b]));
        }
    }
}
