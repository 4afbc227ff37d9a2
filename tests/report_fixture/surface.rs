//! A bifurcation-like lumen for the report's surface views: three tubes of quadratic triangles
//! (the CCA along x ending at the bifurcation, the ICA with a sinus bulge at +25° and the ECA at
//! −25°, in the plane z = 0, the real carotid's dimensions), written as the extract stage
//! writes `indices.vtu` and `wall_shear/step_NNNNNN.vtu`, with the `sites` table on it.

use super::{col_f, col_i, col_s, inflow_shape, write, DT};
use pipeline::vtu::{write_pvd, Field, Grid, VTK_QUADRATIC_TRIANGLE};
use std::f64::consts::PI;
use std::path::Path;

/// The branches' angles from the CCA's axis.
const ICA_ANGLE: f64 = 25.0 * PI / 180.0;
const ECA_ANGLE: f64 = -25.0 * PI / 180.0;

/// A tube: start, unit axis, length, radius along it r(s) [m].
struct Tube {
    start: [f64; 3],
    axis: [f64; 3],
    length: f64,
    radius: fn(f64) -> f64,
}

fn cca_radius(_: f64) -> f64 {
    0.004
}

/// 3.5 mm with a bulb of 0.9 mm over the first 2 cm (widest 8 mm in).
fn ica_radius(s: f64) -> f64 {
    0.0035 + 0.0009 * (-((s - 0.008) / 0.006).powi(2)).exp()
}

fn eca_radius(_: f64) -> f64 {
    0.0025
}

fn tubes() -> [Tube; 3] {
    [
        Tube {
            start: [-0.04, 0.0, 0.0],
            axis: [1.0, 0.0, 0.0],
            length: 0.042,
            radius: cca_radius,
        },
        Tube {
            start: [0.0, 0.0, 0.0],
            axis: [ICA_ANGLE.cos(), ICA_ANGLE.sin(), 0.0],
            length: 0.05,
            radius: ica_radius,
        },
        Tube {
            start: [0.0, 0.0, 0.0],
            axis: [ECA_ANGLE.cos(), ECA_ANGLE.sin(), 0.0],
            length: 0.04,
            radius: eca_radius,
        },
    ]
}

/// A point of a tube at arc length s and angle θ from the bifurcation plane's in-plane normal.
fn on(t: &Tube, s: f64, theta: f64) -> [f64; 3] {
    let side = [-t.axis[1], t.axis[0], 0.0];
    let r = (t.radius)(s);
    [
        t.start[0] + s * t.axis[0] + r * theta.cos() * side[0],
        t.start[1] + s * t.axis[1] + r * theta.cos() * side[1],
        r * theta.sin(),
    ]
}

/// The lumen: points and Tri6 connectivity (corners, then the midpoints of edges 0–1, 1–2,
/// 2–0, as VTK's type 22), each tube a grid of 2n_s + 1 by 2n_θ nodes.
fn lumen() -> (Vec<[f64; 3]>, Vec<u32>) {
    let (ns, nt) = (40usize, 24usize);
    let (mut points, mut cells) = (Vec::new(), Vec::new());
    for t in tubes() {
        let base = points.len() as u32;
        let (rows, cols) = (2 * ns + 1, 2 * nt);
        for i in 0..rows {
            for j in 0..cols {
                let s = t.length * i as f64 / (rows - 1) as f64;
                points.push(on(&t, s, 2.0 * PI * j as f64 / cols as f64));
            }
        }
        let id = |i: usize, j: usize| base + (i * cols + j % cols) as u32;
        for i in (0..rows - 1).step_by(2) {
            for j in (0..cols).step_by(2) {
                cells.extend([
                    id(i, j),
                    id(i + 2, j),
                    id(i + 2, j + 2),
                    id(i + 1, j),
                    id(i + 2, j + 1),
                    id(i + 1, j + 1),
                ]);
                cells.extend([
                    id(i, j),
                    id(i + 2, j + 2),
                    id(i, j + 2),
                    id(i + 1, j + 1),
                    id(i + 1, j + 2),
                    id(i, j + 1),
                ]);
            }
        }
    }
    (points, cells)
}

/// Low TAWSS and high OSI in the bulb, a bright spot of TAWSS at the apex (a percentile scale
/// clips it), somewhat lower in the run numbered k.
fn indices_at(p: &[f64; 3], k: usize) -> (f64, f64) {
    let bulb = (-((p[0] - 0.008).powi(2) + (p[1] - 0.007).powi(2)) / 2e-5).exp();
    let apex = (-((p[0] - 0.009).powi(2) + p[1].powi(2)) / 2e-6).exp();
    let tawss = (1.0 - 0.1 * k as f64) * (1.5 - 1.3 * bulb + 25.0 * apex);
    (tawss, 0.02 + 0.4 * bulb)
}

/// The output steps of the WSS surfaces: every fifth of the last cycle.
fn wall_shear_steps() -> Vec<i64> {
    (101..=200).filter(|n| n % 5 == 0).collect()
}

/// `indices.vtu`, `wall_shear.pvd` with its step files and `sites.parquet` in `dir`.
pub fn files(dir: &Path, k: usize) {
    let (points, connectivity) = lumen();
    let ids: Vec<i64> = (0..points.len() as i64).collect();
    let (tawss, osi): (Vec<f64>, Vec<f64>) = points.iter().map(|p| indices_at(p, k)).unzip();
    let grid = |point_data: Vec<Field>| Grid {
        points: points.clone(),
        nodes_per_cell: 6,
        cell_type: VTK_QUADRATIC_TRIANGLE,
        connectivity: connectivity.clone(),
        point_data,
        cell_data: vec![],
    };
    let rrt = tawss
        .iter()
        .zip(&osi)
        .map(|(t, o)| 1.0 / ((1.0 - 2.0 * o) * t))
        .collect();
    let ecap = tawss.iter().zip(&osi).map(|(t, o)| o / t).collect();
    grid(vec![
        Field::real("tawss", 1, tawss.clone()),
        Field::real("osi", 1, osi),
        Field::real("rrt", 1, rrt),
        Field::real("ecap", 1, ecap),
        Field::ids("node", ids.clone()),
    ])
    .write(&dir.join("indices.vtu"))
    .unwrap();
    std::fs::create_dir_all(dir.join("wall_shear")).unwrap();
    let mut entries = Vec::new();
    for n in wall_shear_steps() {
        let t = n as f64 * DT;
        let m: Vec<f64> = tawss.iter().map(|v| v * (1.0 + inflow_shape(t))).collect();
        let file = format!("wall_shear/step_{n:06}.vtu");
        grid(vec![
            Field::real("wss", 3, m.iter().flat_map(|v| [*v, 0.0, 0.0]).collect()),
            Field::real("wss_magnitude", 1, m),
            Field::ids("node", ids.clone()),
        ])
        .write(&dir.join(&file))
        .unwrap();
        entries.push((t, file));
    }
    write_pvd(&dir.join("wall_shear.pvd"), &entries).unwrap();
    sites(&dir.join("sites.parquet"));
}

/// The sites where the extract stage puts them (extract/src/sites.rs), on this lumen.
fn sites(path: &Path) {
    let ica = &tubes()[1];
    let a = 0.016;
    let named = [
        ("ica_outer_A", on(ica, a, 0.0)),
        ("ica_inner_A", on(ica, a, PI)),
        ("sinus_center", on(ica, 0.008, 0.0)),
        ("apex", [0.0085, 0.0, 0.0]),
        ("cca", [-0.024, 0.004, 0.0]),
    ];
    write(
        path,
        vec![
            col_s("site", named.iter().map(|n| n.0.to_string()).collect()),
            col_i("node", (0..named.len() as i64).collect()),
            col_f("x", named.iter().map(|n| n.1[0]).collect()),
            col_f("y", named.iter().map(|n| n.1[1]).collect()),
            col_f("z", named.iter().map(|n| n.1[2]).collect()),
        ],
    );
}
