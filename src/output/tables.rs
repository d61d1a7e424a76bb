//! Small tables printed by commands (`seatopt weighting`).

use crate::iso2631::{Weighting, third_octave_centres_hz};
use std::fmt::Write as _;

/// The weighting's factor and phase at `frequencies_hz` (default: the exact one-third-octave
/// centres 10^(n/10) Hz from 0.1 to 400 Hz), as CSV (`frequency_hz,factor,phase_deg`) or aligned
/// columns.
pub fn weighting_table(w: Weighting, frequencies_hz: Option<&[f64]>, csv: bool) -> String {
    let freqs = match frequencies_hz {
        Some(f) => f.to_vec(),
        None => third_octave_centres_hz(0.1, 400.0),
    };
    let mut s = String::new();
    if csv {
        s.push_str("frequency_hz,factor,phase_deg\n");
        for f in freqs {
            let _ = writeln!(s, "{f},{},{}", w.factor(f), w.phase_deg(f));
        }
    } else {
        let _ = writeln!(s, "weighting {w} (ISO 8041-1:2017 analogue filter product)");
        let _ = writeln!(s, "{:>12} {:>10} {:>10}", "frequency_hz", "factor", "phase_deg");
        for f in freqs {
            let _ = writeln!(s, "{:>12.4} {:>10.4} {:>10.2}", f, w.factor(f), w.phase_deg(f));
        }
    }
    s
}
