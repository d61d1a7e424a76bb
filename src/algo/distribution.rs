//! Probability distributions of population inputs, sampled by inverse CDF so that a Gaussian copula
//! can correlate them.
//!
//! Every random input x is drawn as x = F⁻¹(u), u = Φ(z), z a standard normal (correlated across
//! inputs by a Cholesky factor, see [`crate::study::population`]). Truncation to [min, max] maps u onto
//! [F(min), F(max)] first, which samples the truncated law exactly (no rejection, so the number of
//! random draws per sample is fixed and results do not depend on evaluation order).
//!
//! - normal(mean, sd);
//! - lognormal given the variable's mean and sd: σ_ln² = ln(1 + (sd/mean)²), μ_ln = ln mean − σ_ln²/2;
//! - uniform(min, max);
//! - percentiles: a piecewise-linear inverse CDF through given (percent, value) points; below the
//!   first / above the last point it holds the end value, unless `min` / `max` are given, which
//!   become the 0th / 100th percentiles.
//!
//! Φ is computed from `erfc` (libm); Φ⁻¹ by Wichura's AS 241 ([`normal_quantile`]), about 1e-16
//! relative.

use std::f64::consts::SQRT_2;

/// A sampled (or fixed) input.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    Fixed(f64),
    Normal {
        mean: f64,
        sd: f64,
        bounds: Bounds,
    },
    LogNormal {
        mu_ln: f64,
        sigma_ln: f64,
        bounds: Bounds,
    },
    Uniform {
        min: f64,
        max: f64,
    },
    /// Ascending (probability in [0, 1], value) points.
    Percentiles {
        points: Vec<(f64, f64)>,
    },
}

/// Optional truncation bounds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bounds {
    pub min: Option<f64>,
    pub max: Option<f64>,
}

impl Distribution {
    /// Is this input random (does it consume a normal draw)?
    pub fn is_random(&self) -> bool {
        !matches!(self, Distribution::Fixed(_))
    }

    /// The value at probability u ∈ (0, 1) (u is ignored by a fixed input).
    pub fn inverse_cdf(&self, u: f64) -> f64 {
        self.inverse_cdf_in(u, self.u_range())
    }

    /// [F(min), F(max)] of a truncated law ([0, 1] otherwise): computed once per population, since
    /// the CDF costs an erfc each.
    pub fn u_range(&self) -> (f64, f64) {
        let range =
            |b: &Bounds, cdf: &dyn Fn(f64) -> f64| (b.min.map(cdf).unwrap_or(0.0), b.max.map(cdf).unwrap_or(1.0));
        match self {
            Distribution::Normal { mean, sd, bounds } => range(bounds, &|x| normal_cdf((x - mean) / sd)),
            Distribution::LogNormal {
                mu_ln,
                sigma_ln,
                bounds,
            } => range(bounds, &|x| {
                if x <= 0.0 {
                    0.0
                } else {
                    normal_cdf((x.ln() - mu_ln) / sigma_ln)
                }
            }),
            _ => (0.0, 1.0),
        }
    }

    /// [`Distribution::inverse_cdf`] with the truncation range of [`Distribution::u_range`] given.
    pub fn inverse_cdf_in(&self, u: f64, (lo, hi): (f64, f64)) -> f64 {
        // Keep strictly inside (0, 1) so the quantile stays finite.
        let truncate = |u: f64| (lo + (hi - lo) * u).clamp(1e-300, 1.0 - 1e-16);
        match self {
            Distribution::Fixed(v) => *v,
            Distribution::Normal { mean, sd, .. } => mean + sd * normal_quantile(truncate(u)),
            Distribution::LogNormal { mu_ln, sigma_ln, .. } => (mu_ln + sigma_ln * normal_quantile(truncate(u))).exp(),
            Distribution::Uniform { min, max } => min + (max - min) * u,
            Distribution::Percentiles { points } => {
                if u <= points[0].0 {
                    return points[0].1;
                }
                for w in points.windows(2) {
                    let ((p0, v0), (p1, v1)) = (w[0], w[1]);
                    if u <= p1 {
                        return v0 + (v1 - v0) * (u - p0) / (p1 - p0);
                    }
                }
                points[points.len() - 1].1
            }
        }
    }

    /// The median (the value at u = 0.5), used to describe a population.
    pub fn median(&self) -> f64 {
        self.inverse_cdf(0.5)
    }
}

/// Standard normal CDF Φ(z) = ½ erfc(−z/√2).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * libm::erfc(-z / SQRT_2)
}

/// Standard normal quantile Φ⁻¹(p), p ∈ (0, 1), by M. J. Wichura's algorithm AS 241 (PPND16,
/// *Applied Statistics* 37(3), 1988, 477–484): a rational function of degree 7 in each of three
/// regions (|p − ½| ≤ 0.425, then r = √(−ln min(p, 1 − p)) ≤ 5 and > 5), relative error about
/// 1e-16. No iteration, no erfc: one logarithm and one square root in the tails.
#[allow(clippy::excessive_precision)] // the coefficients as published, 20 digits
pub fn normal_quantile(p: f64) -> f64 {
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    // Coefficients of AS 241, lowest degree first (the denominators' constant terms are 1).
    const A: [f64; 8] = [
        3.387_132_872_796_366_608,
        1.331_416_678_917_843_774_5e2,
        1.971_590_950_306_551_442_7e3,
        1.373_169_376_550_946_112_5e4,
        4.592_195_393_154_987_145_7e4,
        6.726_577_092_700_870_085_3e4,
        3.343_057_558_358_812_810_5e4,
        2.509_080_928_730_122_672_7e3,
    ];
    const B: [f64; 8] = [
        1.0,
        4.231_333_070_160_091_125_2e1,
        6.871_870_074_920_579_083e2,
        5.394_196_021_424_751_107_7e3,
        2.121_379_430_158_659_586_7e4,
        3.930_789_580_009_271_061e4,
        2.872_908_573_572_194_267_4e4,
        5.226_495_278_852_854_561e3,
    ];
    const C: [f64; 8] = [
        1.423_437_110_749_683_577_34,
        4.630_337_846_156_545_295_9,
        5.769_497_221_460_691_405_5,
        3.647_848_324_763_204_605_04,
        1.270_458_252_452_368_382_58,
        2.417_807_251_774_506_117_7e-1,
        2.272_384_498_926_918_458_33e-2,
        7.745_450_142_783_414_076_4e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.053_191_626_637_758_821_87,
        1.676_384_830_183_803_849_4,
        6.897_673_349_851_000_045_5e-1,
        1.481_039_764_274_800_745_9e-1,
        1.519_866_656_361_645_719_66e-2,
        5.475_938_084_995_344_946e-4,
        1.050_750_071_644_416_843_24e-9,
    ];
    const E: [f64; 8] = [
        6.657_904_643_501_103_777_2,
        5.463_784_911_164_114_369_9,
        1.784_826_539_917_291_335_8,
        2.965_605_718_285_048_912_3e-1,
        2.653_218_952_657_612_309_3e-2,
        1.242_660_947_388_078_438_6e-3,
        2.711_555_568_743_487_578_15e-5,
        2.010_334_399_292_288_132_65e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        5.998_322_065_558_879_376_9e-1,
        1.369_298_809_227_358_053_1e-1,
        1.487_536_129_085_061_485_25e-2,
        7.868_691_311_456_132_591e-4,
        1.846_318_317_510_054_681_8e-5,
        1.421_511_758_316_445_888_7e-7,
        2.044_263_103_389_939_785_64e-15,
    ];
    let horner = |c: &[f64; 8], x: f64| c.iter().rev().fold(0.0, |acc, &k| acc * x + k);
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180_625 - q * q;
        return q * horner(&A, r) / horner(&B, r);
    }
    let r = (-(p.min(1.0 - p)).ln()).sqrt();
    let x = if r <= 5.0 {
        horner(&C, r - 1.6) / horner(&D, r - 1.6)
    } else {
        horner(&E, r - 5.0) / horner(&F, r - 5.0)
    };
    if q < 0.0 { -x } else { x }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    /// Golden: scipy.special.ndtri (Cephes) at 20 points from 1e-300 to 1 − 2⁻⁵²
    /// (tests/golden/make_normal_quantile_golden.py), within 2e-15 relative.
    #[test]
    fn normal_quantile_matches_scipy() {
        let text = include_str!("../../tests/golden/normal_quantile_golden.csv");
        let mut n = 0;
        for line in text.lines().skip(1) {
            let (p, z) = line.split_once(',').unwrap();
            let (p, z): (f64, f64) = (p.parse().unwrap(), z.parse().unwrap());
            let got = normal_quantile(p);
            assert!((got - z).abs() <= 2e-15 * z.abs(), "p = {p}: {got} vs {z}");
            n += 1;
        }
        assert_eq!(n, 20);
    }

    #[test]
    fn normal_quantile_inverts_the_cdf() {
        // Reference quantiles: Abramowitz & Stegun Table 26.5 / any statistics table.
        assert_abs_diff_eq!(normal_quantile(0.975), 1.959_963_984_540_054, epsilon = 1e-12);
        assert_abs_diff_eq!(normal_quantile(0.95), 1.644_853_626_951_472_2, epsilon = 1e-12);
        assert_abs_diff_eq!(normal_quantile(0.5), 0.0, epsilon = 1e-14);
        for &p in &[1e-12, 1e-6, 0.01, 0.2, 0.7, 0.99, 1.0 - 1e-9] {
            let z = normal_quantile(p);
            assert!((normal_cdf(z) - p).abs() <= 1e-13 * p.max(1e-3), "p = {p}");
        }
    }

    #[test]
    fn truncated_normal_stays_inside_and_keeps_order() {
        let d = Distribution::Normal {
            mean: 75.0,
            sd: 12.0,
            bounds: Bounds {
                min: Some(50.0),
                max: Some(90.0),
            },
        };
        let mut last = f64::NEG_INFINITY;
        for i in 1..1000 {
            let x = d.inverse_cdf(i as f64 / 1000.0);
            assert!((50.0..=90.0).contains(&x));
            assert!(x > last);
            last = x;
        }
    }

    #[test]
    fn lognormal_from_mean_and_sd_has_that_mean() {
        let (mean, sd) = (75.0_f64, 15.0_f64);
        let s2 = (1.0 + (sd / mean).powi(2)).ln();
        let d = Distribution::LogNormal {
            mu_ln: mean.ln() - s2 / 2.0,
            sigma_ln: s2.sqrt(),
            bounds: Bounds::default(),
        };
        // Midpoint rule in u over 10^5 cells.
        let n = 100_000;
        let m: f64 = (0..n).map(|i| d.inverse_cdf((i as f64 + 0.5) / n as f64)).sum::<f64>() / n as f64;
        assert!((m - mean).abs() < 0.05, "{m}");
    }

    #[test]
    fn percentiles_interpolate_between_points() {
        let d = Distribution::Percentiles {
            points: vec![(0.05, 55.0), (0.5, 75.0), (0.95, 100.0)],
        };
        assert_abs_diff_eq!(d.inverse_cdf(0.5), 75.0, epsilon = 1e-12);
        assert_abs_diff_eq!(d.inverse_cdf(0.275), 65.0, epsilon = 1e-12);
        assert_abs_diff_eq!(d.inverse_cdf(0.01), 55.0, epsilon = 1e-12);
        assert_abs_diff_eq!(d.inverse_cdf(0.99), 100.0, epsilon = 1e-12);
    }
}
