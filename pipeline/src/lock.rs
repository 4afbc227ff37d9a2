//! One writer per output folder. A stage holds `.<folder>.lock`, beside the folder, while it
//! writes there: an advisory lock on the file that the operating system releases when the
//! process ends, however it ends (a `kill -9` included), so a dead holder's lock is taken over
//! with no clean-up. The file names the holder, for the message a second writer gets. Beside
//! and not inside, so that a stage that stops on bad input leaves no folder behind.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The lock's file for folder `dir`: `parent/.name.lock`.
pub fn lock_path(dir: &Path) -> PathBuf {
    match (dir.parent(), dir.file_name()) {
        (Some(parent), Some(name)) => parent.join(format!(".{}.lock", name.to_string_lossy())),
        _ => dir.join(".lock"),
    }
}

/// A folder held by this process until dropped.
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
}

/// Hold `dir` (its parent created if missing) for `what` (`solve carotid steady`), or say who holds it:
/// `out/carotid/coarse/steady: in use by solve carotid steady (pid 4242); ...`.
pub fn acquire(dir: &Path, what: &str) -> Result<FolderLock, String> {
    let path = lock_path(dir);
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            let holder = holder.trim();
            let holder = if holder.is_empty() {
                "another process"
            } else {
                holder
            };
            return Err(format!(
                "{}: in use by {holder}; wait for it to finish or stop it",
                dir.display()
            ));
        }
        Err(TryLockError::Error(e)) => return Err(format!("{}: {e}", path.display())),
    }
    let named = format!("{what} (pid {})\n", std::process::id());
    file.set_len(0)
        .and_then(|_| file.rewind())
        .and_then(|_| file.write_all(named.as_bytes()))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    sweep_partials(dir);
    Ok(FolderLock { _file: file })
}

/// Remove the temporary files a killed writer left in `dir` and its subfolders (not those
/// another lock guards): while the lock is held no one else writes there.
fn sweep_partials(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let (path, name) = (
            entry.path(),
            entry.file_name().to_string_lossy().into_owned(),
        );
        if crate::atomic::is_partial(&name) {
            let _ = std::fs::remove_file(&path);
        } else if path.is_dir() && !lock_path(&path).exists() {
            sweep_partials(&path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A second holder is refused with the first one named; once the first lets go (as a
    /// process that ends does), the folder is taken over.
    #[test]
    fn a_held_folder_is_refused_naming_its_holder_then_taken_over() {
        let base = std::env::temp_dir().join(format!("lock-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let dir = base.join("steady");
        std::fs::create_dir_all(dir.join("fields")).unwrap();
        let left = dir.join("fields/.step_000003.partial-99999.vtu");
        std::fs::write(&left, "half").unwrap();
        let first = acquire(&dir, "solve tube wave").unwrap();
        assert!(!left.exists(), "a killed writer's temporary file is swept");
        let e = acquire(&dir, "solve tube wave").unwrap_err();
        let pid = std::process::id();
        assert_eq!(
            e,
            format!(
                "{}: in use by solve tube wave (pid {pid}); wait for it to finish or stop it",
                dir.display()
            )
        );
        drop(first);
        let again = acquire(&dir, "extract tube wave").unwrap();
        let named = std::fs::read_to_string(lock_path(&dir)).unwrap();
        assert_eq!(named, format!("extract tube wave (pid {pid})\n"));
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
        let third = acquire(&dir, "solve tube wave").unwrap();
        assert!(!dir.exists(), "the folder itself is the stage's to make");
        drop(third);
        std::fs::remove_dir_all(base).unwrap();
    }
}
