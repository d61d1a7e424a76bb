//! The one way seatopt writes a file: whole or not at all.
//!
//! [`write_atomic`] writes a temporary sibling (same folder, so the rename is atomic on one file
//! system) and renames it into place: a reader, or a run killed half-way, never sees a partial
//! file under the final name. With [`Durability::Synced`] the bytes are on disk before the rename,
//! and the rename itself is on disk before the call returns (the folder is synced too), which is
//! what a checkpoint needs before it may name any bytes; Parquet tables are synced as well, plain
//! text (reports, figures) only flushed.

use super::parquet::OutputError;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// How far a write is taken before the call returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// Handed to the operating system (survives the process, not a power cut).
    Flushed,
    /// On disk, with the rename (the file and its folder are fsynced).
    Synced,
}

/// Temporary sibling of `path` (hidden, with the process id, so that concurrent processes never
/// share one).
pub fn temporary_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Write `bytes` to `path` atomically, creating its folder; see the module doc.
pub fn write_atomic(path: &Path, bytes: &[u8], durability: Durability) -> Result<(), OutputError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(dir) = dir {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
    }
    let tmp = temporary_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&tmp).map_err(|e| OutputError::io(&tmp, e))?;
        file.write_all(bytes).map_err(|e| OutputError::io(&tmp, e))?;
        if durability == Durability::Synced {
            file.sync_all().map_err(|e| OutputError::io(&tmp, e))?;
        }
        std::fs::rename(&tmp, path).map_err(|e| OutputError::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result?;
    if durability == Durability::Synced {
        sync_dir(dir.unwrap_or(Path::new(".")))?;
    }
    Ok(())
}

/// fsync a folder, so that a rename or a new file in it is on disk.
pub fn sync_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(|e| OutputError::io(dir, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_whole_files_and_leaves_no_temporary_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("a.txt");
        write_atomic(&path, b"first", Durability::Synced).unwrap();
        write_atomic(&path, b"second", Durability::Flushed).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.txt")]);
        // A folder that cannot be created is an error naming it, and nothing is written.
        let blocked = path.join("below-a-file.txt");
        let e = write_atomic(&blocked, b"x", Durability::Synced).unwrap_err();
        assert!(e.to_string().contains("a.txt"), "{e}");
    }
}
