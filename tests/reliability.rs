//! Reliability through the binaries, as a user meets it, on a short tube (17k unknowns with a
//! flexible wall, about 1 s a step):
//! - a run killed with `kill -9` between checkpoints, or while a checkpoint or a field file is
//!   being written, resumes with `--restart` to the uninterrupted run's results bit for bit
//!   (every field file, checkpoint and log row but the clocks), for a flexible wall on frozen
//!   factors and on the split preconditioner and for a rigid wall on the block preconditioner;
//! - a checkpoint cut short is passed over, named, for the one before; one of another mesh is
//!   refused;
//! - a second writer of a folder (solve, extract, mesh) stops naming the first, and takes over once it is gone;
//! - inputs that are not what their producer wrote (a truncated geometry or mesh) are refused
//!   in one line, fast;
//! - a full disk (injected, and a real small tmpfs where the machine lets the test mount one), a
//!   read-only folder and a folder that cannot be made stop the stage in one line and leave the
//!   last complete files readable;
//! - unphysical but valid inputs (a wall so soft that elements invert, a time step far too large,
//!   a Reynolds number far above the mesh's) stop with the step, the reason and a finite last
//!   good state.

mod common;

use common::*;
use pipeline::vtu::Grid;
use solver::{read_iteration_table, read_step_table, write_checkpoint, State, StepRecord};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const GEOMETRY: &str = env!("CARGO_BIN_EXE_geometry");
const MESH: &str = env!("CARGO_BIN_EXE_mesh");
const SOLVE: &str = env!("CARGO_BIN_EXE_solve");
const EXTRACT: &str = env!("CARGO_BIN_EXE_extract");

const STEPS: usize = 10;
const CHECKPOINT_EVERY: usize = 4;

/// The tube case with one simulation per `(name, table body)`.
fn tube_case(dir: &Path, viscosity: f64, simulations: &[(&str, String)]) -> PathBuf {
    let mut text = format!(
        "[geometry.tube]\ndiameter = 0.02\nlength = 0.03\nwall_thickness = 0.002\n\n\
         [fluid]\ndensity = 1000.0\nviscosity = {viscosity:e}\n"
    );
    for (name, body) in simulations {
        text.push_str(&format!("\n[simulation.{name}]\n{body}"));
    }
    let case = dir.join("tube.toml");
    std::fs::write(&case, text).unwrap();
    case
}

/// A pressure step at the inlet, `STEPS` steps of 0.1 ms, fields every step, checkpoints
/// every `CHECKPOINT_EVERY`; `wall` and `solver` as the case file writes them ("" for none).
fn wave(wall: &str, solver: &str) -> String {
    format!(
        "{wall}time = {{ dt = 1e-4, end = {}, rho_inf = 0.5 }}\n\
         output = {{ every = 1, checkpoint_every = {CHECKPOINT_EVERY} }}\n{solver}\
         boundary.inlet = {{ pressure = 1333.2 }}\n",
        STEPS as f64 * 1e-4
    )
}

const ELASTIC: &str =
    "wall = { youngs_modulus = 1e6, poisson_ratio = 0.3, density = 1000.0, ends = \"clamped\" }\n";

struct Study {
    case: String,
    out: PathBuf,
}

impl Study {
    /// Geometry and mesh of `case` into `dir/out`.
    fn new(dir: &Path, case: PathBuf) -> Study {
        let out = dir.join("out");
        let s = Study {
            case: case.display().to_string(),
            out,
        };
        for exe in [GEOMETRY, MESH] {
            let r = s.stage(exe, &[]);
            assert_eq!(r.status, 0, "{}{}", r.stdout, r.stderr);
        }
        s
    }

    fn args<'a>(&'a self, extra: &[&'a str]) -> Vec<&'a str> {
        let mut args = vec![self.case.as_str(), "--out", self.out.to_str().unwrap()];
        args.extend_from_slice(extra);
        args
    }

    fn stage(&self, exe: &str, extra: &[&str]) -> Stage {
        run(exe, &self.args(extra))
    }

    fn sim(&self, name: &str) -> PathBuf {
        self.out.join("coarse").join(name)
    }

    /// Start `exe` with `extra` arguments and `fault` (`HEMODYNAMICS_FAULT`), and wait until a
    /// line of its stdout or stderr starts with `until`; the process is still running then.
    fn start_until(&self, exe: &str, extra: &[&str], fault: Option<&str>, until: &str) -> Child {
        let mut cmd = Command::new(exe);
        cmd.args(self.args(extra))
            .current_dir(repo())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        if let Some(f) = fault {
            cmd.env(pipeline::atomic::FAULT_VARIABLE, f);
        }
        let mut child = cmd.spawn().unwrap();
        let (tx, rx) = std::sync::mpsc::channel();
        let out = child.stdout.take().unwrap();
        let err = child.stderr.take().unwrap();
        for pipe in [
            Box::new(out) as Box<dyn std::io::Read + Send>,
            Box::new(err) as Box<dyn std::io::Read + Send>,
        ] {
            let tx = tx.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(pipe).lines().map_while(Result::ok) {
                    let _ = tx.send(line);
                }
            });
        }
        let deadline = Instant::now() + Duration::from_secs(240);
        let mut seen = Vec::new();
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match rx.recv_timeout(left) {
                Ok(line) if line.starts_with(until) => return child,
                Ok(line) => seen.push(line),
                Err(_) => {
                    let _ = child.kill();
                    panic!("no line '{until}' from {exe}:\n{}", seen.join("\n"));
                }
            }
        }
    }
}

/// `kill -9` and reap.
fn kill(mut child: Child) {
    child.kill().unwrap();
    child.wait().unwrap();
}

fn one_line_error(r: &Stage, needles: &[&str]) -> String {
    assert_ne!(r.status, 0, "accepted:\n{}", r.stdout);
    let err = r.stderr.trim_end();
    assert_eq!(err.lines().count(), 1, "not one line:\n{err}");
    assert!(
        err.starts_with("error: ") && !err.contains("panicked"),
        "{err}"
    );
    for n in needles {
        assert!(err.contains(n), "'{err}' should say '{n}'");
    }
    println!("{err}");
    err.to_string()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The log's rows without the clocks, which no two runs share.
fn log_rows(sim: &Path) -> Vec<StepRecord> {
    let mut rows = read_step_table(&sim.join("log.parquet")).unwrap();
    for r in &mut rows {
        (r.assembly_seconds, r.solve_seconds) = (0.0, 0.0);
    }
    rows
}

/// Every output of run `b` equals run `a`'s: field files, checkpoints and the PVD byte for
/// byte, the log and the residual history row for row.
fn assert_same_run(a: &Path, b: &Path) {
    for sub in ["fields", "checkpoints"] {
        let (fa, fb) = (files(&a.join(sub)), files(&b.join(sub)));
        assert_eq!(fa, fb, "{sub} differ");
        for f in &fa {
            let (x, y) = (a.join(sub).join(f), b.join(sub).join(f));
            assert!(
                std::fs::read(&x).unwrap() == std::fs::read(&y).unwrap(),
                "{} differs from {}",
                y.display(),
                x.display()
            );
        }
    }
    let pvd = |d: &Path| std::fs::read_to_string(d.join("flow.pvd")).unwrap();
    assert_eq!(pvd(a), pvd(b));
    let (la, lb) = (log_rows(a), log_rows(b));
    assert_eq!(la.len(), STEPS);
    assert_eq!(la, lb, "log rows differ");
    let history = |d: &Path| read_iteration_table(&d.join("iterations.parquet")).unwrap();
    assert_eq!(history(a), history(b), "residual histories differ");
}

/// `solve` resumed with `--restart` from checkpoint `from`.
fn restart(study: &Study, sim: &str, from: usize) -> Stage {
    let r = study.stage(SOLVE, &[sim, "--restart"]);
    assert_eq!(r.status, 0, "{}{}", r.stdout, r.stderr);
    let ck = format!("checkpoint_{from:06}.bin (step {from},");
    assert!(
        r.stdout.contains(&ck),
        "not resumed from {ck}:\n{}",
        r.stdout
    );
    r
}

/// Kill-and-resume for one wall and linear strategy: the uninterrupted run, one killed after
/// step 6 (between the checkpoints of steps 4 and 8) and, with `torn`, one killed while
/// writing that file (a field file or a checkpoint), which must resume from the checkpoint of
/// the step given; each resumed.
fn resumes_exactly(name: &str, wall: &str, solver: &str, torn: Option<(&str, usize)>) {
    let dir = scratch(&format!("reliability-{name}"));
    let body = wave(wall, solver);
    let names = ["full", "killed", "torn"];
    let sims: Vec<(&str, String)> = names.iter().map(|n| (*n, body.clone())).collect();
    let study = Study::new(&dir, tube_case(&dir, 4e-3, &sims));
    let full = study.stage(SOLVE, &["full"]);
    assert_eq!(full.status, 0, "{}{}", full.stdout, full.stderr);

    kill(study.start_until(SOLVE, &["killed"], None, &format!("step 6/{STEPS}")));
    assert_eq!(
        files(&study.sim("killed").join("checkpoints")),
        ["checkpoint_000004.bin"]
    );
    restart(&study, "killed", 4);
    assert_same_run(&study.sim("full"), &study.sim("killed"));

    let Some((torn, torn_from)) = torn else {
        return;
    };
    let fault = format!("hold:{torn}");
    kill(study.start_until(SOLVE, &["torn"], Some(&fault), "fault: holding"));
    let left = [
        files(&study.sim("torn").join("fields")),
        files(&study.sim("torn").join("checkpoints")),
    ]
    .concat();
    assert!(
        left.iter().any(|f| pipeline::atomic::is_partial(f)),
        "the kill should leave {torn} half-written: {left:?}"
    );
    restart(&study, "torn", torn_from);
    assert_same_run(&study.sim("full"), &study.sim("torn"));
    for sub in ["fields", "checkpoints"] {
        let left = files(&study.sim("torn").join(sub));
        assert!(
            !left.iter().any(|f| pipeline::atomic::is_partial(f)),
            "{left:?}"
        );
    }
}

#[test]
fn a_killed_flexible_run_on_frozen_factors_resumes_bit_for_bit() {
    resumes_exactly("frozen", ELASTIC, "", Some(("checkpoint_000008.bin", 4)));
}

#[test]
fn a_killed_flexible_run_on_the_split_resumes_bit_for_bit() {
    let split = "solver = { linear = \"split\" }\n";
    resumes_exactly("split", ELASTIC, split, None);
}

#[test]
fn a_killed_rigid_run_resumes_bit_for_bit_and_passes_over_a_bad_checkpoint() {
    resumes_exactly("rigid", "", "", Some(("step_000009.vtu", 8)));
    let dir = repo().join("target/test-out/reliability-rigid");
    let study = Study {
        case: dir.join("tube.toml").display().to_string(),
        out: dir.join("out"),
    };
    // The latest checkpoint cut short, as a full disk or a crash of the file system may leave
    // it: named, passed over, and the run resumed from the one before to the same end.
    let latest = study.sim("torn").join("checkpoints/checkpoint_000008.bin");
    let bytes = std::fs::read(&latest).unwrap();
    std::fs::write(&latest, &bytes[..bytes.len() / 2]).unwrap();
    let r = restart(&study, "torn", 4);
    let warning = r.stderr.trim_end();
    assert_eq!(warning.lines().count(), 1, "{warning}");
    assert!(
        warning.contains("checkpoint_000008.bin") && warning.contains("truncated"),
        "{warning}"
    );
    assert_same_run(&study.sim("full"), &study.sim("torn"));
    // A checkpoint of another mesh (of 5 unknowns) is passed over the same way; with no other
    // left the restart is refused.
    let other = State {
        step: 8,
        time: 8e-4,
        solution: vec![0.0; 5],
        acceleration: vec![0.0; 3],
        wall_acceleration: Vec::new(),
        displacement: Vec::new(),
        windkessel: Vec::new(),
    };
    write_checkpoint(&latest, &other).unwrap();
    let r = restart(&study, "torn", 4);
    assert!(
        r.stderr.contains("5 values where the mesh has"),
        "{}",
        r.stderr
    );
    assert_same_run(&study.sim("full"), &study.sim("torn"));
    let checkpoints = study.sim("torn").join("checkpoints");
    for f in files(&checkpoints) {
        write_checkpoint(&checkpoints.join(f), &other).unwrap();
    }
    one_line_error(
        &study.stage(SOLVE, &["torn", "--restart"]),
        &["no usable checkpoint", "values where the mesh has"],
    );
}

/// A run started from another's numbers its steps on from it: killed between its checkpoints
/// (steps 8 and 12 of a run from step 4 to 14), it resumes to the uninterrupted run's results.
#[test]
fn a_run_started_from_another_resumes_bit_for_bit() {
    let dir = scratch("reliability-started");
    let first = "time = { dt = 1e-4, end = 0.0004 }\noutput = { checkpoint_every = 4 }\n\
                 boundary.inlet = { pressure = 1333.2 }\n";
    let from = "start = { from = \"first\", time = 0.0004 }\n\
                time = { dt = 1e-4, end = 0.0014 }\n\
                output = { every = 1, checkpoint_every = 4 }\n\
                boundary.inlet = { pressure = 1333.2 }\n";
    let sims = [
        ("first", first.to_string()),
        ("full", from.to_string()),
        ("killed", from.to_string()),
    ];
    let study = Study::new(&dir, tube_case(&dir, 4e-3, &sims));
    for sim in ["first", "full"] {
        let r = study.stage(SOLVE, &[sim]);
        assert_eq!(r.status, 0, "{}{}", r.stdout, r.stderr);
    }
    kill(study.start_until(SOLVE, &["killed"], None, "step 10/14"));
    restart(&study, "killed", 8);
    assert_same_run(&study.sim("full"), &study.sim("killed"));
}

/// A second `solve`, `extract` or `mesh` of the same folder stops naming the first; once the first is
/// killed, the folder is taken over and its temporary files are swept.
#[test]
fn one_writer_per_folder() {
    let dir = scratch("reliability-writers");
    let study = Study::new(&dir, tube_case(&dir, 4e-3, &[("wave", wave(ELASTIC, ""))]));
    let first = study.start_until(SOLVE, &["wave"], Some("hold:step_000002.vtu"), "fault:");
    let pid = first.id();
    let second = study.stage(SOLVE, &["wave"]);
    let holder = format!("in use by solve tube wave (pid {pid})");
    one_line_error(&second, &[&holder, "coarse/wave"]);
    kill(first);
    let third = study.stage(SOLVE, &["wave"]);
    assert_eq!(third.status, 0, "{}{}", third.stdout, third.stderr);
    assert_eq!(log_rows(&study.sim("wave")).len(), STEPS);
    let first = study.start_until(EXTRACT, &["wave"], Some("hold:openings.parquet"), "fault:");
    let pid = first.id();
    let holder = format!("in use by extract tube wave (pid {pid})");
    one_line_error(&study.stage(EXTRACT, &["wave"]), &[&holder]);
    kill(first);
    let again = study.stage(EXTRACT, &["wave"]);
    assert_eq!(again.status, 0, "{}{}", again.stdout, again.stderr);

    let first = study.start_until(MESH, &["--force"], Some("hold:mesh.vtu"), "fault:");
    let pid = first.id();
    one_line_error(
        &study.stage(MESH, &[]),
        &[&format!("in use by mesh tube coarse (pid {pid})")],
    );
    kill(first);
    let again = study.stage(MESH, &["--force"]);
    assert_eq!(again.status, 0, "{}{}", again.stdout, again.stderr);
    let left = files(&study.out.join("coarse"));
    assert!(
        !left.iter().any(|f| pipeline::atomic::is_partial(f)),
        "{left:?}"
    );
}

/// A geometry or mesh file that is not the one its stage wrote is refused before gmsh or the
/// solver reads it (a truncated `geometry.brep` once kept gmsh busy for minutes).
#[test]
fn inputs_that_are_not_their_producers_are_refused_fast() {
    let dir = scratch("reliability-inputs");
    let study = Study::new(&dir, tube_case(&dir, 4e-3, &[("wave", wave(ELASTIC, ""))]));
    for (file, stage, producer) in [
        ("geometry.brep", MESH, "geometry"),
        ("coarse/mesh.vtu", SOLVE, "mesh"),
    ] {
        let path = study.out.join(file);
        let whole = std::fs::read(&path).unwrap();
        std::fs::write(&path, &whole[..1000]).unwrap();
        let began = Instant::now();
        let r = study.stage(stage, &["--force"]);
        let seconds = began.elapsed().as_secs_f64();
        let why = format!("not the file the {producer} stage wrote");
        one_line_error(&r, &[file, &why]);
        assert!(seconds < 10.0, "{seconds} s to refuse {file}");
        std::fs::write(&path, whole).unwrap();
    }
    assert!(!study.sim("wave").exists());
}

/// A full disk, injected at a field file: one line, and what was written before it whole.
fn assert_left_whole(sim: &Path) {
    let rows = log_rows(sim);
    assert!(
        !rows.is_empty() && rows.len() < STEPS,
        "{} rows",
        rows.len()
    );
    assert_eq!(
        rows.iter().map(|r| r.step).collect::<Vec<_>>(),
        (1..=rows.len()).collect::<Vec<_>>()
    );
    let pvd = std::fs::read_to_string(sim.join("flow.pvd")).unwrap();
    for file in pvd.split("file=\"").skip(1) {
        let file = &file[..file.find('"').unwrap()];
        Grid::read(&sim.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    }
    for sub in [
        sim.to_path_buf(),
        sim.join("fields"),
        sim.join("checkpoints"),
    ] {
        let left = files(&sub);
        assert!(
            !left.iter().any(|f| pipeline::atomic::is_partial(f)),
            "{left:?}"
        );
    }
}

#[test]
fn a_full_disk_or_a_folder_that_cannot_be_written_stops_in_one_line() {
    let dir = scratch("reliability-disk");
    let study = Study::new(&dir, tube_case(&dir, 4e-3, &[("wave", wave("", ""))]));
    let r = run_with_env(
        SOLVE,
        &study.args(&["wave"]),
        &[(pipeline::atomic::FAULT_VARIABLE, "full:step_000005.vtu")],
    );
    one_line_error(&r, &["step_000005.vtu", "No space left on device"]);
    assert_left_whole(&study.sim("wave"));

    // An output folder under a plain file cannot be made.
    let blocked = dir.join("a-file");
    std::fs::write(&blocked, "").unwrap();
    let under = blocked.join("out").join("tube");
    let (case, under) = (study.case.as_str(), under.to_str().unwrap());
    for exe in [GEOMETRY, MESH, SOLVE] {
        one_line_error(&run(exe, &[case, "--out", under]), &["a-file"]);
    }

    // A real small file system, where the machine lets the test mount one (root in a
    // container with CAP_SYS_ADMIN; the injected fault above covers the same path elsewhere).
    // Room for the copied inputs, six field files but not seven, and the logs and a
    // checkpoint: the disk fills at step 6, after the checkpoint of step 4.
    std::fs::remove_dir_all(study.sim("wave").join("checkpoints")).ok();
    let field = std::fs::metadata(study.sim("wave").join("fields/step_000001.vtu"))
        .unwrap()
        .len();
    std::fs::remove_dir_all(study.sim("wave")).unwrap();
    let room = bytes_in(&study.out) + 6 * field + field / 2;
    let Some(disk) = Tmpfs::mount(&dir.join("disk"), room) else {
        return;
    };
    let copy = disk.path.join("out");
    let status = Command::new("cp")
        .args(["-r", study.out.to_str().unwrap(), copy.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());
    let small = Study {
        case: study.case.clone(),
        out: copy,
    };
    // The OS's message, as the injected fault gives it (not vtkio's rendering of it).
    one_line_error(
        &small.stage(SOLVE, &["wave"]),
        &["No space left on device (os error 28)"],
    );
    assert_left_whole(&small.sim("wave"));
    // Room made, the run resumes to the end; read-only, the stage refuses in one line and
    // leaves the folder as it was.
    disk.remount("size=64m");
    let r = small.stage(SOLVE, &["wave", "--restart"]);
    assert_eq!(r.status, 0, "{}{}", r.stdout, r.stderr);
    disk.remount("ro");
    let before = files(&small.sim("wave").join("fields"));
    one_line_error(
        &small.stage(SOLVE, &["wave", "--force"]),
        &["Read-only file system"],
    );
    assert_eq!(files(&small.sim("wave").join("fields")), before);
}

/// The bytes of the files under `dir`.
fn bytes_in(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            match e.file_type().unwrap().is_dir() {
                true => bytes_in(&e.path()),
                false => e.metadata().unwrap().len(),
            }
        })
        .sum()
}

/// A tmpfs of `bytes` at `path`, unmounted when dropped.
struct Tmpfs {
    path: PathBuf,
}

impl Tmpfs {
    fn mount(path: &Path, bytes: u64) -> Option<Tmpfs> {
        std::fs::create_dir_all(path).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={bytes}"), "tmpfs"])
            .arg(path)
            .output()
            .ok()?;
        if !out.status.success() {
            println!(
                "no tmpfs here ({}): the injected full disk stands for it",
                String::from_utf8_lossy(&out.stderr).trim()
            );
            return None;
        }
        Some(Tmpfs {
            path: path.to_path_buf(),
        })
    }

    fn remount(&self, options: &str) {
        let status = Command::new("mount")
            .args(["-o", &format!("remount,{options}")])
            .arg(&self.path)
            .status()
            .unwrap();
        assert!(status.success());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.path).status();
    }
}

/// Every value of a field file is finite.
fn assert_finite(file: &Path) {
    let grid = Grid::read(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    for name in ["velocity", "pressure"] {
        let f = grid.point_field(name).unwrap();
        assert!(f.values.iter().all(|v| v.is_finite()), "{name} in {file:?}");
    }
}

/// Unphysical but valid: each run stops with the step and the reason, and its last good state
/// is written and finite; no field file holds a NaN.
#[test]
fn unphysical_inputs_stop_with_the_step_the_reason_and_the_last_good_state() {
    let dir = scratch("reliability-unphysical");
    let soft = "wall = { youngs_modulus = 50.0, poisson_ratio = 0.3, density = 1000.0, ends = \"clamped\" }\n";
    let sims = [
        (
            "soft",
            // At 150 mmHg: inverted within a few steps.
            wave(soft, "").replace("pressure = 1333.2", "pressure = 2e4"),
        ),
        (
            "huge-step",
            "time = { dt = 0.5, end = 2.0 }\nboundary.inlet = { pressure = 1333.2 }\n".into(),
        ),
    ];
    let study = Study::new(&dir, tube_case(&dir, 4e-3, &sims));
    let cases = [
        ("soft", "inverted by the wall's motion (det J/det J_ref = -"),
        ("huge-step", "step 1 (t = 0.5 s) diverged"),
    ];
    let mut stops = Vec::new();
    for (sim, why) in cases {
        let err = one_line_error(&study.stage(SOLVE, &[sim]), &[why, "last good state (step"]);
        stops.push((study.sim(sim), err));
    }
    // ν a thousandth of blood's: Re ~ 10⁶ on a mesh made for hundreds.
    let high = dir.join("high-re");
    std::fs::create_dir_all(&high).unwrap();
    let steady = "boundary.inlet = { pressure = 1333.2 }\n".to_string();
    let study = Study::new(&high, tube_case(&high, 1e-6, &[("steady", steady)]));
    let err = one_line_error(
        &study.stage(SOLVE, &["steady"]),
        &["step 1 (t = 0 s) diverged", "last good state (step 0)"],
    );
    stops.push((study.sim("steady"), err));
    for (sim, err) in &stops {
        let last: Vec<String> = files(&sim.join("fields"))
            .into_iter()
            .filter(|f| f.starts_with("last_good_step_"))
            .collect();
        assert_eq!(last.len(), 1, "{err}");
        assert!(err.contains(&last[0]), "{err}");
        for f in files(&sim.join("fields")) {
            assert_finite(&sim.join("fields").join(f));
        }
    }
}
