//! `solve CASE.toml [SIMULATION ...]`: run a case's flow simulations on its mesh.
//!
//! Reads the geometry sidecar and the mesh from the case folder and writes, per simulation,
//! into `<case folder>/<profile>/<simulation>/`: `fields/step_NNNNNN.vtu` (velocity and pressure
//! on the fluid's quadratic tetrahedra), `flow.pvd` (the time series for ParaView), `log.parquet`
//! (a row per step), `iterations.parquet` (the residual history) and `checkpoints/`. With
//! `--restart` a run resumes from its latest checkpoint.
//!
//! Built with `--features mpi`, `mpirun -n N solve …` solves on N ranks (PETSc's distributed
//! matrices and solvers; docs/distributed.md): rank 0 decides what to run, writes every file
//! and prints; the others solve their share.

use clap::Parser;
use extract::periodicity::{write_cycles, SiteWatch};
use pipeline::case::{Case, Start};
use pipeline::stamp::Inputs;
use pipeline::tables;
use solver::{run_simulation, RunPaths};
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(about = "Solve a case's flow simulations (P2/P1 Navier–Stokes, generalized-α)")]
struct Args {
    /// The case file (TOML).
    case: PathBuf,
    /// Simulations to run (default: every [simulation.<name>] of the case, in name order).
    simulations: Vec<String>,
    /// Case output folder (default: out/<case name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Mesh profile: coarse or paper (default: the case file's).
    #[arg(long)]
    profile: Option<String>,
    /// Resume each simulation from its latest checkpoint.
    #[arg(long)]
    restart: bool,
    /// Rerun a simulation even if its inputs are unchanged since its last complete run.
    #[arg(long)]
    force: bool,
}

fn main() {
    #[cfg(feature = "mpi")]
    let _mpi = petsc::init().unwrap_or_else(|e| tools::fail(format!("MPI: {e}")));
    let args = Args::parse();
    let case = tools::load_case(&args.case);
    let dir = tools::case_dir(&case, args.out.as_deref());
    let case = tools::measured(case, &dir);
    let profile = tools::profile(&case, args.profile.as_deref());
    let names = tools::simulation_names(&case, &args.simulations, &args.case, "run");
    let mesh_dir = dir.join(profile.name());
    for name in &names {
        let paths = RunPaths {
            case_file_dir: tools::case_file_dir(&args.case),
            geometry_dir: dir.clone(),
            mesh_dir: mesh_dir.clone(),
            out_dir: mesh_dir.join(name),
        };
        let inputs = solve_inputs(&args.case, &case, name, &paths);
        let mesh_files = ["mesh.vtu", "boundary.vtu"].map(|f| paths.mesh_dir.join(f));
        tools::verify_inputs(&inputs, &paths.mesh_dir, "mesh", &mesh_files);
        let sidecar = [paths.geometry_dir.join("geometry.json")];
        tools::verify_inputs(&inputs, &paths.geometry_dir, "geometry", &sidecar);
        let what = format!("solve {} {name}", case.name);
        let _lock = root().then(|| tools::lock_folder(&paths.out_dir, &what));
        // A restart is asked for explicitly: it resumes whatever the stamp says.
        let force = args.force || args.restart;
        if agreed(|| Ok(tools::up_to_date(&what, &paths.out_dir, &inputs, force)))
            .unwrap_or_else(|e| tools::fail(e))
        {
            continue;
        }
        let mut watch = CycleWatch::new(&case, name, &paths)
            .unwrap_or_else(|e| tools::fail(format!("{}: {name}: {e}", args.case.display())));
        let summary = run_simulation(&case, name, &paths, args.restart, false, &mut |_| {
            agreed(|| watch.as_mut().map_or(Ok(true), |w| w.periodic(&paths)))
        })
        .unwrap_or_else(|e| match root() {
            true => tools::fail(format!("{}: {name}: {e}", args.case.display())),
            // Every rank meets the same error; rank 0 says it.
            false => std::process::exit(1),
        });
        if !root() {
            continue;
        }
        println!(
            "solve {} {name}: {} steps, {} unknowns, {:.1} s -> {}",
            case.name,
            summary.steps.len(),
            summary.n_dofs,
            summary.seconds,
            paths.out_dir.display()
        );
        #[cfg(feature = "mpi")]
        if let Some(world) = petsc::world() {
            println!(
                "MPI: {} ranks; rank 0 received {:.1} MB gathering whole vectors",
                world.size,
                petsc::gathered_bytes() as f64 / 1e6
            );
        }
        let mut outputs: Vec<PathBuf> = ["log.parquet", "iterations.parquet", "flow.pvd"]
            .map(|f| paths.out_dir.join(f))
            .into();
        if watch.is_some() {
            outputs.push(paths.out_dir.join(tables::periodicity::FILE));
        }
        tools::record_stamp(&paths.out_dir, &inputs, &outputs);
    }
}

/// Whether this process decides, writes and prints: rank 0 of an MPI run, or the one process.
fn root() -> bool {
    #[cfg(feature = "mpi")]
    if let Some(world) = petsc::world() {
        return world.rank == 0;
    }
    true
}

/// Rank 0's `answer`, which it alone computes (it reads and writes the run's files), given to
/// every rank; on one process, the answer.
fn agreed(answer: impl FnOnce() -> Result<bool, String>) -> Result<bool, String> {
    #[cfg(feature = "mpi")]
    if let Some(world) = petsc::world() {
        let mut said = [0.0];
        let mut error = None;
        if world.rank == 0 {
            said[0] = match answer() {
                Ok(yes) => yes as u8 as f64,
                Err(e) => {
                    error = Some(e);
                    -1.0
                }
            };
        }
        world.sum(&mut said).map_err(|e| e.to_string())?;
        return match said[0] {
            s if s < 0.0 => Err(error.unwrap_or_else(|| "rank 0 failed (its error above)".into())),
            s => Ok(s > 0.5),
        };
    }
    answer()
}

/// What simulation `name` is made from: its table and the case's shared ones (fluid, wall),
/// the mesh, the sidecar and the waveform files its conditions read.
fn solve_inputs(case_file: &Path, case: &Case, name: &str, paths: &RunPaths) -> Inputs {
    tools::stage_inputs("solve", |mut i| {
        i = i
            .case_simulation(case_file, name)?
            .file(&paths.mesh_dir.join("mesh.vtu"))?
            .file(&paths.mesh_dir.join("boundary.vtu"))?
            .file(&paths.geometry_dir.join("geometry.json"))?;
        if let Some(sim) = case.simulation.get(name) {
            // The checkpoint it starts from: rerun when that run changes it.
            if let Start::From(from) = &sim.start {
                let file = solver::start_checkpoint(case, from, &paths.mesh_dir);
                // A missing one is the run's error to report, with what to run first.
                if file.exists() {
                    i = i.file(&file)?;
                }
            }
            for file in sim.waveform_files() {
                i = i.file(&paths.case_file_dir.join(file))?;
            }
        }
        Ok(i)
    })
}

/// What a `time.periodic` run watches at the end of each cycle: the sites' axial WSS (read
/// from the fields it has written), its inflow and lumen volume (from its log).
struct CycleWatch {
    sites: Option<SiteWatch>,
    viscosity: f64,
    /// The run's start and the waveforms' period \[s\].
    start: f64,
    period: f64,
    tolerance: f64,
}

impl CycleWatch {
    /// The watch of simulation `name`, or None if it is not periodic.
    fn new(case: &Case, name: &str, paths: &RunPaths) -> Result<Option<CycleWatch>, String> {
        let sim = case.simulation_named(name).map_err(|e| e.to_string())?;
        let Some(periodic) = sim.time.and_then(|t| t.periodic) else {
            return Ok(None);
        };
        let period = sim
            .period(&paths.case_file_dir)?
            .ok_or("time.periodic: no waveform condition gives a period")?;
        Ok(Some(CycleWatch {
            sites: None,
            viscosity: case.fluid.map_or(0.0, |f| f.viscosity),
            start: sim.start.time(),
            period,
            tolerance: periodic.tolerance,
        }))
    }

    /// Whether the run's last cycle repeats the one before to the tolerance, with a line
    /// saying how far each quantity is from it; every cycle's check goes to
    /// `periodicity.parquet`.
    fn periodic(&mut self, paths: &RunPaths) -> Result<bool, String> {
        if self.sites.is_none() {
            self.sites = Some(
                SiteWatch::new(&paths.mesh_dir, &paths.geometry_dir, self.viscosity)
                    .map_err(|e| e.to_string())?,
            );
        }
        let sites = self.sites.as_mut().expect("set above");
        let rows = sites
            .cycles(&paths.out_dir, self.start, self.period)
            .map_err(|e| e.to_string())?;
        write_cycles(&paths.out_dir, &rows).map_err(|e| e.to_string())?;
        let Some(cycle) = rows.last().map(|r| r.cycle) else {
            println!("periodicity: one cycle run, none to compare it with");
            return Ok(false);
        };
        let last: Vec<_> = rows.iter().filter(|r| r.cycle == cycle).collect();
        let worst = last
            .iter()
            .max_by(|a, b| a.relative().total_cmp(&b.relative()))
            .expect("a row per quantity");
        let each: Vec<String> = last
            .iter()
            .map(|r| format!("{} {:.2}%", r.quantity, 100.0 * r.relative()))
            .collect();
        let periodic = worst.relative() < self.tolerance;
        println!(
            "periodicity, cycle {cycle} against {} (t = {:.6} s): worst {:.2}% ({}), {} the tolerance {}%: {}",
            cycle - 1,
            worst.time,
            100.0 * worst.relative(),
            worst.quantity,
            if periodic { "within" } else { "over" },
            100.0 * self.tolerance,
            each.join(", ")
        );
        Ok(periodic)
    }
}
