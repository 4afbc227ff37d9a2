//! A rigid tube with a three-element Windkessel (RCR) outlet under a sinusoidal inflow,
//! Q(t) = Q₀(1 + ½ sin ωt), at Womersley number 4 (T = 10 s, R = 1 cm). In a rigid vessel the outflow is the inflow at every instant, so
//! the outlet's pressure is the 0D model's: P_d + (R_p + R_d) Q₀ + Im(Z(ω) ½Q₀ e^{iωt}),
//! Z(ω) = R_p + R_d/(1 + iωR_dC), once the capacitor starts on its periodic state. The test
//! measures the mean pressure over the outlet from the computed field (not the load the
//! solver imposed) and fits its first harmonic over the second period: amplitude and phase
//! against Z's within 1% (the complex error |p̂ − Z Q̂|/|Z Q̂| < 0.01). Then the same tube with
//! the outflow imposed as a velocity over the first half period: Newton's iterations a step
//! must not grow with the Windkessel's implicit coupling.

mod common;

use analytic::windkessel::Rcr;
use common::{build_tube, coarse_paths};
use extract::openings::opening_flow;
use nalgebra::Vector3;
use pipeline::mesh::SurfaceTag;
use solver::Run;
use std::f64::consts::PI;

const RADIUS: f64 = 0.01;
const PERIOD: f64 = 10.0;
const STEPS_PER_PERIOD: usize = 50;
/// R_p, C, R_d, P_d: τ = R_dC = T/2π puts the capacitor's corner at the forcing's frequency,
/// where the phase of Z is largest.
const RCR: (f64, f64, f64, f64) = (1e6, 1.5915494309189535e-7, 1e7, 200.0);

/// The tube's case with `outlet`, run for `periods`.
fn case_text(outlet: &str, periods: f64) -> String {
    let q0 = PI * RADIUS * RADIUS * 0.05;
    let dt = PERIOD / STEPS_PER_PERIOD as f64;
    format!(
        "[geometry.tube]\ndiameter = 0.02\nlength = 0.04\nwall_thickness = 0.002\n\
         [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
         [simulation.pulse]\nsolver = {{ linear = \"frozen-lu\", nonlinear_tolerance = 1e-9 }}\n\
         time = {{ dt = {dt}, end = {end} }}\noutput = {{ every = 1000, checkpoint_every = 0 }}\n\
         boundary.inlet = {{ velocity = {{ profile = \"womersley\", flow = {{ waveform = \"sine.txt\", scale = {q0:e} }} }} }}\n\
         boundary.outlet = {outlet}\n",
        end = periods * PERIOD,
    )
}

/// Q/Q₀ = 1 + ½ sin ωt, one closed period finely sampled.
fn write_sine(dir: &std::path::Path) {
    let n = 4000;
    let text: String = (0..=n)
        .map(|k| {
            let t = PERIOD * k as f64 / n as f64;
            format!(
                "{t:.15e} {:.15e}\n",
                1.0 + 0.5 * (2.0 * PI * t / PERIOD).sin()
            )
        })
        .collect();
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("sine.txt"), text).unwrap();
}

struct Sampled {
    time: Vec<f64>,
    flow: Vec<f64>,
    pressure: Vec<f64>,
    iterations: Vec<usize>,
}

/// Run the pulse with `outlet` for `periods`, sampling the outlet's flow and mean pressure
/// every step.
fn run(name: &str, outlet: &str, periods: f64) -> Sampled {
    let text = case_text(outlet, periods);
    let repo = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf();
    write_sine(&repo.join("target").join("test-out").join(name));
    let (case, dir, mesh, sidecar) = build_tube(name, &text);
    let paths = coarse_paths(&dir, "pulse");
    let _ = std::fs::remove_dir_all(&paths.out_dir);
    let mut run = Run::new(&case, "pulse", &mesh, &sidecar, &paths).unwrap();
    run.quiet = true;
    let dofs = run.system.dofs.clone();
    let mut s = Sampled {
        time: Vec::new(),
        flow: Vec::new(),
        pressure: Vec::new(),
        iterations: Vec::new(),
    };
    let summary = run
        .run_observed(false, &mut |state| {
            let x = &state.solution;
            let velocity: Vec<Vector3<f64>> = (0..mesh.points.len() as u32)
                .map(|n| match dofs.velocity_dof(n, 0) {
                    Some(d) => Vector3::new(x[d], x[d + 1], x[d + 2]),
                    None => Vector3::zeros(),
                })
                .collect();
            let pressure: Vec<f64> = (0..mesh.points.len() as u32)
                .map(|n| dofs.pressure_dof(n).map_or(0.0, |d| x[d]))
                .collect();
            let (q, p) = opening_flow(&mesh, SurfaceTag::Outlet, &velocity, &pressure);
            s.time.push(state.time);
            s.flow.push(q);
            s.pressure.push(p);
        })
        .unwrap();
    s.iterations = summary
        .steps
        .iter()
        .map(|r| r.nonlinear_iterations)
        .collect();
    s
}

/// The first harmonic (a, b) of `v` over the last period of `time`: v ≈ c + a sin ωt + b cos ωt.
fn first_harmonic(time: &[f64], v: &[f64]) -> (f64, f64) {
    let omega = 2.0 * PI / PERIOD;
    let last = time.len() - STEPS_PER_PERIOD;
    let (mut a, mut b) = (0.0, 0.0);
    for k in last..time.len() {
        a += v[k] * (omega * time[k]).sin();
        b += v[k] * (omega * time[k]).cos();
    }
    let n = STEPS_PER_PERIOD as f64;
    (2.0 * a / n, 2.0 * b / n)
}

#[test]
fn an_rcr_outlet_gives_the_windkessel_impedance_and_newton_keeps_its_pace() {
    let (r_p, c, r_d, p_d) = RCR;
    let q0 = PI * RADIUS * RADIUS * 0.05;
    let omega = 2.0 * PI / PERIOD;
    let rcr = Rcr {
        proximal: r_p,
        capacitance: c,
        distal: r_d,
    };
    // The capacitor's periodic pressure at t = 0: P_d + R_d Q₀ + the cosine part of
    // Im(R_d/(1 + iωτ) ½Q₀ e^{iωt}).
    let tau = r_d * c;
    let p_c0 = p_d + r_d * q0 - 0.5 * q0 * r_d * omega * tau / (1.0 + (omega * tau).powi(2));
    let outlet = format!(
        "{{ profile = \"parabolic\", windkessel = {{ proximal_resistance = {r_p:e}, capacitance = {c:e}, distal_resistance = {r_d:e}, distal_pressure = {p_d:e}, initial_pressure = {p_c0:e} }} }}"
    );
    // A period and a half: the flow starts from rest, and the last period is read.
    let rcr_run = run("windkessel_rcr", &outlet, 1.5);

    // The outflow is the inflow (rigid): its first harmonic is ½Q₀ sin ωt to the flux's
    // discretisation.
    let (qa, qb) = first_harmonic(&rcr_run.time, &rcr_run.flow);
    let (pa, pb) = first_harmonic(&rcr_run.time, &rcr_run.pressure);
    // Q̂ = qa − i qb for Q = qa sin ωt + qb cos ωt = Im((qa + i qb) e^{iωt}); likewise p.
    let q_hat = (qa, qb);
    let z = rcr.impedance(omega);
    let (zr, zi) = (z.re, z.im);
    let expected = (zr * q_hat.0 - zi * q_hat.1, zr * q_hat.1 + zi * q_hat.0);
    let error = ((pa - expected.0).powi(2) + (pb - expected.1).powi(2)).sqrt()
        / expected.0.hypot(expected.1);
    let amplitude = pa.hypot(pb) / expected.0.hypot(expected.1) - 1.0;
    let phase = pb.atan2(pa) - expected.1.atan2(expected.0);
    let mean_p: f64 = rcr_run.pressure[rcr_run.time.len() - STEPS_PER_PERIOD..]
        .iter()
        .sum::<f64>()
        / STEPS_PER_PERIOD as f64;
    let mean_expected = p_d + (r_p + r_d) * q0;
    println!(
        "outflow harmonic {:.6e} (imposed {:.6e}); outlet pressure harmonic {:.4} Pa at {:.4} rad against Z Q̂ {:.4} Pa at {:.4} rad: amplitude {:+.3}%, phase {:+.4} rad, complex error {:.3}%; cycle mean {mean_p:.3} Pa against {mean_expected:.3}",
        qa.hypot(qb),
        0.5 * q0,
        pa.hypot(pb),
        pb.atan2(pa),
        expected.0.hypot(expected.1),
        expected.1.atan2(expected.0),
        100.0 * amplitude,
        phase,
        100.0 * error
    );
    assert!(
        error < 0.01,
        "outlet pressure off Z Q̂ by {:.3}%",
        100.0 * error
    );
    assert!(
        (mean_p - mean_expected).abs() < 0.01 * mean_expected,
        "cycle-mean pressure {mean_p} against {mean_expected}"
    );

    let velocity_run = run(
        "windkessel_velocity",
        &format!(
            "{{ velocity = {{ profile = \"womersley\", flow = {{ waveform = \"sine.txt\", scale = {q0:e} }} }} }}"
        ),
        0.5,
    );
    // Over the same steps, the first half period.
    let mean = |v: &[usize]| v.iter().sum::<usize>() as f64 / v.len() as f64;
    let n = velocity_run.iterations.len();
    let (rcr_its, velocity_its) = (
        mean(&rcr_run.iterations[..n]),
        mean(&velocity_run.iterations),
    );
    println!(
        "Newton iterations a step: {rcr_its:.2} with the RCR outlet, {velocity_its:.2} with the velocity outlet (largest {} and {})",
        rcr_run.iterations[..n].iter().max().unwrap(),
        velocity_run.iterations.iter().max().unwrap()
    );
    assert!(
        rcr_its <= velocity_its + 0.25,
        "the RCR outlet takes {rcr_its:.2} Newton iterations a step against {velocity_its:.2}"
    );
}
