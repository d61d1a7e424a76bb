//! A minimal Chrome DevTools Protocol client for integration tests.
//!
//! Drives headless Chromium over `--remote-debugging-pipe`: commands go to the
//! browser's fd 3 and responses/events come back on its fd 4, each message a
//! JSON object terminated by a NUL byte. No network port is opened.
#![allow(dead_code)]

use std::fs::{self, File};
use std::io::{self, BufRead, BufReader, PipeWriter, Write};
use std::os::fd::AsRawFd;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::thread;
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// How long a single CDP command may take before the browser is declared stuck.
const COMMAND_TIMEOUT: Duration = Duration::from_secs(20);
/// How long page loading may take in [`Browser::launch`].
const LOAD_TIMEOUT: Duration = Duration::from_secs(20);
/// How long [`Drop`] waits for a graceful `Browser.close` before killing.
const CLOSE_TIMEOUT: Duration = Duration::from_secs(5);
/// Interval between evaluations in [`Browser::wait_for`].
const POLL_INTERVAL: Duration = Duration::from_millis(50);
/// Number of intermediate mouse moves in [`Browser::drag`].
const DRAG_STEPS: u32 = 5;

/// Distinguishes profiles of browsers launched by the same process.
static PROFILE_COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A headless Chromium child process with an attached page session.
pub struct Browser {
    child: Child,
    commands: Option<PipeWriter>,
    messages: Receiver<Value>,
    next_id: u64,
    session_id: String,
    log_path: PathBuf,
}

impl Browser {
    /// Launches `program` (e.g. "chromium") headless with --remote-debugging-pipe, a fresh
    /// --user-data-dir under `profile_dir`, window `width`x`height`, and opens `url` (file://...).
    /// Attaches to the page target and waits until `document.readyState == "complete"`.
    pub fn launch(program: &str, profile_dir: &Path, url: &str, width: u32, height: u32) -> Result<Browser, String> {
        let n = PROFILE_COUNTER.fetch_add(1, Ordering::Relaxed);
        let user_data = profile_dir.join(format!("chromium-{}-{n}", std::process::id()));
        if user_data.exists() {
            fs::remove_dir_all(&user_data).map_err(|e| format!("cannot clear {}: {e}", user_data.display()))?;
        }
        fs::create_dir_all(&user_data).map_err(|e| format!("cannot create {}: {e}", user_data.display()))?;
        let log_path = user_data.with_extension("log");
        let log = File::create(&log_path).map_err(|e| format!("cannot create {}: {e}", log_path.display()))?;

        let (cmd_read, cmd_write) = io::pipe().map_err(|e| format!("pipe: {e}"))?;
        let (resp_read, resp_write) = io::pipe().map_err(|e| format!("pipe: {e}"))?;
        let child_in = cmd_read.as_raw_fd();
        let child_out = resp_write.as_raw_fd();

        let mut command = Command::new(program);
        command
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--remote-debugging-pipe",
            ])
            .arg(format!("--user-data-dir={}", user_data.display()))
            .arg(format!("--window-size={width},{height}"))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(log)
            // Own process group, so that helper processes can be killed together.
            .process_group(0);
        // SAFETY: the closure only calls async-signal-safe functions (fcntl, dup2).
        unsafe {
            command.pre_exec(move || map_pipe_fds(child_in, child_out));
        }
        let child = command.spawn().map_err(|e| format!("cannot start {program}: {e}"))?;
        // The child has its own copies; closing ours lets the reader see EOF when it exits.
        drop(cmd_read);
        drop(resp_write);

        let (sender, messages) = mpsc::channel();
        thread::Builder::new()
            .name("cdp-reader".into())
            .spawn(move || read_messages(resp_read, &sender))
            .map_err(|e| format!("cannot start reader thread: {e}"))?;

        // From here on, Drop cleans up the child if anything fails.
        let mut browser = Browser {
            child,
            commands: Some(cmd_write),
            messages,
            next_id: 0,
            session_id: String::new(),
            log_path,
        };
        browser.attach(width, height)?;
        browser.navigate(url)?;
        Ok(browser)
    }

    /// Runtime.evaluate with returnByValue=true, awaitPromise=true; returns the value, or Err
    /// with the exception text when the script threw.
    pub fn eval(&mut self, expression: &str) -> Result<Value, String> {
        self.try_eval(expression)?
    }

    /// Polls `expression` (a JS boolean expression) every 50 ms until true or `timeout` passes.
    pub fn wait_for(&mut self, expression: &str, timeout: Duration) -> Result<(), String> {
        let deadline = Instant::now() + timeout;
        let wrapped = format!("!!({expression})");
        loop {
            let outcome = self.try_eval(&wrapped)?;
            if outcome == Ok(Value::Bool(true)) {
                return Ok(());
            }
            if Instant::now() >= deadline {
                let last = match outcome {
                    Ok(value) => format!("last value {value}"),
                    Err(e) => format!("last exception: {e}"),
                };
                return Err(format!(
                    "timed out after {timeout:?} waiting for `{expression}` ({last})"
                ));
            }
            thread::sleep(POLL_INTERVAL);
        }
    }

    /// Input.dispatchMouseEvent mouseMoved at CSS pixel (x, y) of the viewport.
    pub fn hover(&mut self, x: f64, y: f64) -> Result<(), String> {
        self.mouse("mouseMoved", x, y, "none", 0)
    }

    /// mouseMoved, mousePressed, mouseReleased (left button, clickCount 1) at (x, y).
    pub fn click(&mut self, x: f64, y: f64) -> Result<(), String> {
        self.mouse("mouseMoved", x, y, "none", 0)?;
        self.mouse("mousePressed", x, y, "left", 1)?;
        self.mouse("mouseReleased", x, y, "left", 0)
    }

    /// Press at (x0,y0), move in a few steps with the left button held (buttons=1), release
    /// at (x1,y1): a drag, for brushing a rectangle.
    pub fn drag(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) -> Result<(), String> {
        self.mouse("mouseMoved", x0, y0, "none", 0)?;
        self.mouse("mousePressed", x0, y0, "left", 1)?;
        for step in 1..=DRAG_STEPS {
            let t = f64::from(step) / f64::from(DRAG_STEPS);
            self.mouse("mouseMoved", x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, "left", 1)?;
        }
        self.mouse("mouseReleased", x1, y1, "left", 0)
    }

    /// The viewport centre of the first element matching a CSS selector (scrolled into view
    /// first with `element.scrollIntoView({block: "center"})`), via getBoundingClientRect.
    pub fn centre_of(&mut self, selector: &str) -> Result<(f64, f64), String> {
        let quoted = Value::from(selector).to_string();
        self.centre_of_element(&format!("document.querySelector({quoted})"))
            .map_err(|e| e.replace("the element", &format!("`{selector}`")))
    }

    /// The same for the element a JavaScript expression evaluates to.
    pub fn centre_of_element(&mut self, expression: &str) -> Result<(f64, f64), String> {
        let script = format!(
            "(() => {{
                const el = {expression};
                if (!el) return null;
                el.scrollIntoView({{block: 'center', inline: 'center'}});
                const r = el.getBoundingClientRect();
                return [r.left + r.width / 2, r.top + r.height / 2];
            }})()"
        );
        let value = self.eval(&script)?;
        match (
            value.get(0).and_then(Value::as_f64),
            value.get(1).and_then(Value::as_f64),
        ) {
            (Some(x), Some(y)) => Ok((x, y)),
            _ if value.is_null() => Err("no such element: the element".to_owned()),
            _ => Err(format!("unexpected bounding box for the element: {value}")),
        }
    }

    /// Finds (or creates) a page target, attaches to it and fixes the viewport size.
    fn attach(&mut self, width: u32, height: u32) -> Result<(), String> {
        let targets = self.call("Target.getTargets", json!({}), false)?;
        let existing = targets["targetInfos"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|t| t["type"] == "page")
            .and_then(|t| t["targetId"].as_str())
            .map(str::to_owned);
        let target_id = match existing {
            Some(id) => id,
            None => {
                let created = self.call("Target.createTarget", json!({"url": "about:blank"}), false)?;
                created["targetId"]
                    .as_str()
                    .ok_or_else(|| format!("Target.createTarget returned {created}"))?
                    .to_owned()
            }
        };
        let attached = self.call(
            "Target.attachToTarget",
            json!({"targetId": target_id, "flatten": true}),
            false,
        )?;
        self.session_id = attached["sessionId"]
            .as_str()
            .ok_or_else(|| format!("Target.attachToTarget returned {attached}"))?
            .to_owned();
        // Pin the CSS viewport so coordinates do not depend on window decorations or DPI.
        self.call(
            "Emulation.setDeviceMetricsOverride",
            json!({"width": width, "height": height, "deviceScaleFactor": 1, "mobile": false}),
            true,
        )?;
        Ok(())
    }

    /// Navigates the page session to `url` and waits for the load to complete.
    fn navigate(&mut self, url: &str) -> Result<(), String> {
        let nav = self.call("Page.navigate", json!({"url": url}), true)?;
        if let Some(error) = nav["errorText"].as_str().filter(|e| !e.is_empty()) {
            return Err(format!("cannot open {url}: {error}"));
        }
        // Page.navigate answers once the navigation commits; the old about:blank document
        // (already "complete") must not be mistaken for the new one.
        let loaded = if url == "about:blank" {
            "document.readyState === 'complete'"
        } else {
            "location.href !== 'about:blank' && document.readyState === 'complete'"
        };
        self.wait_for(loaded, LOAD_TIMEOUT)
            .map_err(|e| format!("loading {url}: {e}"))
    }

    /// Evaluates in the page; the outer error is a transport failure, the inner one a JS
    /// exception.
    fn try_eval(&mut self, expression: &str) -> Result<Result<Value, String>, String> {
        let reply = self.call(
            "Runtime.evaluate",
            json!({"expression": expression, "returnByValue": true, "awaitPromise": true}),
            true,
        )?;
        if let Some(details) = reply.get("exceptionDetails") {
            let text = details["exception"]["description"]
                .as_str()
                .or_else(|| details["text"].as_str())
                .unwrap_or("unknown exception");
            return Ok(Err(format!("`{expression}` threw: {text}")));
        }
        Ok(Ok(reply["result"].get("value").cloned().unwrap_or(Value::Null)))
    }

    /// Dispatches one mouse event to the page.
    fn mouse(&mut self, kind: &str, x: f64, y: f64, button: &str, buttons: u8) -> Result<(), String> {
        let mut params = json!({"type": kind, "x": x, "y": y, "button": button, "buttons": buttons});
        if kind != "mouseMoved" {
            params["clickCount"] = json!(1);
        }
        self.call("Input.dispatchMouseEvent", params, true).map(drop)
    }

    /// Sends one command (to the page session if `in_page`) and waits for its result.
    fn call(&mut self, method: &str, params: Value, in_page: bool) -> Result<Value, String> {
        self.call_within(method, params, in_page, COMMAND_TIMEOUT)
    }

    /// Like [`Browser::call`], giving up after `timeout`.
    fn call_within(&mut self, method: &str, params: Value, in_page: bool, timeout: Duration) -> Result<Value, String> {
        self.next_id += 1;
        let id = self.next_id;
        let mut message = json!({"id": id, "method": method, "params": params});
        if in_page {
            message["sessionId"] = Value::from(self.session_id.as_str());
        }
        let mut bytes = message.to_string().into_bytes();
        bytes.push(0);
        let writer = self
            .commands
            .as_mut()
            .ok_or_else(|| "browser pipe already closed".to_owned())?;
        writer
            .write_all(&bytes)
            .map_err(|e| format!("{method}: cannot write to browser: {e}{}", self.log_hint()))?;

        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let reply = match self.messages.recv_timeout(left) {
                Ok(reply) => reply,
                Err(RecvTimeoutError::Timeout) => {
                    return Err(format!("{method}: no reply within {timeout:?}{}", self.log_hint()));
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(format!("{method}: browser closed the pipe{}", self.log_hint()));
                }
            };
            // Events have no "id"; replies to other ids are stale (e.g. after a timeout).
            if reply["id"].as_u64() != Some(id) {
                continue;
            }
            if let Some(error) = reply.get("error") {
                return Err(format!("{method} failed: {error}"));
            }
            return Ok(reply.get("result").cloned().unwrap_or(Value::Null));
        }
    }

    /// Points at chromium's stderr log for diagnosis.
    fn log_hint(&self) -> String {
        format!(" (chromium log: {})", self.log_path.display())
    }

    /// Whether the child has exited, without reaping it (so its pid stays reserved).
    fn has_exited(&self) -> bool {
        let pid: libc::id_t = self.child.id();
        // SAFETY: an all-zero siginfo_t is valid; waitid only writes into it.
        let mut info: libc::siginfo_t = unsafe { std::mem::zeroed() };
        // SAFETY: plain syscall on our own child; WNOWAIT leaves it waitable.
        let rc = unsafe {
            libc::waitid(
                libc::P_PID,
                pid,
                &mut info,
                libc::WEXITED | libc::WNOHANG | libc::WNOWAIT,
            )
        };
        // SAFETY: si_pid is meaningful after a successful waitid.
        rc != 0 || unsafe { info.si_pid() } != 0
    }
}

impl Drop for Browser {
    /// Asks the browser to close, kills its process group if needed, and reaps it.
    fn drop(&mut self) {
        if !self.has_exited() && self.commands.is_some() {
            let _ = self.call_within("Browser.close", json!({}), false, CLOSE_TIMEOUT);
        }
        self.commands = None;
        let deadline = Instant::now() + CLOSE_TIMEOUT;
        while !self.has_exited() && Instant::now() < deadline {
            thread::sleep(Duration::from_millis(20));
        }
        // The leader is alive or a zombie, so its process group id cannot have been reused.
        if let Ok(pgid) = libc::pid_t::try_from(self.child.id()) {
            // SAFETY: signals only the group created for this child.
            unsafe {
                libc::kill(-pgid, libc::SIGKILL);
            }
        }
        let _ = self.child.wait();
    }
}

/// In the forked child: places `input` at fd 3 and `output` at fd 4, inheritable across exec.
fn map_pipe_fds(input: i32, output: i32) -> io::Result<()> {
    // Move both ends out of the way first, so neither dup2 can clobber the other
    // (or be a no-op that keeps FD_CLOEXEC) when a pipe end already sits at 3 or 4.
    let check = |fd: i32| {
        if fd < 0 {
            Err(io::Error::last_os_error())
        } else {
            Ok(fd)
        }
    };
    // SAFETY: fcntl and dup2 are async-signal-safe and touch only descriptors.
    unsafe {
        let input = check(libc::fcntl(input, libc::F_DUPFD_CLOEXEC, 10))?;
        let output = check(libc::fcntl(output, libc::F_DUPFD_CLOEXEC, 10))?;
        check(libc::dup2(input, 3))?;
        check(libc::dup2(output, 4))?;
    }
    Ok(())
}

/// Reader thread: splits the browser's output on NUL and forwards parsed JSON messages.
fn read_messages(pipe: io::PipeReader, sender: &mpsc::Sender<Value>) {
    let mut reader = BufReader::new(pipe);
    let mut buf = Vec::new();
    loop {
        buf.clear();
        match reader.read_until(0, &mut buf) {
            Ok(0) | Err(_) => return,
            Ok(_) => {}
        }
        if buf.last() == Some(&0) {
            buf.pop();
        }
        if let Ok(message) = serde_json::from_slice::<Value>(&buf)
            && sender.send(message).is_err()
        {
            return;
        }
    }
}
