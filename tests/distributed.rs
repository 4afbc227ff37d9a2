//! The solve on two MPI ranks (`--features mpi`, `just test-mpi`) against the serial solve on
//! the same mesh: the coarse steady carotid (MUMPS against UMFPACK, Newton to 1e-8) and the
//! first ten steps of the flexible tube's pressure wave (FGMRES on frozen factors, Newton on
//! the moving mesh; then on the fluid–wall split). The serial reference runs in this process, which never starts MPI, so it
//! takes the serial strategies; the distributed run is `mpirun -n 2 solve`, as a user runs it.
//! A restart of a two-rank run's checkpoint on one rank must carry on as the serial run, and
//! held flows (an outlet's pressure with a held profile, and the pressure level: held modes
//! whose rows the ranks share) must give the serial solution too.

mod common;

use common::*;
use pipeline::case::Case;
use pipeline::vtu::Grid;
use solver::{run_simulation, RunPaths};
use std::path::{Path, PathBuf};

/// `mpirun -n RANKS solve CASE SIMULATION --out OUT EXTRA…`, which must succeed.
fn solve_on(ranks: usize, case: &Path, simulation: &str, out: &Path, extra: &[&str]) -> Stage {
    let stage = mpirun_solve(ranks, case, simulation, out, extra, &[]);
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

/// Where both runs of a comparison are: the case file, the serial and the two-rank folders.
struct Runs {
    dir: PathBuf,
    case: PathBuf,
    serial: PathBuf,
    ranks: PathBuf,
}

/// Mesh `case_file` (of cases/) into a scratch folder `name`, copy the mesh for the two-rank
/// run, and solve `simulation` serially and on two ranks; with `edit`, of the case's text
/// edited so (written beside the runs).
fn serial_and_two_ranks(
    name: &str,
    case_file: &str,
    edit: Option<&dyn Fn(&str) -> String>,
    simulation: &str,
) -> Runs {
    let dir = scratch(name);
    let (serial, ranks) = (dir.join("serial"), dir.join("ranks"));
    geometry_and_mesh(case_file, &serial, "coarse");
    copy_stages(&serial, &ranks);
    let original = repo().join("cases").join(case_file);
    let case = match edit {
        Some(edit) => {
            let text = std::fs::read_to_string(&original).unwrap();
            let edited = edit(&text);
            assert_ne!(edited, text, "the case's settings as this test expects");
            let case = dir.join(case_file);
            std::fs::write(&case, edited).unwrap();
            case
        }
        None => original,
    };
    solve_serial(&case, simulation, &serial);
    let solved = solve_on(2, &case, simulation, &ranks, &[]);
    assert!(
        solved.stdout.contains("on 2 MPI ranks"),
        "the run says it is distributed: {}",
        solved.stdout
    );
    Runs {
        dir,
        case,
        serial,
        ranks,
    }
}

impl Runs {
    /// A third folder `name` beside the two runs, with the mesh stage's files and no output
    /// of `simulation` yet, for a further run.
    fn fresh(&self, name: &str, simulation: &str) -> PathBuf {
        let dir = self.dir.join(name);
        copy_stages(&self.serial, &dir);
        std::fs::remove_dir_all(dir.join("coarse").join(simulation)).unwrap();
        dir
    }

    /// The two runs' fields of `simulation` at `file` agree to [`BOUND`].
    fn assert_same(&self, what: &str, simulation: &str, file: &str) {
        let (a, b) = (
            fields(&self.serial, simulation),
            fields(&self.ranks, simulation),
        );
        assert_same_fields(what, &a, &b, file, BOUND);
    }
}

/// A simulation's fields folder under a run's folder.
fn fields(run: &Path, simulation: &str) -> PathBuf {
    run.join("coarse").join(simulation).join("fields")
}

#[test]
fn the_steady_carotid_on_two_ranks_is_the_serial_solution() {
    let runs = serial_and_two_ranks("distributed-carotid", "carotid.toml", None, "steady");
    // The extraction reads the two-rank run's files as the serial run's.
    let extract = run(
        env!("CARGO_BIN_EXE_extract"),
        &[
            runs.case.to_str().unwrap(),
            "steady",
            "--out",
            runs.ranks.to_str().unwrap(),
        ],
    );
    assert_eq!(
        extract.status, 0,
        "extract: {}{}",
        extract.stdout, extract.stderr
    );
    runs.assert_same("steady carotid", "steady", "step_000001.vtu");

    // `iterative` on two ranks (PETSc's fieldsplit) against the same serial solution.
    let text = std::fs::read_to_string(&runs.case).unwrap();
    let direct = "solver = { linear = \"direct\", nonlinear_tolerance = 1e-8";
    assert!(text.contains(direct), "the steady run's solver settings");
    let iterative = runs.fresh("iterative", "steady");
    let case = iterative.join("carotid.toml");
    std::fs::write(
        &case,
        text.replacen(direct, &direct.replace("direct", "iterative"), 1),
    )
    .unwrap();
    let solved = solve_on(2, &case, "steady", &iterative, &[]);
    assert!(solved.stdout.contains("fieldsplit"), "{}", solved.stdout);
    assert_same_fields(
        "steady carotid, fieldsplit on 2 ranks",
        &fields(&runs.serial, "steady"),
        &fields(&iterative, "steady"),
        "step_000001.vtu",
        BOUND,
    );
}

#[test]
fn ten_steps_of_the_tube_wave_on_two_ranks_are_the_serial_steps() {
    // The wave's first 10 steps (1 ms); a checkpoint at step 5 for the restart below.
    let short = |text: &str| {
        text.replace("end = 0.012", "end = 0.001")
            .replace("checkpoint_every = 40", "checkpoint_every = 5")
    };
    let runs = serial_and_two_ranks("distributed-tube", "tube.toml", Some(&short), "wave");
    runs.assert_same("tube wave, 2 ranks", "wave", "step_000010.vtu");

    // Five steps on two ranks, then the last five resumed from its checkpoint on one.
    let text = std::fs::read_to_string(&runs.case).unwrap();
    let half = runs.dir.join("half").join("tube.toml");
    std::fs::create_dir_all(half.parent().unwrap()).unwrap();
    std::fs::write(&half, text.replace("end = 0.001", "end = 0.0005")).unwrap();
    let resumed = runs.fresh("resumed", "wave");
    solve_on(2, &half, "wave", &resumed, &[]);
    solve_on(1, &runs.case, "wave", &resumed, &["--restart"]);
    assert_same_fields(
        "tube wave, 5 steps on 2 ranks + 5 on 1",
        &fields(&runs.serial, "wave"),
        &fields(&resumed, "wave"),
        "step_000010.vtu",
        BOUND,
    );

    // The fluid–wall split (eq. 28) on two ranks: no factorisation of the whole system.
    let time = "time = { dt = 1e-4, end = 0.001, rho_inf = 0.5 }";
    assert!(text.contains(time), "the wave's time settings");
    let split = runs.fresh("split", "wave");
    let case = split.join("tube.toml");
    let solver = format!("{time}\nsolver = {{ linear = \"split\" }}");
    std::fs::write(&case, text.replacen(time, &solver, 1)).unwrap();
    let solved = solve_on(2, &case, "wave", &split, &[]);
    assert!(
        solved.stdout.contains("fluid–wall split"),
        "{}",
        solved.stdout
    );
    assert_same_fields(
        "tube wave, the split on 2 ranks",
        &fields(&runs.serial, "wave"),
        &fields(&split, "wave"),
        "step_000010.vtu",
        BOUND,
    );
}

#[test]
fn a_held_outlet_profile_on_two_ranks_is_the_serial_one() {
    // Poiseuille flow into an outlet at a pressure that keeps a parabolic profile: two held
    // modes (the outlet's profile, whose amplitude carries the whole outflow, and the
    // pressure level), their equations on rows both ranks own.
    let held = |text: &str| {
        text.replacen(
            "boundary.outlet = { velocity = { profile = \"parabolic\", flow = 3.141592653589793e-5 } }",
            "boundary.outlet = { pressure = 0.0, profile = \"parabolic\" }",
            1,
        )
    };
    let runs = serial_and_two_ranks(
        "distributed-held",
        "tube-flow.toml",
        Some(&held),
        "poiseuille",
    );
    runs.assert_same(
        "tube-flow Poiseuille into a held outlet profile, 2 ranks",
        "poiseuille",
        "step_000001.vtu",
    );
}
