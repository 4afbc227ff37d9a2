//! Time steps of the flexible-wall solve (prints, asserts nothing): the paper's tube (D = 0.02 m,
//! h = 0.002 m, L = 0.07 m here, E = 1e6 Pa, ν = 0.3, a 1333.2 Pa step at the inlet, Δt = 1e-4 s)
//! at four gmsh sizes, rigid beside flexible, and the coarse carotid's pulsatile cases
//! (`cases/carotid.toml`, seven steps each from rest; the mesh is built in target/bench-out).
//! Each flexible run twice, both by Newton with the mesh's motion in its matrix (eq. 27): on
//! frozen LU factors of the whole system and on the split preconditioner (eq. 28), which
//! `iterative` chooses from `solver::strategy::SPLIT_FROM` unknowns. For each: unknowns, median seconds per step after the first (which
//! pays the first factorisation), nonlinear and linear iterations per step, the first step's
//! seconds, peak memory (VmHWM, reset before each run); then the growth of the seconds per step
//! and of the peak memory with the unknowns between the tube's sizes, as exponents of N.
//!
//! Run: `cargo bench -p solver --bench fsi_step` (about 20 minutes; `FSI_BENCH_CAROTID=0`
//! leaves the carotid out, `FSI_BENCH_STEPS` sets the tube's steps, default 8).

use pipeline::case::{Case, Profile};
use pipeline::mesh::TaggedMesh;
use pipeline::sidecar::Sidecar;
use solver::{Run, RunPaths};
use std::path::{Path, PathBuf};

mod common;

use common::{median, peak_memory_mib, reset_peak_memory};

/// Geometry and coarse mesh of `case` in `dir`.
fn build(case: &Case, dir: &Path) -> (TaggedMesh, Sidecar) {
    geometry::model(case, std::path::Path::new("."))
        .unwrap()
        .build(dir)
        .unwrap();
    meshing::run(case, dir, dir, Profile::Coarse).unwrap();
    let m = dir.join("coarse");
    (
        TaggedMesh::read(&m.join("mesh.vtu"), &m.join("boundary.vtu")).unwrap(),
        Sidecar::read(&dir.join("geometry.json")).unwrap(),
    )
}

/// What one run measured.
struct Figures {
    unknowns: usize,
    seconds_per_step: f64,
    peak_mib: f64,
}

#[allow(clippy::too_many_arguments)]
fn bench(
    label: &str,
    case: &Case,
    sim: &str,
    how: &str,
    case_dir: &Path,
    dir: &Path,
    mesh: &TaggedMesh,
    sidecar: &Sidecar,
) -> Figures {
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
    let seconds = |r: &solver::StepRecord| r.assembly_seconds + r.solve_seconds;
    let later = |f: &dyn Fn(&solver::StepRecord) -> f64| -> f64 {
        median(steps[1..].iter().map(f).collect())
    };
    let figures = Figures {
        unknowns: summary.n_dofs,
        seconds_per_step: later(&seconds),
        peak_mib: peak_memory_mib(),
    };
    println!(
        "| {label} | {sim} | {how} | {} | {:.2} | {:.0} | {:.0} | {:.1} | {:.0} |",
        figures.unknowns,
        figures.seconds_per_step,
        later(&|r| r.nonlinear_iterations as f64),
        later(&|r| r.linear_iterations as f64),
        seconds(&steps[0]),
        figures.peak_mib
    );
    figures
}

/// `case` with `linear = "split"` in its flexible simulation's solver table.
fn with_linear(text: &str, sim: &str, linear: &str) -> String {
    text.replace(
        &format!("[simulation.{sim}]\n"),
        &format!("[simulation.{sim}]\nsolver = {{ linear = \"{linear}\" }}\n"),
    )
}

fn main() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out = repo.join("target").join("bench-out").join("fsi");
    let steps: usize = std::env::var("FSI_BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(8);
    println!("| mesh | simulation | linear solve | unknowns | s/step | nonlinear its/step | linear its/step | first step s | peak MiB |");
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut growth: Vec<(&str, Vec<Figures>)> =
        vec![("frozen LU", Vec::new()), ("split", Vec::new())];
    for size in [0.2, 0.15, 0.1, 0.07] {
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
        let label = format!("tube {:.1} mm", size * 20.0);
        let case = Case::parse(&text, &dir.join("tube.toml"), "tube").unwrap();
        let (mesh, sidecar) = build(&case, &dir);
        bench(
            &label,
            &case,
            "rigid",
            "iterative",
            &dir,
            &dir,
            &mesh,
            &sidecar,
        );
        let frozen = with_linear(&text, "flexible", "frozen-lu");
        let case = Case::parse(&frozen, &dir.join("tube.toml"), "tube").unwrap();
        let f = bench(
            &label,
            &case,
            "flexible",
            "frozen LU",
            &dir,
            &dir,
            &mesh,
            &sidecar,
        );
        growth[0].1.push(f);
        let split = with_linear(&text, "flexible", "split");
        let case = Case::parse(&split, &dir.join("tube.toml"), "tube").unwrap();
        let f = bench(
            &label, &case, "flexible", "split", &dir, &dir, &mesh, &sidecar,
        );
        growth[1].1.push(f);
    }
    println!();
    for (how, figures) in &growth {
        for pair in figures.windows(2) {
            let n = (pair[1].unknowns as f64 / pair[0].unknowns as f64).ln();
            println!(
                "tube, {how}: {} → {} unknowns: s/step grows as N^{:.2}, peak memory as N^{:.2}",
                pair[0].unknowns,
                pair[1].unknowns,
                (pair[1].seconds_per_step / pair[0].seconds_per_step).ln() / n,
                (pair[1].peak_mib / pair[0].peak_mib).ln() / n,
            );
        }
    }
    if std::env::var("FSI_BENCH_CAROTID").as_deref() != Ok("0") {
        println!();
        let file: PathBuf = repo.join("cases").join("carotid.toml");
        let text = std::fs::read_to_string(&file).unwrap();
        // Seven steps of each pulsatile case, from rest into the systolic rise.
        let text = text
            .replace(", periodic = { tolerance = 0.01, max_cycles = 6 }", "")
            .replace("end = 1.902", "end = 0.0666")
            .replace("end = 3.804", "end = 0.0666")
            .replace("start = { from = \"pulsatile-rigid\", time = 1.902 }\n", "")
            .replace(
                "start = { from = \"pulsatile-rigid\", time = 1.902, wall = \"loaded\" }\n",
                "",
            );
        let dir = out.join("carotid");
        for (how, text) in [
            (
                "frozen LU",
                with_linear(&text, "pulsatile-rigid", "frozen-lu").replace(
                    "solver = { max_nonlinear = 40 }",
                    "solver = { max_nonlinear = 40, linear = \"frozen-lu\" }",
                ),
            ),
            (
                "split",
                text.replace(
                    "solver = { max_nonlinear = 40 }",
                    "solver = { max_nonlinear = 40, linear = \"split\" }",
                ),
            ),
            ("iterative", text.clone()),
        ] {
            let case = Case::parse(&text, &file, "carotid").unwrap();
            let (mesh, sidecar) = build(&case, &dir);
            let sims: &[&str] = match how {
                "frozen LU" => &["pulsatile-rigid", "pulsatile-flexible"],
                "split" => &["pulsatile-flexible"],
                _ => &["pulsatile-rigid"],
            };
            for sim in sims {
                bench(
                    "carotid coarse",
                    &case,
                    sim,
                    how,
                    &repo.join("cases"),
                    &dir,
                    &mesh,
                    &sidecar,
                );
            }
        }
    }
}
