//! What the stage binaries share: resolving a case's output folder, holding it while they
//! write, skipping a stage whose inputs are unchanged, and turning any error into one line on stderr with a non-zero exit.

use pipeline::case::{Case, Profile};
use pipeline::stamp::{self, Freshness, Inputs};
use std::path::{Path, PathBuf};

/// Print `error: <message>` and exit with status 1. Errors are already one line naming the
/// file and field; no backtrace reaches the user.
pub fn fail(message: impl std::fmt::Display) -> ! {
    let text = message.to_string();
    eprintln!("error: {}", text.lines().next().unwrap_or(""));
    std::process::exit(1)
}

/// Load a case or exit with its one-line error.
pub fn load_case(path: &Path) -> Case {
    Case::load(path).unwrap_or_else(|e| fail(e))
}

/// The case with a surface's measures (its openings' diameters) from the geometry stage's
/// sidecar in `dir`, or exit naming the missing sidecar; the parametric kinds as they are.
pub fn measured(mut case: Case, dir: &Path) -> Case {
    if case.geometry.surface.is_some() {
        let path = pipeline::GeometryFiles::in_dir(dir).sidecar;
        let sidecar = pipeline::Sidecar::read(&path).unwrap_or_else(|e| fail(e));
        case.measure(&sidecar);
    }
    case
}

/// The folder a case file's own relative paths (its waveforms) are read from: the file's.
pub fn case_file_dir(case_file: &Path) -> PathBuf {
    case_file.parent().map(PathBuf::from).unwrap_or_default()
}

/// The case's folder: `--out` if given, else `out/<case name>`.
pub fn case_dir(case: &Case, out: Option<&Path>) -> PathBuf {
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out").join(&case.name))
}

/// The simulations a stage works on: those named on the command line, else every
/// `[simulation.<name>]` of the case in name order; none at all exits with an error naming
/// the case file and what the stage would have done (`verb`: "run", "extract").
pub fn simulation_names(
    case: &Case,
    named: &[String],
    case_file: &Path,
    verb: &str,
) -> Vec<String> {
    let names: Vec<String> = if named.is_empty() {
        case.simulation.keys().cloned().collect()
    } else {
        named.to_vec()
    };
    if names.is_empty() {
        fail(format!(
            "{}: no [simulation.<name>] to {verb}",
            case_file.display()
        ));
    }
    names
}

/// The profile: the command line's if given, else the case file's.
pub fn profile(case: &Case, cli: Option<&str>) -> Profile {
    match cli {
        None => case.mesh.profile,
        Some(p) => Profile::parse(p).unwrap_or_else(|| {
            fail(format!(
                "--profile: '{p}' is not a profile; expected coarse or paper"
            ))
        }),
    }
}

/// Hold the output folder `dir` for `what` (`solve carotid steady`) until the returned lock
/// is dropped, or exit naming the process that holds it: one writer per folder.
pub fn lock_folder(dir: &Path, what: &str) -> pipeline::lock::FolderLock {
    pipeline::lock::acquire(dir, what).unwrap_or_else(|e| fail(e))
}

/// Whether a stage can be skipped: its stamp in `dir` matches `inputs` and its outputs are as
/// it left them. Says so in one line either way (`mesh tube: up to date`). With `force`, or
/// when stale, the old stamp is removed before the stage runs.
pub fn up_to_date(what: &str, dir: &Path, inputs: &Inputs, force: bool) -> bool {
    match (force, stamp::check(dir, inputs)) {
        (false, Freshness::UpToDate) => {
            println!("{what}: up to date");
            return true;
        }
        (true, _) => println!("{what}: running (--force)"),
        (false, Freshness::Stale(why)) => println!("{what}: running ({why})"),
    }
    stamp::clear(dir, inputs.stage());
    false
}

/// Check that `files`, inputs of this stage, are as stage `producer` wrote them into `dir`
/// ([`stamp::verify_produced`]), or exit with the one-line error.
pub fn verify_inputs(inputs: &Inputs, dir: &Path, producer: &str, files: &[PathBuf]) {
    stamp::verify_produced(inputs, dir, producer, files).unwrap_or_else(|e| fail(e))
}

/// Record a finished stage's stamp, or exit with its one-line error.
pub fn record_stamp(dir: &Path, inputs: &Inputs, outputs: &[PathBuf]) {
    stamp::record(dir, inputs, outputs).unwrap_or_else(|e| fail(e))
}

/// Inputs of `stage` hashed with the running executable, or exit with the error.
pub fn stage_inputs(stage: &str, add: impl FnOnce(Inputs) -> Result<Inputs, String>) -> Inputs {
    add(Inputs::new(stage))
        .and_then(Inputs::executable)
        .unwrap_or_else(|e| fail(e))
}
