//! The extraction on the validation tube: fields written to VTU from known functions (linear:
//! reproduced exactly by the isoparametric P2 interpolation, curved elements included;
//! quadratic: to interpolation accuracy), a flexible wall's travelling front, and solved
//! Poiseuille and Womersley flows against their analytic wall shear stress.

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
    geometry::model(&case).build(&dir).unwrap();
    meshing::run(&case, &dir, Profile::Coarse).unwrap();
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

fn validation_rows(sim_dir: &Path) -> Vec<(String, f64, f64, f64)> {
    let df =
        pipeline::table::read_parquet(&sim_dir.join("extract").join("validation.parquet")).unwrap();
    let q = strings(&df, "quantity");
    let (m, a, e) = (
        floats(&df, "measured"),
        floats(&df, "analytic"),
        floats(&df, "relative_error"),
    );
    (0..q.len())
        .map(|k| (q[k].clone(), m[k], a[k], e[k]))
        .collect()
}

/// Steady Poiseuille flow solved on the coarse tube (parabolic profile at both openings),
/// extracted: the recovered WSS over the middle third within 2% of 4μQ/(πR³) on average and
/// at every lumen node, for the default recovery (the L2 projection); the nodal average is
/// measured beside it.
#[test]
fn poiseuille_wall_shear_stress_through_the_extraction() {
    let q = 0.1 * std::f64::consts::PI * R * R;
    let flow = format!("velocity = {{ profile = \"parabolic\", flow = {q:e} }}");
    let text = case_text(&format!(
        "[simulation.poiseuille]\nsolver = {{ linear = \"direct\", nonlinear_tolerance = 1e-10 }}\n\
         boundary.inlet = {{ {flow} }}\nboundary.outlet = {{ {flow} }}\n"
    ));
    let (case, dir, _, _) = build("extract-poiseuille", &text);
    let run_paths = solver::run::RunPaths {
        case_file_dir: dir.clone(),
        geometry_dir: dir.clone(),
        mesh_dir: dir.join("coarse"),
        out_dir: dir.join("coarse").join("poiseuille"),
    };
    solver::run::run_simulation(&case, "poiseuille", &run_paths, false, true).unwrap();
    let mut results = Vec::new();
    for recovery in [Recovery::NodalAverage, Recovery::Projection] {
        let p = paths(&dir, "poiseuille");
        extract_simulation(
            &case,
            "poiseuille",
            &p,
            &Options {
                quiet: true,
                recovery,
            },
        )
        .unwrap();
        let rows = validation_rows(&p.sim_dir);
        for (quantity, measured, analytic, error) in &rows {
            println!(
                "{recovery:?}: {quantity}: {measured:.6e} against {analytic:.6e} ({:.3}%)",
                100.0 * error
            );
        }
        results.push(rows);
    }
    // The last extraction (the default recovery) is the one left on disk and checked.
    let rows = results.pop().unwrap();
    let get = |name: &str| rows.iter().find(|r| r.0 == name).unwrap().3;
    assert!(get("wss_mean_middle_third") < 0.02);
    assert!(get("wss_worst_node_middle_third") < 0.02);
    assert!(get("pressure_drop") < 0.01);
}

/// Womersley flow at α = 4 (four harmonics, 50 steps per period, from the analytic state, as
/// solver/tests/womersley_tube.rs), every step written and extracted: the mean axial WSS over
/// the middle third against the analytic history over the second period, within 3% of its
/// peak.
///
/// On the tube refined at its lumen (`mesh.lumen_size` 0.05 D, 1 mm, against 3 mm inside):
/// without it the error was 8.20% with either recovery, the P2 gradient's across the fourth
/// harmonic's Stokes layer (√2 R/α₄ ≈ 0.18 R against h ≈ 0.3 R), which no recovery can change.
#[test]
fn womersley_wall_shear_stress_history_through_the_extraction() {
    use solver::run::{Run, RunPaths};
    use solver::signal::TimeSignal;
    use solver::state::State;
    use std::f64::consts::PI;
    use std::fmt::Write;

    let (r, l, rho, mu, alpha) = (R, 0.02, 1000.0, MU, 4.0);
    let omega = alpha * alpha * mu / (rho * r * r);
    let period = 2.0 * PI / omega;
    let q_mean = 0.05 * PI * r * r;
    let steps_per_period = 50;
    let dt = period / steps_per_period as f64;
    let shape = |t: f64| {
        let w = omega * t;
        1.0 + 0.6 * w.cos() + 0.3 * (2.0 * w).sin() + 0.15 * (3.0 * w - 0.5).cos()
            - 0.05 * (4.0 * w).sin()
    };
    let mut waveform = String::from("# four harmonics around a mean of 1\n");
    for k in 0..1000 {
        let t = period * k as f64 / 1000.0;
        writeln!(waveform, "{t:.15e} {:.15e}", shape(t)).unwrap();
    }
    let flow = format!(
        "velocity = {{ profile = \"womersley\", flow = {{ waveform = \"pulse.txt\", scale = {q_mean:e} }} }}"
    );
    let text = format!(
        "[geometry.tube]\ndiameter = {}\nlength = {l}\nwall_thickness = 0.002\n\
         [mesh]\nlumen_size = 0.05\n\
         [fluid]\ndensity = {rho}\nviscosity = {mu}\n\
         [simulation.womersley]\ntime = {{ dt = {dt:e}, end = {:e} }}\n\
         output = {{ every = 1, checkpoint_every = 0 }}\n\
         solver = {{ linear = \"iterative\", nonlinear_tolerance = 1e-5 }}\n\
         boundary.inlet = {{ {flow} }}\nboundary.outlet = {{ {flow} }}\n",
        2.0 * r,
        2.0 * period
    );
    let (case, dir, mesh, sidecar) = build("extract-womersley", &text);
    std::fs::write(dir.join("pulse.txt"), waveform).unwrap();
    let run_paths = RunPaths {
        case_file_dir: dir.clone(),
        geometry_dir: dir.clone(),
        mesh_dir: dir.join("coarse"),
        out_dir: dir.join("coarse").join("womersley"),
    };
    let _ = std::fs::remove_dir_all(&run_paths.out_dir);
    let mut run = Run::new(&case, "womersley", &mesh, &sidecar, &run_paths).unwrap();
    run.quiet = true;
    let exact = {
        let inlet = &case.simulation["womersley"].boundary["inlet"];
        TimeSignal::new(&inlet.velocity.as_ref().unwrap().flow, &dir, "flow")
            .unwrap()
            .womersley(
                r,
                &solver::fluid::Fluid {
                    density: rho,
                    viscosity: mu,
                },
            )
            .unwrap()
    };
    // The analytic state at t = 0 (velocity, and acceleration by a centred difference).
    let dofs = run.system.dofs.clone();
    let mut initial = State::rest(dofs.n_dofs(), dofs.n_velocity(), false);
    let h = 1e-4 * period;
    for (n, p) in mesh.points.iter().enumerate() {
        if let Some(d) = dofs.velocity_dof(n as u32, 0) {
            let rr = (p[1] * p[1] + p[2] * p[2]).sqrt().min(r);
            initial.solution[d] = exact.velocity(rr, 0.0);
            initial.acceleration[d] = (exact.velocity(rr, h) - exact.velocity(rr, -h)) / (2.0 * h);
        }
    }
    for &n in &run.conditions.no_slip {
        let d = dofs.velocity_dof(n, 0).unwrap();
        initial.solution[d] = 0.0;
        initial.acceleration[d] = 0.0;
    }
    run.initial = Some(initial);
    run.run(false).unwrap();
    for recovery in [Recovery::NodalAverage, Recovery::Projection] {
        let p = paths(&dir, "womersley");
        let summary = extract_simulation(
            &case,
            "womersley",
            &p,
            &Options {
                quiet: true,
                recovery,
            },
        )
        .unwrap();
        for (quantity, measured, analytic, error) in validation_rows(&p.sim_dir) {
            println!(
                "{recovery:?} ({} steps in the last cycle): {quantity}: {measured:.5e} against {analytic:.5e} ({:.3}%)",
                summary.cycle_steps,
                100.0 * error
            );
            if quantity == "wss_history_worst_error" && recovery == Recovery::Projection {
                assert!(
                    error < 0.03,
                    "WSS history off by {:.2}% of its peak",
                    100.0 * error
                );
            }
        }
        if recovery == Recovery::Projection {
            // What a user's Python reads: every table with its documented columns, the
            // Womersley history among them, and the surface VTUs.
            let out = std::process::Command::new("python3")
                .arg(repo().join("tests/python/check_extract.py"))
                .arg(p.sim_dir.join("extract"))
                .args([&summary.steps.to_string(), "1", "validation", "womersley"])
                .output()
                .expect("python3 runs");
            assert!(
                out.status.success(),
                "pyarrow/meshio check failed:\n{}{}",
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
}
