//! Outputs appear whole or not at all: write beside the destination, then rename.
//!
//! For the reliability tests, `HEMODYNAMICS_FAULT` makes the write of one file fail as a
//! real machine would, after its bytes but the buffer's last are in the temporary file:
//! `full:<file name>` as on a full disk, `hold:<file name>` by stopping there (saying so on
//! stderr) until the process is killed.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The temporary sibling of `path` that is filled before renaming: `dir/.stem.partial-PID.ext`.
/// Same folder, so the rename is atomic on one file system; same extension, because programs
/// such as gmsh choose the format they write from it.
pub fn temp_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!(
            ".{stem}.partial-{}.{}",
            std::process::id(),
            ext.to_string_lossy()
        ),
        None => format!(".{stem}.partial-{}", std::process::id()),
    };
    path.with_file_name(name)
}

/// Whether `name` is a temporary file of [`temp_path`]'s: one a killed writer left behind.
pub fn is_partial(name: &str) -> bool {
    name.starts_with('.') && name.contains(".partial-")
}

/// Write `path` through `fill`, which receives a buffered writer on a temporary file. On any
/// error the temporary file is removed and `path` is left as it was.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            fs::create_dir_all(dir)?;
        }
    }
    let tmp = temp_path(path);
    let result = (|| {
        let file = fs::File::create(&tmp)?;
        let mut w = io::BufWriter::new(file);
        fill(&mut w)?;
        injected_fault(path)?;
        w.flush()?;
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// The environment variable naming a write to fail ([module docs](self)).
pub const FAULT_VARIABLE: &str = "HEMODYNAMICS_FAULT";

/// The fault `HEMODYNAMICS_FAULT` asks for on the write of `path`, if any.
fn injected_fault(path: &Path) -> io::Result<()> {
    let Ok(fault) = std::env::var(FAULT_VARIABLE) else {
        return Ok(());
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    match fault.split_once(':') {
        // ENOSPC, as Linux and macOS number it: the message is a real full disk's.
        Some(("full", f)) if name.as_deref() == Some(f) => Err(io::Error::from_raw_os_error(28)),
        Some(("hold", f)) if name.as_deref() == Some(f) => {
            eprintln!("fault: holding {} half-written", path.display());
            loop {
                std::thread::park();
            }
        }
        _ => Ok(()),
    }
}

/// Write `bytes` to `path` atomically.
pub fn write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_with(path, |w| w.write_all(bytes))
}

/// Rename a file produced by an external program (gmsh) into place, removing it on failure.
pub fn commit(tmp: &Path, path: &Path) -> io::Result<()> {
    fs::rename(tmp, path).inspect_err(|_| {
        let _ = fs::remove_file(tmp);
    })
}
