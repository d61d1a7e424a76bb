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
    /// A line for the person running it (warnings, interruptions, resumes: shown even when
    /// quiet).
    fn notice(&mut self, text: &str);
    /// A line about what the run is doing, for someone watching (not shown when quiet).
    fn status(&mut self, _text: &str) {}
    /// Work after the last unit (the Sobol' bootstrap) begins: `total` steps of `what`. Returns
    /// what to call, from any thread, with each number of steps done.
    fn phase(&mut self, _total: u64, _what: &'static str) -> Tick {
        Box::new(|_| {})
    }
    /// The work announced by [`Observer::phase`] is done.
    fn end_phase(&mut self) {}
}

/// Counts steps of a phase from any thread (see [`Observer::phase`]).
pub type Tick = Box<dyn Fn(u64) + Send + Sync>;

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
    quiet: bool,
}

impl TerminalProgress {
    pub fn new(quiet: bool) -> Self {
        TerminalProgress {
            bar: indicatif::ProgressBar::hidden(),
            show_bar: !quiet && std::io::stderr().is_terminal(),
            quiet,
        }
    }
}

impl Observer for TerminalProgress {
    fn start(&mut self, total: u64, done: u64, unit: &'static str) {
        if !self.show_bar {
            return;
        }
        let bar = indicatif::ProgressBar::new(total);
        // Rate and ETA from the work of this process only: after a resume the units done before
        // are on the bar but took no time here.
        let since_start = move |state: &indicatif::ProgressState| {
            let work = state.pos().saturating_sub(done);
            let seconds = state.elapsed().as_secs_f64();
            (work > 0 && seconds > 0.0).then(|| work as f64 / seconds)
        };
        let template = format!(
            "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{human_pos}}/{{human_len}} {unit}  {{rate}}  ETA {{left}}"
        );
        let style = indicatif::ProgressStyle::with_template(&template)
            .expect("a valid template")
            .with_key(
                "rate",
                move |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = match since_start(state) {
                        Some(rate) => write!(w, "{}/s", rounded_rate(rate)),
                        None => write!(w, "–/s"),
                    };
                },
            )
            .with_key(
                "left",
                move |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let left = state.len().unwrap_or(0).saturating_sub(state.pos());
                    let _ = match since_start(state) {
                        Some(rate) => write!(w, "{}", clock(left as f64 / rate)),
                        None => write!(w, "–"),
                    };
                },
            );
        bar.set_style(style);
        bar.set_position(done);
        self.bar = bar;
    }

    fn advance(&mut self, n: u64) {
        self.bar.inc(n);
    }

    fn finish(&mut self, _completed: bool) {
        // Cleared either way, so that what follows (the interruption notice, the summary) starts
        // on a line of its own; the notice says how far the run got.
        self.bar.finish_and_clear();
    }

    fn notice(&mut self, text: &str) {
        self.bar.suspend(|| eprintln!("{text}"));
    }

    fn status(&mut self, text: &str) {
        if !self.quiet {
            self.notice(text);
        }
    }

    fn phase(&mut self, total: u64, what: &'static str) -> Tick {
        if !self.show_bar {
            return Box::new(|_| {});
        }
        let bar = indicatif::ProgressBar::new(total);
        let template = format!("{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{percent:>3}} % {what}  ETA {{left}}");
        let style = indicatif::ProgressStyle::with_template(&template)
            .expect("a valid template")
            .with_key(
                "left",
                |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let seconds = state.elapsed().as_secs_f64();
                    let left = state.len().unwrap_or(0).saturating_sub(state.pos());
                    // The first second is too early to tell (the scalar objectives go faster than
                    // the spectrum).
                    let _ = if state.pos() > 0 && seconds >= 1.0 {
                        write!(w, "{}", clock(left as f64 * seconds / state.pos() as f64))
                    } else {
                        write!(w, "–")
                    };
                },
            );
        bar.set_style(style);
        self.bar = bar.clone();
        Box::new(move |n| bar.inc(n))
    }

    fn end_phase(&mut self) {
        // Drawn once at 100 % (the bar redraws at most a few times a second), then cleared.
        self.bar.finish();
        self.bar.finish_and_clear();
    }
}

/// A rate for people: whole units with thousands separators from 10/s up (`184,160`), one
/// decimal from 1/s (`2.4`), two below (`0.37`).
pub fn rounded_rate(rate: f64) -> String {
    if !rate.is_finite() || rate < 0.0 {
        return "–".to_owned();
    }
    if rate >= 10.0 {
        thousands(rate.round() as u64)
    } else if rate >= 1.0 {
        format!("{rate:.1}")
    } else {
        format!("{rate:.2}")
    }
}

/// A count with thousands separators, as the bar writes its position: `1,622,016`.
pub fn thousands(n: u64) -> String {
    indicatif::HumanCount(n).to_string()
}

/// Seconds as `42s`, `3m 05s` or `2h 07m`.
fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m {:02}s", s / 60, s % 60),
        _ => format!("{}h {:02}m", s / 3600, (s % 3600) / 60),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_are_rounded_for_people() {
        assert_eq!(rounded_rate(184_160.011_1), "184,160");
        assert_eq!(rounded_rate(9_411_216_811.576_2), "9,411,216,812");
        assert_eq!(rounded_rate(999.6), "1,000");
        assert_eq!(rounded_rate(12.4), "12");
        assert_eq!(rounded_rate(2.44), "2.4");
        assert_eq!(rounded_rate(0.374), "0.37");
        assert_eq!(rounded_rate(f64::NAN), "–");
        assert_eq!(thousands(1_622_016), "1,622,016");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(0), "0");
        assert_eq!(clock(0.4), "0s");
        assert_eq!(clock(185.0), "3m 05s");
        assert_eq!(clock(7620.0), "2h 07m");
    }
}
