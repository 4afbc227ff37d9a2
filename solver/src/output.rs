//! What a run writes: the fields at output steps (VTU, quadratic tetrahedra of the fluid, with
//! velocity and pressure at every P2 node, the mesh node each point is (`node`, so that a
//! reader can match the mesh stage's `boundary.vtu`) and each cell's `region`), the PVD collection ParaView opens as a time series,
//! the per-step log and the per-iteration residual history (Parquet), and restart checkpoints.
//! Every file is written to a temporary name and renamed.

use crate::system::FlowSystem;
use pipeline::mesh::{Region, TET10_EDGES};
use pipeline::vtu::{Field, Grid, VTK_QUADRATIC_TETRA};
use polars::prelude::*;
use std::path::{Path, PathBuf};

/// The solver state after a step: velocity and pressure unknowns (the system's order), the
/// fluid acceleration per velocity unknown, and where in time it is.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub step: usize,
    pub time: f64,
    /// [velocity block; pressure block], as the system numbers them.
    pub solution: Vec<f64>,
    /// Fluid acceleration (eq. 10), per velocity unknown.
    pub acceleration: Vec<f64>,
}

/// One row of the run's log: a step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    pub step: usize,
    pub time: f64,
    pub nonlinear_iterations: usize,
    pub linear_iterations: usize,
    /// Nonlinear residual before the step's first solve and at convergence (free rows, 2-norm).
    pub first_residual: f64,
    pub residual: f64,
    pub assembly_seconds: f64,
    pub solve_seconds: f64,
    /// Flow rate in through the inlet, and the net flow out through every opening [m³/s].
    pub inflow: f64,
    pub net_outflow: f64,
}

/// One nonlinear iteration, for the residual history.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationRecord {
    pub step: usize,
    pub iteration: usize,
    pub residual: f64,
    pub linear_iterations: usize,
}

/// The fluid part of the mesh as a VTU grid, with the map from mesh nodes to its points.
pub struct FieldWriter {
    grid: Grid,
    /// Mesh node of each grid point.
    nodes: Vec<u32>,
    /// For each grid point, the two pressure vertices whose mean is its pressure (the P1
    /// pressure at an edge node of the reference element); a vertex names itself twice.
    pressure_from: Vec<[u32; 2]>,
}

impl FieldWriter {
    pub fn new(system: &FlowSystem) -> FieldWriter {
        let mesh = system.mesh;
        let mut point_of = vec![u32::MAX; mesh.points.len()];
        let mut nodes = Vec::new();
        let mut pressure_from = Vec::new();
        let mut connectivity = Vec::new();
        for (t, tet) in mesh.tets.iter().enumerate() {
            if mesh.regions[t] != Region::Fluid {
                continue;
            }
            for (a, &n) in tet.iter().enumerate() {
                if point_of[n as usize] == u32::MAX {
                    point_of[n as usize] = nodes.len() as u32;
                    nodes.push(n);
                    let pair = if a < 4 {
                        [n, n]
                    } else {
                        let (i, j) = TET10_EDGES[a - 4];
                        [tet[i], tet[j]]
                    };
                    pressure_from.push(pair.map(|v| system.dofs.pressure_dof(v).unwrap() as u32));
                }
                connectivity.push(point_of[n as usize]);
            }
        }
        let n_cells = connectivity.len() / 10;
        let grid = Grid {
            points: nodes.iter().map(|&n| mesh.points[n as usize]).collect(),
            nodes_per_cell: 10,
            cell_type: VTK_QUADRATIC_TETRA,
            connectivity,
            point_data: Vec::new(),
            cell_data: vec![Field::ids(
                "region",
                std::iter::repeat_n(Region::Fluid.id() as i64, n_cells),
            )],
        };
        FieldWriter {
            grid,
            nodes,
            pressure_from,
        }
    }

    /// The grid with the state's fields: `velocity` (3 components) and `pressure`.
    pub fn grid(&self, system: &FlowSystem, state: &State) -> Grid {
        let x = &state.solution;
        let mut velocity = Vec::with_capacity(3 * self.nodes.len());
        for &n in &self.nodes {
            let d = system.dofs.velocity_dof(n, 0).expect("fluid node");
            velocity.extend_from_slice(&x[d..d + 3]);
        }
        let pressure = self
            .pressure_from
            .iter()
            .map(|[a, b]| 0.5 * (x[*a as usize] + x[*b as usize]))
            .collect();
        let mut grid = self.grid.clone();
        grid.point_data = vec![
            Field::real("velocity", 3, velocity),
            Field::real("pressure", 1, pressure),
            Field::ids("node", self.nodes.iter().map(|&n| n as i64)),
        ];
        grid
    }
}

/// A PVD collection: one VTU file per output time, paths relative to the PVD's folder.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> std::io::Result<()> {
    pipeline::atomic::write_with(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "  <Collection>")?;
        for (t, file) in entries {
            writeln!(
                w,
                "    <DataSet timestep=\"{t:.12e}\" group=\"\" part=\"0\" file=\"{file}\"/>"
            )?;
        }
        writeln!(w, "  </Collection>")?;
        writeln!(w, "</VTKFile>")
    })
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
        count("step", rows, |r| r.step),
        column("time", rows, |r| r.time),
        count("nonlinear_iterations", rows, |r| r.nonlinear_iterations),
        count("linear_iterations", rows, |r| r.linear_iterations),
        column("first_residual", rows, |r| r.first_residual),
        column("residual", rows, |r| r.residual),
        column("assembly_seconds", rows, |r| r.assembly_seconds),
        column("solve_seconds", rows, |r| r.solve_seconds),
        column("inflow", rows, |r| r.inflow),
        column("net_outflow", rows, |r| r.net_outflow),
    ])
    .expect("columns of equal length")
}

pub fn iteration_table(rows: &[IterationRecord]) -> DataFrame {
    DataFrame::new(vec![
        count("step", rows, |r| r.step),
        count("iteration", rows, |r| r.iteration),
        column("residual", rows, |r| r.residual),
        count("linear_iterations", rows, |r| r.linear_iterations),
    ])
    .expect("columns of equal length")
}

/// Read back a step log written by [`step_table`].
pub fn read_step_table(path: &Path) -> Result<Vec<StepRecord>, String> {
    let df = pipeline::table::read_parquet(path)?;
    let bad = |e: PolarsError| format!("{}: not a solver log: {e}", path.display());
    let u = |name: &str| -> Result<Vec<usize>, String> {
        Ok(df
            .column(name)
            .map_err(bad)?
            .u64()
            .map_err(bad)?
            .into_no_null_iter()
            .map(|v| v as usize)
            .collect())
    };
    let f = |name: &str| -> Result<Vec<f64>, String> {
        Ok(df
            .column(name)
            .map_err(bad)?
            .f64()
            .map_err(bad)?
            .into_no_null_iter()
            .collect())
    };
    let (step, nl, lin) = (
        u("step")?,
        u("nonlinear_iterations")?,
        u("linear_iterations")?,
    );
    let (time, r0, r, ta, ts, qin, qnet) = (
        f("time")?,
        f("first_residual")?,
        f("residual")?,
        f("assembly_seconds")?,
        f("solve_seconds")?,
        f("inflow")?,
        f("net_outflow")?,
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
        })
        .collect())
}

const CHECKPOINT_MAGIC: &[u8; 8] = b"HEMOCK01";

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
        for v in [&state.solution, &state.acceleration] {
            w.write_all(&(v.len() as u64).to_le_bytes())?;
            for x in v.iter() {
                w.write_all(&x.to_le_bytes())?;
            }
        }
        Ok(())
    })
}

/// Read a checkpoint, checking it belongs to a system of `n_dofs` unknowns.
pub fn read_checkpoint(path: &Path, n_dofs: usize, n_velocity: usize) -> Result<State, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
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
    for expected in [n_dofs, n_velocity] {
        let n = u64::from_le_bytes(word(at)?) as usize;
        if n != expected {
            return Err(bad(&format!("{n} values where the mesh has {expected}")));
        }
        at += 8;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(f64::from_le_bytes(word(at)?));
            at += 8;
        }
        arrays.push(v);
    }
    let acceleration = arrays.pop().expect("two arrays");
    let solution = arrays.pop().expect("two arrays");
    Ok(State {
        step,
        time,
        solution,
        acceleration,
    })
}

/// The latest checkpoint in `dir`, if any.
pub fn latest_checkpoint(dir: &Path) -> Option<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("checkpoint_") && n.ends_with(".bin"))
        })
        .collect();
    found.sort();
    found.pop()
}
