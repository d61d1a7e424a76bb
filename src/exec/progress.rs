//! Who hears about a run while it goes: the progress bar, and notices (resuming, interrupted,
//! warnings).

use std::io::IsTerminal as _;

/// Receives a run's progress (on the thread that drives it).
pub trait Observer {
    /// The run starts: `total` units of work of which `done` were done before (a resume).
    fn start(&mut self, total: u64, done: u64, unit: &'static str);
    /// `n` more units done.
    fn advance(&mut self, n: u64);
    /// The loop ended, `completed` or stopped early.
    fn finish(&mut self, completed: bool);
    /// A line for the person running it.
    fn notice(&mut self, text: &str);
}

/// Hears nothing (library callers that want only the report).
#[derive(Debug, Default)]
pub struct Silent;

impl Observer for Silent {
    fn start(&mut self, _: u64, _: u64, _: &'static str) {}
    fn advance(&mut self, _: u64) {}
    fn finish(&mut self, _: bool) {}
    fn notice(&mut self, _: &str) {}
}

/// The CLI's observer: a progress bar with rate and ETA on stderr when stderr is a terminal (and
/// the run is not `--quiet`), notices on stderr always.
pub struct TerminalProgress {
    bar: indicatif::ProgressBar,
    show_bar: bool,
}

impl TerminalProgress {
    pub fn new(quiet: bool) -> Self {
        TerminalProgress {
            bar: indicatif::ProgressBar::hidden(),
            show_bar: !quiet && std::io::stderr().is_terminal(),
        }
    }
}

impl Observer for TerminalProgress {
    fn start(&mut self, total: u64, done: u64, unit: &'static str) {
        if !self.show_bar {
            return;
        }
        let bar = indicatif::ProgressBar::new(total);
        let template = format!(
            "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{human_pos}}/{{human_len}} {unit}  {{per_sec}}  ETA {{eta}}"
        );
        bar.set_style(indicatif::ProgressStyle::with_template(&template).expect("a valid template"));
        bar.set_position(done);
        bar.reset_eta();
        self.bar = bar;
    }

    fn advance(&mut self, n: u64) {
        self.bar.inc(n);
    }

    fn finish(&mut self, completed: bool) {
        if completed {
            self.bar.finish_and_clear();
        } else {
            self.bar.abandon();
        }
    }

    fn notice(&mut self, text: &str) {
        self.bar.suspend(|| eprintln!("{text}"));
    }
}
