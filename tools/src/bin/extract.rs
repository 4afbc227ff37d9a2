//! `extract CASE.toml [SIMULATION ...]`: post-process a case's solved simulations.
//!
//! Reads, per simulation, `<case folder>/<profile>/<simulation>/` (the solve stage's
//! `flow.pvd` and `fields/`), the mesh of that profile and the geometry sidecar, and writes
//! `<simulation>/extract/`: the lumen's wall shear stress per step (`wall_shear.pvd`), the
//! cycle's indices, section profiles and grids, site histories, the bifurcation-plane pressure,
//! the openings' flows and pressures, and for the tube its wall motion, wave speed and
//! validation errors. Columns: docs/extract.md.

use clap::Parser;
use extract::{extract_simulation, ExtractPaths, Options};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    about = "Extract wall shear stress, indices, profiles and tables from solved simulations"
)]
struct Args {
    /// The case file (TOML).
    case: PathBuf,
    /// Simulations to extract (default: every [simulation.<name>] of the case, in name order).
    simulations: Vec<String>,
    /// Case output folder (default: out/<case name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Mesh profile: coarse or paper (default: the case file's).
    #[arg(long)]
    profile: Option<String>,
    /// Rerun even if the simulation's outputs are unchanged since the last extraction.
    #[arg(long)]
    force: bool,
}

fn main() {
    let args = Args::parse();
    let case = tools::load_case(&args.case);
    let dir = tools::case_dir(&case, args.out.as_deref());
    let case = tools::measured(case, &dir);
    let profile = tools::profile(&case, args.profile.as_deref());
    let names = tools::simulation_names(&case, &args.simulations, &args.case, "extract");
    let mesh_dir = dir.join(profile.name());
    for name in &names {
        let paths = ExtractPaths {
            case_file_dir: tools::case_file_dir(&args.case),
            geometry_dir: dir.clone(),
            mesh_dir: mesh_dir.clone(),
            sim_dir: mesh_dir.join(name),
        };
        let extract_dir = paths.sim_dir.join("extract");
        // The solve stage rewrites its log whenever it reruns, so the log and the PVD stand
        // for the field files (hashing every VTU would cost more than some extractions).
        let inputs = tools::stage_inputs("extract", |i| {
            i.case_simulation(&args.case, name)?
                .file(&paths.sim_dir.join("log.parquet"))?
                .file(&paths.sim_dir.join("flow.pvd"))?
                .file(&mesh_dir.join("mesh.vtu"))?
                .file(&dir.join("geometry.json"))
        });
        tools::verify_inputs(&inputs, &mesh_dir, "mesh", &[mesh_dir.join("mesh.vtu")]);
        tools::verify_inputs(&inputs, &dir, "geometry", &[dir.join("geometry.json")]);
        let what = format!("extract {} {name}", case.name);
        let _lock = tools::lock_folder(&extract_dir, &what);
        if tools::up_to_date(&what, &extract_dir, &inputs, args.force) {
            continue;
        }
        let summary = extract_simulation(&case, name, &paths, &Options::default())
            .unwrap_or_else(|e| tools::fail(format!("{}: {name}: {e}", args.case.display())));
        println!(
            "extract {} {name}: {} steps ({} in the last cycle){}, {:.1} s -> {}",
            case.name,
            summary.steps,
            summary.cycle_steps,
            if summary.moving { ", moving wall" } else { "" },
            summary.seconds,
            summary.out_dir.display()
        );
        tools::record_stamp(
            &extract_dir,
            &inputs,
            &[extract_dir.join("openings.parquet")],
        );
    }
}
