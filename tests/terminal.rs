//! What a person sees in a terminal: the progress bar on a pseudo-terminal (util-linux `script`),
//! Ctrl-C as the terminal sends it (SIGINT to the foreground process), then `--resume`.
//!
//! Checked: rates are whole numbers with thousands separators (`433,114/s`, not
//! `433,114.0111/s`); after a resume the rate counts this process's work only (not the units the
//! checkpoint already held, which made it 10⁹/s with `ETA 0s`); the interruption notice starts on a
//! line of its own (not glued to the bar, `ETA 0sinterrupted:`); `--quiet` shows no bar.

mod common;

use common::*;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn has_script() -> bool {
    Command::new("script")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// `seatopt ARGS` on a pseudo-terminal, its terminal output recorded in `log`.
///
/// `script` starts the command through `$SHELL -c`; Debian's `/bin/sh` (dash) forks for it
/// instead of replacing itself, so the command is `exec`ed and `SHELL` pinned to `/bin/sh`, the
/// shell a bare CI machine has.
fn on_terminal(args: &str, log: &Path, cwd: &Path) -> Child {
    Command::new("script")
        .args([
            "-qfec",
            &format!("exec {} {args}", env!("CARGO_BIN_EXE_seatopt")),
            log.to_str().unwrap(),
        ])
        .env("SHELL", "/bin/sh")
        .current_dir(cwd)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

fn children(pid: u32) -> Vec<u32> {
    std::fs::read_to_string(format!("/proc/{pid}/task/{pid}/children"))
        .unwrap_or_default()
        .split_whitespace()
        .filter_map(|c| c.parse().ok())
        .collect()
}

/// The seatopt process under `script`, searched among all its descendants by name.
fn seatopt_under(script: &Child) -> Option<u32> {
    let mut todo = children(script.id());
    while let Some(pid) = todo.pop() {
        let name = std::fs::read_to_string(format!("/proc/{pid}/comm")).unwrap_or_default();
        if name.trim() == "seatopt" {
            return Some(pid);
        }
        todo.extend(children(pid));
    }
    None
}

/// Ctrl-C as a terminal delivers it: SIGINT to seatopt's process group (the pty's foreground
/// group), not to one pid.
fn ctrl_c(script: &Child) {
    let pid = seatopt_under(script).expect("seatopt runs under script");
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    // Field 5 (after the parenthesised command name) is the process group.
    let pgid: u32 = stat
        .rsplit_once(')')
        .unwrap()
        .1
        .split_whitespace()
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        Command::new("kill")
            .args(["-INT", "--", &format!("-{pgid}")])
            .status()
            .unwrap()
            .success()
    );
}

/// Runs until the log shows `samples` progress at least twice, then sends SIGINT to seatopt.
fn interrupt_when_running(mut script: Child, log: &Path) -> String {
    let t0 = Instant::now();
    loop {
        let text = std::fs::read_to_string(log).unwrap_or_default();
        if text.matches("/s  ETA").count() >= 3 {
            break;
        }
        assert!(
            script.try_wait().unwrap().is_none(),
            "the run ended before it was interrupted: {text}"
        );
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "no progress bar in 60 s: {text}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    ctrl_c(&script);
    let t0 = Instant::now();
    while script.try_wait().unwrap().is_none() {
        assert!(t0.elapsed() < Duration::from_secs(60), "no exit within 60 s of Ctrl-C");
        std::thread::sleep(Duration::from_millis(50));
    }
    std::fs::read_to_string(log).unwrap()
}

/// Every rate on the bar: the text before `/s  ETA`, back to the previous space.
fn rates(text: &str) -> Vec<String> {
    text.split("/s  ETA")
        .filter_map(|before| before.rsplit(' ').next())
        .filter(|r| !r.is_empty() && r.chars().all(|c| c.is_ascii_digit() || c == ',' || c == '.'))
        .map(str::to_owned)
        .collect()
}

fn rate_value(r: &str) -> f64 {
    r.replace(',', "").parse().unwrap()
}

#[test]
fn progress_rates_resume_and_ctrl_c_on_a_terminal() {
    if !has_script() {
        eprintln!("SKIPPED: util-linux `script` (a pseudo-terminal) is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    // Big enough to be interrupted twice on a fast host (about 400 000 samples/s on 2 threads).
    let study = write_study(
        dir.path(),
        "p.toml",
        &study_text("population.toml", &[("size = 2000", "size = 20000000")]),
    );
    let args = format!("run {} --out out --no-plots", study.display());

    let log = dir.path().join("first.log");
    let first = interrupt_when_running(on_terminal(&args, &log, dir.path()), &log);
    let shown = rates(&first);
    assert!(!shown.is_empty(), "no rate on the bar: {first}");
    for r in &shown {
        assert!(!r.contains('.') || rate_value(r) < 10.0, "rate {r}/s is not rounded");
    }
    let at = first
        .find("interrupted:")
        .unwrap_or_else(|| panic!("no interruption notice: {first}"));
    let before = &first[..at];
    assert!(
        before.ends_with('\n') || before.ends_with("\x1b[2K") || before.ends_with('\r'),
        "the notice is glued to the bar: {:?}",
        &before[before.len().saturating_sub(80)..]
    );
    assert!(dir.path().join("out/checkpoint.json").exists());
    let first_rate = rate_value(shown.last().unwrap());

    let log = dir.path().join("second.log");
    let second = interrupt_when_running(on_terminal(&format!("{args} --resume"), &log, dir.path()), &log);
    assert!(second.contains("resuming from"), "{second}");
    let resumed = rates(&second);
    let last = rate_value(resumed.last().expect("a rate after the resume"));
    // The rate counts this process's samples: the same order as before the interruption, not the
    // checkpoint's samples divided by a second of this run.
    assert!(
        last < 5.0 * first_rate && last > first_rate / 5.0,
        "rate after resume {last}/s against {first_rate}/s before"
    );
    assert!(second.contains("interrupted:"), "{second}");

    // --quiet: no bar at all, the notice still shown.
    let log = dir.path().join("quiet.log");
    let mut quiet = on_terminal(&format!("{args} --resume --quiet"), &log, dir.path());
    std::thread::sleep(Duration::from_millis(1500));
    ctrl_c(&quiet);
    quiet.wait().unwrap();
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(!text.contains("/s  ETA"), "a bar with --quiet: {text}");
    assert!(
        text.contains("interrupted:"),
        "the notice is shown even when quiet: {text}"
    );
}

/// The Sobol' bootstrap after the last row has a bar of its own (it took 15 s of silence at 100 %
/// before): the log shows it counting up to 100 %, and the indices follow.
#[test]
fn the_sensitivity_bootstrap_shows_its_progress() {
    if !has_script() {
        eprintln!("SKIPPED: util-linux `script` (a pseudo-terminal) is not installed");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(
        dir.path(),
        "s.toml",
        &study_text("sensitivity.toml", &[("bootstrap = 200", "bootstrap = 1000")]),
    );
    let log = dir.path().join("s.log");
    let mut run = on_terminal(
        &format!("run {} --out out --no-plots", study.display()),
        &log,
        dir.path(),
    );
    assert!(run.wait().unwrap().success());
    let text = std::fs::read_to_string(&log).unwrap();
    let phase: Vec<&str> = text
        .split(['\r', '\n'])
        .filter(|l| l.contains("bootstrap of the Sobol' indices"))
        .collect();
    assert!(!phase.is_empty(), "no bootstrap bar: {text}");
    let percent = |l: &str| -> Option<u32> { l.split(" % ").next()?.rsplit(' ').next()?.parse().ok() };
    let shown: Vec<u32> = phase.iter().filter_map(|l| percent(l)).collect();
    assert!(shown.windows(2).all(|w| w[0] <= w[1]), "{shown:?}");
    assert_eq!(shown.last(), Some(&100), "{shown:?}");
    let after = &text[text.rfind("bootstrap of the Sobol' indices").unwrap()..];
    assert!(after.contains("wrote out/sobol.parquet"), "{after}");
}
