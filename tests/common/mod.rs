//! Helpers shared by the CLI tests that drive the real `seatopt` binary: shrunk copies of the
//! shipped study files, runs, signals, and comparisons of output folders.

#![allow(dead_code)] // each test file uses its own subset

use polars::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant, SystemTime};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_seatopt"))
}

/// `studies/<name>` as text, its `from = "..."` paths (and the foam files a `[design] foam`
/// list names) made absolute, so that a copy written anywhere still includes the shipped foam,
/// occupant and population files.
pub fn shipped_study(name: &str) -> String {
    let studies = root().join("studies");
    let text = std::fs::read_to_string(studies.join(name)).unwrap();
    absolute_library_paths(&text)
}

/// `text` with its `from = "..."` paths and its `"foams/…"` strings made absolute (relative to
/// the shipped `studies/`).
pub fn absolute_library_paths(text: &str) -> String {
    let studies = root().join("studies");
    let absolute = format!("\"{}/", studies.display());
    // Idempotent: paths made absolute once are left as they are.
    text.replace(&absolute, "\"")
        .replace("from = \"", &format!("from = {absolute}"))
        .replace("\"foams/", &format!("{absolute}foams/"))
}

/// `studies/<name>` with each `from = "..."` replaced by the text of the table it includes, laid
/// out as one file (the section's own keys, the included keys, then the included sub-tables), for
/// tests that edit a section's text.
pub fn inlined_study(name: &str) -> String {
    let studies = root().join("studies");
    let text = std::fs::read_to_string(studies.join(name)).unwrap();
    let is_header = |l: &str| l.starts_with('[');
    let mut out: Vec<String> = Vec::new();
    let mut pending: Vec<String> = Vec::new(); // included sub-tables, due before the next header
    let mut section = String::new();
    for line in text.lines() {
        if is_header(line) {
            out.append(&mut pending);
            section = line.trim_matches(|c| c == '[' || c == ']').to_owned();
        }
        // `[design] foam = ["foams/…", …]`: each file's [foam] table, inline.
        if let Some(list) = line.strip_prefix("foam = [\"").filter(|_| section == "design") {
            let foams: Vec<toml::Value> = list
                .trim_end_matches(']')
                .split(',')
                .map(|p| {
                    let file = p.trim().trim_matches('"');
                    let mut doc: toml::Table =
                        toml::from_str(&std::fs::read_to_string(studies.join(file)).unwrap()).unwrap();
                    doc.remove("foam").expect("a [foam] table")
                })
                .collect();
            out.push(format!("foam = {}", toml::Value::Array(foams)));
            continue;
        }
        let Some(from) = line.strip_prefix("from = \"").and_then(|r| r.split('"').next()) else {
            out.push(line.to_owned());
            continue;
        };
        let included = std::fs::read_to_string(studies.join(from)).unwrap();
        // A seat test's [[person]] includes an occupant file; its sub-tables become the person's.
        let file_section = if section == "person" {
            "occupant"
        } else {
            section.as_str()
        };
        let header = format!("[{file_section}]");
        let body = included
            .split_once(&format!("\n{header}\n"))
            .expect("the included table")
            .1;
        let (keys, tables) = match body.find("\n[") {
            Some(i) => body.split_at(i + 1),
            None => (body, ""),
        };
        out.extend(keys.lines().map(str::to_owned));
        pending = std::iter::once(String::new())
            .chain(
                tables
                    .lines()
                    .map(|l| l.replace(&format!("[[{file_section}."), &format!("[[{section}."))),
            )
            .collect();
    }
    out.append(&mut pending);
    out.join("\n") + "\n"
}

/// `studies/<name>` ([`shipped_study`]) with every `(from, to)` replaced; each `from` must occur,
/// so that a change to the shipped study cannot silently leave a test running the full-size study.
pub fn study_text(name: &str, replacements: &[(&str, &str)]) -> String {
    let mut text = shipped_study(name);
    for (from, to) in replacements {
        assert!(text.contains(from), "studies/{name} no longer contains {from:?}");
        text = text.replace(from, to);
    }
    text
}

pub fn write_study(dir: &Path, file_name: &str, text: &str) -> PathBuf {
    let path = dir.join(file_name);
    std::fs::write(&path, text).unwrap();
    path
}

fn run_command(study: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.args(["run", study.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .args(extra);
    c
}

/// `seatopt run STUDY --out OUT EXTRA..`, waited for.
pub fn run(study: &Path, out: &Path, extra: &[&str]) -> Output {
    run_command(study, out, extra).output().unwrap()
}

/// As [`run`], with environment variables set (e.g. `RAYON_NUM_THREADS`).
pub fn run_env(study: &Path, out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = run_command(study, out, extra);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// `seatopt run` started in the background (stdout discarded, stderr kept).
pub fn spawn(study: &Path, out: &Path, extra: &[&str]) -> Child {
    run_command(study, out, extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Ctrl-C: SIGINT to the process, as a terminal sends it.
pub fn sigint(child: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success(), "kill -INT failed");
}

/// Wait for a child up to `limit`; kill -9 it and panic if it is still running then.
pub fn wait_with_limit(child: Child, limit: Duration) -> Output {
    let id = child.id();
    let t0 = Instant::now();
    let mut child = child;
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let o = child.wait_with_output().unwrap();
            panic!(
                "process {id} still running after {limit:?}; stderr: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Stdout and stderr of a finished command, for messages and assertions.
pub fn shown(o: &Output) -> String {
    format!(
        "[exit {:?}]\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

pub fn assert_exit(o: &Output, code: i32, what: &str) {
    assert_eq!(o.status.code(), Some(code), "{what}: {}", shown(o));
}

pub fn frame(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
        .finish()
        .unwrap()
}

/// The named files of two output folders are byte for byte the same.
pub fn assert_same_bytes(a: &Path, b: &Path, files: &[&str], what: &str) {
    for f in files {
        let (x, y) = (a.join(f), b.join(f));
        let x = std::fs::read(&x).unwrap_or_else(|e| panic!("{what}: {}: {e}", x.display()));
        let y = std::fs::read(&y).unwrap_or_else(|e| panic!("{what}: {}: {e}", y.display()));
        assert!(x == y, "{what}: {f} differs ({} vs {} bytes)", x.len(), y.len());
    }
}

/// Every file under `dir` (recursively): its bytes and modification time.
pub fn snapshot(dir: &Path) -> BTreeMap<PathBuf, (Vec<u8>, SystemTime)> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            let meta = e.metadata().unwrap();
            if meta.is_dir() {
                stack.push(p);
            } else {
                files.insert(p.clone(), (std::fs::read(&p).unwrap(), meta.modified().unwrap()));
            }
        }
    }
    files
}

/// Two snapshots hold the same files with the same bytes and modification times.
pub fn assert_untouched(
    before: &BTreeMap<PathBuf, (Vec<u8>, SystemTime)>,
    after: &BTreeMap<PathBuf, (Vec<u8>, SystemTime)>,
    what: &str,
) {
    let names = |s: &BTreeMap<PathBuf, _>| s.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(before), names(after), "{what}: the set of files changed");
    for (p, (bytes, mtime)) in before {
        let (b, m) = &after[p];
        assert!(bytes == b, "{what}: {} was rewritten with other bytes", p.display());
        assert_eq!(mtime, m, "{what}: {} was rewritten (mtime changed)", p.display());
    }
}

/// Every visible Parquet file under `dir` opens and reads completely.
pub fn assert_no_truncated_parquet(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if p.is_dir() {
            assert_no_truncated_parquet(&p);
        } else if name.ends_with(".parquet") && !name.starts_with('.') {
            let file = std::fs::File::open(&p).unwrap();
            assert!(
                ParquetReader::new(file).finish().is_ok(),
                "truncated or unreadable: {}",
                p.display()
            );
        }
    }
}

/// Pseudo-random delays in [lo, hi) ms (a fixed LCG: reproducible test, varied interruption points).
pub fn delays(seed: u64, n: usize, lo: u64, hi: u64) -> Vec<u64> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (x >> 33) % (hi - lo)
        })
        .collect()
}
