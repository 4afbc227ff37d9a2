//! Womersley flow in the rigid tube: a flow rate of four harmonics imposed as the Womersley
//! profile at both openings. The fully developed solution is the analytic one everywhere, so
//! the solver must reproduce it inside the tube: the centreline velocity at mid-length and the
//! mean wall shear stress over the middle third within 1% (of their peaks) of the
//! Bessel-function solution over the last period.
//!
//! The lumen is sized from the flow (`[mesh] stokes_layer`): 3 elements across the Stokes layer
//! of the highest harmonic carrying 1% of the WSS peak, here the fourth, √2 R/(α√4). The 3 is
//! a calibration: at α = 4, 1.76 elements a layer (0.05 D) gave 1.39% and 2.5 gave 0.73%, but
//! at α = 8, 2.5 gave 1.06%, the fourth harmonic carrying more of the WSS there. The benchmark
//! `womersley_wall_shear_stress_at_alpha_8_and_12` checks the rule where the layers are two and
//! three times thinner (docs/mesh.md).
//!
//! The same run, every step written, goes through the extraction stage: its WSS history
//! against the analytic one (`womersley_wall_shear_stress_history_through_the_extraction`).
//!
//! The run starts from the analytic state at t = 0 rather than from rest: the slowest viscous
//! mode decays as exp(−j₀₁² ν t/R²), whose time constant is α²/(j₀₁² ω) ≈ 0.44 periods at
//! α = 4, so a start from rest would still be off by about 10% at the start of the second period.
//! From the analytic state the start's transient carries no net flow and is gone within a
//! fifth of a period, so the run is 1.2 periods and the last period is read.

mod common;

use analytic::womersley::Womersley;
use common::{coarse_paths, evaluate_at, mesh_case, parse_case, repo, validation_rows};
use pipeline::case::Case;
use pipeline::mesh::{SurfaceTag, TaggedMesh};
use pipeline::signal::TimeSignal;
use solver::{Run, State};
use std::f64::consts::PI;
use std::fmt::Write;
use std::path::PathBuf;
use std::sync::OnceLock;

/// Elements across the Stokes layer of the highest significant harmonic, on the lumen.
const PER_STOKES_LAYER: f64 = 3.0;

/// Steps a period.
const STEPS_PER_PERIOD: usize = 50;

/// Periods run; the last is read.
const PERIODS: f64 = 1.2;

/// Worst errors over the last period (centreline velocity, mean WSS) and their peaks, and
/// where the run's case and fields are.
struct Errors {
    velocity: f64,
    shear: f64,
    peak_velocity: f64,
    peak_shear: f64,
    case: Case,
    dir: PathBuf,
}

#[test]
fn womersley_centreline_velocity_in_the_rigid_tube() {
    let e = simulate();
    assert!(
        e.velocity < 0.01 * e.peak_velocity,
        "centreline velocity off by {:.2}%",
        100.0 * e.velocity / e.peak_velocity
    );
}

/// Needs the lumen's layer refined: with the coarse tube's h ≈ 0.3 R throughout, against the
/// fourth harmonic's Stokes layer of √2 R/α₄ ≈ 0.18 R, the error was 8.2%.
#[test]
fn womersley_wall_shear_stress_in_the_rigid_tube() {
    let e = simulate();
    assert!(
        e.shear < 0.01 * e.peak_shear,
        "WSS off by {:.2}%",
        100.0 * e.shear / e.peak_shear
    );
}

/// The run both tests read, made once.
fn simulate() -> &'static Errors {
    static ERRORS: OnceLock<Errors> = OnceLock::new();
    ERRORS.get_or_init(|| run_womersley(4.0, "womersley"))
}

/// The benchmark of the sizing rule where the Stokes layers are thinner: the same flow and
/// lumen rule at α = 8 and 12 (139,000 and 322,000 fluid tetrahedra; α = 12 took 72 min and
/// 8.1 GB: docs/mesh.md). Prints each error; fails above 1%.
/// `WOMERSLEY_ALPHA=12` runs one of them.
#[test]
#[ignore]
fn womersley_wall_shear_stress_at_alpha_8_and_12() {
    let alphas: Vec<f64> = match std::env::var("WOMERSLEY_ALPHA") {
        Ok(a) => vec![a.parse().expect("WOMERSLEY_ALPHA is a number")],
        Err(_) => vec![8.0, 12.0],
    };
    for alpha in alphas {
        let e = run_womersley(alpha, &format!("womersley-{alpha}"));
        assert!(
            e.shear < 0.01 * e.peak_shear && e.velocity < 0.01 * e.peak_velocity,
            "α = {alpha}: WSS off by {:.2}%, centreline velocity by {:.2}%",
            100.0 * e.shear / e.peak_shear,
            100.0 * e.velocity / e.peak_velocity
        );
    }
}

/// Womersley flow at Womersley number `alpha` (the period set by it, R = 1 cm), its case
/// and outputs in `target/test-out/<name>`.
fn run_womersley(alpha: f64, name: &str) -> Errors {
    let start = std::time::Instant::now();
    let (r, l, rho, mu) = (0.01, 0.02, 1000.0, 4e-3);
    let omega = alpha * alpha * mu / (rho * r * r);
    let period = 2.0 * PI / omega;
    let q_mean = 0.05 * PI * r * r; // mean velocity 5 cm/s
    let steps_per_period = STEPS_PER_PERIOD;
    let dt = period / steps_per_period as f64;
    let shape = |t: f64| {
        let w = omega * t;
        1.0 + 0.6 * w.cos() + 0.3 * (2.0 * w).sin() + 0.15 * (3.0 * w - 0.5).cos()
            - 0.05 * (4.0 * w).sin()
    };
    let mut waveform = String::from("# four harmonics around a mean of 1\n");
    let samples = 1000;
    for k in 0..samples {
        let t = period * k as f64 / samples as f64;
        writeln!(waveform, "{t:.15e} {:.15e}", shape(t)).unwrap();
    }
    let flow = format!(
        "velocity = {{ profile = \"womersley\", flow = {{ waveform = \"pulse.txt\", scale = {q_mean:e} }} }}"
    );
    let text = format!(
        "[geometry.tube]\ndiameter = {}\nlength = {l}\nwall_thickness = 0.002\n\
         [mesh]\nstokes_layer = {{ simulation = \"womersley\", elements = {PER_STOKES_LAYER} }}\n\
         [fluid]\ndensity = {rho}\nviscosity = {mu}\n\
         [simulation.womersley]\ntime = {{ dt = {dt:e}, end = {:e} }}\n\
         output = {{ every = 1, checkpoint_every = 0 }}\n\
         solver = {{ nonlinear_tolerance = 1e-5 }}\n\
         boundary.inlet = {{ {flow} }}\nboundary.outlet = {{ {flow} }}\n",
        2.0 * r,
        (PERIODS * steps_per_period as f64).round() * dt
    );
    let (case, dir) = parse_case(name, &text);
    std::fs::write(dir.join("pulse.txt"), waveform).unwrap();
    let (mesh, sidecar) = mesh_case(&case, &dir);
    let paths = coarse_paths(&dir, "womersley");
    let _ = std::fs::remove_dir_all(&paths.out_dir);
    let mut run = Run::new(&case, "womersley", &mesh, &sidecar, &paths).unwrap();
    run.quiet = std::env::var_os("WOMERSLEY_VERBOSE").is_none();
    let exact = {
        let inlet = &case.simulation["womersley"].boundary["inlet"];
        let flow = &inlet.velocity.as_ref().unwrap().flow;
        Womersley::of_signal(&TimeSignal::new(flow, &dir, "flow").unwrap(), r, rho, mu).unwrap()
    };
    assert!((exact.womersley_number() - alpha).abs() < 1e-12);

    // The analytic state at t = 0: velocity, and acceleration by a centred difference.
    let dofs = &run.system.dofs;
    let mut initial = State::rest(dofs.n_dofs(), dofs.n_velocity(), false);
    let radius_of = |p: &[f64; 3]| (p[1] * p[1] + p[2] * p[2]).sqrt().min(r);
    let h = 1e-4 * period;
    for (n, p) in mesh.points.iter().enumerate() {
        if let Some(d) = dofs.velocity_dof(n as u32, 0) {
            let rr = radius_of(p);
            initial.solution[d] = exact.velocity(rr, 0.0);
            initial.acceleration[d] = (exact.velocity(rr, h) - exact.velocity(rr, -h)) / (2.0 * h);
        }
    }
    // Lumen nodes are at rest whatever the rounding of their radius.
    for &n in &run.conditions.no_slip {
        let d = dofs.velocity_dof(n, 0).unwrap();
        initial.solution[d] = 0.0;
        initial.acceleration[d] = 0.0;
    }
    run.initial = Some(initial);

    let steps = (PERIODS * steps_per_period as f64).round() as usize;
    let (worst_u, worst_tau, peak_u, peak_tau) =
        run_sampled(&mut run, &mesh, &exact, l, mu, steps - steps_per_period);
    let stokes = meshing::stokes_lumen(&case, &dir).unwrap().unwrap();
    println!(
        "Womersley α = {alpha}, {steps_per_period} steps a period: lumen {:.4} D ({PER_STOKES_LAYER} elements across δ_{} = {:.4} R), {} fluid tetrahedra, {} unknowns, {:.0} s; centreline velocity error {:.3}% of its peak {:.4} m/s, mean WSS error {:.3}% of its peak {:.4} Pa (last period)",
        stokes.size / (2.0 * r),
        stokes.harmonic,
        stokes.layer / r,
        mesh.count_region(pipeline::mesh::Region::Fluid),
        run.system.n_dofs(),
        start.elapsed().as_secs_f64(),
        100.0 * worst_u / peak_u,
        peak_u,
        100.0 * worst_tau / peak_tau,
        peak_tau
    );
    Errors {
        velocity: worst_u,
        shear: worst_tau,
        peak_velocity: peak_u,
        peak_shear: peak_tau,
        case: case.clone(),
        dir,
    }
}

/// Run, observing after every step past `skip` (the last period) the centreline velocity at
/// mid-length and the mean axial WSS over the middle third; returns the worst errors and the
/// peaks.
fn run_sampled(
    run: &mut Run,
    mesh: &TaggedMesh,
    exact: &Womersley,
    l: f64,
    mu: f64,
    skip: usize,
) -> (f64, f64, f64, f64) {
    let shear = extract::wss::WallShear::default();
    let middle: Vec<usize> = (0..mesh.faces.len())
        .filter(|&f| {
            mesh.face_tags[f] == SurfaceTag::LUMEN && {
                let c = mesh.face_nodes(f);
                let x = (c[0][0] + c[1][0] + c[2][0]) / 3.0;
                x > l / 3.0 && x < 2.0 * l / 3.0
            }
        })
        .collect();
    let (mut worst_u, mut worst_tau, mut peak_u, mut peak_tau) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let dofs = run.system.dofs.clone();
    let dofs = &dofs;
    let mut observe = |state: &State| {
        if state.step <= skip {
            return;
        }
        let t = state.time;
        let u = evaluate_at(mesh, dofs, &state.solution, [l / 2.0, 0.0, 0.0])[0];
        let (mut tau, mut area) = (0.0, 0.0);
        for &f in &middle {
            let s = shear.face(mesh, dofs, &state.solution, mu, f);
            for (a, w) in s.areas.iter().zip(&s.shear) {
                tau += a * w[0];
                area += a;
            }
        }
        let tau = tau / area;
        let (ue, te) = (exact.centreline_velocity(t), exact.wall_shear_stress(t));
        worst_u = worst_u.max((u - ue).abs());
        worst_tau = worst_tau.max((tau - te).abs());
        peak_u = peak_u.max(ue.abs());
        peak_tau = peak_tau.max(te.abs());
    };
    run.run_observed(false, &mut observe).unwrap();
    (worst_u, worst_tau, peak_u, peak_tau)
}

/// Womersley flow at α = 4 (four harmonics, 50 steps per period, from the analytic state: the
/// run above), every step written and extracted: the mean axial WSS over the middle third
/// against the analytic history over the last period, within 1% of its peak.
///
/// On the tube refined at its lumen (3 elements across the fourth harmonic's Stokes layer):
/// on the coarse tube (h ≈ 0.3 R) the error was 8.20% with either recovery, the P2 gradient's
/// across that layer (√2 R/α₄ ≈ 0.18 R), which no recovery can change.
#[test]
fn womersley_wall_shear_stress_history_through_the_extraction() {
    use extract::surface::Recovery;
    use extract::{extract_simulation, ExtractPaths, Options};

    let e = simulate();
    let (case, dir) = (&e.case, &e.dir);
    for recovery in [Recovery::NodalAverage, Recovery::Projection] {
        let p = ExtractPaths {
            case_file_dir: dir.clone(),
            geometry_dir: dir.clone(),
            mesh_dir: dir.join("coarse"),
            sim_dir: dir.join("coarse").join("womersley"),
        };
        let summary = extract_simulation(
            case,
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
                    error < 0.01,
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
