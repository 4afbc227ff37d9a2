//! Steady flow in the rigid coarse tube driven by pressures alone: Δp at the inlet, 0 at the
//! outlet, both openings keeping a parabolic profile whose flow is an unknown (the pressure
//! imposed as the profile's mean). Poiseuille's law fixes the flow, Q = πR⁴Δp/(8μL), and the
//! P2/P1 pair holds the parabola and the linear pressure exactly, so the computed flow must be
//! within 1% of it (the curved wall's interpolation is the only error), the same at both
//! openings (mass), and the velocity within 1% of 2U(1 − r²/R²) at points off the wall
//! (r ≤ 0.6 R, in straight elements, where the sampling is exact).

mod common;

use common::{build_tube, evaluate_at};
use fem::dofmap::DofMap;
use pipeline::mesh::Region;
use solver::run::{run_simulation, RunPaths};

const CASE: &str = "[geometry.tube]\ndiameter = 0.02\nlength = 0.04\nwall_thickness = 0.002\n\
     [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
     [simulation.driven]\nsolver = { nonlinear_tolerance = 1e-10 }\n\
     boundary.inlet = { pressure = 0.1, profile = \"parabolic\" }\n\
     boundary.outlet = { pressure = 0.0, profile = \"parabolic\" }\n";

#[test]
fn a_pressure_drop_drives_poiseuille_flow_through_profiled_openings() {
    let (case, dir, mesh, _) = build_tube("pressure_driven", CASE);
    let paths = RunPaths {
        case_file_dir: dir.clone(),
        geometry_dir: dir.clone(),
        mesh_dir: dir.join("coarse"),
        out_dir: dir.join("coarse").join("driven"),
    };
    let _ = std::fs::remove_dir_all(&paths.out_dir);
    let run = run_simulation(&case, "driven", &paths, false, true).unwrap();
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
    assert!(
        q_err < 0.01,
        "flow off Poiseuille's by {:.3}%",
        100.0 * q_err
    );
    assert!(mass < 1e-8, "net outflow {mass:e} of the inflow");
    assert!(
        worst < 0.01,
        "velocity off by {:.3}% of the peak",
        100.0 * worst
    );
}
