//! Ctrl-C: a run stops at its next unit of work, checkpoints, and exits with status 130.
//!
//! The handler (SIGINT, as a terminal sends it) only sets a flag;
//! the loop of [`super::engine::drive`] reads it between units, so the unit in flight is finished
//! and folded, and nothing computed is lost.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Install the handler (once per process; later calls do nothing).
pub fn install() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // A process that cannot install it (another handler is set) still runs; it just cannot
        // stop cleanly.
        let _ = ctrlc::set_handler(request);
    });
}

/// Ask the run to stop at its next unit (what the handler does; also for embedding programs).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Forget an earlier request, before a new run in the same process (embedding programs).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
