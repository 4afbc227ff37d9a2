//! Time steps of the flexible-wall solve next to the rigid one on the same mesh (prints,
//! asserts nothing): the paper's tube (D = 0.02 m, h = 0.002 m, L = 0.07 m here, E = 1e6 Pa,
//! ν = 0.3, a 1333.2 Pa step at the inlet, Δt = 1e-4 s) at two gmsh sizes, and the coarse
//! carotid's pulsatile cases (`cases/carotid.toml`, three steps each; the mesh is built in
//! target/bench-out). For each: unknowns, median seconds per step after the first (which pays
//! the first factorisation), seconds per interface iteration (geometry update + assembly +
//! solve), linear iterations per step, the first step's seconds, peak memory (VmHWM, reset
//! before each run).
//!
//! Run: `cargo bench -p solver --bench fsi_step` (about 15 minutes; `FSI_BENCH_CAROTID=0`
//! leaves the carotid out, `FSI_BENCH_STEPS` sets the tube's steps, default 8).

use pipeline::case::{Case, Profile};
use pipeline::mesh::TaggedMesh;
use pipeline::sidecar::Sidecar;
use solver::run::{Run, RunPaths};
use std::path::{Path, PathBuf};

mod common;

use common::{median, peak_memory_mib, reset_peak_memory};

/// Geometry and coarse mesh of `case` in `dir`.
fn build(case: &Case, dir: &Path) -> (TaggedMesh, Sidecar) {
    geometry::model(case).build(dir).unwrap();
    meshing::run(case, dir, Profile::Coarse).unwrap();
    let m = dir.join("coarse");
    (
        TaggedMesh::read(&m.join("mesh.vtu"), &m.join("boundary.vtu")).unwrap(),
        Sidecar::read(&dir.join("geometry.json")).unwrap(),
    )
}

fn bench(
    label: &str,
    case: &Case,
    sim: &str,
    case_dir: &Path,
    dir: &Path,
    mesh: &TaggedMesh,
    sidecar: &Sidecar,
) {
    reset_peak_memory();
    let paths = RunPaths {
        case_file_dir: case_dir.to_path_buf(),
        geometry_dir: dir.to_path_buf(),
        mesh_dir: dir.join("coarse"),
        out_dir: dir.join("coarse").join(format!("bench-{sim}")),
    };
    let mut run = Run::new(case, sim, mesh, sidecar, &paths).unwrap();
    run.quiet = true;
    let summary = run.run(false).unwrap();
    let steps = &summary.steps;
    let seconds = |r: &solver::state::StepRecord| r.assembly_seconds + r.solve_seconds;
    let later: Vec<f64> = steps[1..].iter().map(seconds).collect();
    let per_interface: Vec<f64> = steps[1..]
        .iter()
        .map(|r| seconds(r) / r.interface_iterations.max(r.nonlinear_iterations).max(1) as f64)
        .collect();
    let linear: Vec<f64> = steps[1..]
        .iter()
        .map(|r| r.linear_iterations as f64)
        .collect();
    println!(
        "| {label} | {sim} | {} | {:.2} | {:.2} | {:.0} | {:.1} | {:.0} |",
        summary.n_dofs,
        median(later),
        median(per_interface),
        median(linear),
        seconds(&steps[0]),
        peak_memory_mib()
    );
}

fn main() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out = repo.join("target").join("bench-out").join("fsi");
    let steps: usize = std::env::var("FSI_BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(8);
    println!("| mesh | simulation | unknowns | s/step | s/interface iteration | linear its/step | first step s | peak MiB |");
    println!("|---|---|---|---|---|---|---|---|");
    for size in [0.15, 0.1] {
        let dt = 1e-4;
        let text = format!(
            "[geometry.tube]\nlength = 0.07\n[mesh]\nsize = {size}\n\
             [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
             [simulation.flexible]\n\
             wall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1000.0 }}\n\
             time = {{ dt = {dt}, end = {} }}\noutput = {{ every = 100000, checkpoint_every = 0 }}\n\
             boundary.inlet = {{ pressure = 1333.2 }}\n\
             [simulation.rigid]\n\
             time = {{ dt = {dt}, end = {} }}\noutput = {{ every = 100000, checkpoint_every = 0 }}\n\
             boundary.inlet = {{ pressure = 1333.2 }}\n",
            steps as f64 * dt,
            steps as f64 * dt
        );
        let dir = out.join(format!("tube_{}", (size * 100.0) as usize));
        let case = Case::parse(&text, &dir.join("tube.toml"), "tube").unwrap();
        let (mesh, sidecar) = build(&case, &dir);
        let label = format!("tube {} mm", size * 20.0);
        for sim in ["rigid", "flexible"] {
            bench(&label, &case, sim, &dir, &dir, &mesh, &sidecar);
        }
    }
    if std::env::var("FSI_BENCH_CAROTID").as_deref() != Ok("0") {
        let file: PathBuf = repo.join("cases").join("carotid.toml");
        let text = std::fs::read_to_string(&file).unwrap();
        // Three steps of each pulsatile case.
        let text = text.replace("end = 1.902", "end = 0.02853");
        let case = Case::parse(&text, &file, "carotid").unwrap();
        let dir = out.join("carotid");
        let (mesh, sidecar) = build(&case, &dir);
        for sim in ["pulsatile-rigid", "pulsatile-flexible"] {
            bench(
                "carotid coarse",
                &case,
                sim,
                &repo.join("cases"),
                &dir,
                &mesh,
                &sidecar,
            );
        }
    }
}
