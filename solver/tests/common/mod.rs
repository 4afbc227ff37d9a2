//! What the solver's end-to-end tests share: a tube case built and meshed from case text, and
//! point evaluation of a P2 velocity.

#![allow(dead_code)]

use fem::dofmap::DofMap;
use fem::shape::tet10_values;
use nalgebra::Vector3;
use pipeline::case::{Case, Profile};
use pipeline::mesh::{Region, TaggedMesh};
use pipeline::sidecar::Sidecar;
use solver::RunPaths;
use std::path::{Path, PathBuf};

/// Geometry and coarse mesh of the tube case `text`, in `target/test-out/<name>`.
pub fn build_tube(name: &str, text: &str) -> (Case, PathBuf, TaggedMesh, Sidecar) {
    let (case, dir) = parse_case(name, text);
    let (mesh, sidecar) = mesh_case(&case, &dir);
    (case, dir, mesh, sidecar)
}

/// The case `text` as if in `target/test-out/<name>/<name>.toml`, and that folder (created).
pub fn parse_case(name: &str, text: &str) -> (Case, PathBuf) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let dir = repo.join("target").join("test-out").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let case = Case::parse(text, &dir.join(format!("{name}.toml")), name).unwrap();
    (case, dir)
}

/// Geometry and coarse mesh of a case whose files (and outputs) are in `dir`.
pub fn mesh_case(case: &Case, dir: &Path) -> (TaggedMesh, Sidecar) {
    geometry::model(case, std::path::Path::new("."))
        .unwrap()
        .build(dir)
        .unwrap();
    meshing::run(case, dir, dir, Profile::Coarse).unwrap();
    let m = dir.join("coarse");
    let mesh = TaggedMesh::read(&m.join("mesh.vtu"), &m.join("boundary.vtu")).unwrap();
    let sidecar = Sidecar::read(&dir.join("geometry.json")).unwrap();
    (mesh, sidecar)
}

/// Where simulation `name` of a case built by [`build_tube`] in `dir` reads and writes: the
/// case's folder for its inputs, `dir/coarse` for the mesh, `dir/coarse/<name>` for its outputs.
pub fn coarse_paths(dir: &Path, name: &str) -> RunPaths {
    RunPaths {
        case_file_dir: dir.to_path_buf(),
        geometry_dir: dir.to_path_buf(),
        mesh_dir: dir.join("coarse"),
        out_dir: dir.join("coarse").join(name),
    }
}

/// The velocity of `x` (velocity block first) at point `p`, located in a fluid tetrahedron by
/// the barycentric coordinates of its vertices (exact on the straight interior elements the
/// tests sample).
pub fn evaluate_at(mesh: &TaggedMesh, dofs: &DofMap, x: &[f64], p: [f64; 3]) -> Vector3<f64> {
    let p = Vector3::from(p);
    for (t, tet) in mesh.tets.iter().enumerate() {
        if mesh.regions[t] != Region::Fluid {
            continue;
        }
        let v: [Vector3<f64>; 4] =
            std::array::from_fn(|i| Vector3::from(mesh.points[tet[i] as usize]));
        let m = nalgebra::Matrix3::from_columns(&[v[1] - v[0], v[2] - v[0], v[3] - v[0]]);
        let Some(inv) = m.try_inverse() else { continue };
        let l = inv * (p - v[0]);
        let bary = [1.0 - l.sum(), l[0], l[1], l[2]];
        if bary.iter().all(|&b| b >= -1e-10) {
            let n = tet10_values(bary);
            return (0..10)
                .map(|a| {
                    let d = dofs.velocity_dof(tet[a], 0).unwrap();
                    Vector3::new(x[d], x[d + 1], x[d + 2]) * n[a]
                })
                .sum();
        }
    }
    panic!("{p:?} is in no fluid element")
}

fn column<'a>(df: &'a polars::prelude::DataFrame, name: &str) -> &'a polars::prelude::Column {
    df.column(name).unwrap()
}

/// The extraction's validation table of a simulation folder: (quantity, measured, analytic,
/// relative error) per row.
pub fn validation_rows(sim_dir: &Path) -> Vec<(String, f64, f64, f64)> {
    let df =
        pipeline::table::read_parquet(&sim_dir.join("extract").join("validation.parquet")).unwrap();
    let q: Vec<String> = column(&df, "quantity")
        .str()
        .unwrap()
        .into_iter()
        .map(|v| v.unwrap().to_string())
        .collect();
    let floats = |name: &str| -> Vec<f64> {
        column(&df, name)
            .f64()
            .unwrap()
            .into_iter()
            .map(|v| v.unwrap())
            .collect()
    };
    let (m, a, e) = (
        floats("measured"),
        floats("analytic"),
        floats("relative_error"),
    );
    (0..q.len())
        .map(|k| (q[k].clone(), m[k], a[k], e[k]))
        .collect()
}

/// The repository's root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}
