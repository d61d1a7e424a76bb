//! A results folder belongs to one study and one run at a time.
//!
//! - **Lock.** A run holds `DIR/.seatopt.lock` (a shard `DIR/.seatopt-shard-I-of-N.lock`, so the
//!   shards of one study share their folder) with an exclusive advisory lock
//!   ([`std::fs::File::try_lock`]) and its process id inside. A second run into the folder refuses
//!   at once, naming that process. The operating system drops the lock when its process ends, so a
//!   killed run's lock file is taken over; a finished run removes it.
//! - **Manifest.** `DIR/.seatopt-run.json` ([`Manifest`]) names the study (name, kind, SHA-256),
//!   how its last run ended, and every file that run wrote. A run of another study into the
//!   folder is refused, naming both studies, unless `--force`; with `--force`, and for a rerun of
//!   the same study without `--resume`, every file of the earlier run is removed first
//!   ([`clean`]): those the manifest lists and those seatopt writes by name (tables, figures,
//!   reports, checkpoints, shard parts, stored inputs, exports), which also covers folders written
//!   before manifests existed (their study is read from their Parquet metadata) and runs killed
//!   before they could list their files. Other files of the folder are left alone.
//! - **Inputs.** Every file the study read (data files and included files) is copied under
//!   `DIR/inputs/` ([`store_inputs`]), so that the folder rebuilds its study on its own
//!   ([`crate::study::inputs`]).

use super::ExecError;
use crate::output::OutputError;
use crate::output::atomic::{Durability, write_atomic};
use crate::study::Study;
use crate::study::inputs::{INPUTS_DIR, stored_name};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::io::Write as _;
use std::path::{Component, Path, PathBuf};

/// The manifest of a results folder.
pub const MANIFEST: &str = ".seatopt-run.json";

/// The lock file of an unsharded run.
pub const LOCK: &str = ".seatopt.lock";

/// What `DIR/.seatopt-run.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The study's name and kind, as `[study]` gives them.
    pub study: String,
    pub kind: String,
    pub study_sha256: String,
    /// `running` (while it goes, or after a kill), `finished`, `interrupted` (Ctrl-C, with a
    /// checkpoint) or `failed` (an error).
    pub status: String,
    /// Every file the run wrote, relative to the folder, sorted.
    pub files: Vec<String>,
}

/// The study whose results a folder holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Owner {
    pub study: String,
    pub kind: String,
    /// The manifest, when the folder has one.
    pub manifest: Option<Manifest>,
}

/// The lock a run holds on its folder; released (and its file removed) on drop.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    _file: std::fs::File,
}

impl FolderLock {
    /// Take the lock `name` of `dir` (created if need be), or refuse at once when another process
    /// holds it.
    pub fn take(dir: &Path, name: &str) -> Result<FolderLock, ExecError> {
        std::fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
        let path = dir.join(name);
        loop {
            let mut file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| OutputError::io(&path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    let pid = std::fs::read_to_string(&path).ok().and_then(|t| t.trim().parse().ok());
                    return Err(ExecError::Locked {
                        dir: dir.to_owned(),
                        pid,
                    });
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(OutputError::io(&path, e).into()),
            }
            // The run that held it may have removed the file between our open and our lock: then
            // the lock is on a file nobody else will open, and we start again.
            if !same_file(&file, &path) {
                continue;
            }
            file.set_len(0).map_err(|e| OutputError::io(&path, e))?;
            write!(file, "{}", std::process::id()).map_err(|e| OutputError::io(&path, e))?;
            return Ok(FolderLock { path, _file: file });
        }
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Removed while still locked, so that no other run locks this file after us.
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(unix)]
fn same_file(file: &std::fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &std::fs::File, path: &Path) -> bool {
    path.exists()
}

/// The lock file of a run: [`LOCK`], or one per shard.
pub fn lock_name(shard: Option<super::Shard>) -> String {
    match shard {
        None => LOCK.to_owned(),
        Some(s) => format!(".seatopt-shard-{}-of-{}.lock", s.index, s.count),
    }
}

/// The manifest of `dir`, if it has a readable one.
pub fn manifest(dir: &Path) -> Option<Manifest> {
    let text = std::fs::read_to_string(dir.join(MANIFEST)).ok()?;
    serde_json::from_str(&text).ok()
}

/// The study whose results `dir` holds: its manifest's, else the study in the Parquet metadata of
/// its tables (folders written before manifests existed); `None` for a folder without seatopt
/// results.
pub fn owner(dir: &Path) -> Option<Owner> {
    if let Some(m) = manifest(dir) {
        return Some(Owner {
            study: m.study.clone(),
            kind: m.kind.clone(),
            manifest: Some(m),
        });
    }
    let mut tables = Vec::new();
    for sub in [dir.to_owned(), dir.join("samples")] {
        let Ok(entries) = std::fs::read_dir(&sub) else { continue };
        let mut found: Vec<PathBuf> = entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                let name = p
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                name.ends_with(".parquet") && !name.starts_with('.') && p.is_file()
            })
            .collect();
        found.sort();
        tables.extend(found);
    }
    tables.into_iter().find_map(|t| {
        let kv = crate::output::parquet::key_value_metadata(&t).ok()?;
        let get = |k: &str| kv.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
        Some(Owner {
            study: get("seatopt.study_name")?,
            kind: get("seatopt.study_kind")?,
            manifest: None,
        })
    })
}

/// Whether `rel` (a path relative to a results folder, `/`-separated) is a file seatopt writes
/// there by name: the tables, figures, reports, run record, fit files, checkpoints, shard parts,
/// stored inputs and exports, and the hidden partial and temporary files of each.
pub fn written_by_seatopt(rel: &str) -> bool {
    let first = rel.split('/').next().unwrap_or_default();
    if rel.contains('/') {
        return matches!(first, "figures" | "samples" | "rows" | "export-csv") || first == INPUTS_DIR;
    }
    let hidden_scratch = first.starts_with('.') && (first.ends_with(".partial") || first.ends_with(".tmp"));
    hidden_scratch
        || (first.ends_with(".parquet") && !first.starts_with('.'))
        || matches!(
            first,
            "report.html" | "report.md" | "report.txt" | "run.json" | "fit.toml" | "dynamic.toml" | "export.xlsx"
        )
        || (first.starts_with("checkpoint") && first.ends_with(".json"))
}

/// Every file below `dir`, relative to it and `/`-separated, sorted; the lock files and the
/// manifest left out.
pub fn files_below(dir: &Path) -> BTreeSet<String> {
    fn walk(root: &Path, at: &Path, out: &mut BTreeSet<String>) {
        let Ok(entries) = std::fs::read_dir(at) else { return };
        for e in entries.flatten() {
            let p = e.path();
            let Ok(kind) = e.file_type() else { continue };
            if kind.is_dir() {
                walk(root, &p, out);
            } else if let Ok(rel) = p.strip_prefix(root) {
                let rel = rel.to_string_lossy().replace('\\', "/");
                let name = rel.rsplit('/').next().unwrap_or_default();
                let ours = name == MANIFEST || (name.starts_with(".seatopt") && name.ends_with(".lock"));
                if !ours || rel.contains('/') {
                    out.insert(rel);
                }
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

/// Remove every file an earlier run wrote in `dir` (see the module doc), and the folders that are
/// left empty; returns how many files went.
pub fn clean(dir: &Path, owner: &Owner) -> Result<usize, ExecError> {
    let listed: BTreeSet<String> = owner.manifest.iter().flat_map(|m| m.files.iter().cloned()).collect();
    let mut removed = 0;
    let mut parents = BTreeSet::new();
    for rel in files_below(dir) {
        if !(listed.contains(&rel) || written_by_seatopt(&rel)) {
            continue;
        }
        let path = dir.join(&rel);
        std::fs::remove_file(&path).map_err(|e| OutputError::io(&path, e))?;
        removed += 1;
        let mut parent = Path::new(&rel).parent();
        while let Some(p) = parent.filter(|p| !p.as_os_str().is_empty()) {
            parents.insert(p.to_owned());
            parent = p.parent();
        }
    }
    // Deepest first; a folder that still holds a file of someone else's stays.
    for p in parents.iter().rev() {
        let _ = std::fs::remove_dir(dir.join(p));
    }
    let manifest = dir.join(MANIFEST);
    if manifest.exists() {
        std::fs::remove_file(&manifest).map_err(|e| OutputError::io(&manifest, e))?;
    }
    Ok(removed)
}

/// Remove `dir` when it holds nothing but a run's bookkeeping (its manifest and stored inputs):
/// the folder a failed run created, so that a refused study leaves nothing behind.
pub fn remove_if_only_bookkeeping(dir: &Path) {
    let files = files_below(dir);
    if files.iter().all(|f| f.starts_with(&format!("{INPUTS_DIR}/"))) {
        let _ = std::fs::remove_dir_all(dir.join(INPUTS_DIR));
        let _ = std::fs::remove_file(dir.join(MANIFEST));
        let _ = std::fs::remove_dir(dir);
    }
}

/// Write `manifest` to `dir`.
pub fn write_manifest(dir: &Path, manifest: &Manifest) -> Result<(), ExecError> {
    let text = serde_json::to_string_pretty(manifest).map_err(|e| ExecError::Encode {
        what: "folder manifest",
        reason: e.to_string(),
    })?;
    write_atomic(&dir.join(MANIFEST), text.as_bytes(), Durability::Flushed)?;
    Ok(())
}

/// The manifest of a run of `study` with `status`, listing `files`.
pub fn manifest_of(study: &Study, status: &str, files: Vec<String>) -> Manifest {
    Manifest {
        study: study.name.clone(),
        kind: study.kind.as_str().to_owned(),
        study_sha256: study.source.sha256.clone(),
        status: status.to_owned(),
        files,
    }
}

/// Copy every file `study` read (its data files and included files) under `dir/inputs/`; a copy
/// that already holds the same text is left untouched. Returns the copies.
pub fn store_inputs(dir: &Path, study: &Study) -> Result<Vec<PathBuf>, ExecError> {
    let mut copies: Vec<(PathBuf, &str)> = study
        .source
        .inputs
        .iter()
        .map(|i| (dir.join(&i.stored), i.text.as_str()))
        .collect();
    for inc in &study.source.includes {
        copies.push((dir.join(INPUTS_DIR).join(stored_name(&inc.from)), inc.text.as_str()));
    }
    let mut written = Vec::new();
    for (path, text) in copies {
        debug_assert!(
            path.strip_prefix(dir)
                .is_ok_and(|r| r.components().all(|c| matches!(c, Component::Normal(_))))
        );
        if std::fs::read(&path).ok().as_deref() != Some(text.as_bytes()) {
            write_atomic(&path, text.as_bytes(), Durability::Synced)?;
        }
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_seatopt_writes_are_known_and_other_files_are_not() {
        for ours in [
            "summary.parquet",
            "figures/front.svg",
            "samples/part-0-of-2.parquet",
            "checkpoint-0-of-2.json",
            ".samples.parquet.partial",
            "inputs/data/rec.csv",
            "export-csv/study.toml",
            "fit.toml",
        ] {
            assert!(written_by_seatopt(ours), "{ours}");
        }
        for theirs in ["notes.txt", "study.toml", "data/rec.csv", ".hidden.parquet", "my.json"] {
            assert!(!written_by_seatopt(theirs), "{theirs}");
        }
    }

    #[test]
    fn a_second_lock_is_refused_with_the_holders_pid_and_the_first_is_released_on_drop() {
        let dir = tempfile::tempdir().unwrap();
        let first = FolderLock::take(dir.path(), LOCK).unwrap();
        match FolderLock::take(dir.path(), LOCK) {
            Err(ExecError::Locked { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
            other => panic!("expected a refusal, got {other:?}"),
        }
        drop(first);
        assert!(!dir.path().join(LOCK).exists());
        let _again = FolderLock::take(dir.path(), LOCK).unwrap();
    }

    #[test]
    fn clean_removes_listed_and_known_files_and_keeps_the_others() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for f in [
            "summary.parquet",
            "figures/a.svg",
            "extra/listed.txt",
            "notes.txt",
            "extra/mine.txt",
        ] {
            let p = d.join(f);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, "x").unwrap();
        }
        let owner = Owner {
            study: "s".into(),
            kind: "evaluate".into(),
            manifest: Some(Manifest {
                study: "s".into(),
                kind: "evaluate".into(),
                study_sha256: String::new(),
                status: "finished".into(),
                files: vec!["extra/listed.txt".into()],
            }),
        };
        std::fs::write(d.join(MANIFEST), "{}").unwrap();
        assert_eq!(clean(d, &owner).unwrap(), 3);
        let left: Vec<String> = files_below(d).into_iter().collect();
        assert_eq!(left, vec!["extra/mine.txt", "notes.txt"]);
        assert!(!d.join("figures").exists());
        assert!(!d.join(MANIFEST).exists());
    }
}
