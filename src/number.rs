//! Numbers in messages: four significant digits, so that a user reads `pre_strain 0.5707`, not
//! `0.5706936760081694` (tables and Parquet keep every digit).

use std::fmt;

/// `v` with four significant digits and no trailing zeros; exponent notation outside
/// 1e-4 ≤ |v| < 1e6 (`Short(0.5706936)` → `0.5707`, `Short(22000.0)` → `22000`,
/// `Short(1.5e-7)` → `1.5e-7`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl fmt::Display for Short {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() || v == 0.0 {
            return write!(f, "{v}");
        }
        let magnitude = v.abs().log10().floor() as i32;
        if !(-4..6).contains(&magnitude) {
            let text = format!("{v:.3e}");
            let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
            return write!(f, "{}e{exponent}", trim(mantissa));
        }
        let decimals = (3 - magnitude).max(0) as usize;
        write!(f, "{}", trim(&format!("{v:.decimals$}")))
    }
}

fn trim(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::Short;

    #[test]
    fn four_significant_digits() {
        let s = |v: f64| Short(v).to_string();
        assert_eq!(s(0.5706936760081694), "0.5707");
        assert_eq!(s(0.5), "0.5");
        assert_eq!(s(22000.0), "22000");
        assert_eq!(s(123456.7), "123457");
        assert_eq!(s(16.9123), "16.91");
        assert_eq!(s(-7.65432), "-7.654");
        assert_eq!(s(0.000123456), "0.0001235");
        assert_eq!(s(1.5e-7), "1.5e-7");
        assert_eq!(s(2.5e9), "2.5e9");
        assert_eq!(s(0.0), "0");
        assert_eq!(s(f64::NAN), "NaN");
        assert_eq!(s(80.0), "80");
    }
}
