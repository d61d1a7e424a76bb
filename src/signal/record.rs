//! A measured floor record from a CSV file.
//!
//! The file has a header line naming its columns (by default `time_s` and `acceleration_m_s2`;
//! other columns are ignored, lines starting with `#` are comments) and one sample per line.
//! Checks, each an error naming the file's line: every value finite, time strictly increasing and
//! uniformly sampled (every step within 1 % of the mean step, so times printed to a few decimals
//! pass), at least 16 samples, a rate of at least [`MIN_SAMPLE_RATE_HZ`] (the ISO 2631-1 comfort
//! band reaches 80 Hz; a slower record is refused, not upsampled: the content above its Nyquist
//! frequency is not in it).
//!
//! Spreadsheet exports read as they are (`;` with decimal commas: [`csv_text::Dialect`]). Units
//! come from the column names' suffixes (time `_s`, `_ms`, `_us`; acceleration `_m_s2`, `_mm_s2`,
//! `_cm_s2`, `_g`, `_mg`), each conversion stated in the notes; a recognised unit seatopt does not
//! convert (`_min`, `_ft_s2`, ...) is refused. A record read in m/s² that looks like g (a mean of
//! 1 ± 0.1 with little spread, or a peak below 0.05 m/s²) comes with a warning.
//!
//! Conditioning (stated in the signal's notes): the mean and the least-squares linear trend are
//! removed, then the drift below the weighting's band is removed by a zero-phase high pass,
//! |H(f)|² = (f/fc)⁴ / (1 + (f/fc)⁴) squared (a second-order Butterworth run forward and backward),
//! applied by FFT with the record padded by its own length of zeros, so that nothing wraps around;
//! fc is half the weighting's band-limiting corner (0.2 Hz for Wk, whose corner is 0.4 Hz).

use super::{Signal, SignalError};
use crate::csv_text;
use crate::number::Short;
use num_complex::Complex64;
use rustfft::FftPlanner;
use std::path::Path;

/// The lowest record rate accepted, Hz: its Nyquist frequency is the top of the comfort band.
pub const MIN_SAMPLE_RATE_HZ: f64 = 160.0;

/// Relative tolerance of each time step against the mean step.
pub const STEP_TOLERANCE: f64 = 0.01;

/// Which columns hold what.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordColumns {
    pub time: String,
    pub acceleration: String,
}

impl Default for RecordColumns {
    fn default() -> Self {
        RecordColumns {
            time: "time_s".to_owned(),
            acceleration: "acceleration_m_s2".to_owned(),
        }
    }
}

/// Read, check and condition a record; `drift_cutoff_hz` is fc of the drift filter (0: none).
pub fn from_csv_file(path: &Path, columns: &RecordColumns, drift_cutoff_hz: f64) -> Result<Signal, SignalError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| SignalError::Record(format!("cannot read the record {}: {e}", path.display())))?;
    from_csv_text(path, &text, columns, drift_cutoff_hz)
}

/// As [`from_csv_file`], with the file's text already read (a study reads its inputs once).
pub fn from_csv_text(
    path: &Path,
    text: &str,
    columns: &RecordColumns,
    drift_cutoff_hz: f64,
) -> Result<Signal, SignalError> {
    let name = path
        .file_name()
        .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    from_csv_str(text, &name, columns, drift_cutoff_hz)
        .map_err(|e| SignalError::Record(format!("{}: {e}", path.display())))
}

/// As [`from_csv_file`], from text; `label` names the signal.
pub fn from_csv_str(text: &str, label: &str, columns: &RecordColumns, drift_cutoff_hz: f64) -> Result<Signal, String> {
    read_csv_str(text, label, columns, drift_cutoff_hz).map(|r| r.signal)
}

/// A record read from CSV, with what looks like a unit slip.
#[derive(Debug, Clone)]
pub struct Record {
    pub signal: Signal,
    /// Suspected slips (a record in g under a m/s² header), each a sentence naming the column.
    pub warnings: Vec<String>,
}

/// As [`from_csv_text`], with the record's unit warnings.
pub fn record_from_csv_text(
    path: &Path,
    text: &str,
    columns: &RecordColumns,
    drift_cutoff_hz: f64,
) -> Result<Record, SignalError> {
    let name = path
        .file_name()
        .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    read_csv_str(text, &name, columns, drift_cutoff_hz)
        .map_err(|e| SignalError::Record(format!("{}: {e}", path.display())))
}

/// A column's unit, read from its name's suffix.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Unit {
    /// As written in the suffix (`ms`, `g`, `mm_s2`).
    suffix: &'static str,
    /// Multiplies a value into s or m/s².
    factor: f64,
}

const TIME_UNITS: &[Unit] = &[
    Unit {
        suffix: "s",
        factor: 1.0,
    },
    Unit {
        suffix: "sec",
        factor: 1.0,
    },
    Unit {
        suffix: "ms",
        factor: 1e-3,
    },
    Unit {
        suffix: "us",
        factor: 1e-6,
    },
];
const TIME_REFUSED: &[&str] = &["min", "h", "hr", "ns"];
const ACCELERATION_UNITS: &[Unit] = &[
    Unit {
        suffix: "m_s2",
        factor: 1.0,
    },
    Unit {
        suffix: "ms2",
        factor: 1.0,
    },
    Unit {
        suffix: "mm_s2",
        factor: 1e-3,
    },
    Unit {
        suffix: "cm_s2",
        factor: 1e-2,
    },
    Unit {
        suffix: "g",
        factor: crate::seat::STANDARD_GRAVITY_M_PER_S2,
    },
    Unit {
        suffix: "mg",
        factor: crate::seat::STANDARD_GRAVITY_M_PER_S2 * 1e-3,
    },
];
const ACCELERATION_REFUSED: &[&str] = &["ft_s2", "in_s2", "gal", "km_h_s"];

/// The unit a column name ends in (`_ms`, `_g`, ...); `Ok(None)` when it names none of these
/// (read in s or m/s², as always); an error for a unit seatopt recognises but does not convert.
fn unit_of(name: &str, units: &[Unit], refused: &[&str], what: &str, accepted: &str) -> Result<Option<Unit>, String> {
    let lower = name.to_ascii_lowercase();
    let ends = |suffix: &str| lower.ends_with(&format!("_{suffix}"));
    if let Some(r) = refused.iter().find(|r| ends(r)) {
        return Err(format!(
            "the {what} column \"{name}\" is in {r}, a unit seatopt does not convert; give it in {accepted}"
        ));
    }
    // The longest matching suffix: `_mm_s2` before `_m_s2` cannot clash (the underscore), but
    // `_mg` and `_g` are told apart by it.
    Ok(units
        .iter()
        .filter(|u| ends(u.suffix))
        .max_by_key(|u| u.suffix.len())
        .copied())
}

/// The header index of a wanted column; a default name that is missing falls back to the one
/// header name of the same stem with a known unit (`time_ms` for `time_s`).
fn find_column(
    names: &[std::borrow::Cow<'_, str>],
    want: &str,
    default: &str,
    stem: &str,
    units: &[Unit],
) -> Option<usize> {
    if let Some(i) = names.iter().position(|n| n == want) {
        return Some(i);
    }
    if want != default {
        return None;
    }
    let candidates: Vec<usize> = names
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            n.strip_prefix(stem)
                .and_then(|rest| rest.strip_prefix('_'))
                .is_some_and(|suffix| units.iter().any(|u| u.suffix == suffix.to_ascii_lowercase()))
        })
        .map(|(i, _)| i)
        .collect();
    match candidates[..] {
        [i] => Some(i),
        _ => None,
    }
}

/// The peak |a − mean| below which a record under a m/s² header is likely in g, m/s².
pub const G_SLIP_PEAK_M_S2: f64 = 0.05;

/// A mean |a| within this of 1 (and a spread about it below [`G_SLIP_SPREAD`]) reads as gravity
/// in g.
pub const G_SLIP_OFFSET_TOLERANCE: f64 = 0.1;

/// The largest r.m.s. about the mean for the 1 g offset rule.
pub const G_SLIP_SPREAD: f64 = 0.5;

/// Read, check and condition a record from text; `label` names the signal.
pub fn read_csv_str(text: &str, label: &str, columns: &RecordColumns, drift_cutoff_hz: f64) -> Result<Record, String> {
    let dialect = csv_text::Dialect::detect(text).map_err(|e| e.to_string())?;
    let mut lines = csv_text::data_lines(text);
    let Some((header_line, header)) = lines.next() else {
        return Err("the file is empty: it needs a header line naming its columns, then one sample per line".into());
    };
    let names = dialect.cells(header);
    let defaults = RecordColumns::default();
    let ti = find_column(&names, &columns.time, &defaults.time, "time", TIME_UNITS);
    let ai = find_column(
        &names,
        &columns.acceleration,
        &defaults.acceleration,
        "acceleration",
        ACCELERATION_UNITS,
    );
    let (Some(ti), Some(ai)) = (ti, ai) else {
        return Err(format!(
            "line {header_line}: the header names the columns {names:?}, but a record needs \"{}\" and \"{}\" \
             (time_column / acceleration_column to use others; a unit suffix such as time_ms or acceleration_g \
             is converted)",
            columns.time, columns.acceleration
        ));
    };
    let (time_name, acc_name) = (names[ti].to_string(), names[ai].to_string());
    let at = |e: String| format!("line {header_line}: {e}");
    let time_unit = unit_of(
        &time_name,
        TIME_UNITS,
        TIME_REFUSED,
        "time",
        "s, ms or us (time_s, time_ms, time_us)",
    )
    .map_err(at)?;
    let acc_unit = unit_of(
        &acc_name,
        ACCELERATION_UNITS,
        ACCELERATION_REFUSED,
        "acceleration",
        "m/s², mm/s², cm/s², g or mg (acceleration_m_s2, _mm_s2, _cm_s2, _g, _mg)",
    )
    .map_err(at)?;
    let time_factor = time_unit.map_or(1.0, |u| u.factor);
    let acc_factor = acc_unit.map_or(1.0, |u| u.factor);
    // The file line of each sample, for messages about the time step.
    let (mut time, mut acc, mut sample_lines) = (Vec::new(), Vec::new(), Vec::new());
    for (line, l) in lines {
        let cells = dialect.cells(l);
        let cell = |i: usize, what: &str| -> Result<f64, String> {
            let c = cells
                .get(i)
                .ok_or_else(|| format!("line {line}: has {} values, no {what} column", cells.len()))?;
            let v: f64 = c
                .parse()
                .map_err(|_| format!("line {line}: {what} \"{c}\" is not a number"))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!("line {line}: {what} is {v}; every value must be finite"))
            }
        };
        let t = cell(ti, &time_name)? * time_factor;
        let a = cell(ai, &acc_name)? * acc_factor;
        if let Some(&last) = time.last()
            && t <= last
        {
            return Err(format!(
                "line {line}: time {t} s is not after the previous sample's {last} s; time must increase"
            ));
        }
        time.push(t);
        sample_lines.push(line);
        acc.push(a);
    }
    if time.len() < 16 {
        return Err(format!("has {} samples; a record needs at least 16", time.len()));
    }
    let n = time.len();
    let dt = (time[n - 1] - time[0]) / (n - 1) as f64;
    if let Some(i) = (1..n).find(|&i| ((time[i] - time[i - 1]) - dt).abs() > STEP_TOLERANCE * dt) {
        return Err(format!(
            "line {}: the step from {} s to {} s is {} s, but the record's mean step is {} s; a record must be \
             uniformly sampled (each step within {} % of the mean); resample it first",
            sample_lines[i],
            Short(time[i - 1]),
            Short(time[i]),
            Short(time[i] - time[i - 1]),
            Short(dt),
            STEP_TOLERANCE * 100.0
        ));
    }
    let rate = 1.0 / dt;
    if rate < MIN_SAMPLE_RATE_HZ {
        return Err(format!(
            "is sampled at {} Hz; the ISO 2631-1 weighting needs content up to 80 Hz, so a record must be \
             sampled at {MIN_SAMPLE_RATE_HZ} Hz or more (seatopt does not upsample: what lies above this record's \
             Nyquist frequency of {} Hz was never measured)",
            Short(rate),
            Short(rate / 2.0)
        ));
    }
    let mut notes = Vec::new();
    notes.extend(dialect.note().map(|n| format!("{label}: {n}")));
    for (name, unit, into) in [(&time_name, time_unit, "s"), (&acc_name, acc_unit, "m/s²")] {
        if let Some(u) = unit.filter(|u| u.factor != 1.0) {
            notes.push(format!(
                "column \"{name}\" read in {}: multiplied by {} into {into}",
                u.suffix.replace("_s2", "/s²"),
                u.factor
            ));
        }
    }
    let warnings = if acc_factor == 1.0 {
        g_slip(&acc, &acc_name)
    } else {
        Vec::new()
    };
    notes.extend(warnings.iter().map(|w| format!("warning: {w}")));
    let (mean, slope) = detrend(&mut acc, dt);
    notes.push(format!(
        "record of {n} samples at {} Hz; mean {} m/s² and linear trend {} m/s³ removed",
        Short(rate),
        Short(mean),
        Short(slope)
    ));
    if drift_cutoff_hz > 0.0 {
        high_pass_zero_phase(&mut acc, rate, drift_cutoff_hz);
        notes.push(format!(
            "drift below the weighting's band removed: zero-phase 4th-order high pass at {drift_cutoff_hz} Hz"
        ));
    }
    notes.push("simulated from rest (zero state), no pre-roll".to_owned());
    Ok(Record {
        signal: Signal {
            label: label.to_owned(),
            sample_rate_hz: rate,
            acceleration_m_s2: acc,
            periodic: false,
            notes,
        },
        warnings,
    })
}

/// A record read as m/s² whose values look like g: a mean |a| within
/// [`G_SLIP_OFFSET_TOLERANCE`] of 1 with a spread below [`G_SLIP_SPREAD`] (gravity, 1 g, in the
/// signal), or a peak |a − mean| below [`G_SLIP_PEAK_M_S2`] (a vehicle floor in m/s² moves more).
fn g_slip(acc: &[f64], column: &str) -> Vec<String> {
    let n = acc.len() as f64;
    let mean = acc.iter().sum::<f64>() / n;
    let spread = (acc.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n).sqrt();
    let peak = acc.iter().map(|a| (a - mean).abs()).fold(0.0, f64::max);
    let short = crate::number::Short;
    if (mean.abs() - 1.0).abs() <= G_SLIP_OFFSET_TOLERANCE && spread < G_SLIP_SPREAD {
        vec![format!(
            "the column \"{column}\" is read in m/s², but its mean is {} with an r.m.s. of {} about it: \
             a record in g with gravity's 1 g offset? (name the column acceleration_g to read it in g)",
            short(mean),
            short(spread)
        )]
    } else if peak < G_SLIP_PEAK_M_S2 {
        vec![format!(
            "the column \"{column}\" is read in m/s², but its peak about the mean is {} m/s², implausibly small \
             for a vehicle floor (below {G_SLIP_PEAK_M_S2} m/s²): a record in g? (name the column acceleration_g \
             to read it in g; 0.05 g is 0.49 m/s²)",
            short(peak)
        )]
    } else {
        Vec::new()
    }
}

/// Remove the least-squares line a + b·t; returns (mean, slope).
fn detrend(x: &mut [f64], dt: f64) -> (f64, f64) {
    let n = x.len() as f64;
    let t_mean = (n - 1.0) / 2.0 * dt;
    let mean = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let t = i as f64 * dt - t_mean;
        sxy += t * (v - mean);
        sxx += t * t;
    }
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    for (i, v) in x.iter_mut().enumerate() {
        *v -= mean + slope * (i as f64 * dt - t_mean);
    }
    (mean, slope)
}

/// Zero-phase high pass by FFT, |H|² = ((f/fc)⁴/(1 + (f/fc)⁴))², with as many zeros padded as there
/// are samples.
fn high_pass_zero_phase(x: &mut [f64], rate_hz: f64, cutoff_hz: f64) {
    let n = x.len();
    let m = 2 * n;
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    buf.resize(m, Complex64::new(0.0, 0.0));
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(m).process(&mut buf);
    for (k, b) in buf.iter_mut().enumerate() {
        let f = k.min(m - k) as f64 * rate_hz / m as f64;
        let r4 = (f / cutoff_hz).powi(4);
        *b *= r4 / (1.0 + r4) / m as f64;
    }
    planner.plan_fft_inverse(m).process(&mut buf);
    for (v, b) in x.iter_mut().zip(&buf) {
        *v = b.re;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn csv(rate: f64, n: usize, f: impl Fn(f64) -> f64) -> String {
        let mut s = String::from("time_s,acceleration_m_s2\n");
        for i in 0..n {
            let t = i as f64 / rate;
            s.push_str(&format!("{t:.6},{}\n", f(t)));
        }
        s
    }

    fn read(text: &str) -> Result<Signal, String> {
        from_csv_str(text, "test.csv", &RecordColumns::default(), 0.2)
    }

    #[test]
    fn a_sine_record_keeps_its_amplitude_and_loses_its_offset_and_drift() {
        let text = csv(1000.0, 20_000, |t| {
            0.3 + 0.05 * t + (2.0 * std::f64::consts::PI * 5.0 * t).sin()
        });
        let s = read(&text).unwrap();
        assert_relative_eq!(s.sample_rate_hz, 1000.0, max_relative = 1e-9);
        assert!(!s.periodic);
        // A 5 Hz sine of amplitude 1 keeps its r.m.s. 1/√2 (5 Hz is far above the 0.2 Hz drift filter).
        assert_relative_eq!(s.rms_m_s2(), std::f64::consts::FRAC_1_SQRT_2, max_relative = 2e-3);
        assert!(s.acceleration_m_s2.iter().sum::<f64>().abs() / 20_000.0 < 1e-3);
        assert!(s.notes.iter().any(|n| n.contains("drift")));
    }

    #[test]
    fn other_column_names_and_comments() {
        let text = "# exported by a logger\nt,az,ay\n".to_owned()
            + &(0..100)
                .map(|i| format!("{},{},0\n", i as f64 * 0.002, (i as f64).sin()))
                .collect::<String>();
        let columns = RecordColumns {
            time: "t".into(),
            acceleration: "az".into(),
        };
        let s = from_csv_str(&text, "x", &columns, 0.0).unwrap();
        assert_eq!(s.acceleration_m_s2.len(), 100);
        assert_relative_eq!(s.sample_rate_hz, 500.0, max_relative = 1e-9);
    }

    #[test]
    fn a_spreadsheet_export_with_byte_order_mark_and_quoted_cells_reads_like_the_plain_file() {
        let plain = csv(1000.0, 200, |t| (2.0 * std::f64::consts::PI * 5.0 * t).sin());
        let exported = "\u{feff}".to_owned()
            + &plain
                .lines()
                .map(|l| l.split(',').map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(",") + "\r\n")
                .collect::<String>();
        let (a, b) = (read(&plain).unwrap(), read(&exported).unwrap());
        assert_eq!(a.acceleration_m_s2, b.acceleration_m_s2);
        assert_eq!(a.sample_rate_hz, b.sample_rate_hz);
        // Line numbers still count the file's lines: the step error points at line 52.
        let broken = exported.replace("\"0.050000\"", "\"0.050500\"");
        assert!(read(&broken).unwrap_err().contains("line 52: the step"));
    }

    #[test]
    fn a_european_export_reads_like_the_plain_file_and_says_so() {
        let plain = csv(1000.0, 200, |t| (2.0 * std::f64::consts::PI * 5.0 * t).sin());
        let european = plain.replace(',', ";").replace('.', ",");
        let (a, b) = (read(&plain).unwrap(), read(&european).unwrap());
        assert_eq!(a.acceleration_m_s2, b.acceleration_m_s2);
        assert!(!a.notes.iter().any(|n| n.contains("delimiter")));
        assert_eq!(
            b.notes[0],
            "test.csv: delimiter ';' and decimal comma detected; read as ';'-separated cells with ',' as the decimal mark"
        );
    }

    #[test]
    fn unit_suffixes_are_converted_found_without_keys_and_stated() {
        let plain = csv(1000.0, 200, |t| (2.0 * std::f64::consts::PI * 5.0 * t).sin());
        let mut in_units = String::from("time_ms,acceleration_mg\n");
        for i in 0..200 {
            let t = i as f64 / 1000.0;
            let a = (2.0 * std::f64::consts::PI * 5.0 * t).sin();
            in_units.push_str(&format!(
                "{},{}\n",
                i,
                a / (crate::seat::STANDARD_GRAVITY_M_PER_S2 * 1e-3)
            ));
        }
        let (a, b) = (read(&plain).unwrap(), read(&in_units).unwrap());
        assert_relative_eq!(b.sample_rate_hz, 1000.0, max_relative = 1e-12);
        for (x, y) in a.acceleration_m_s2.iter().zip(&b.acceleration_m_s2) {
            assert!((x - y).abs() < 1e-9, "{x} vs {y}");
        }
        assert!(
            b.notes
                .contains(&"column \"time_ms\" read in ms: multiplied by 0.001 into s".to_owned())
        );
        assert!(
            b.notes
                .iter()
                .any(|n| n.starts_with("column \"acceleration_mg\" read in mg: multiplied by 0.0098"))
        );
        // Two candidates for the default: neither is guessed.
        let two = in_units.replacen("time_ms,acceleration_mg", "time_ms,acceleration_mg,acceleration_g", 1);
        assert!(
            read(&two)
                .unwrap_err()
                .contains("needs \"time_s\" and \"acceleration_m_s2\"")
        );
        // Named by a key, a unit seatopt does not convert is refused.
        let minutes = in_units.replacen("time_ms", "time_min", 1);
        let columns = RecordColumns {
            time: "time_min".into(),
            acceleration: "acceleration_mg".into(),
        };
        let e = from_csv_str(&minutes, "x", &columns, 0.0).unwrap_err();
        assert!(
            e.starts_with("line 1: the time column \"time_min\" is in min, a unit seatopt does not convert"),
            "{e}"
        );
        // A name without a unit is read in s and m/s², as always, with nothing stated.
        let s = from_csv_str(
            &plain.replacen("time_s,acceleration_m_s2", "t,az", 1),
            "x",
            &RecordColumns {
                time: "t".into(),
                acceleration: "az".into(),
            },
            0.0,
        )
        .unwrap();
        assert!(!s.notes.iter().any(|n| n.contains("column")));
    }

    #[test]
    fn a_record_in_g_under_a_m_s2_header_warns() {
        let record =
            |f: &dyn Fn(f64) -> f64| read_csv_str(&csv(1000.0, 2000, f), "x", &RecordColumns::default(), 0.2).unwrap();
        let sine = |t: f64| (2.0 * std::f64::consts::PI * 5.0 * t).sin();
        assert!(record(&sine).warnings.is_empty());
        assert!(
            record(&|t| 9.81 + sine(t)).warnings.is_empty(),
            "gravity in m/s² is no slip"
        );
        let w = record(&|t| -1.0 + 0.05 * sine(t)).warnings;
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("its mean is -1 with an r.m.s. of 0.03536"), "{}", w[0]);
        let w = record(&|t| 0.03 * sine(t)).warnings;
        assert!(w[0].contains("peak about the mean is 0.03 m/s²"), "{}", w[0]);
        let s = record(&|t| 0.03 * sine(t)).signal;
        assert!(s.notes.iter().any(|n| n.starts_with("warning: the column")));
        // In g by its name: converted, no warning.
        let text = csv(1000.0, 2000, |t| 0.03 * sine(t)).replacen("acceleration_m_s2", "acceleration_g", 1);
        assert!(
            read_csv_str(&text, "x", &RecordColumns::default(), 0.2)
                .unwrap()
                .warnings
                .is_empty()
        );
    }

    #[test]
    fn bad_records_are_clear_errors_naming_the_line() {
        let cases: Vec<(String, &str)> = vec![
            (String::new(), "empty"),
            (
                "time_s\n0\n0.001\n".into(),
                "needs \"time_s\" and \"acceleration_m_s2\"",
            ),
            (csv(1000.0, 5, |_| 0.0), "at least 16"),
            (
                csv(1000.0, 100, |t| if t > 0.05 && t < 0.052 { f64::NAN } else { 0.0 }),
                "line 53: acceleration_m_s2 is NaN",
            ),
            (
                csv(1000.0, 100, |_| 0.0).replace("0.050000,", "0.050500,"),
                "line 52: the step",
            ),
            (
                csv(1000.0, 100, |_| 0.0).replace("0.050000,", "0.048500,"),
                "line 52: time 0.0485 s is not after",
            ),
            (csv(50.0, 100, |_| 0.0), "160 Hz or more"),
            (
                csv(1000.0, 100, |_| 0.0).replace("0.050000,0", "0.050000,x"),
                "line 52: acceleration_m_s2 \"x\" is not a number",
            ),
        ];
        for (text, want) in cases {
            let e = read(&text).unwrap_err();
            assert!(e.contains(want), "wanted {want:?} in: {e}");
        }
    }
}
