//! Running gmsh (the Debian package, with OpenCASCADE) headless on a script, both for the
//! geometry stage (build the CAD model) and the mesh stage. gmsh reports most problems as
//! `Error :` lines while still exiting 0, so the log is scanned as well as the exit status.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum GmshError {
    #[error(
        "gmsh not found (looked for '{0}'); install it with 'bash tools/setup.sh' or set GMSH"
    )]
    NotFound(String),
    #[error("gmsh failed on {script}: {first_error} (full log: {log})")]
    Failed {
        script: String,
        first_error: String,
        log: String,
    },
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// What a gmsh run left behind.
#[derive(Debug, Clone)]
pub struct GmshRun {
    pub seconds: f64,
    pub log: String,
    /// `Warning :` lines, for the report.
    pub warnings: Vec<String>,
}

/// The gmsh executable: `$GMSH` or `gmsh` on the PATH.
pub fn executable() -> String {
    std::env::var("GMSH").unwrap_or_else(|_| "gmsh".to_string())
}

/// Run `gmsh <args> <script>` with `dir` as working directory; write its log to `log_path`.
pub fn run(
    script: &Path,
    args: &[&str],
    dir: &Path,
    log_path: &Path,
) -> Result<GmshRun, GmshError> {
    let exe = executable();
    let start = Instant::now();
    let out = Command::new(&exe)
        .args(args)
        .arg(script)
        .current_dir(dir)
        .output()
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => GmshError::NotFound(exe.clone()),
            _ => GmshError::Io(e),
        })?;
    let seconds = start.elapsed().as_secs_f64();
    let mut log = String::from_utf8_lossy(&out.stdout).into_owned();
    log.push_str(&String::from_utf8_lossy(&out.stderr));
    crate::atomic::write(log_path, log.as_bytes())?;
    let first_error = log.lines().find(|l| l.starts_with("Error")).map(|l| {
        l.trim_start_matches("Error")
            .trim_start_matches([' ', ':'])
            .trim()
            .to_string()
    });
    if !out.status.success() || first_error.is_some() {
        return Err(GmshError::Failed {
            script: script.display().to_string(),
            first_error: first_error.unwrap_or_else(|| format!("exit status {}", out.status)),
            log: log_path.display().to_string(),
        });
    }
    let warnings = log
        .lines()
        .filter(|l| l.starts_with("Warning"))
        .map(|l| l.to_string())
        .collect();
    Ok(GmshRun {
        seconds,
        log,
        warnings,
    })
}

/// A path gmsh will write to (it picks the format from the extension, so the temporary name
/// keeps it): `dir/.name.partial-PID.ext`.
pub fn temp_output(path: &Path) -> PathBuf {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem = path
        .file_stem()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{stem}.partial-{}.{ext}", std::process::id()))
}
