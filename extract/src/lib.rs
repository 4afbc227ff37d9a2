//! The extraction stage: from a simulation's field VTUs to the quantities a study reads —
//! wall shear stress on the lumen per output step, the time-averaged indices of the last
//! cycle, velocity profiles and secondary flow in the sidecar's sections, WSS histories at
//! named sites, the pressure on the bifurcation plane, flows and pressures at the openings, and
//! for the tube the wall's radial motion, the wave speed and the errors against analytic flows.
//! Outputs and columns: docs/extract.md.
//!
//! An extraction fixes what it samples first (`sampling`: the mesh, the points of `plan`, the
//! sites, the tube's wall), computes each output step's contribution in parallel (`step`), and
//! from those the run's own outputs: the indices of the last cycle, the tables, and for the
//! tube its wave speed and `validation`.
//!
//! Everything is computed before anything is written, into a temporary folder renamed to
//! `extract/` at the end: a failed extraction leaves no partial output.

// Index loops over nodes and components read like the formulas; iterator chains would not.
#![allow(clippy::needless_range_loop)]

mod error;
pub mod fields;
pub mod indices;
pub mod locate;
pub mod openings;
mod options;
pub mod periodicity;
mod plan;
pub mod sample;
mod sampling;
pub mod sites;
mod step;
pub mod surface;
pub mod table;
pub mod tube;
mod validation;
pub mod wss;

use fields::{output_steps, OutputStep};
use nalgebra::Vector3;
use pipeline::case::{Case, Simulation};
use pipeline::mesh::TaggedMesh;
use pipeline::tables;
use pipeline::vtu::Field;
use rayon::prelude::*;
use sampling::Sampling;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use step::{StepOutput, StepTables};
use surface::Lumen;
use table::{Table, Value};
use Value::{F, U};

pub use error::ExtractError;
pub use options::{ExtractPaths, Options};

/// What an extraction reports.
#[derive(Debug, Clone)]
pub struct Summary {
    pub steps: usize,
    /// Steps of the last cycle the indices average over.
    pub cycle_steps: usize,
    pub moving: bool,
    pub seconds: f64,
    pub out_dir: PathBuf,
}

/// Extract simulation `name` of `case` into `<sim_dir>/extract/`: the sampling fixed, then
/// every output written to a temporary folder that becomes `extract/` only once complete.
pub fn extract_simulation(
    case: &Case,
    name: &str,
    paths: &ExtractPaths,
    options: &Options,
) -> Result<Summary, ExtractError> {
    let start = std::time::Instant::now();
    let sim = case.simulation_named(name).map_err(ExtractError::Other)?;
    let viscosity = case
        .fluid
        .expect("validated: a case with simulations has [fluid]")
        .viscosity;
    let steps = output_steps(&paths.sim_dir)?;
    let sampling = Sampling::new(case, name, sim, viscosity, paths, options, &steps)?;

    let out_dir = paths.sim_dir.join(tables::EXTRACT_DIR);
    let tmp = paths
        .sim_dir
        .join(format!(".extract.partial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(tmp.join("wall_shear")).map_err(|e| ExtractError::output(&tmp, e))?;
    match write_outputs(case, name, sim, paths, options, &steps, &sampling, &tmp) {
        Ok(cycle_steps) => {
            let _ = std::fs::remove_dir_all(&out_dir);
            std::fs::rename(&tmp, &out_dir).map_err(|e| ExtractError::output(&out_dir, e))?;
            Ok(Summary {
                steps: steps.len(),
                cycle_steps,
                moving: sampling.moving,
                seconds: start.elapsed().as_secs_f64(),
                out_dir,
            })
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            Err(e)
        }
    }
}

/// Every output of the extraction, written to `dir`: the steps' WSS surfaces and their PVD,
/// the indices of the last cycle, the sites, the steps' tables, and for the tube its wave
/// speed and validation. Returns the number of steps in the last cycle.
#[allow(clippy::too_many_arguments)]
fn write_outputs(
    case: &Case,
    name: &str,
    sim: &Simulation,
    paths: &ExtractPaths,
    options: &Options,
    steps: &[OutputStep],
    sampling: &Sampling,
    dir: &Path,
) -> Result<usize, ExtractError> {
    let done = AtomicUsize::new(0);
    let n_steps = steps.len();
    let outputs = steps
        .par_iter()
        .map(|s| {
            let out = StepOutput::extract(sampling, s, dir)?;
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            // About ten progress lines whatever the number of steps.
            if !options.quiet && (10 * k) / n_steps != (10 * (k - 1)) / n_steps {
                println!("extract {} {name}: {k}/{n_steps} steps", case.name);
            }
            Ok(out)
        })
        .collect::<Result<Vec<StepOutput>, ExtractError>>()?;

    let entries: Vec<(f64, String)> = outputs
        .iter()
        .map(|o| (o.time, format!("wall_shear/step_{:06}.vtu", o.step)))
        .collect();
    let pvd = dir.join("wall_shear.pvd");
    pipeline::vtu::write_pvd(&pvd, &entries).map_err(|e| ExtractError::output(&pvd, e))?;

    // Indices over the last cycle.
    let times: Vec<f64> = outputs.iter().map(|o| o.time).collect();
    let period = if sim.time.is_some() {
        sim.period(&paths.case_file_dir)
            .map_err(|e| ExtractError::Other(format!("{}: {e}", paths.case_file_dir.display())))?
    } else {
        None
    };
    let cycle = indices::last_cycle(&times, period);
    let wss_cycle: Vec<Vec<Vector3<f64>>> = outputs[cycle.clone()]
        .iter()
        .map(|o| o.wss.clone())
        .collect();
    let lumen = &sampling.recovery.lumen;
    write_indices(
        dir,
        &sampling.mesh,
        lumen,
        &times[cycle.clone()],
        &wss_cycle,
    )?;
    sites::table(&sampling.sites).write(dir, tables::sites::FILE)?;

    let stations = sampling.tube.as_ref().map_or(0, |t| t.stations.len());
    let mut station_histories = vec![Vec::new(); stations];
    for o in &outputs {
        for (h, &u) in station_histories.iter_mut().zip(&o.stations) {
            h.push(u);
        }
    }
    let opening_values: Vec<Vec<(f64, f64)>> =
        outputs.iter().map(|o| o.opening_values.clone()).collect();
    let all_wss: Vec<Vec<Vector3<f64>>> = outputs.iter().map(|o| o.wss.clone()).collect();
    let mut rows = StepTables::new();
    for o in outputs {
        rows.append(o.tables);
    }
    let moving_tube = sampling.tube.as_ref().filter(|_| sampling.moving);
    rows.write(dir, moving_tube.is_some())?;
    if let Some(tube) = moving_tube {
        tube.wave_speed(&times, &station_histories)
            .write(dir, tables::wave_speed::FILE)?;
    }
    if let Some(tube) = &sampling.tube {
        let validation = validation::validation(
            case,
            name,
            paths,
            &sampling.mesh,
            &tube.axis,
            lumen,
            sampling.viscosity,
            &times,
            &all_wss,
            &opening_values,
        )?;
        if let Some((t, history)) = validation {
            t.write(dir, tables::validation::FILE)?;
            if let Some(h) = history {
                h.write(dir, tables::womersley_wss::FILE)?;
            }
        }
    }
    Ok(cycle.len())
}

/// The hemodynamic indices of the WSS `wss` at `times` (the last cycle), on the lumen's
/// surface (`indices.vtu`) and as a table of its nodes.
fn write_indices(
    dir: &Path,
    mesh: &TaggedMesh,
    lumen: &Lumen,
    times: &[f64],
    wss: &[Vec<Vector3<f64>>],
) -> Result<(), ExtractError> {
    let idx = indices::hemodynamic_indices(times, wss);
    let grid = lumen.grid(
        &mesh.points,
        vec![
            Field::real("tawss", 1, idx.tawss.clone()),
            Field::real("osi", 1, idx.osi.clone()),
            Field::real("rrt", 1, idx.rrt.clone()),
            Field::real("ecap", 1, idx.ecap.clone()),
        ],
    );
    let path = dir.join("indices.vtu");
    grid.write(&path)
        .map_err(|e| ExtractError::output(&path, e))?;
    let mut t = Table::new(tables::indices::COLUMNS);
    for (k, &n) in lumen.nodes.iter().enumerate() {
        let p = mesh.points[n as usize];
        t.push(&[
            U(n as u64),
            F(p[0]),
            F(p[1]),
            F(p[2]),
            F(idx.tawss[k]),
            F(idx.osi[k]),
            F(idx.rrt[k]),
            F(idx.ecap[k]),
        ]);
    }
    t.write(dir, tables::indices::FILE)
}
