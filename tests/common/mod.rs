//! What the end-to-end tests share: running the stages into a scratch folder, and checks of
//! the written mesh that are independent of the code that tagged it.

#![allow(dead_code)]

use fem::measure::Measure;
use pipeline::mesh::{Region, SurfaceTag, TaggedMesh, TET_FACES};
use pipeline::Sidecar;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// A fresh scratch folder for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = repo().join("target").join("test-out").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub struct Stage {
    pub status: i32,
    pub stdout: String,
    pub stderr: String,
}

pub fn run(exe: &str, args: &[&str]) -> Stage {
    run_with_env(exe, args, &[])
}

pub fn run_with_env(exe: &str, args: &[&str], env: &[(&str, &str)]) -> Stage {
    let out = Command::new(exe)
        .args(args)
        .envs(env.iter().copied())
        .current_dir(repo())
        .output()
        .unwrap();
    Stage {
        status: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// `mpirun -n RANKS solve CASE SIMULATION --out OUT EXTRA…` with the environment `env` besides
/// one thread per rank (two ranks on two cores) and leave to run as root: the solve built with
/// the `mpi` feature (`--features mpi`).
pub fn mpirun_solve(
    ranks: usize,
    case: &Path,
    simulation: &str,
    out: &Path,
    extra: &[&str],
    env: &[(&str, &str)],
) -> Stage {
    let n = ranks.to_string();
    let (c, o) = (case.to_str().unwrap(), out.to_str().unwrap());
    let mut args = vec![
        "--oversubscribe",
        "-n",
        &n,
        env!("CARGO_BIN_EXE_solve"),
        c,
        simulation,
        "--out",
        o,
    ];
    args.extend_from_slice(extra);
    let mut all = vec![
        ("RAYON_NUM_THREADS", "1"),
        ("OMPI_ALLOW_RUN_AS_ROOT", "1"),
        ("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1"),
    ];
    all.extend_from_slice(env);
    run_with_env("mpirun", &args, &all)
}

/// Run geometry then mesh for `case` into `dir` with `profile`; panic with their output if
/// either fails.
pub fn geometry_and_mesh(
    case: &str,
    dir: &Path,
    profile: &str,
) -> (TaggedMesh, Sidecar, serde_json::Value) {
    let case = repo().join("cases").join(case);
    let (case, dir_s) = (case.to_str().unwrap(), dir.to_str().unwrap());
    let g = run(env!("CARGO_BIN_EXE_geometry"), &[case, "--out", dir_s]);
    assert_eq!(g.status, 0, "geometry failed: {}{}", g.stdout, g.stderr);
    let m = run(
        env!("CARGO_BIN_EXE_mesh"),
        &[case, "--out", dir_s, "--profile", profile],
    );
    assert_eq!(m.status, 0, "mesh failed: {}{}", m.stdout, m.stderr);
    println!("{}", m.stdout);
    let p = dir.join(profile);
    let mesh = TaggedMesh::read(&p.join("mesh.vtu"), &p.join("boundary.vtu")).unwrap();
    let sidecar = Sidecar::read(&dir.join("geometry.json")).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(p.join("mesh_report.json")).unwrap())
            .unwrap();
    (mesh, sidecar, report)
}

pub fn rel_err(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// The conformity checks of the mesh issue, recomputed from the written files:
/// the sidecar's openings are `openings`, in that order, and every surface of the sidecar
/// (`lumen`, `outer`, each opening's disk and ring) has faces and no other tag has;
/// each `lumen` face is a face of exactly one fluid and one wall
/// tetrahedron and every fluid–wall face is tagged `lumen`; boundary tags sit on exactly one
/// tetrahedron of the right region (no fluid tetrahedron has a face on `outer`); no curved
/// tetrahedron is inverted.
pub fn check_conformity(mesh: &TaggedMesh, sidecar: &Sidecar, openings: &[&str]) {
    let names: Vec<&str> = sidecar.openings.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, openings, "the sidecar's openings");
    let surfaces = sidecar.surfaces();
    assert_eq!(surfaces.len(), 2 + 2 * openings.len());
    for (t, name) in &surfaces {
        assert!(mesh.count_tag(*t) > 0, "tag {name} ({}) is empty", t.id());
    }
    let name = |t: SurfaceTag| {
        sidecar
            .surface_name(t)
            .unwrap_or_else(|| panic!("tag {} is no surface of the sidecar", t.id()))
    };
    for &t in &mesh.face_tags {
        name(t);
    }
    let mut owners: HashMap<[u32; 3], Vec<Region>> = HashMap::new();
    for (t, tet) in mesh.tets.iter().enumerate() {
        for f in TET_FACES {
            let mut k = [tet[f[0]], tet[f[1]], tet[f[2]]];
            k.sort_unstable();
            owners.entry(k).or_default().push(mesh.regions[t]);
        }
    }
    let key = |f: &[u32; 6]| {
        let mut k = [f[0], f[1], f[2]];
        k.sort_unstable();
        k
    };
    let mut lumen = 0;
    for (f, tag) in mesh.faces.iter().zip(&mesh.face_tags) {
        let o = owners
            .get(&key(f))
            .unwrap_or_else(|| panic!("{} face is no tetrahedron's face", name(*tag)));
        match *tag {
            SurfaceTag::LUMEN => {
                lumen += 1;
                assert!(
                    o.len() == 2 && o.contains(&Region::Fluid) && o.contains(&Region::Wall),
                    "a lumen face is shared by {o:?}"
                );
            }
            SurfaceTag::OUTER => {
                assert_eq!(o, &vec![Region::Wall], "an outer face belongs to {o:?}")
            }
            t if t.is_ring() => assert_eq!(
                o,
                &vec![Region::Wall],
                "a {} face belongs to {o:?}",
                name(t)
            ),
            t => assert_eq!(
                o,
                &vec![Region::Fluid],
                "a {} face belongs to {o:?}",
                name(t)
            ),
        }
    }
    let interface = owners
        .values()
        .filter(|o| o.len() == 2 && o[0] != o[1])
        .count();
    assert_eq!(interface, lumen, "fluid–wall faces not tagged lumen");
    let boundary = owners.values().filter(|o| o.len() == 1).count();
    assert_eq!(
        boundary + lumen,
        mesh.faces.len(),
        "boundary faces missing a tag"
    );
    assert!(
        owners.values().all(|o| o.len() <= 2),
        "a face has more than two tetrahedra"
    );
    let worst = (0..mesh.tets.len())
        .map(|t| mesh.min_jacobian_ratio(t))
        .fold(f64::INFINITY, f64::min);
    assert!(
        worst > 0.0,
        "an inverted tetrahedron (min det J ratio {worst})"
    );
}

/// Read both VTU files with meshio (Python) and compare their counts and tags with the report.
pub fn check_with_meshio(profile_dir: &Path) {
    let script = repo().join("tests").join("python").join("check_mesh.py");
    let out = Command::new("python3")
        .arg(&script)
        .arg(profile_dir)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "meshio check failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{}", String::from_utf8_lossy(&out.stdout));
}
