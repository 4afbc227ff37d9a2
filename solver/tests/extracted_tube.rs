//! Solved flows in the validation tube through the extraction stage: steady Poiseuille and
//! Womersley flow, solved, then extracted, the recovered wall shear stress against the
//! analytic one in the extraction's own validation table. (Moved here from extract's tests so
//! that extract does not depend on the solver, not even to test.)

mod common;

use common::build_tube;
use extract::surface::Recovery;
use extract::{extract_simulation, ExtractPaths, Options};
use polars::prelude::DataFrame;
use std::path::{Path, PathBuf};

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

fn paths(dir: &Path, sim: &str) -> ExtractPaths {
    ExtractPaths {
        case_file_dir: dir.to_path_buf(),
        geometry_dir: dir.to_path_buf(),
        mesh_dir: dir.join("coarse"),
        sim_dir: dir.join("coarse").join(sim),
    }
}

fn column<'a>(df: &'a DataFrame, name: &str) -> &'a polars::prelude::Column {
    df.column(name).unwrap()
}

fn validation_rows(sim_dir: &Path) -> Vec<(String, f64, f64, f64)> {
    let df =
        pipeline::table::read_parquet(&sim_dir.join("extract").join("validation.parquet")).unwrap();
    let q: Vec<String> = column(&df, "quantity")
        .str()
        .unwrap()
        .into_iter()
        .map(|v| v.unwrap().to_string())
        .collect();
    let floats = |name: &str| -> Vec<f64> {
        column(&df, name)
            .f64()
            .unwrap()
            .into_iter()
            .map(|v| v.unwrap())
            .collect()
    };
    let (m, a, e) = (
        floats("measured"),
        floats("analytic"),
        floats("relative_error"),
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
    let (case, dir, _, _) = build_tube("extract-poiseuille", &text);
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
    use analytic::womersley::Womersley;
    use pipeline::signal::TimeSignal;
    use solver::run::{Run, RunPaths};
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
         solver = {{ linear = \"frozen-lu\", nonlinear_tolerance = 1e-5 }}\n\
         boundary.inlet = {{ {flow} }}\nboundary.outlet = {{ {flow} }}\n",
        2.0 * r,
        2.0 * period
    );
    let (case, dir, mesh, sidecar) = build_tube("extract-womersley", &text);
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
        let flow = TimeSignal::new(&inlet.velocity.as_ref().unwrap().flow, &dir, "flow").unwrap();
        Womersley::of_signal(&flow, r, rho, mu).unwrap()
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
