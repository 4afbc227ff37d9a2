//! The extraction on the validation tube: fields written to VTU from known functions (linear:
//! reproduced exactly by the isoparametric P2 interpolation, curved elements included;
//! quadratic: to interpolation accuracy) and a flexible wall's travelling front. Solved
//! Poiseuille and Womersley flows through the extraction are the solver's tests
//! (solver/tests/extracted_tube.rs): extract does not depend on the solver.

mod common;

use common::*;
use extract::surface::Recovery;
use extract::{extract_simulation, ExtractPaths, Options};
use nalgebra::Vector3;
use pipeline::case::{Case, Profile};
use pipeline::mesh::TaggedMesh;
use pipeline::sidecar::Sidecar;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const R: f64 = 0.01;
const L: f64 = 0.1;
const MU: f64 = 4e-3;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn case_text(simulations: &str) -> String {
    format!(
        "[geometry.tube]\ndiameter = {}\nlength = {L}\nwall_thickness = 0.002\n\
         [fluid]\ndensity = 1000.0\nviscosity = {MU}\n{simulations}",
        2.0 * R
    )
}

/// A simulation that is only read (its fields are written by the tests).
const SYNTHETIC: &str = "[simulation.steady]\nboundary.inlet = { pressure = 0.0 }\n\
    [simulation.moving]\ntime = { dt = 1e-4, end = 0.02 }\nboundary.inlet = { pressure = 0.0 }\n";

/// Geometry and coarse mesh of `text` in `target/test-out/<name>`.
fn build(name: &str, text: &str) -> (Case, PathBuf, TaggedMesh, Sidecar) {
    let dir = repo().join("target").join("test-out").join(name);
    let case = Case::parse(text, &dir.join(format!("{name}.toml")), name).unwrap();
    geometry::model(&case, std::path::Path::new("."))
        .unwrap()
        .build(&dir)
        .unwrap();
    meshing::run(&case, &dir, &dir, Profile::Coarse).unwrap();
    let m = dir.join("coarse");
    let mesh = TaggedMesh::read(&m.join("mesh.vtu"), &m.join("boundary.vtu")).unwrap();
    let sidecar = Sidecar::read(&dir.join("geometry.json")).unwrap();
    (case, dir, mesh, sidecar)
}

/// The synthetic tube, meshed once for the tests of this file.
fn synthetic() -> &'static (Case, PathBuf, TaggedMesh, Sidecar) {
    static TUBE: OnceLock<(Case, PathBuf, TaggedMesh, Sidecar)> = OnceLock::new();
    TUBE.get_or_init(|| build("extract-synthetic", &case_text(SYNTHETIC)))
}

fn paths(dir: &Path, sim: &str) -> ExtractPaths {
    ExtractPaths {
        case_file_dir: dir.to_path_buf(),
        geometry_dir: dir.to_path_buf(),
        mesh_dir: dir.join("coarse"),
        sim_dir: dir.join("coarse").join(sim),
    }
}

/// Profiles, section grid and bifurcation-plane pressure of a linear field: exact to 1e-10 of
/// the field's size; inside and outside as the geometry says; steady OSI = 0.
#[test]
fn a_linear_field_is_sampled_exactly() {
    let (case, dir, mesh, _) = synthetic();
    let sim_dir = dir.join("coarse").join("steady");
    write_fields(mesh, &sim_dir, &[(1, 0.0)], false, |_, p| {
        (linear_velocity(p), linear_pressure(p), None)
    });
    extract_simulation(
        case,
        "steady",
        &paths(dir, "steady"),
        &Options {
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    let scale = 0.1; // the velocity's size [m/s]
    let axis = Vector3::x();
    let (ea, eb) = (Vector3::y(), axis.cross(&Vector3::y()));

    let profiles = read(dir, "steady", "profiles.parquet");
    assert_eq!(profiles.height(), 2 * 101);
    let (worst, inside) = worst_linear_error(&profiles, &[("axial_velocity", axis)]);
    println!(
        "profiles: {inside} of 202 points inside, worst error {:.2e} of the velocity",
        worst / scale
    );
    assert!(worst < 1e-10 * scale, "profile error {worst:e}");
    let s_over_r = floats(&profiles, "s_over_r");
    let flags = bools(&profiles, "inside");
    for (s, inside) in s_over_r.iter().zip(&flags) {
        if s.abs() < 0.97 {
            assert!(inside, "s/R = {s} is in the lumen");
        }
        if s.abs() > 1.03 {
            assert!(!inside, "s/R = {s} is in the wall");
        }
    }

    let secondary = read(dir, "steady", "secondary.parquet");
    assert_eq!(secondary.height(), 41 * 41);
    let (worst, inside) = worst_linear_error(
        &secondary,
        &[
            ("axial_velocity", axis),
            ("secondary_a", ea),
            ("secondary_b", eb),
        ],
    );
    println!(
        "section grid: {inside} points inside, worst error {:.2e}",
        worst / scale
    );
    assert!(worst < 1e-10 * scale);
    // The disk covers π R² of the (2.6 R)² square: ~46% of the grid is lumen.
    assert!((700..860).contains(&inside), "{inside} grid points inside");

    let midplane = read(dir, "steady", "midplane_pressure.parquet");
    let (x, y, z) = (
        floats(&midplane, "x"),
        floats(&midplane, "y"),
        floats(&midplane, "z"),
    );
    let (p, inside) = (floats(&midplane, "pressure"), bools(&midplane, "inside"));
    // The pressure is P1 in the reference coordinates: a linear field is exact on the straight
    // elements of the core, to interpolation accuracy on the curved ones at the wall.
    let (mut worst_core, mut worst): (f64, f64) = (0.0, 0.0);
    for k in 0..p.len() {
        let r = y[k].hypot(z[k]);
        if inside[k] {
            let e = (p[k] - linear_pressure([x[k], y[k], z[k]])).abs();
            worst = worst.max(e);
            if r < 0.5 * R {
                worst_core = worst_core.max(e);
            }
        } else {
            assert!(p[k].is_nan());
        }
        if r < 0.97 * R && x[k] > 1e-4 && x[k] < L - 1e-4 {
            assert!(inside[k], "({}, {}) is in the fluid", x[k], y[k]);
        }
        if r > 1.03 * R || x[k] < -1e-4 || x[k] > L + 1e-4 {
            assert!(!inside[k], "({}, {}) is outside the fluid", x[k], y[k]);
        }
    }
    println!(
        "mid-plane: {} points, worst pressure error {worst_core:.2e} Pa within R/2, {worst:.2e} Pa overall (range 8 Pa)",
        p.len()
    );
    assert!(worst_core < 1e-10 * 10.0);
    assert!(worst < 1e-3 * 8.0);

    let indices = read(dir, "steady", "indices.parquet");
    assert!(floats(&indices, "osi").iter().all(|&o| o == 0.0));
    // A linear velocity has a constant gradient: τ_w is exact, so TAWSS = |τ_w| can be
    // checked at every node against the closed form.
    let tawss = floats(&indices, "tawss");
    let (ix, iy, iz) = (
        floats(&indices, "x"),
        floats(&indices, "y"),
        floats(&indices, "z"),
    );
    let grad = nalgebra::Matrix3::new(0.5, -2.0, 0.0, 0.0, 0.0, 3.0, -0.7, 1.5, 0.0);
    let strain = MU * (grad + grad.transpose());
    let mut worst: f64 = 0.0;
    for k in 0..tawss.len() {
        if ix[k] < 1e-3 || ix[k] > L - 1e-3 {
            continue; // rim nodes: the normal turns onto the openings
        }
        let n = Vector3::new(0.0, iy[k], iz[k]).normalize();
        let tn = strain * n;
        let tau = (tn - n * tn.dot(&n)).norm();
        worst = worst.max((tawss[k] - tau).abs() / tau);
    }
    println!("TAWSS of the linear field: worst relative error {worst:.2e} (curved faces: normal from the P2 surface)");
    assert!(worst < 0.02, "{worst}");
}

/// A parabolic (Poiseuille) velocity written at the nodes: sampled to the P2 interpolation's
/// accuracy on the curved elements, and its WSS recovered by both methods.
#[test]
fn a_parabolic_field_to_interpolation_accuracy() {
    let (case, dir, mesh, _) = synthetic();
    let u = 0.2;
    let exact = |p: [f64; 3]| u * (1.0 - (p[1] * p[1] + p[2] * p[2]) / (R * R));
    for recovery in [Recovery::Projection, Recovery::NodalAverage] {
        // The case's `steady` simulation, read from a folder of its own per recovery.
        let sim = "steady";
        let sim_dir = dir.join("coarse").join(format!("parabolic-{recovery:?}"));
        write_fields(mesh, &sim_dir, &[(1, 0.0)], false, |_, p| {
            (Vector3::new(exact(p), 0.0, 0.0), 0.0, None)
        });
        let mut p = paths(dir, sim);
        p.sim_dir = sim_dir.clone();
        extract_simulation(
            case,
            sim,
            &p,
            &Options {
                quiet: true,
                recovery,
            },
        )
        .unwrap();
        let df = pipeline::table::read_parquet(&sim_dir.join("extract").join("profiles.parquet"))
            .unwrap();
        let (y, z) = (floats(&df, "y"), floats(&df, "z"));
        let (v, inside) = (floats(&df, "axial_velocity"), bools(&df, "inside"));
        let worst = (0..v.len())
            .filter(|&k| inside[k])
            .map(|k| (v[k] - exact([0.0, y[k], z[k]])).abs())
            .fold(0.0, f64::max);
        println!(
            "parabolic profile: worst error {:.3e} of the peak",
            worst / u
        );
        assert!(worst < 2e-3 * u, "{}", worst / u);
        let indices =
            pipeline::table::read_parquet(&sim_dir.join("extract").join("indices.parquet"))
                .unwrap();
        let (x, tawss) = (floats(&indices, "x"), floats(&indices, "tawss"));
        let tau = 2.0 * MU * u / R;
        let errors: Vec<f64> = (0..x.len())
            .filter(|&k| x[k] > L / 3.0 && x[k] < 2.0 * L / 3.0)
            .map(|k| (tawss[k] - tau).abs() / tau)
            .collect();
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        let worst = errors.iter().cloned().fold(0.0, f64::max);
        println!("{recovery:?}: |τ_w| of the interpolated parabola, middle third: mean error {:.3}%, worst node {:.3}%", 100.0 * mean, 100.0 * worst);
    }
}

/// A flexible wall's radial front u = U s((t − z/c)/τ) r̂ travelling at c: the fitted wave
/// speed is c; fields sampled at the written (deformed) positions stay exact.
#[test]
fn a_travelling_front_gives_its_speed() {
    let (case, dir, mesh, _) = synthetic();
    let (c, tau, amplitude) = (10.0, 1e-3, 2e-5);
    let smooth = |x: f64| {
        let x = x.clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    };
    let steps: Vec<(usize, f64)> = (1..=100).map(|k| (k, 1e-4 * k as f64)).collect();
    let sim_dir = dir.join("coarse").join("moving");
    write_fields(mesh, &sim_dir, &steps, true, |t, p| {
        let r = Vector3::new(0.0, p[1], p[2]);
        let radial = if r.norm() > 0.0 { r.normalize() } else { r };
        let d = radial * (amplitude * smooth((t - p[0] / c) / tau) * r.norm() / R);
        let moved = Vector3::from(p) + d;
        (
            linear_velocity(moved.into()),
            linear_pressure(moved.into()),
            Some(d),
        )
    });
    extract_simulation(
        case,
        "moving",
        &paths(dir, "moving"),
        &Options {
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    let speed = read(dir, "moving", "wave_speed.parquet");
    let station = strings(&speed, "station");
    let fitted = floats(&speed, "speed")[station.iter().position(|s| s == "fit").unwrap()];
    println!("front at {c} m/s: fitted {fitted:.4} m/s");
    assert!((fitted - c).abs() < 0.01 * c, "{fitted}");
    let radial = read(dir, "moving", "wall_radial.parquet");
    let last = floats(&radial, "radial_displacement");
    let peak = last.iter().cloned().fold(0.0, f64::max);
    // The outer wall at r = 1.2 R moves by 1.2 U once the front has passed.
    assert!((peak - 1.2 * amplitude).abs() < 0.02 * amplitude, "{peak}");
    let profiles = read(dir, "moving", "profiles.parquet");
    let (worst, _) = worst_linear_error(&profiles, &[("axial_velocity", Vector3::x())]);
    assert!(worst < 1e-10 * 0.1, "{worst}");
}
