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

/// A triangulated surface in patches as gmsh's MSH 2.2 ASCII, each patch an elementary (and
/// physical) surface of its own id, the points shared and exact (`{:e}` reads back the same
/// double): gmsh takes the patches as discrete surfaces a script can bound volumes with.
/// Written to a temporary file and renamed.
pub fn write_triangles(
    path: &Path,
    points: &[[f64; 3]],
    patches: &[(i32, &[[u32; 3]])],
) -> std::io::Result<()> {
    use std::fmt::Write;
    let mut s = String::from("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n");
    writeln!(s, "{}", points.len()).unwrap();
    for (i, p) in points.iter().enumerate() {
        writeln!(s, "{} {:e} {:e} {:e}", i + 1, p[0], p[1], p[2]).unwrap();
    }
    let count: usize = patches.iter().map(|(_, t)| t.len()).sum();
    writeln!(s, "$EndNodes\n$Elements\n{count}").unwrap();
    let mut id = 0;
    for (tag, triangles) in patches {
        for t in *triangles {
            id += 1;
            let [a, b, c] = t.map(|v| v + 1);
            writeln!(s, "{id} 2 2 {tag} {tag} {a} {b} {c}").unwrap();
        }
    }
    s.push_str("$EndElements\n");
    crate::atomic::write(path, s.as_bytes())
}

/// Points, and triangles (indices into them) each with its elementary surface.
pub type Triangles = (Vec<[f64; 3]>, Vec<([u32; 3], i32)>);

/// The triangles of MSH 2.2 ASCII text (`-format msh22`) with each one's elementary surface,
/// the points in the file's order; errors are one line.
pub fn read_triangles(text: &str) -> Result<Triangles, String> {
    let mut lines = text.lines();
    let mut ids = std::collections::HashMap::new();
    let (mut points, mut triangles) = (Vec::new(), Vec::new());
    let bad = |l: &str| format!("malformed line '{}'", l.escape_debug());
    while let Some(line) = lines.next() {
        match line.trim() {
            "$Nodes" => {
                let n: usize = lines
                    .next()
                    .and_then(|l| l.trim().parse().ok())
                    .ok_or("expected the number of nodes after $Nodes")?;
                for _ in 0..n {
                    let l = lines.next().ok_or("truncated $Nodes")?;
                    let f: Vec<&str> = l.split_whitespace().collect();
                    let num = |k: usize| f.get(k).and_then(|x| x.parse::<f64>().ok());
                    let (Some(id), Some(x), Some(y), Some(z)) = (
                        f.first().and_then(|x| x.parse::<u64>().ok()),
                        num(1),
                        num(2),
                        num(3),
                    ) else {
                        return Err(bad(l));
                    };
                    ids.insert(id, points.len() as u32);
                    points.push([x, y, z]);
                }
            }
            "$Elements" => {
                let n: usize = lines
                    .next()
                    .and_then(|l| l.trim().parse().ok())
                    .ok_or("expected the number of elements after $Elements")?;
                for _ in 0..n {
                    let l = lines.next().ok_or("truncated $Elements")?;
                    let f: Vec<u64> = l
                        .split_whitespace()
                        .map(|x| x.parse::<u64>().map_err(|_| bad(l)))
                        .collect::<Result<_, _>>()?;
                    if f.get(1) != Some(&2) {
                        continue;
                    }
                    let ntags = f.get(2).map(|&n| n as usize).ok_or_else(|| bad(l))?;
                    let (Some(&entity), Some(nodes)) = (f.get(4), f.get(3 + ntags..)) else {
                        return Err(bad(l));
                    };
                    if ntags < 2 || nodes.len() != 3 {
                        return Err(bad(l));
                    }
                    let mut t = [0u32; 3];
                    for (k, id) in nodes.iter().enumerate() {
                        t[k] = *ids
                            .get(id)
                            .ok_or_else(|| format!("a triangle refers to missing node {id}"))?;
                    }
                    triangles.push((t, entity as i32));
                }
            }
            _ => {}
        }
    }
    Ok((points, triangles))
}
