//! What the extraction tests share: field files written from known functions, and reading
//! the tables back.

#![allow(dead_code)]

use nalgebra::Vector3;
use pipeline::mesh::{Region, TaggedMesh};
use pipeline::vtu::{Field, Grid, VTK_QUADRATIC_TETRA};
use polars::prelude::*;
use std::path::Path;

/// Nodal values of one step: velocity, pressure and (flexible wall) displacement.
pub type Nodal = (Vector3<f64>, f64, Option<Vector3<f64>>);

/// Write `fields/step_*.vtu` and `flow.pvd` for `steps` (number, time) into `sim_dir`, with
/// the fluid cells (and the wall's when `with_wall`), at the positions moved by the
/// displacement if there is one.
pub fn write_fields(
    mesh: &TaggedMesh,
    sim_dir: &Path,
    steps: &[(usize, f64)],
    with_wall: bool,
    field: impl Fn(f64, [f64; 3]) -> Nodal,
) {
    let _ = std::fs::remove_dir_all(sim_dir);
    let cells: Vec<usize> = (0..mesh.tets.len())
        .filter(|&t| with_wall || mesh.regions[t] == Region::Fluid)
        .collect();
    let mut entries = Vec::new();
    for &(step, time) in steps {
        let values: Vec<Nodal> = mesh.points.iter().map(|p| field(time, *p)).collect();
        let moving = values[0].2.is_some();
        let points = mesh
            .points
            .iter()
            .zip(&values)
            .map(|(p, v)| (Vector3::from(*p) + v.2.unwrap_or_default()).into())
            .collect();
        let mut point_data = vec![
            Field::real(
                "velocity",
                3,
                values.iter().flat_map(|v| [v.0.x, v.0.y, v.0.z]).collect(),
            ),
            Field::real("pressure", 1, values.iter().map(|v| v.1).collect()),
            Field::ids("node", 0..mesh.points.len() as i64),
        ];
        if moving {
            let d = values.iter().flat_map(|v| {
                let d = v.2.unwrap();
                [d.x, d.y, d.z]
            });
            point_data.push(Field::real("displacement", 3, d.collect()));
        }
        let grid = Grid {
            points,
            nodes_per_cell: 10,
            cell_type: VTK_QUADRATIC_TETRA,
            connectivity: cells.iter().flat_map(|&t| mesh.tets[t]).collect(),
            point_data,
            cell_data: vec![Field::ids(
                "region",
                cells.iter().map(|&t| mesh.regions[t].id() as i64),
            )],
        };
        let file = format!("fields/step_{step:06}.vtu");
        grid.write(&sim_dir.join(&file)).unwrap();
        entries.push((time, file));
    }
    pipeline::vtu::write_pvd(&sim_dir.join("flow.pvd"), &entries).unwrap();
}

pub fn read(dir: &Path, sim: &str, file: &str) -> DataFrame {
    pipeline::table::read_parquet(&dir.join("coarse").join(sim).join("extract").join(file)).unwrap()
}

pub fn floats(df: &DataFrame, name: &str) -> Vec<f64> {
    df.column(name)
        .unwrap()
        .f64()
        .unwrap()
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

pub fn bools(df: &DataFrame, name: &str) -> Vec<bool> {
    df.column(name)
        .unwrap()
        .bool()
        .unwrap()
        .into_iter()
        .map(|v| v.unwrap())
        .collect()
}

pub fn strings(df: &DataFrame, name: &str) -> Vec<String> {
    df.column(name)
        .unwrap()
        .str()
        .unwrap()
        .into_iter()
        .map(|v| v.unwrap().to_string())
        .collect()
}

/// A linear velocity and pressure: what the P2 (and P1) interpolation reproduces exactly on
/// curved isoparametric elements.
pub fn linear_velocity(p: [f64; 3]) -> Vector3<f64> {
    let x = Vector3::from(p);
    Vector3::new(
        0.1 + 0.5 * x.x - 2.0 * x.y,
        -0.05 + 3.0 * x.z,
        0.02 + 1.5 * x.y - 0.7 * x.x,
    )
}

pub fn linear_pressure(p: [f64; 3]) -> f64 {
    10.0 - 80.0 * p[0] + 30.0 * p[1] - 5.0 * p[2]
}

/// Largest error of sampled columns against the field at the rows' points, over inside rows.
pub fn worst_linear_error(df: &DataFrame, columns: &[(&str, Vector3<f64>)]) -> (f64, usize) {
    let (x, y, z) = (floats(df, "x"), floats(df, "y"), floats(df, "z"));
    let inside = bools(df, "inside");
    let mut worst: f64 = 0.0;
    for (name, dir) in columns {
        let got = floats(df, name);
        for k in 0..got.len() {
            if inside[k] {
                let want = linear_velocity([x[k], y[k], z[k]]).dot(dir);
                worst = worst.max((got[k] - want).abs());
            } else {
                assert!(got[k].is_nan(), "{name} outside the fluid is NaN");
            }
        }
    }
    (worst, inside.iter().filter(|&&b| b).count())
}
