//! Newton's matrix on a moving mesh (eq. 27) against central differences of the residual, on
//! a short flexible tube a few steps into a pressure-driven start: upwinding on, the αf history
//! nonzero, the mesh moving with the wall.

mod common;

use common::{build_tube, coarse_paths};
use solver::{Run, State};

#[test]
fn newton_matrix_is_the_derivative_of_the_moving_mesh_residual() {
    let text = "[geometry.tube]\ndiameter = 0.02\nlength = 0.03\nwall_thickness = 0.002\n\
         [mesh]\nsize = 0.35\n\
         [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
         [simulation.start]\n\
         wall = { youngs_modulus = 1e5, poisson_ratio = 0.3, density = 1000.0 }\n\
         time = { dt = 1e-3, end = 3e-3, rho_inf = 0.5 }\n\
         output = { every = 100000, checkpoint_every = 0 }\n\
         boundary.inlet = { pressure = 1333.2 }\n";
    let (case, dir, mesh, sidecar) = build_tube("newton_fsi", text);
    let paths = coarse_paths(&dir, "start");
    let mut run = Run::new(&case, "start", &mesh, &sidecar, &paths).unwrap();
    run.quiet = true;
    let summary = run.run(false).unwrap();
    // The steps' residual histories, for the record (the inexact solves of eq. 25 set the
    // rate once Newton's own is faster: each linear solve stops at η = 0.1 ρ_k or looser).
    let history = pipeline::table::read_parquet(&paths.out_dir.join("iterations.parquet")).unwrap();
    println!("{history}");
    let old: State = summary.state;
    let n = old.solution.len();
    let nv = run.system.dofs.n_velocity();
    let speed = old.solution[..nv]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let wall_speed = (0..nv)
        .filter(|&d| run.system.wall_node[d / 3])
        .fold(0.0f64, |m, d| m.max(old.solution[d].abs()));
    // An iterate off the solution and a direction that moves the wall and the fluid.
    let wobble = |k: usize, a: f64| a * (((k * 7919) % 1000) as f64 / 500.0 - 1.0);
    let x: Vec<f64> = (0..n)
        .map(|k| old.solution[k] + wobble(k, if k < nv { 0.05 * speed } else { 50.0 }))
        .collect();
    let direction: Vec<f64> = (0..n)
        .map(|k| wobble(k + 13, if k < nv { 1.0 } else { 1e3 }))
        .collect();
    let at = run.linearisation(&old, &x, &direction).unwrap();
    let (product, x) = (at.product, at.iterate);
    // The step's change of the wall's displacement is ~Δt β/γ v: ε moves it by ~1e-7 of the
    // radius per unit of the direction.
    let eps = 1e-7 * speed.max(wall_speed) / speed;
    let shifted = |run: &mut Run, s: f64| {
        let xs: Vec<f64> = x.iter().zip(&direction).map(|(x, d)| x + s * d).collect();
        run.linearisation(&old, &xs, &direction).unwrap().residual
    };
    let (rp, rm) = (shifted(&mut run, eps), shifted(&mut run, -eps));
    let fd: Vec<f64> = rp
        .iter()
        .zip(&rm)
        .map(|(p, m)| -(p - m) / (2.0 * eps))
        .collect();
    let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let diff: Vec<f64> = fd.iter().zip(&product).map(|(a, b)| a - b).collect();
    let error = norm(&diff) / norm(&fd);
    println!(
        "{n} unknowns, max |v| {speed:.3e} m/s (wall {wall_speed:.3e}): ‖J δ − FD‖/‖FD‖ = {error:.2e}"
    );
    assert!(
        error < 1e-5,
        "Newton's product is off the residual's derivative by {error:.2e}"
    );
}
