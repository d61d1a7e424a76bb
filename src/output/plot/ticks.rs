//! Tick choice and number formatting. Linear axes get "nice" steps (1, 2, 2.5 or 5 × 10ⁿ) giving
//! the interval count nearest a target, each label printed with as many decimals as the step needs
//! (exponential from 1e7 up or for steps below 1e-4). Logarithmic axes label decades over wide
//! ranges, 1-2-5 over up to about 2.5 decades and every mantissa over shorter spans, with unlabelled
//! minor grid lines at the other mantissas.

use super::frame::Axis;
use super::text::{TICK_FONT_PX, text_width};

/// Tick positions in data units: labelled major ticks (an empty label draws the grid line only)
/// and unlabelled minor grid lines.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Ticks {
    pub(super) major: Vec<(f64, String)>,
    pub(super) minor: Vec<f64>,
}

impl Ticks {
    pub(super) fn max_label_width(&self) -> i32 {
        self.major
            .iter()
            .map(|(_, s)| text_width(s, TICK_FONT_PX))
            .max()
            .unwrap_or(0)
    }
}

pub(super) fn tick_target(length_px: i32, spacing_px: i32) -> usize {
    (length_px / spacing_px).max(2) as usize
}

pub(super) fn axis_ticks(axis: &Axis, target: usize) -> Ticks {
    if axis.log {
        log_ticks(axis.lo, axis.hi, target)
    } else {
        linear_ticks(axis.lo, axis.hi, target)
    }
}

/// A "nice" step (1, 2, 2.5 or 5 times a power of ten) giving the interval count nearest `target`.
fn nice_step(span: f64, target: usize) -> f64 {
    let target = target.max(1) as f64;
    let mag = 10f64.powf((span / target).log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .min_by(|a, b| ((span / a) - target).abs().total_cmp(&((span / b) - target).abs()))
        .unwrap_or(mag)
}

pub(super) fn linear_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    let span = hi - lo;
    if !(span.is_finite() && span > 0.0) {
        return Ticks::default();
    }
    let step = nice_step(span, target);
    let decimals = decimals_for_step(step);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let major = (first..=last)
        .map(|k| {
            let v = if k == 0 { 0.0 } else { k as f64 * step };
            (v, format_linear(v, step, decimals))
        })
        .collect();
    Ticks {
        major,
        minor: Vec::new(),
    }
}

/// Decimals needed to print multiples of `step` exactly (0.25 → 2, 5 → 0).
fn decimals_for_step(step: f64) -> usize {
    let mut d = 0;
    let mut s = step;
    while d < 12 && (s - s.round()).abs() > 1e-6 * s.abs().max(1.0) {
        s *= 10.0;
        d += 1;
    }
    d
}

fn format_linear(v: f64, step: f64, decimals: usize) -> String {
    if v != 0.0 && (v.abs() >= 1e7 || step < 1e-4) {
        return format_sci(v);
    }
    let s = format!("{v:.decimals$}");
    // "-0.0" reads as a different number from "0.0".
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

fn format_sci(v: f64) -> String {
    // Rust's shortest exponential form: 2.5e-5, 1e7.
    format!("{v:e}")
}

/// A value on a log axis: plain decimals between 1e-4 and 1e7, exponential outside.
fn format_log(v: f64) -> String {
    if !(1e-4..1e7).contains(&v.abs()) {
        return format_sci(v);
    }
    let decimals = (-(v.abs().log10() + 1e-9).floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

fn log_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Ticks::default();
    }
    let in_range = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let d0 = lo.log10().floor() as i32;
    let d1 = hi.log10().ceil() as i32;
    let mut candidates: Vec<(f64, u32)> = Vec::new(); // (value, mantissa 1..9)
    for d in d0..=d1 {
        for m in 1..=9u32 {
            let v = f64::from(m) * 10f64.powi(d);
            if in_range(v) {
                candidates.push((v, m));
            }
        }
    }
    let decades = candidates.iter().filter(|(_, m)| *m == 1).count();
    let span_decades = (hi / lo).log10();
    // Which mantissas get a label: decades over wide ranges, 1-2-5 over up to ~2.5 decades, and
    // every integer mantissa when even 1-2-5 would leave fewer than three labels.
    let labelled: &[u32] = if span_decades > 2.5 && decades >= 2 {
        &[1]
    } else if candidates.iter().filter(|(_, m)| matches!(m, 1 | 2 | 5)).count() >= 3 {
        &[1, 2, 5]
    } else {
        &[1, 2, 3, 4, 5, 6, 7, 8, 9]
    };
    let decades_only = labelled.len() == 1;
    // Thin decade labels over very wide ranges.
    let every = if decades_only {
        decades.div_ceil(target.max(2)).max(1)
    } else {
        1
    };
    let mut major = Vec::new();
    let mut minor = Vec::new();
    let mut decade_index = 0usize;
    for (v, m) in candidates {
        if labelled.contains(&m) {
            if decades_only {
                let label = if decade_index.is_multiple_of(every) {
                    format_log(v)
                } else {
                    String::new()
                };
                decade_index += 1;
                major.push((v, label));
            } else {
                major.push((v, format_log(v)));
            }
        } else {
            minor.push(v);
        }
    }
    Ticks { major, minor }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice_numbers() {
        let t = linear_ticks(0.5, 20.0, 8);
        let v: Vec<f64> = t.major.iter().map(|p| p.0).collect();
        assert_eq!(v, vec![2.5, 5.0, 7.5, 10.0, 12.5, 15.0, 17.5, 20.0]);
        assert_eq!(t.major[1].1, "5.0");
        let t = linear_ticks(-0.03, 0.61, 6);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["0.0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6"]);
        assert_eq!(nice_step(2.6, 5), 0.5);
        let t = linear_ticks(-1.0e-3, 1.0e-3, 4);
        assert!(t.major.iter().any(|p| p.1 == "0.0000" || p.1 == "0"), "{t:?}");
        assert_eq!(format_linear(2.5e7, 5e6, 0), "2.5e7");
    }

    #[test]
    fn log_ticks_label_decades() {
        let t = log_ticks(0.5, 200.0, 8);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["1", "10", "100"]);
        assert!(t.minor.contains(&0.5) && t.minor.iter().any(|v| (v - 20.0).abs() < 1e-9));
        // Under one decade the 1-2-5 values are labelled.
        let t = log_ticks(1.5, 9.0, 8);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["2", "3", "4", "5", "6", "7", "8", "9"]);
        // Up to about 2.5 decades: 1-2-5.
        let t = log_ticks(0.8, 30.0, 8);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["1", "2", "5", "10", "20"]);
        // Many decades: every other decade labelled, the rest keep their grid line.
        let t = log_ticks(0.1, 1.0e6, 4);
        let labels: Vec<&str> = t.major.iter().map(|p| p.1.as_str()).collect();
        assert_eq!(labels, vec!["0.1", "", "10", "", "1000", "", "100000", ""]);
        assert_eq!(format_log(0.02), "0.02");
        assert_eq!(format_log(1e-6), "1e-6");
    }
}
