//! The flexible wall's split preconditioner (eq. 28) against the direct LU on a short flexible
//! tube whose openings are all held (a profiled pressure inlet, a prescribed outflow): the
//! fluid's block is then singular with the lumen held, and only the volume mode joins the fluid
//! to the wall. The same steps solved both ways must give the same fields, FGMRES on the
//! split must converge in few iterations per solve, and Newton with exact solves at its own
//! rate (the held modes' responses follow each iteration's matrix).

mod common;

use common::{build_tube, coarse_paths};
use solver::{Run, Summary};

fn tube(linear: &str) -> String {
    format!(
        "[geometry.tube]\ndiameter = 0.02\nlength = 0.03\nwall_thickness = 0.002\n\
         [mesh]\nsize = 0.25\n\
         [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
         [simulation.start]\n\
         wall = {{ youngs_modulus = 1e5, poisson_ratio = 0.49, density = 1000.0 }}\n\
         time = {{ dt = 1e-4, end = 4e-4, rho_inf = 0.5 }}\n\
         solver = {{ linear = \"{linear}\", nonlinear_tolerance = 1e-9 }}\n\
         output = {{ every = 100000, checkpoint_every = 0 }}\n\
         boundary.inlet = {{ pressure = 1333.2, profile = \"parabolic\", resistance = 1e7 }}\n\
         boundary.outlet = {{ velocity = {{ profile = \"parabolic\", flow = 1e-6 }} }}\n"
    )
}

fn solve(linear: &str) -> Summary {
    let (case, dir, mesh, sidecar) = build_tube(&format!("fsi_split_{linear}"), &tube(linear));
    let paths = coarse_paths(&dir, "start");
    let mut run = Run::new(&case, "start", &mesh, &sidecar, &paths).unwrap();
    run.quiet = true;
    run.run(false).unwrap()
}

#[test]
fn split_preconditioner_gives_the_direct_solution_in_few_iterations() {
    let (split, direct) = (solve("split"), solve("direct"));
    let (a, b) = (&split.state, &direct.state);
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let difference = |x: &[f64], y: &[f64]| {
        let d: Vec<f64> = x.iter().zip(y).map(|(x, y)| x - y).collect();
        largest(&d) / largest(y)
    };
    let nv = split.state.displacement.len();
    let velocity = difference(&a.solution[..nv], &b.solution[..nv]);
    let pressure = difference(&a.solution[nv..], &b.solution[nv..]);
    let displacement = difference(&a.displacement, &b.displacement);
    let direct_newton: usize = direct.steps.iter().map(|s| s.nonlinear_iterations).sum();
    let (linear, nonlinear): (usize, usize) = split.steps.iter().fold((0, 0), |(l, n), s| {
        (l + s.linear_iterations, n + s.nonlinear_iterations)
    });
    // Each step's first iteration also finds the held modes' two responses, and each later
    // one brings them to its matrix (two more solves).
    let solves = 3 * nonlinear;
    let per_solve = linear as f64 / solves as f64;
    println!(
        "{} unknowns: velocity {velocity:.2e}, pressure {pressure:.2e}, displacement \
         {displacement:.2e} of their largest; split: {nonlinear} Newton iterations, {linear} \
         FGMRES iterations ({per_solve:.1} a solve); direct: {direct_newton} Newton iterations",
        split.n_dofs,
    );
    for (name, d) in [
        ("velocity", velocity),
        ("pressure", pressure),
        ("displacement", displacement),
    ] {
        assert!(
            d < 1e-6,
            "{name} differs from the direct solution's by {d:.2e}"
        );
    }
    // 8.2 a solve measured (SIMPLE's Schur approximation); 16.1 with Cahouet–Chabard's, 20.1
    // without the volume mode's correction.
    assert!(
        per_solve < 10.0,
        "FGMRES took {per_solve:.1} iterations a solve on the split (eq. 28)"
    );
    // Exact solves, so Newton's rate is its own once the held modes' responses follow each
    // iteration's matrix: 8 iterations for the 4 steps; 11 with the first matrix's responses.
    assert!(
        direct_newton <= 9,
        "Newton took {direct_newton} iterations for {} steps with exact linear solves",
        direct.steps.len()
    );
}
