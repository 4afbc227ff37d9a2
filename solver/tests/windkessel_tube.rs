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

/// `shape(t)` over one closed period of `period`, finely sampled, as `sine.txt` in `dir`.
fn write_waveform(dir: &std::path::Path, period: f64, shape: impl Fn(f64) -> f64) {
    let n = 4000;
    let text: String = (0..=n)
        .map(|k| {
            let t = period * k as f64 / n as f64;
            format!("{t:.15e} {:.15e}\n", shape(t))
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
    // Q/Q₀ = 1 + ½ sin ωt.
    write_waveform(
        &repo.join("target").join("test-out").join(name),
        PERIOD,
        |t| 1.0 + 0.5 * (2.0 * PI * t / PERIOD).sin(),
    );
    let (case, dir, mesh, sidecar) = build_tube(name, &text);
    let paths = coarse_paths(&dir, "pulse");
    let _ = std::fs::remove_dir_all(&paths.out_dir);
    let mut run = Run::new(&case, "pulse", &mesh, &sidecar, &paths).unwrap();
    run.quiet = true;
    let (outlet, _) = sidecar
        .opening_tags("outlet", &dir.join("geometry.json"))
        .unwrap();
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
            let (q, p) = opening_flow(&mesh, outlet, &velocity, &pressure);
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

/// The tube with an elastic wall (E = 1e6 Pa, h = 2 mm: its lumen holds C_a ≈ 1e-10 m³/Pa)
/// and an RCR whose capacitor is as large (C = 1e-10 m³/Pa, R_d = 1.25e9, R_p = 6e7 Pa·s/m³)
/// under Q = Q₀(1 − ½ cos ωt) with a period T = 0.5 s near the artery-and-capacitor time
/// constant R_d (C + C_a) ≈ 0.25 s, so that a wall started undeformed fills over several
/// periods. Started `wall = "loaded"` from a rigid run at t = T/5, where the 0D pressure is
/// lowest (the wall momentarily at rest, as at end-diastole), the lumen volume must come back
/// to its start after one period to 0.2% of its swing. The 0D model (RK4, with the C_a the
/// run's own mean volume and mean pressure give) says how far a start at rest would be, and
/// that must be far above the tolerance, so the test tells the two starts apart.
#[test]
fn a_loaded_wall_starts_the_windkessel_tube_on_its_periodic_volume() {
    let (r_p, c, r_d) = (6e7, 1e-10, 1.25e9);
    let (period, steps) = (0.5, 50);
    let q0 = 1.6e-6;
    let dt = period / steps as f64;
    let t0 = 10.0 * dt;
    let outlet = format!(
        "{{ profile = \"parabolic\", windkessel = {{ proximal_resistance = {r_p:e}, capacitance = {c:e}, distal_resistance = {r_d:e}, distal_pressure = 0.0 }} }}"
    );
    let inlet = format!(
        "{{ velocity = {{ profile = \"womersley\", flow = {{ waveform = \"sine.txt\", scale = {q0:e} }} }} }}"
    );
    let sim = |name: &str, rest: &str| {
        format!(
            "[simulation.{name}]\nsolver = {{ linear = \"frozen-lu\", nonlinear_tolerance = 1e-9 }}\n{rest}\
             boundary.inlet = {inlet}\nboundary.outlet = {outlet}\n"
        )
    };
    let text = format!(
        "[geometry.tube]\ndiameter = 0.02\nlength = 0.04\nwall_thickness = 0.002\n\
         [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n{}{}",
        sim(
            "rigid",
            &format!("time = {{ dt = {dt}, end = {t0} }}\noutput = {{ every = 1000, checkpoint_every = 10 }}\n")
        ),
        sim(
            "loaded",
            &format!(
                "start = {{ from = \"rigid\", time = {t0}, wall = \"loaded\" }}\n\
                 wall = {{ youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1000.0 }}\n\
                 time = {{ dt = {dt}, end = {} }}\noutput = {{ every = 1000, checkpoint_every = 0 }}\n",
                t0 + period
            )
        ),
    );
    let name = "windkessel_loaded";
    let (case, dir) = common::parse_case(name, &text);
    write_waveform(&dir, period, |t| 1.0 - 0.5 * (2.0 * PI * t / period).cos());
    let (mesh, sidecar) = common::mesh_case(&case, &dir);
    for sim in ["rigid", "loaded"] {
        let _ = std::fs::remove_dir_all(coarse_paths(&dir, sim).out_dir);
    }
    let paths = coarse_paths(&dir, "rigid");
    let mut rigid = Run::new(&case, "rigid", &mesh, &sidecar, &paths).unwrap();
    rigid.quiet = true;
    rigid.run(false).unwrap();

    let paths = coarse_paths(&dir, "loaded");
    let mut run = Run::new(&case, "loaded", &mesh, &sidecar, &paths).unwrap();
    let initial = run
        .start(&case, "loaded", &sidecar, &paths)
        .unwrap()
        .unwrap();
    let v0 = run.system.fluid_volume(&initial.displacement);
    let v_rest = run
        .system
        .fluid_volume(&vec![0.0; initial.displacement.len()]);
    run.initial = Some(initial);
    run.quiet = true;
    let summary = run.run(false).unwrap();
    let volumes: Vec<f64> = summary.steps.iter().map(|r| r.lumen_volume).collect();
    let (lo, hi) = volumes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let end = volumes[volumes.len() - 1];
    let drift = (end - v0).abs() / (hi - lo);

    // The artery's compliance from the run: its mean volume over the period against the mean
    // pressure (R_p + R_d) Q₀ that the outlet's resistances set.
    let v_mean = volumes.iter().sum::<f64>() / volumes.len() as f64;
    let c_a = (v_mean - v_rest) / ((r_p + r_d) * q0);
    let rcr = Rcr {
        proximal: r_p,
        capacitance: c,
        distal: r_d,
    };
    let rest = rest_drift(rcr, c_a, q0, period, t0);
    println!(
        "loaded start: lumen volume {v0:.6e} m³ ({:.3}% above rest), after a period {end:.6e}: {:.3}% of its swing {:.3e}; C_a {c_a:.3e} m³/Pa from the run's mean; the 0D model from rest {:.1}%",
        100.0 * (v0 / v_rest - 1.0),
        100.0 * drift,
        hi - lo,
        100.0 * rest
    );
    assert!(
        rest > 0.1,
        "a start at rest would drift only {:.2}%: the test cannot tell",
        100.0 * rest
    );
    // Measured: 0.048% (278% from rest in the 0D model; 2.3% with the load on the undeformed
    // lumen and the volume linear in it).
    assert!(
        drift < 0.002,
        "the loaded start's volume drifts {:.3}% of its swing",
        100.0 * drift
    );
}

/// The 0D model's root-pressure change over the first period from `t0` with the wall at rest
/// (root pressure 0) and the capacitor at its periodic value without the artery, relative to the
/// periodic swing: C_a dp/dt = Q − (p − P_c)/R_p, C dP_c/dt = (p − P_c)/R_p − P_c/R_d (RK4),
/// Q = Q₀(1 − ½ cos ωt). The lumen volume is V₀ + C_a p, so the ratio is the volume's.
fn rest_drift(o: Rcr, c_a: f64, q0: f64, period: f64, t0: f64) -> f64 {
    let omega = 2.0 * PI / period;
    let q = |t: f64| q0 * (1.0 - 0.5 * (omega * t).cos());
    let rate = |t: f64, x: [f64; 2]| {
        let out = (x[0] - x[1]) / o.proximal;
        [(q(t) - out) / c_a, (out - x[1] / o.distal) / o.capacitance]
    };
    let flow = [
        nalgebra::Complex::new(q0, 0.0),
        nalgebra::Complex::new(-0.5 * q0, 0.0),
    ];
    let (_, p_c0) = analytic::windkessel::compliant_root(&[o], 0.0, &flow, period, t0);
    let n = 20_000;
    let h = period / n as f64;
    let mut x = [0.0, p_c0[0]];
    let cycle = |x: &mut [f64; 2]| {
        let (start, mut lo, mut hi) = (x[0], f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            let t = t0 + i as f64 * h;
            let add = |x: [f64; 2], k: [f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
            let k1 = rate(t, *x);
            let k2 = rate(t + h / 2.0, add(*x, k1, h / 2.0));
            let k3 = rate(t + h / 2.0, add(*x, k2, h / 2.0));
            let k4 = rate(t + h, add(*x, k3, h));
            *x = [0, 1].map(|c| x[c] + h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]));
            lo = lo.min(x[0]);
            hi = hi.max(x[0]);
        }
        (x[0] - start, hi - lo)
    };
    let (first, _) = cycle(&mut x);
    let mut swing = 0.0;
    for _ in 0..60 {
        swing = cycle(&mut x).1;
    }
    (first / swing).abs()
}
