//! What the stage binaries share: resolving a case's output folder, and turning any error into
//! one line on stderr with a non-zero exit.

use pipeline::case::{Case, Profile};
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

/// The case's folder: `--out` if given, else `out/<case name>`.
pub fn case_dir(case: &Case, out: Option<&Path>) -> PathBuf {
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("out").join(&case.name))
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
