//! The flexible wall's split preconditioner (eq. 28) against the direct LU on a short flexible
//! tube whose openings are all held (a profiled pressure inlet, a prescribed outflow): the
//! fluid's block is then singular with the lumen held, and only the volume mode joins the fluid
//! to the wall. The same steps solved both ways must give the same fields, and FGMRES on the
//! split must converge in few iterations per solve.

mod common;

use common::{build_tube, coarse_paths};
use solver::run::{Run, Summary};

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
    let (linear, nonlinear): (usize, usize) = split.steps.iter().fold((0, 0), |(l, n), s| {
        (l + s.linear_iterations, n + s.nonlinear_iterations)
    });
    // Each step's first solve also finds the held modes' two responses.
    let solves = nonlinear + 2 * split.steps.len();
    let per_solve = linear as f64 / solves as f64;
    println!(
        "{} unknowns: velocity {velocity:.2e}, pressure {pressure:.2e}, displacement \
         {displacement:.2e} of their largest; split: {nonlinear} Newton iterations, {linear} \
         FGMRES iterations ({per_solve:.1} a solve); direct: {} Newton iterations",
        split.n_dofs,
        direct
            .steps
            .iter()
            .map(|s| s.nonlinear_iterations)
            .sum::<usize>()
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
    // 16.1 a solve measured; 20.1 without the volume mode's correction.
    assert!(
        per_solve < 18.0,
        "FGMRES took {per_solve:.1} iterations a solve on the split (eq. 28)"
    );
}
