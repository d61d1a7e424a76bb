//! Small tables printed by commands (`seatopt weighting`).

use crate::iso2631::{Weighting, third_octave_centres_hz};
use std::fmt::Write as _;

/// The nominal one-third-octave band label of an exact centre 10^(n/10) Hz: the preferred
/// numbers of IEC 61260-1 / ISO 266 (1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8 per decade), so
/// that 0.12589… Hz reads as the 0.125 Hz band. `None` when `f` is not such a centre (to 1e-9).
pub fn nominal_band_hz(f: f64) -> Option<f64> {
    const PREFERRED: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];
    if !(f.is_finite() && f > 0.0) {
        return None;
    }
    let n = (10.0 * f.log10()).round();
    if (10f64.powf(n / 10.0) / f - 1.0).abs() > 1e-9 {
        return None;
    }
    let n = n as i64;
    let (decade, step) = (n.div_euclid(10), n.rem_euclid(10) as usize);
    // Rounded to the preferred number's own digits (0.125, not 0.12500000000000003).
    let value = PREFERRED[step] * 10f64.powi(decade as i32);
    Some(format!("{value:.6}").parse().expect("a formatted number parses"))
}

/// The weighting's factor and phase at `frequencies_hz` (default: the exact one-third-octave
/// centres 10^(n/10) Hz from 0.1 to 400 Hz), as CSV (`frequency_hz,factor,phase_deg,band_hz`,
/// `band_hz` the nominal band label, empty for a frequency that is no band centre) or aligned
/// columns.
pub fn weighting_table(w: Weighting, frequencies_hz: Option<&[f64]>, csv: bool) -> String {
    let freqs = match frequencies_hz {
        Some(f) => f.to_vec(),
        None => third_octave_centres_hz(0.1, 400.0),
    };
    let mut s = String::new();
    if csv {
        s.push_str("frequency_hz,factor,phase_deg,band_hz\n");
        for f in freqs {
            let band = nominal_band_hz(f).map(|b| b.to_string()).unwrap_or_default();
            let _ = writeln!(s, "{f},{},{},{band}", w.factor(f), w.phase_deg(f));
        }
    } else {
        let _ = writeln!(s, "weighting {w} (ISO 8041-1:2017 analogue filter product)");
        let _ = writeln!(
            s,
            "{:>12} {:>10} {:>10} {:>10}",
            "frequency_hz", "factor", "phase_deg", "band_hz"
        );
        for f in freqs {
            let band = nominal_band_hz(f).map(|b| b.to_string()).unwrap_or_default();
            let _ = writeln!(
                s,
                "{:>12.4} {:>10.4} {:>10.2} {:>10}",
                f,
                w.factor(f),
                w.phase_deg(f),
                band
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_centres_get_their_nominal_band() {
        let centres = third_octave_centres_hz(0.1, 400.0);
        let bands: Vec<f64> = centres.iter().map(|&f| nominal_band_hz(f).unwrap()).collect();
        assert_eq!(&bands[..4], &[0.1, 0.125, 0.16, 0.2]);
        assert!(bands.contains(&3.15) && bands.contains(&6.3) && bands.contains(&315.0));
        assert_eq!(*bands.last().unwrap(), 400.0);
        assert_eq!(nominal_band_hz(3.0), None);
        let csv = weighting_table(Weighting::Wk, None, true);
        assert!(csv.lines().nth(2).unwrap().ends_with(",0.125"), "{csv}");
        assert!(csv.starts_with("frequency_hz,factor,phase_deg,band_hz\n"));
        let given = weighting_table(Weighting::Wk, Some(&[3.0]), true);
        assert!(given.lines().nth(1).unwrap().ends_with(','), "{given}");
    }
}
