//! The distributed solve's scaling on this machine (`just bench-mpi`; docs/distributed.md):
//! `mpirun -n 1` and `-n 2` on the same mesh (strong scaling) for the coarse steady carotid
//! (MUMPS LU) and the first ten steps of the flexible tube wave (FGMRES on frozen MUMPS
//! factors, Newton on the moving mesh); the tube at about twice the unknowns on two ranks
//! beside the coarse tube on one (weak scaling); both tubes again on the fluid–wall split. Per run: assembly and solve seconds per
//! step (medians over the steps, from `log.parquet`), the whole step, the peak memory per
//! rank and the MPI traffic per rank (PETSc's `-log_view` and `-memory_view`, and the bytes the
//! solve counts gathering whole vectors, which PETSc's log undercounts). Then, for the
//! estimate at 64 ranks, the ghost unknowns a rank would exchange on 2 to 64 ranks, under
//! slabs of the banded order and under PT-Scotch's partition (what the solve uses), computed
//! from the meshes here. One thread per rank throughout.

#[path = "../../tests/common/mod.rs"]
mod common;

use common::*;
use pipeline::case::Case;
use pipeline::mesh::TaggedMesh;
use solver::{FlowSystem, Fluid, Layout, Solid};
use std::path::Path;

struct Figures {
    unknowns: usize,
    steps: usize,
    assembly: f64,
    solve: f64,
    step: f64,
    memory_max: f64,
    memory_min: f64,
    messages: f64,
    bytes: f64,
    reductions: f64,
    /// Bytes rank 0 received gathering whole vectors (the solve's own count).
    gathered: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The figure after `label` in PETSc's log: the `column`-th number (0: max over the ranks).
fn logged(text: &str, label: &str, column: usize) -> f64 {
    text.lines()
        .find(|l| l.starts_with(label))
        .and_then(|l| {
            l[label.len()..]
                .split_whitespace()
                .filter_map(|w| w.parse::<f64>().ok())
                .nth(column)
        })
        .unwrap_or(f64::NAN)
}

fn solve_on(ranks: usize, case: &Path, simulation: &str, out: &Path) -> Figures {
    let sim_dir = out.join("coarse").join(simulation);
    let _ = std::fs::remove_dir_all(&sim_dir);
    let view = out.join(format!("log_view_{simulation}_{ranks}.txt"));
    let options = format!("-log_view :{} -memory_view", view.display());
    let r = mpirun_solve(
        ranks,
        case,
        simulation,
        out,
        &[],
        &[("PETSC_OPTIONS", options.as_str())],
    );
    assert_eq!(r.status, 0, "{}{}", r.stdout, r.stderr);
    let summary = r
        .stdout
        .lines()
        .find(|l| l.starts_with("solve ") && l.contains(" steps, "))
        .expect("the run's summary line");
    let words: Vec<&str> = summary.split_whitespace().collect();
    let number = |after: &str| -> f64 {
        let k = words
            .iter()
            .position(|w| w.trim_end_matches(',') == after)
            .unwrap();
        words[k - 1].parse().unwrap()
    };
    let (steps, unknowns, seconds) = (number("steps"), number("unknowns"), number("s"));
    let log = pipeline::table::read_parquet(&sim_dir.join("log.parquet")).unwrap();
    let column = |name: &str| -> Vec<f64> {
        log.column(name)
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect()
    };
    let memory = r
        .stdout
        .lines()
        .find(|l| l.starts_with("Maximum (over computational time) process memory"))
        .unwrap_or("");
    let after = |word: &str| -> f64 {
        let w: Vec<&str> = memory.split_whitespace().collect();
        w.iter()
            .position(|x| *x == word)
            .and_then(|k| w.get(k + 1))
            .and_then(|x| x.parse().ok())
            .unwrap_or(f64::NAN)
    };
    let text = std::fs::read_to_string(&view).unwrap_or_default();
    let gathered = r
        .stdout
        .lines()
        .find_map(|l| l.split("received ").nth(1))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|x| x.parse::<f64>().ok())
        .unwrap_or(f64::NAN);
    Figures {
        unknowns: unknowns as usize,
        steps: steps as usize,
        assembly: median(column("assembly_seconds")),
        solve: median(column("solve_seconds")),
        step: seconds / steps,
        memory_max: after("max") / 1e6,
        memory_min: after("min") / 1e6,
        messages: logged(&text, "MPI Msg Count:", 0),
        bytes: logged(&text, "MPI Msg Len (bytes):", 0),
        reductions: logged(&text, "MPI Reductions:", 0),
        gathered,
    }
}

fn print_row(what: &str, ranks: usize, f: &Figures) {
    println!(
        "| {what} | {ranks} | {} | {} | {:.3} | {:.3} | {:.3} | {:.0}–{:.0} | {:.0} | {:.2} | {:.2} | {:.0} |",
        f.unknowns,
        f.steps,
        f.assembly,
        f.solve,
        f.step,
        f.memory_min,
        f.memory_max,
        f.messages / f.steps as f64,
        f.bytes / f.steps as f64 / 1e6,
        f.gathered / f.steps as f64,
        f.reductions / f.steps as f64,
    );
}

/// The ghost unknowns per rank (largest, mean over the ranks) of `system` on `ranks` ranks,
/// under the slab layout and under PT-Scotch's partition.
fn ghosts(system: &FlowSystem, ranks: usize) -> [(usize, f64); 2] {
    let summary = |counts: Vec<usize>| {
        let mean = counts.iter().sum::<usize>() as f64 / ranks as f64;
        (*counts.iter().max().unwrap(), mean)
    };
    let (nv, np) = (system.dofs.n_velocity(), system.dofs.n_pressure);
    let slabs = (0..ranks)
        .map(|r| Layout::slabs(nv, np, r, ranks).ghosts(&system.pattern))
        .collect();
    let parts = Layout::partition(system, ranks).unwrap();
    let scotch = (0..ranks)
        .map(|r| Layout::with_nodes(system, &parts, r, ranks).ghosts(&system.pattern))
        .collect();
    [summary(slabs), summary(scotch)]
}

fn main() {
    let dir = repo().join("target").join("bench-out").join("distributed");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(repo().join("cases").join("tube.toml")).unwrap();
    // The wave's first ten steps, fields written once.
    let wave = text.replace("end = 0.012", "end = 0.001").replace(
        "every = 2, checkpoint_every = 40",
        "every = 10, checkpoint_every = 0",
    );
    assert_ne!(wave, text);
    // About twice the coarse tube's unknowns: the element size × 2^(-1/3).
    let fine = wave.replace("profile = \"coarse\"", "profile = \"coarse\"\nsize = 0.119");
    assert_ne!(fine, wave);
    // The same two on the fluid–wall split (eq. 28) instead of frozen factors.
    let time = "time = { dt = 1e-4, end = 0.001, rho_inf = 0.5 }";
    let split = |text: &str| {
        text.replacen(
            time,
            &format!("{time}\nsolver = {{ linear = \"split\" }}"),
            1,
        )
    };
    let (wave_split, fine_split) = (split(&wave), split(&fine));
    assert_ne!(wave_split, wave);
    let (mut meshes, mut splits) = (Vec::new(), Vec::new());
    for (name, text) in [
        ("tube", &wave),
        ("tube-fine", &fine),
        ("tube-split", &wave_split),
        ("tube-fine-split", &fine_split),
    ] {
        let case_dir = dir.join(name);
        std::fs::create_dir_all(&case_dir).unwrap();
        let case = case_dir.join("tube.toml");
        std::fs::write(&case, text).unwrap();
        let (c, o) = (case.to_str().unwrap(), case_dir.to_str().unwrap());
        for exe in [env!("CARGO_BIN_EXE_geometry"), env!("CARGO_BIN_EXE_mesh")] {
            let r = run(exe, &[c, "--out", o]);
            assert_eq!(r.status, 0, "{}{}", r.stdout, r.stderr);
        }
        match name.ends_with("split") {
            true => splits.push((case, case_dir, "wave")),
            false => meshes.push((case, case_dir, "wave")),
        }
    }
    let carotid = repo().join("cases").join("carotid.toml");
    let carotid_dir = dir.join("carotid");
    geometry_and_mesh("carotid.toml", &carotid_dir, "coarse");
    meshes.push((carotid.clone(), carotid_dir, "steady"));

    println!("| run | ranks | unknowns | steps | assembly s/step | solve s/step | step s | memory/rank MB | PETSc messages/rank/step | PETSc MB/rank/step | gathered MB/rank/step | reductions/step |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut strong = Vec::new();
    for (case, out, simulation) in [&meshes[0], &meshes[2]] {
        let one = solve_on(1, case, simulation, out);
        let two = solve_on(2, case, simulation, out);
        let what = format!(
            "{} {simulation}",
            out.file_name().unwrap().to_string_lossy()
        );
        print_row(&what, 1, &one);
        print_row(&what, 2, &two);
        strong.push((what, one, two));
    }
    let (case, out, simulation) = &meshes[1];
    let fine = solve_on(2, case, simulation, out);
    print_row("tube-fine wave", 2, &fine);
    let (case, out, simulation) = &splits[0];
    for ranks in [1, 2] {
        print_row(
            "tube wave, split",
            ranks,
            &solve_on(ranks, case, simulation, out),
        );
    }
    let (case, out, simulation) = &splits[1];
    print_row(
        "tube-fine wave, split",
        2,
        &solve_on(2, case, simulation, out),
    );
    println!();
    println!("Strong scaling (1 rank / 2 ranks, same mesh):");
    for (what, one, two) in &strong {
        println!(
            "  {what}: assembly {:.2}×, solve {:.2}×, step {:.2}×",
            one.assembly / two.assembly,
            one.solve / two.solve,
            one.step / two.step
        );
    }
    let coarse = &strong[0].1;
    println!(
        "Weak scaling (tube {} unknowns on 1 rank, {} on 2): step {:.3} s → {:.3} s, efficiency {:.2}",
        coarse.unknowns,
        fine.unknowns,
        coarse.step,
        fine.step,
        coarse.step / fine.step * fine.unknowns as f64 / (2 * coarse.unknowns) as f64
    );

    println!();
    println!("Ghost unknowns per rank, slabs / PT-Scotch (largest over the ranks; the mean in brackets):");
    println!("| mesh | unknowns | 2 | 4 | 8 | 16 | 32 | 64 |");
    println!("|---|---|---|---|---|---|---|---|");
    // PETSc in this process now, on one rank, for PT-Scotch (after the mpirun children).
    let _mpi = petsc::init().unwrap();
    for (case_file, out, simulation) in &meshes {
        let case = Case::load(case_file).unwrap();
        let p = out.join("coarse");
        let mesh = TaggedMesh::read(&p.join("mesh.vtu"), &p.join("boundary.vtu")).unwrap();
        let sim = case.simulation_named(simulation).unwrap();
        let solid = sim.wall.elastic().map(|w| Solid::of(&case, w));
        let system = FlowSystem::new(&mesh, Fluid::from(case.fluid.unwrap()), solid);
        let cells: Vec<String> = [2, 4, 8, 16, 32, 64]
            .iter()
            .map(|&r| {
                let [(s, sm), (p, pm)] = ghosts(&system, r);
                format!("{s} ({sm:.0}) / {p} ({pm:.0})")
            })
            .collect();
        println!(
            "| {} {simulation} | {} | {} |",
            out.file_name().unwrap().to_string_lossy(),
            system.n_dofs(),
            cells.join(" | ")
        );
    }
}
