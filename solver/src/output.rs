//! What a run writes: the fields at output steps (VTU, quadratic tetrahedra of the fluid and a
//! flexible wall, with velocity, pressure and displacement at every P2 node on the deformed
//! mesh, the mesh node each point is (`node`, so that a reader can match the mesh stage's
//! `boundary.vtu`) and each cell's `region`), the PVD collection ParaView opens as a time series,
//! the per-step log and the per-iteration residual history (Parquet), and restart checkpoints.
//! Every file is written to a temporary name and renamed.

use crate::state::{IterationRecord, State, StepRecord};
use crate::system::FlowSystem;
use pipeline::case::LinearMethod;
use pipeline::mesh::TET10_EDGES;
use pipeline::tables::{iterations, log};
use pipeline::vtu::{Field, Grid, VTK_QUADRATIC_TETRA};
use polars::prelude::*;
use std::path::{Path, PathBuf};

/// The solved part of the mesh (the fluid, and the wall when it is flexible) as a VTU grid,
/// with the map from mesh nodes to its points.
pub struct FieldWriter {
    grid: Grid,
    /// Mesh node of each grid point.
    nodes: Vec<u32>,
    /// For each grid point, the two pressure unknowns whose mean is its pressure (the P1
    /// pressure at an edge node of the reference element; a vertex names itself twice), or
    /// none for a node of the wall alone (written as 0).
    pressure_from: Vec<Option<[u32; 2]>>,
}

impl FieldWriter {
    pub fn new(system: &FlowSystem) -> FieldWriter {
        let mesh = system.mesh;
        let mut point_of = vec![u32::MAX; mesh.points.len()];
        let mut nodes = Vec::new();
        let mut pressure_from = Vec::new();
        let mut connectivity = Vec::new();
        let pressure = |n: u32| system.dofs.pressure_dof(n).map(|d| d as u32);
        // Fluid elements first, so that a lumen node takes its pressure from the fluid.
        for tet in &system.tets {
            for (a, &n) in tet.iter().enumerate() {
                if point_of[n as usize] == u32::MAX {
                    point_of[n as usize] = nodes.len() as u32;
                    nodes.push(n);
                    let pair = if a < 4 {
                        pressure(n).map(|p| [p, p])
                    } else {
                        let (i, j) = TET10_EDGES[a - 4];
                        pressure(tet[i]).zip(pressure(tet[j])).map(|(p, q)| [p, q])
                    };
                    pressure_from.push(pair);
                }
                connectivity.push(point_of[n as usize]);
            }
        }
        let grid = Grid {
            points: nodes.iter().map(|&n| mesh.points[n as usize]).collect(),
            nodes_per_cell: 10,
            cell_type: VTK_QUADRATIC_TETRA,
            connectivity,
            point_data: Vec::new(),
            cell_data: vec![Field::ids(
                "region",
                system.regions.iter().map(|r| r.id() as i64),
            )],
        };
        FieldWriter {
            grid,
            nodes,
            pressure_from,
        }
    }

    /// The grid with the state's fields: `velocity` (3 components), `pressure`, `node` (the
    /// mesh node), and for a flexible wall `displacement`, with the points where the mesh is
    /// (reference plus displacement: the deformed artery, no warp needed).
    pub fn grid(&self, system: &FlowSystem, state: &State) -> Grid {
        let x = &state.solution;
        let at = |v: &[f64], n: u32| {
            let d = system.dofs.velocity_dof(n, 0).expect("velocity node");
            [v[d], v[d + 1], v[d + 2]]
        };
        let velocity = self.nodes.iter().flat_map(|&n| at(x, n)).collect();
        let pressure = self
            .pressure_from
            .iter()
            .map(|p| p.map_or(0.0, |[a, b]| 0.5 * (x[a as usize] + x[b as usize])))
            .collect();
        let mut grid = self.grid.clone();
        grid.point_data = vec![
            Field::real("velocity", 3, velocity),
            Field::real("pressure", 1, pressure),
            Field::ids("node", self.nodes.iter().map(|&n| n as i64)),
        ];
        if !state.displacement.is_empty() {
            let u = &state.displacement;
            for (p, &n) in grid.points.iter_mut().zip(&self.nodes) {
                let d = at(u, n);
                for c in 0..3 {
                    p[c] += d[c];
                }
            }
            let displacement = self.nodes.iter().flat_map(|&n| at(u, n)).collect();
            grid.point_data
                .push(Field::real("displacement", 3, displacement));
        }
        grid
    }
}

fn column<T>(name: &str, rows: &[T], f: impl Fn(&T) -> f64) -> Column {
    Column::new(name.into(), rows.iter().map(f).collect::<Vec<f64>>())
}

fn count<T>(name: &str, rows: &[T], f: impl Fn(&T) -> usize) -> Column {
    Column::new(
        name.into(),
        rows.iter().map(|r| f(r) as u64).collect::<Vec<u64>>(),
    )
}

/// The step log as a table (columns as [`StepRecord`]'s fields).
pub fn step_table(rows: &[StepRecord]) -> DataFrame {
    DataFrame::new(vec![
        count(log::STEP, rows, |r| r.step),
        column(log::TIME, rows, |r| r.time),
        count(log::NONLINEAR_ITERATIONS, rows, |r| r.nonlinear_iterations),
        count(log::LINEAR_ITERATIONS, rows, |r| r.linear_iterations),
        column(log::FIRST_RESIDUAL, rows, |r| r.first_residual),
        column(log::RESIDUAL, rows, |r| r.residual),
        column(log::ASSEMBLY_SECONDS, rows, |r| r.assembly_seconds),
        column(log::SOLVE_SECONDS, rows, |r| r.solve_seconds),
        column(log::INFLOW, rows, |r| r.inflow),
        column(log::NET_OUTFLOW, rows, |r| r.net_outflow),
        column(log::MIN_JACOBIAN, rows, |r| r.min_jacobian),
        count(log::MIN_JACOBIAN_CELL, rows, |r| r.min_jacobian_cell),
        column(log::LUMEN_VOLUME, rows, |r| r.lumen_volume),
        count(log::INTERFACE_ITERATIONS, rows, |r| r.interface_iterations),
        count(log::MESH_LINEAR_ITERATIONS, rows, |r| {
            r.mesh_linear_iterations
        }),
        Column::new(
            log::LINEAR_SOLVER.into(),
            rows.iter().map(|r| r.linear_solver).collect::<Vec<&str>>(),
        ),
    ])
    .expect("columns of equal length")
}

pub fn iteration_table(rows: &[IterationRecord]) -> DataFrame {
    DataFrame::new(vec![
        count(iterations::STEP, rows, |r| r.step),
        count(iterations::ITERATION, rows, |r| r.iteration),
        column(iterations::RESIDUAL, rows, |r| r.residual),
        count(iterations::LINEAR_ITERATIONS, rows, |r| r.linear_iterations),
    ])
    .expect("columns of equal length")
}

/// Read back a residual history a run wrote (`iterations.parquet`).
pub fn read_iteration_table(path: &Path) -> Result<Vec<IterationRecord>, String> {
    let df = pipeline::table::read_parquet(path)?;
    let bad = |e: PolarsError| format!("{}: not a residual history: {e}", path.display());
    let u = |name: &str| counts(&df, name, &bad);
    let residual = reals(&df, iterations::RESIDUAL, &bad)?;
    let (step, iteration, linear) = (
        u(iterations::STEP)?,
        u(iterations::ITERATION)?,
        u(iterations::LINEAR_ITERATIONS)?,
    );
    Ok((0..residual.len())
        .map(|i| IterationRecord {
            step: step[i],
            iteration: iteration[i],
            residual: residual[i],
            linear_iterations: linear[i],
        })
        .collect())
}

/// Column `name` of a table read back, as counts; `bad` words an error.
fn counts(
    df: &DataFrame,
    name: &str,
    bad: &dyn Fn(PolarsError) -> String,
) -> Result<Vec<usize>, String> {
    Ok(df
        .column(name)
        .map_err(bad)?
        .u64()
        .map_err(bad)?
        .into_no_null_iter()
        .map(|v| v as usize)
        .collect())
}

/// Column `name` of a table read back, as reals; `bad` words an error.
fn reals(
    df: &DataFrame,
    name: &str,
    bad: &dyn Fn(PolarsError) -> String,
) -> Result<Vec<f64>, String> {
    pipeline::table::reals(df, name).map_err(bad)
}

/// Read back a step log a run wrote (`log.parquet`).
pub fn read_step_table(path: &Path) -> Result<Vec<StepRecord>, String> {
    let df = pipeline::table::read_parquet(path)?;
    let bad = |e: PolarsError| format!("{}: not a solver log: {e}", path.display());
    let u = |name: &str| counts(&df, name, &bad);
    let f = |name: &str| reals(&df, name, &bad);
    let (step, nl, lin, ii, ml) = (
        u(log::STEP)?,
        u(log::NONLINEAR_ITERATIONS)?,
        u(log::LINEAR_ITERATIONS)?,
        u(log::INTERFACE_ITERATIONS)?,
        u(log::MESH_LINEAR_ITERATIONS)?,
    );
    let cell = u(log::MIN_JACOBIAN_CELL)?;
    let linear: Vec<&'static str> = df
        .column(log::LINEAR_SOLVER)
        .map_err(bad)?
        .str()
        .map_err(bad)?
        .into_no_null_iter()
        .map(|n| LinearMethod::named(n).map(LinearMethod::name))
        .collect::<Option<_>>()
        .ok_or_else(|| {
            format!(
                "{}: not a solver log: unknown linear_solver",
                path.display()
            )
        })?;
    let (jmin, vol) = (f(log::MIN_JACOBIAN)?, f(log::LUMEN_VOLUME)?);
    let (time, r0, r, ta, ts, qin, qnet) = (
        f(log::TIME)?,
        f(log::FIRST_RESIDUAL)?,
        f(log::RESIDUAL)?,
        f(log::ASSEMBLY_SECONDS)?,
        f(log::SOLVE_SECONDS)?,
        f(log::INFLOW)?,
        f(log::NET_OUTFLOW)?,
    );
    Ok((0..step.len())
        .map(|i| StepRecord {
            step: step[i],
            time: time[i],
            nonlinear_iterations: nl[i],
            linear_iterations: lin[i],
            first_residual: r0[i],
            residual: r[i],
            assembly_seconds: ta[i],
            solve_seconds: ts[i],
            inflow: qin[i],
            net_outflow: qnet[i],
            min_jacobian: jmin[i],
            min_jacobian_cell: cell[i],
            lumen_volume: vol[i],
            interface_iterations: ii[i],
            mesh_linear_iterations: ml[i],
            linear_solver: linear[i],
        })
        .collect())
}

const CHECKPOINT_MAGIC: &[u8; 8] = b"HEMOCK03";

/// `dir/checkpoint_<step>.bin`.
pub fn checkpoint_path(dir: &Path, step: usize) -> PathBuf {
    dir.join(format!("checkpoint_{step:06}.bin"))
}

/// Write the state exactly (little-endian f64 bits): magic, step, time, lengths, arrays.
pub fn write_checkpoint(path: &Path, state: &State) -> std::io::Result<()> {
    pipeline::atomic::write_with(path, |w| {
        w.write_all(CHECKPOINT_MAGIC)?;
        w.write_all(&(state.step as u64).to_le_bytes())?;
        w.write_all(&state.time.to_le_bytes())?;
        for v in [
            &state.solution,
            &state.acceleration,
            &state.wall_acceleration,
            &state.displacement,
            &state.windkessel,
        ] {
            w.write_all(&(v.len() as u64).to_le_bytes())?;
            for x in v.iter() {
                w.write_all(&x.to_le_bytes())?;
            }
        }
        Ok(())
    })
}

/// Read a checkpoint, checking it belongs to a system of `n_dofs` unknowns (`n_velocity` of
/// them velocities, with the wall's arrays when `flexible`); its Windkessel pressures are
/// whatever it holds (the caller checks their number).
pub fn read_checkpoint(
    path: &Path,
    n_dofs: usize,
    n_velocity: usize,
    flexible: bool,
) -> Result<State, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse_checkpoint(&bytes, path, n_dofs, n_velocity, flexible)
}

/// The checkpoint in `bytes`, checked as [`read_checkpoint`] does; `path` names the file in the
/// error, which is one line.
pub fn parse_checkpoint(
    bytes: &[u8],
    path: &Path,
    n_dofs: usize,
    n_velocity: usize,
    flexible: bool,
) -> Result<State, String> {
    let bad = |what: &str| format!("{}: not a checkpoint of this run: {what}", path.display());
    if bytes.len() < 24 || &bytes[..8] != CHECKPOINT_MAGIC {
        return Err(bad("wrong header"));
    }
    let word = |k: usize| -> Result<[u8; 8], String> {
        bytes
            .get(k..k + 8)
            .map(|s| s.try_into().expect("8 bytes"))
            .ok_or_else(|| bad("truncated"))
    };
    let step = u64::from_le_bytes(word(8)?) as usize;
    let time = f64::from_le_bytes(word(16)?);
    let mut at = 24;
    let mut arrays = Vec::new();
    let wall = if flexible { n_velocity } else { 0 };
    for expected in [Some(n_dofs), Some(n_velocity), Some(wall), Some(wall), None] {
        let n = u64::from_le_bytes(word(at)?) as usize;
        match expected {
            Some(e) if n != e => {
                return Err(bad(&format!("{n} values where the mesh has {e}")));
            }
            _ => {}
        }
        at += 8;
        // The count is checked against what the file holds before anything is allocated.
        if n > (bytes.len() - at) / 8 {
            return Err(bad("truncated"));
        }
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(f64::from_le_bytes(word(at)?));
            at += 8;
        }
        arrays.push(v);
    }
    if at != bytes.len() {
        return Err(bad("trailing bytes"));
    }
    let [solution, acceleration, wall_acceleration, displacement, windkessel]: [Vec<f64>; 5] =
        arrays.try_into().expect("five arrays");
    Ok(State {
        step,
        time,
        solution,
        acceleration,
        wall_acceleration,
        displacement,
        windkessel,
    })
}

/// The checkpoints in `dir` ([`checkpoint_path`]'s names), the latest first.
pub fn checkpoints_newest_first(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("checkpoint_") && n.ends_with(".bin"))
        })
        .collect();
    found.sort();
    found.reverse();
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A checkpoint reads back bit for bit, Windkessel pressures included; one cut short or
    /// of another mesh is refused with its file named.
    #[test]
    fn a_checkpoint_reads_back_exactly_and_refuses_what_is_not_one() {
        let dir = std::env::temp_dir().join(format!("checkpoint-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let state = State {
            step: 7,
            time: 0.07,
            solution: vec![1.0, -2.5, 3.25e-300, f64::MIN_POSITIVE, 5.0],
            acceleration: vec![0.1, 0.2, 0.3],
            wall_acceleration: vec![0.4, 0.5, 0.6],
            displacement: vec![1e-7, 2e-7, 3e-7],
            windkessel: vec![-147.54, 1.0 / 3.0],
        };
        let path = checkpoint_path(&dir, 7);
        write_checkpoint(&path, &state).unwrap();
        assert_eq!(read_checkpoint(&path, 5, 3, true).unwrap(), state);
        let e = read_checkpoint(&path, 6, 3, true).unwrap_err();
        assert!(
            e.contains("checkpoint_000007.bin") && e.contains("5 values where the mesh has 6"),
            "{e}"
        );
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 4]).unwrap();
        let e = read_checkpoint(&path, 5, 3, true).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
