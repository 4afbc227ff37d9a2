//! A short transient run in the rigid tube with a pulsatile parabolic inflow and a
//! traction-free outlet, through the `solve` stage's library entry point:
//! - mass is conserved: the net flow out through the openings is below 1e-8 of the inflow at
//!   every step (the outlet's flow is computed, not imposed);
//! - the outputs open: a PVD listing every output VTU, VTU fields with velocity and pressure at
//!   every P2 node, and a Parquet log with a row per step;
//! - a run restarted from a checkpoint reproduces the uninterrupted run bit for bit;
//! - a step that cannot converge stops the run with the step named and the last good state
//!   written.

mod common;

use common::{build_tube, coarse_paths};
use pipeline::case::Case;
use solver::{read_checkpoint, read_step_table, run_simulation};

const STEPS: usize = 6;

fn case_text(end_steps: usize, solver: &str) -> String {
    let dt = 2e-3;
    format!(
        "[geometry.tube]\ndiameter = 0.02\nlength = 0.04\nwall_thickness = 0.002\n\
         [fluid]\ndensity = 1000.0\nviscosity = 4e-3\n\
         [simulation.pulse]\ntime = {{ dt = {dt}, end = {} }}\n\
         output = {{ every = 2, checkpoint_every = 3 }}\nsolver = {solver}\n\
         boundary.inlet = {{ velocity = {{ profile = \"parabolic\", flow = {{ waveform = \"pulse.txt\", scale = 3e-5 }} }} }}\n\
         boundary.outlet = {{ pressure = 0.0 }}\n",
        end_steps as f64 * dt
    )
}

#[test]
fn transient_run_conserves_mass_writes_its_outputs_and_restarts_exactly() {
    let iterative = "{ linear = \"iterative\", nonlinear_tolerance = 1e-8 }";
    let (case, dir, _, _) = build_tube("transient", &case_text(STEPS, iterative));
    // A flow rising from 0.2 to 1 of its scale over the steps.
    std::fs::write(dir.join("pulse.txt"), "0 0.2\n0.01 1.0\n0.02 0.2\n").unwrap();
    for sub in ["full", "part"] {
        let _ = std::fs::remove_dir_all(dir.join("coarse").join(sub));
    }

    let full = run_simulation(
        &case,
        "pulse",
        &coarse_paths(&dir, "full"),
        false,
        true,
        &mut |_| Ok(true),
    )
    .unwrap();
    assert_eq!(full.steps.len(), STEPS);
    let mut worst: f64 = 0.0;
    for r in &full.steps {
        assert!(r.inflow > 0.0);
        worst = worst.max(r.net_outflow.abs() / r.inflow);
    }
    println!(
        "{} unknowns; worst |net outflow| / inflow over {STEPS} steps: {worst:.2e}; nonlinear iterations {:?}",
        full.n_dofs,
        full.steps.iter().map(|r| r.nonlinear_iterations).collect::<Vec<_>>()
    );
    assert!(worst < 1e-8, "net outflow {worst:e} of the inflow");

    // Outputs: the log has a row per step, the PVD lists steps 0, 2, 4, 6.
    let out = dir.join("coarse").join("full");
    let log = read_step_table(&out.join("log.parquet")).unwrap();
    assert_eq!(log.len(), STEPS);
    assert_eq!(log, full.steps);
    let pvd = std::fs::read_to_string(out.join("flow.pvd")).unwrap();
    for s in [0, 2, 4, 6] {
        let file = format!("fields/step_{s:06}.vtu");
        assert!(pvd.contains(&file), "{pvd}");
        let grid = pipeline::vtu::Grid::read(&out.join(&file)).unwrap();
        let v = grid.point_field("velocity").unwrap();
        assert_eq!((v.components, v.values.len()), (3, 3 * grid.points.len()));
        assert_eq!(
            grid.point_field("pressure").unwrap().values.len(),
            grid.points.len()
        );
    }
    assert_eq!(pvd.matches("<DataSet").count(), 4);

    // Interrupted after 3 steps (its checkpoint), then resumed to the end.
    // (The same mesh: gmsh's smoothing is not bit-reproducible, so it is not rebuilt.)
    let short = Case::parse(
        &case_text(3, iterative),
        &dir.join("short.toml"),
        "transient",
    )
    .unwrap();
    run_simulation(
        &short,
        "pulse",
        &coarse_paths(&dir, "part"),
        false,
        true,
        &mut |_| Ok(true),
    )
    .unwrap();
    let resumed = run_simulation(
        &case,
        "pulse",
        &coarse_paths(&dir, "part"),
        true,
        true,
        &mut |_| Ok(true),
    )
    .unwrap();
    assert_eq!(resumed.state.step, STEPS);
    let same = resumed
        .state
        .solution
        .iter()
        .zip(&full.state.solution)
        .all(|(a, b)| a.to_bits() == b.to_bits())
        && resumed
            .state
            .acceleration
            .iter()
            .zip(&full.state.acceleration)
            .all(|(a, b)| a.to_bits() == b.to_bits());
    assert!(same, "the restarted run differs from the uninterrupted one");
    let log = read_step_table(&dir.join("coarse/part/log.parquet")).unwrap();
    assert_eq!(
        log.iter().map(|r| r.step).collect::<Vec<_>>(),
        (1..=STEPS).collect::<Vec<_>>()
    );
    // The checkpoint holds the state exactly.
    let ck = read_checkpoint(
        &dir.join("coarse/full/checkpoints/checkpoint_000006.bin"),
        full.n_dofs,
        full.state.acceleration.len(),
        false,
    )
    .unwrap();
    assert_eq!(ck, full.state);
}

#[test]
fn a_step_that_cannot_converge_stops_the_run_and_keeps_the_last_good_state() {
    // One nonlinear iteration allowed at a tolerance a Picard step cannot meet in one.
    let strict = "{ linear = \"direct\", nonlinear_tolerance = 1e-14, max_nonlinear = 1 }";
    let (case, dir, _, _) = build_tube("diverging", &case_text(STEPS, strict));
    std::fs::write(dir.join("pulse.txt"), "0 0.2\n0.01 1.0\n0.02 0.2\n").unwrap();
    let out = dir.join("coarse").join("pulse");
    let _ = std::fs::remove_dir_all(&out);
    let e = match run_simulation(
        &case,
        "pulse",
        &coarse_paths(&dir, "pulse"),
        false,
        true,
        &mut |_| Ok(true),
    ) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("a run that cannot converge finished"),
    };
    println!("{e}");
    assert!(
        e.starts_with("step 1 (t = 0.002 s) diverged: no convergence"),
        "{e}"
    );
    assert!(e.contains("residuals"), "{e}");
    assert!(!e.contains('\n'));
    assert!(out.join("fields/last_good_step_000000.vtu").exists());
    assert!(out.join("checkpoints/checkpoint_000000.bin").exists());
    let history = pipeline::table::read_parquet(&out.join("iterations.parquet")).unwrap();
    assert_eq!(history.height(), 2, "the failed step's residual history");
}

/// `linear = "frozen-lu"` on a rigid wall (FGMRES on the kept factors of an earlier matrix)
/// gives the block preconditioner's flow: the outlet's computed flow agrees to 1e-7 of the
/// inflow at every step (both solve to 1e-8), and mass is conserved to 1e-8 of the inflow.
#[test]
fn frozen_factors_give_the_block_preconditioners_flow() {
    let text = |linear: &str| {
        case_text(
            STEPS,
            &format!("{{ linear = \"{linear}\", nonlinear_tolerance = 1e-8 }}"),
        )
    };
    let mut runs = Vec::new();
    for linear in ["iterative", "frozen-lu"] {
        let (case, dir, _, _) = build_tube(&format!("transient-{linear}"), &text(linear));
        std::fs::write(dir.join("pulse.txt"), "0 0.2\n0.01 1.0\n0.02 0.2\n").unwrap();
        let _ = std::fs::remove_dir_all(dir.join("coarse").join(linear));
        let run = run_simulation(
            &case,
            "pulse",
            &coarse_paths(&dir, linear),
            false,
            true,
            &mut |_| Ok(true),
        )
        .unwrap();
        assert_eq!(run.steps.len(), STEPS);
        for r in &run.steps {
            assert!(
                r.net_outflow.abs() < 1e-8 * r.inflow,
                "{linear}: net outflow {:e} of the inflow at step {}",
                r.net_outflow / r.inflow,
                r.step
            );
        }
        runs.push(run.steps);
    }
    for (a, b) in runs[0].iter().zip(&runs[1]) {
        let d = (a.net_outflow - b.net_outflow)
            .abs()
            .max((a.inflow - b.inflow).abs());
        assert!(d < 1e-7 * a.inflow, "step {}: {a:?} against {b:?}", a.step);
    }
    println!(
        "linear iterations per step: block {:?}, frozen LU {:?}",
        runs[0]
            .iter()
            .map(|r| r.linear_iterations)
            .collect::<Vec<_>>(),
        runs[1]
            .iter()
            .map(|r| r.linear_iterations)
            .collect::<Vec<_>>()
    );
}

/// `time.periodic`: past `end` the run takes a period at a time, asking its check at each
/// cycle's end, and stops on the first yes or when its cycles run out; a restart past `end`
/// resumes the cycle it stopped in, bit for bit.
#[test]
fn a_periodic_run_goes_on_a_cycle_at_a_time_until_its_check_says_periodic() {
    // The waveform's period is 8 ms: 4 steps. Two cycles at least, four at most.
    let text = case_text(8, "{ linear = \"direct\" }").replace(
        "end = 0.016 }",
        "end = 0.016, periodic = { tolerance = 0.01, max_cycles = 4 } }",
    );
    assert!(text.contains("periodic"), "{text}");
    let (case, dir, _, _) = build_tube("periodic", &text);
    std::fs::write(dir.join("pulse.txt"), "0 0.2\n0.004 1.0\n0.008 0.2\n").unwrap();
    for sub in ["yes", "never"] {
        let _ = std::fs::remove_dir_all(dir.join("coarse").join(sub));
    }
    let mut asked = Vec::new();
    let mut second_yes = |s: &solver::State| {
        asked.push(s.step);
        Ok(asked.len() == 2)
    };
    let yes = run_simulation(
        &case,
        "pulse",
        &coarse_paths(&dir, "yes"),
        false,
        true,
        &mut second_yes,
    )
    .unwrap();
    assert_eq!(asked, [8, 12]);
    assert_eq!(yes.state.step, 12);

    let mut asked = Vec::new();
    let mut never = |s: &solver::State| {
        asked.push(s.step);
        Ok(false)
    };
    let capped = run_simulation(
        &case,
        "pulse",
        &coarse_paths(&dir, "never"),
        false,
        true,
        &mut never,
    )
    .unwrap();
    assert_eq!(asked, [8, 12, 16]);
    assert_eq!(capped.state.step, 16);
    let log = read_step_table(&dir.join("coarse/never/log.parquet")).unwrap();
    assert_eq!(log.len(), 16);

    // Resumed from its last checkpoint (step 15, past `end`): it finishes cycle 4 and asks.
    let mut asked = Vec::new();
    let mut never = |s: &solver::State| {
        asked.push(s.step);
        Ok(false)
    };
    let resumed = run_simulation(
        &case,
        "pulse",
        &coarse_paths(&dir, "never"),
        true,
        true,
        &mut never,
    )
    .unwrap();
    assert_eq!(asked, [16]);
    assert_eq!(resumed.state, capped.state);
    let log = read_step_table(&dir.join("coarse/never/log.parquet")).unwrap();
    assert_eq!(log.len(), 16);

    // An error from the check stops the run with it.
    let e = run_simulation(
        &case,
        "pulse",
        &coarse_paths(&dir, "yes"),
        false,
        true,
        &mut |_| Err("fields unreadable".into()),
    );
    assert!(matches!(&e, Err(e) if e.to_string().contains("fields unreadable")));
}
