//! The solve on two MPI ranks (`--features mpi`, `just test-mpi`) against the serial solve on
//! the same mesh: the coarse steady carotid (MUMPS against UMFPACK, Newton to 1e-8) and the
//! first ten steps of the flexible tube's pressure wave (FGMRES on frozen factors, Newton on
//! the moving mesh). The serial reference runs in this process, which never starts MPI, so it
//! takes the serial strategies; the distributed run is `mpirun -n 2 solve`, as a user runs it.
//! A restart of a two-rank run's checkpoint on one rank must carry on as the serial run, and
//! held flows (an outlet's pressure with a held profile, and the pressure level: held modes
//! whose rows the ranks share) must give the serial solution too.

mod common;

use common::*;
use pipeline::case::Case;
use pipeline::vtu::Grid;
use solver::run::{run_simulation, RunPaths};
use std::path::{Path, PathBuf};

/// `mpirun -n RANKS solve CASE SIMULATION --out OUT` (one thread per rank: two ranks on two
/// cores), and its output.
fn solve_on(ranks: usize, case: &Path, simulation: &str, out: &Path, extra: &[&str]) -> Stage {
    let n = ranks.to_string();
    let (c, o) = (case.to_str().unwrap(), out.to_str().unwrap());
    let mut args = vec![
        "--oversubscribe",
        "-n",
        &n,
        env!("CARGO_BIN_EXE_solve"),
        c,
        simulation,
        "--out",
        o,
    ];
    args.extend_from_slice(extra);
    let env = [
        ("RAYON_NUM_THREADS", "1"),
        ("OMPI_ALLOW_RUN_AS_ROOT", "1"),
        ("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1"),
    ];
    let stage = run_with_env("mpirun", &args, &env);
    assert_eq!(
        stage.status, 0,
        "mpirun -n {ranks} solve: {}{}",
        stage.stdout, stage.stderr
    );
    stage
}

/// The serial solve of `simulation` in this process (no MPI: the serial strategies).
fn solve_serial(case_file: &Path, simulation: &str, out: &Path) {
    let case = Case::load(case_file).unwrap();
    let paths = RunPaths {
        case_file_dir: case_file.parent().unwrap().to_path_buf(),
        geometry_dir: out.to_path_buf(),
        mesh_dir: out.join("coarse"),
        out_dir: out.join("coarse").join(simulation),
    };
    run_simulation(&case, simulation, &paths, false, true, &mut |_| Ok(true)).unwrap();
}

/// The largest difference of each point field of two VTU files, relative to the first's
/// largest magnitude.
fn field_differences(a: &Path, b: &Path) -> Vec<(String, f64, f64)> {
    let (a, b) = (Grid::read(a).unwrap(), Grid::read(b).unwrap());
    assert_eq!(a.points.len(), b.points.len(), "the same mesh");
    assert_eq!(a.connectivity, b.connectivity, "the same mesh");
    // A moving wall's fields are written where the mesh has moved to.
    let moved = a.points.iter().zip(&b.points).fold(0.0f64, |m, (p, q)| {
        (0..3).fold(m, |m, c| m.max((p[c] - q[c]).abs()))
    });
    let size = a
        .points
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| m.max(x.abs()));
    let points = ("points".to_string(), moved, moved / size);
    let fields = a.point_data.iter().filter(|f| f.name != "node").map(|f| {
        let g = b.point_field(&f.name).expect("the same fields");
        let scale = f.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = f
            .values
            .iter()
            .zip(&g.values)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        (f.name.clone(), diff, diff / scale.max(f64::MIN_POSITIVE))
    });
    std::iter::once(points).chain(fields).collect()
}

/// Both runs' fields at `file` agree to `bound` (relative), printed.
fn assert_same_fields(what: &str, serial: &Path, distributed: &Path, file: &str, bound: f64) {
    for (name, diff, relative) in field_differences(&serial.join(file), &distributed.join(file)) {
        println!("{what}: {name}: largest difference {diff:.3e} ({relative:.2e} of its peak)");
        assert!(
            relative <= bound,
            "{what}: {name} differs by {relative:.2e} of its peak (bound {bound:e})"
        );
    }
}

/// A copy of the mesh stage's output in a second folder, so that both runs read the same mesh.
fn copy_stages(from: &Path, to: &Path) {
    for entry in walk(from) {
        let target = to.join(entry.strip_prefix(from).unwrap());
        std::fs::create_dir_all(target.parent().unwrap()).unwrap();
        std::fs::copy(&entry, target).unwrap();
    }
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        match p.is_dir() {
            true => files.extend(walk(&p)),
            false => files.push(p),
        }
    }
    files
}

/// The bound on the relative field difference: the runs stop their Newton iterations at a
/// relative residual of 1e-8 or below, so two converged solutions agree far closer than 1e-6
/// of the field's peak; a rank that missed a row or an element would be off at O(1).
const BOUND: f64 = 1e-6;

#[test]
fn the_steady_carotid_on_two_ranks_is_the_serial_solution() {
    let dir = scratch("distributed-carotid");
    let (serial, distributed) = (dir.join("serial"), dir.join("ranks"));
    geometry_and_mesh("carotid.toml", &serial, "coarse");
    copy_stages(&serial, &distributed);
    let case = repo().join("cases").join("carotid.toml");
    solve_serial(&case, "steady", &serial);
    let solved = solve_on(2, &case, "steady", &distributed, &[]);
    assert!(
        solved.stdout.contains("on 2 MPI ranks"),
        "the run says it is distributed: {}",
        solved.stdout
    );
    // The extraction reads the two-rank run's files as the serial run's.
    let o = distributed.to_str().unwrap();
    let extract = run(
        env!("CARGO_BIN_EXE_extract"),
        &[case.to_str().unwrap(), "steady", "--out", o],
    );
    assert_eq!(
        extract.status, 0,
        "extract: {}{}",
        extract.stdout, extract.stderr
    );
    let fields = |d: &Path| d.join("coarse").join("steady").join("fields");
    assert_same_fields(
        "steady carotid",
        &fields(&serial),
        &fields(&distributed),
        "step_000001.vtu",
        BOUND,
    );
}

#[test]
fn ten_steps_of_the_tube_wave_on_two_ranks_are_the_serial_steps() {
    let dir = scratch("distributed-tube");
    let (serial, distributed) = (dir.join("serial"), dir.join("ranks"));
    geometry_and_mesh("tube.toml", &serial, "coarse");
    copy_stages(&serial, &distributed);
    // The wave's first 10 steps (1 ms); a checkpoint at step 5 for the restart below.
    let text = std::fs::read_to_string(repo().join("cases").join("tube.toml")).unwrap();
    let short = text
        .replace("end = 0.012", "end = 0.001")
        .replace("checkpoint_every = 40", "checkpoint_every = 5");
    assert_ne!(
        short, text,
        "the wave's time and output settings as this test expects"
    );
    let (case, half) = (dir.join("tube.toml"), dir.join("half").join("tube.toml"));
    std::fs::write(&case, &short).unwrap();
    std::fs::create_dir_all(half.parent().unwrap()).unwrap();
    std::fs::write(&half, short.replace("end = 0.001", "end = 0.0005")).unwrap();
    solve_serial(&case, "wave", &serial);
    solve_on(2, &case, "wave", &distributed, &[]);
    let fields = |d: &Path| d.join("coarse").join("wave").join("fields");
    assert_same_fields(
        "tube wave, 2 ranks",
        &fields(&serial),
        &fields(&distributed),
        "step_000010.vtu",
        BOUND,
    );

    // Five steps on two ranks, then the last five resumed from its checkpoint on one.
    let resumed = dir.join("resumed");
    copy_stages(&serial, &resumed);
    std::fs::remove_dir_all(resumed.join("coarse").join("wave")).unwrap();
    solve_on(2, &half, "wave", &resumed, &[]);
    solve_on(1, &case, "wave", &resumed, &["--restart"]);
    assert_same_fields(
        "tube wave, 5 steps on 2 ranks + 5 on 1",
        &fields(&serial),
        &fields(&resumed),
        "step_000010.vtu",
        BOUND,
    );
}

#[test]
fn a_held_outlet_profile_on_two_ranks_is_the_serial_one() {
    let dir = scratch("distributed-held");
    let (serial, distributed) = (dir.join("serial"), dir.join("ranks"));
    geometry_and_mesh("tube-flow.toml", &serial, "coarse");
    copy_stages(&serial, &distributed);
    // Poiseuille flow into an outlet at a pressure that keeps a parabolic profile: two held
    // modes (the outlet's profile, whose amplitude carries the whole outflow, and the
    // pressure level), their equations on rows both ranks own.
    let text = std::fs::read_to_string(repo().join("cases").join("tube-flow.toml")).unwrap();
    let outlet =
        "boundary.outlet = { velocity = { profile = \"parabolic\", flow = 3.141592653589793e-5 } }";
    assert!(text.contains(outlet));
    let held = text.replacen(
        outlet,
        "boundary.outlet = { pressure = 0.0, profile = \"parabolic\" }",
        1,
    );
    let case = dir.join("tube-flow.toml");
    std::fs::write(&case, &held).unwrap();
    solve_serial(&case, "poiseuille", &serial);
    let solved = solve_on(2, &case, "poiseuille", &distributed, &[]);
    assert!(
        solved.stdout.contains("on 2 MPI ranks"),
        "{}",
        solved.stdout
    );
    let fields = |d: &Path| d.join("coarse").join("poiseuille").join("fields");
    assert_same_fields(
        "tube-flow Poiseuille into a held outlet profile, 2 ranks",
        &fields(&serial),
        &fields(&distributed),
        "step_000001.vtu",
        BOUND,
    );
}
