//! Steady flow in the rigid coarse tube driven by pressures alone: Δp at the inlet, 0 at the
//! outlet, both openings keeping a parabolic profile whose flow is an unknown (the pressure
//! imposed as the profile's mean). Poiseuille's law fixes the flow, Q = πR⁴Δp/(8μL), and the
//! P2/P1 pair holds the parabola and the linear pressure exactly, so the computed flow must be
//! within 0.02% of it (the curved wall's interpolation is the only error), the same at both
//! openings (mass, to 1e-13), and the velocity within 0.05% of the peak of 2U(1 − r²/R²) at
//! points off the wall (r ≤ 0.6 R, in straight elements, where the sampling is exact).

mod common;

use common::{build_tube, coarse_paths, evaluate_at};
use fem::dofmap::DofMap;
use pipeline::mesh::Region;
use solver::run_simulation;

const CASE: &str = "[geometry.tube]\ndiameter = 0.02\nlength = 0.04\nwall_thickness = 0.002\n\
     [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
     [simulation.driven]\nsolver = { nonlinear_tolerance = 1e-10 }\n\
     boundary.inlet = { pressure = 0.1, profile = \"parabolic\" }\n\
     boundary.outlet = { pressure = 0.0, profile = \"parabolic\" }\n";

#[test]
fn a_pressure_drop_drives_poiseuille_flow_through_profiled_openings() {
    let (case, dir, mesh, _) = build_tube("pressure_driven", CASE);
    let paths = coarse_paths(&dir, "driven");
    let _ = std::fs::remove_dir_all(&paths.out_dir);
    let run = run_simulation(&case, "driven", &paths, false, true, &mut |_| Ok(true)).unwrap();
    let (radius, length, dp, mu) = (0.01_f64, 0.04, 0.1, 4e-3);
    let q_exact = std::f64::consts::PI * radius.powi(4) * dp / (8.0 * mu * length);
    let last = run.steps.last().unwrap();
    let q_err = (last.inflow - q_exact).abs() / q_exact;
    let mass = last.net_outflow.abs() / last.inflow;

    let dofs = DofMap::new(
        mesh.points.len(),
        &mesh.tets,
        &mesh.regions,
        &[Region::Fluid],
    );
    let u_mean = q_exact / (std::f64::consts::PI * radius * radius);
    let mut worst: f64 = 0.0;
    for x in [0.01, 0.02, 0.03] {
        for r in [0.0, 0.3, 0.6] {
            for angle in [0.3_f64, 2.4, 4.4] {
                let p = [x, r * radius * angle.cos(), r * radius * angle.sin()];
                let v = evaluate_at(&mesh, &dofs, &run.state.solution, p);
                let exact = 2.0 * u_mean * (1.0 - r * r);
                worst = worst.max((v.x - exact).abs().max(v.y.hypot(v.z)) / (2.0 * u_mean));
            }
        }
    }
    println!(
        "flow {:.6e} m³/s against Poiseuille's {q_exact:.6e} ({:.3}%); net outflow {mass:.1e} of it; worst interior velocity error {:.3}% of the peak; {} nonlinear iterations",
        last.inflow,
        100.0 * q_err,
        100.0 * worst,
        last.nonlinear_iterations
    );
    // Measured: flow 0.005%, net outflow 8.6e-16, velocity 0.010% of the peak.
    assert!(
        q_err < 2e-4,
        "flow off Poiseuille's by {:.3}%",
        100.0 * q_err
    );
    assert!(mass < 1e-13, "net outflow {mass:e} of the inflow");
    assert!(
        worst < 5e-4,
        "velocity off by {:.3}% of the peak",
        100.0 * worst
    );
}

/// A resistance R in series with the inlet's pressure: the tube's Poiseuille resistance
/// R_P = 8μL/(πR⁴) and R share the drop, so Q = Δp/(R_P + R). With R = R_P the flow halves.
#[test]
fn a_series_resistance_shares_the_pressure_drop() {
    let (radius, length, dp, mu) = (0.01_f64, 0.04, 0.1, 4e-3);
    let r_p = 8.0 * mu * length / (std::f64::consts::PI * radius.powi(4));
    let text = CASE.replace(
        "boundary.inlet = { pressure = 0.1, profile = \"parabolic\" }",
        &format!(
            "boundary.inlet = {{ pressure = 0.1, profile = \"parabolic\", resistance = {r_p:e} }}"
        ),
    );
    let (case, dir, _, _) = build_tube("pressure_resistance", &text);
    let paths = coarse_paths(&dir, "driven");
    let _ = std::fs::remove_dir_all(&paths.out_dir);
    let run = run_simulation(&case, "driven", &paths, false, true, &mut |_| Ok(true)).unwrap();
    let last = run.steps.last().unwrap();
    let q_exact = dp / (r_p + r_p);
    let q_err = (last.inflow - q_exact).abs() / q_exact;
    println!(
        "flow {:.6e} m³/s against Δp/(R_P + R) = {q_exact:.6e} ({:.3}%)",
        last.inflow,
        100.0 * q_err
    );
    // Measured 0.002%.
    assert!(q_err < 1e-4, "flow off by {:.3}%", 100.0 * q_err);
}

/// Time stepping under constant pressures from `start = "steady"` starts on the steady flow:
/// the first step's flow is the steady solve's to the solver tolerance (from rest it would
/// be far below it, the flow taking viscous times to develop).
#[test]
fn a_steady_start_starts_on_the_steady_flow() {
    let text = format!(
        "{CASE}[simulation.started]\nstart = \"steady\"\ntime = {{ dt = 0.05, end = 0.1 }}\n\
         solver = {{ nonlinear_tolerance = 1e-10 }}\noutput = {{ every = 1, checkpoint_every = 1 }}\n\
         boundary.inlet = {{ pressure = 0.1, profile = \"parabolic\" }}\n\
         boundary.outlet = {{ pressure = 0.0, profile = \"parabolic\" }}\n"
    );
    let (case, dir, _, _) = build_tube("pressure_started", &text);
    let steady = run_simulation(
        &case,
        "driven",
        &coarse_paths(&dir, "driven"),
        false,
        true,
        &mut |_| Ok(true),
    )
    .unwrap();
    let started = run_simulation(
        &case,
        "started",
        &coarse_paths(&dir, "started"),
        false,
        true,
        &mut |_| Ok(true),
    )
    .unwrap();
    let q = steady.steps.last().unwrap().inflow;
    for step in &started.steps {
        let err = (step.inflow - q).abs() / q;
        println!(
            "step {}: flow {:.6e} against the steady {q:.6e} ({err:.1e})",
            step.step, step.inflow
        );
        // Measured 1.7e-16.
        assert!(
            err < 1e-13,
            "step {}: flow off the steady one by {err:e}",
            step.step
        );
    }
}

/// `start = { from, time }` carries a run's checkpointed state into another: a second run that
/// starts from the first's step 1 reproduces its step 2 bit for bit.
#[test]
fn a_start_from_another_run_continues_it() {
    let transient = |name: &str, start: &str| {
        format!(
            "[simulation.{name}]\n{start}time = {{ dt = 0.02, end = 0.04 }}\n\
             output = {{ every = 1, checkpoint_every = 1 }}\n\
             boundary.inlet = {{ pressure = 0.1, profile = \"parabolic\" }}\n\
             boundary.outlet = {{ pressure = 0.0, profile = \"parabolic\" }}\n"
        )
    };
    let text = format!(
        "{}{}{}",
        CASE,
        transient("first", ""),
        transient("second", "start = { from = \"first\", time = 0.02 }\n")
    );
    let (case, dir, _, _) = build_tube("pressure_from", &text);
    for sim in ["first", "second"] {
        let _ = std::fs::remove_dir_all(coarse_paths(&dir, sim).out_dir);
    }
    let first = run_simulation(
        &case,
        "first",
        &coarse_paths(&dir, "first"),
        false,
        true,
        &mut |_| Ok(true),
    )
    .unwrap();
    let second = run_simulation(
        &case,
        "second",
        &coarse_paths(&dir, "second"),
        false,
        true,
        &mut |_| Ok(true),
    )
    .unwrap();
    assert_eq!(second.steps.len(), 1, "the second run takes step 2 only");
    assert_eq!(second.state.step, 2);
    assert!(
        first.state.solution == second.state.solution,
        "step 2 differs"
    );
    assert!(first.state.acceleration == second.state.acceleration);
}
