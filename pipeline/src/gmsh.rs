//! Running gmsh (the Debian package, with OpenCASCADE) headless on a script, both for the
//! geometry stage (build the CAD model) and the mesh stage. gmsh reports most problems as
//! `Error :` lines while still exiting 0, so the log is scanned as well as the exit status.

use std::path::Path;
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
    #[error("gmsh did not finish {script} within {seconds} s (set GMSH_TIMEOUT to allow more; log: {log})")]
    Timeout {
        script: String,
        seconds: u64,
        log: String,
    },
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// How long gmsh may run: `$GMSH_TIMEOUT` seconds, else 20 minutes — several times the paper
/// carotid's ~70 s, short of a geometry that sends gmsh into an endless loop.
pub fn timeout() -> std::time::Duration {
    let secs = std::env::var("GMSH_TIMEOUT")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1200);
    std::time::Duration::from_secs(secs)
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

/// Run `gmsh <args> <script>` with `dir` as working directory, its output going to `log_path`.
pub fn run(
    script: &Path,
    args: &[&str],
    dir: &Path,
    log_path: &Path,
) -> Result<GmshRun, GmshError> {
    let exe = executable();
    let start = Instant::now();
    // gmsh's output goes straight to the log, so that a long run can be followed (tail -f).
    if let Some(parent) = log_path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let log_file = std::fs::File::create(log_path)?;
    let mut child = Command::new(&exe)
        .args(args)
        .arg(script)
        .current_dir(dir)
        .stdout(log_file.try_clone()?)
        .stderr(log_file)
        .spawn()
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => GmshError::NotFound(exe.clone()),
            _ => GmshError::Io(e),
        })?;
    let limit = timeout();
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return Err(GmshError::Timeout {
                script: script.display().to_string(),
                seconds: limit.as_secs(),
                log: log_path.display().to_string(),
            });
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    let seconds = start.elapsed().as_secs_f64();
    let log = String::from_utf8_lossy(&std::fs::read(log_path)?).into_owned();
    let first_error = log.lines().find(|l| l.starts_with("Error")).map(|l| {
        l.trim_start_matches("Error")
            .trim_start_matches([' ', ':'])
            .trim()
            .to_string()
    });
    if !status.success() || first_error.is_some() {
        return Err(GmshError::Failed {
            script: script.display().to_string(),
            first_error: first_error.unwrap_or_else(|| format!("exit status {status}")),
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
