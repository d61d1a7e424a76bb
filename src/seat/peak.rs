//! Peaks of |M| and |T| located beyond the grid.
//!
//! The grid maximum of |M| (or |T|) brackets the peak between its neighbours; Brent's method
//! ([`crate::algo::brent`], parabolic steps safeguarded by golden section), started from the vertex
//! of the parabola through the three grid points, refines it on the exact scalar |M(ω)|²
//! ([`SeatSystem::response_sq`], the kernel's algebra for one frequency) to [`PEAK_TOLERANCE_HZ`].
//! Each step computes (iω)^α from the grid maximum's by a short series ([`NearPower`]) instead of a
//! `powf`. The searches run on squared magnitudes (monotone in |·|, no square roots in the loop);
//! the grid maxima come from arg-max scans compiled, like the kernel's passes, for AVX2 and AVX-512.

use super::kernel::simd::simd_dispatch;
use super::{Curve, FrequencyGrid, SeatSystem};
use crate::algo::brent::brent_max;
use crate::body::BodyModel;
use crate::foam::FractionalZener;
use num_complex::Complex64;
use std::f64::consts::PI;

/// A located maximum of a response magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Frequency of the maximum, Hz.
    pub frequency_hz: f64,
    /// Value at the maximum.
    pub value: f64,
    /// True when the maximum lies at the first or last grid frequency (the true peak may lie
    /// outside the grid).
    pub at_grid_edge: bool,
}

/// Refine the maximum of `f` (a function of frequency in Hz) bracketed by the grid maximum of
/// `values` on `frequency_hz`: golden-section search between the neighbours of the grid maximum,
/// to `tolerance_hz`.
pub fn refine_peak(frequency_hz: &[f64], values: &[f64], tolerance_hz: f64, f: impl Fn(f64) -> f64) -> Peak {
    assert_eq!(frequency_hz.len(), values.len());
    let n = values.len();
    let i = (0..n).fold(0, |best, j| if values[j] > values[best] { j } else { best });
    refine_around(frequency_hz, i, values[i], tolerance_hz, f)
}

/// Golden-section refinement of the maximum of `f` between the neighbours of grid point `i`,
/// whose value is `value_at_i`.
fn refine_around(frequency_hz: &[f64], i: usize, value_at_i: f64, tolerance_hz: f64, f: impl Fn(f64) -> f64) -> Peak {
    let n = frequency_hz.len();
    let at_grid_edge = i == 0 || i + 1 == n;
    if n < 2 {
        return Peak {
            frequency_hz: frequency_hz[0],
            value: value_at_i,
            at_grid_edge: true,
        };
    }
    let (mut lo, mut hi) = (frequency_hz[i.saturating_sub(1)], frequency_hz[(i + 1).min(n - 1)]);
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > tolerance_hz {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + INV_PHI * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - INV_PHI * (hi - lo);
            f1 = f(x1);
        }
    }
    let (x, v) = if f1 >= f2 { (x1, f1) } else { (x2, f2) };
    // The grid value can only be beaten, never lost, by the refinement.
    if v >= value_at_i {
        Peak {
            frequency_hz: x,
            value: v,
            at_grid_edge,
        }
    } else {
        Peak {
            frequency_hz: frequency_hz[i],
            value: value_at_i,
            at_grid_edge,
        }
    }
}

/// Index and value of the largest re² + im² (the first on ties; NaN never wins), in the widest
/// compiled variant this CPU runs.
fn argmax_sq(re: &[f64], im: &[f64]) -> (usize, f64) {
    simd_dispatch!(argmax_sq_in(re, im))
}

/// See [`argmax_sq`].
#[inline(always)]
pub(super) fn argmax_sq_in(re: &[f64], im: &[f64]) -> (usize, f64) {
    let n = re.len().min(im.len());
    let (re, im) = (&re[..n], &im[..n]);
    let sq = |j: usize| re[j] * re[j] + im[j] * im[j];
    // The largest value first, by four interleaved running maxima (independent comparisons that
    // vectorise), then the first position that holds it.
    let (re4, re_tail) = re.as_chunks::<4>();
    let (im4, _) = im.as_chunks::<4>();
    let mut lanes = [f64::NEG_INFINITY; 4];
    for (r, i) in re4.iter().zip(im4) {
        for l in 0..4 {
            let v = r[l] * r[l] + i[l] * i[l];
            lanes[l] = if v > lanes[l] { v } else { lanes[l] };
        }
    }
    let mut best = f64::NEG_INFINITY;
    for v in lanes.into_iter().chain((n - re_tail.len()..n).map(sq)) {
        if v > best {
            best = v;
        }
    }
    let j = (0..n).find(|&j| sq(j) == best).unwrap_or(0);
    (j, if n > 0 { sq(j) } else { f64::NAN })
}

/// Index and value of the largest element (the first on ties; NaN never wins), in the widest
/// compiled variant this CPU runs.
fn argmax(x: &[f64]) -> (usize, f64) {
    simd_dispatch!(argmax_in(x))
}

/// See [`argmax`]: eight interleaved running maxima with their positions (independent
/// comparisons and selects that vectorise; on a tie a lane keeps its earlier position), then the
/// best lane, the earliest position among equal values.
#[inline(always)]
pub(super) fn argmax_in(x: &[f64]) -> (usize, f64) {
    let (x8, tail) = x.as_chunks::<8>();
    let mut best = [f64::NEG_INFINITY; 8];
    let mut at = [0u64; 8];
    for (k, v) in x8.iter().enumerate() {
        for l in 0..8 {
            let bigger = v[l] > best[l];
            best[l] = if bigger { v[l] } else { best[l] };
            at[l] = if bigger { (8 * k + l) as u64 } else { at[l] };
        }
    }
    let (mut value, mut index) = (f64::NEG_INFINITY, usize::MAX);
    let lanes = best.iter().zip(&at).map(|(&v, &i)| (v, i as usize));
    let rest = tail.iter().enumerate().map(|(j, &v)| (v, x.len() - tail.len() + j));
    for (v, i) in lanes.chain(rest) {
        if v > value || (v == value && i < index && v > f64::NEG_INFINITY) {
            (value, index) = (v, i);
        }
    }
    if index == usize::MAX {
        // Nothing above −∞: the first value that is not NaN, if any.
        let j = x.iter().position(|v| !v.is_nan()).unwrap_or(0);
        return (j, x.get(j).copied().unwrap_or(f64::NAN));
    }
    (index, value)
}

/// The peak of `f` around grid maximum `i` (value `values_sq.1`, neighbours `values_sq.0` and
/// `values_sq.2`): Brent's method ([`brent_max`]) started from the vertex of the parabola through
/// the three grid points, on a bracket a tenth of the grid spacing wide around it. When the
/// maximum lands on an edge of that narrow bracket (the parabola was off), the full bracket
/// between the neighbours is searched instead. The grid value is never lost: a refinement that
/// does not beat it returns the grid point.
fn refine_from_parabola(
    frequency_hz: &[f64],
    values_sq: (f64, f64, f64),
    i: usize,
    tolerance_hz: f64,
    f: impl Fn(f64) -> f64 + Copy,
) -> Peak {
    let n = frequency_hz.len();
    let at_grid_edge = i == 0 || i + 1 >= n;
    let (y0, y1, y2) = values_sq;
    let keep_best = |(x, v): (f64, f64)| Peak {
        frequency_hz: if v >= y1 { x } else { frequency_hz[i] },
        value: if v >= y1 { v } else { y1 },
        at_grid_edge,
    };
    if n < 2 {
        return Peak {
            frequency_hz: frequency_hz[0],
            value: y1,
            at_grid_edge: true,
        };
    }
    let (x0, x2) = (frequency_hz[i.saturating_sub(1)], frequency_hz[(i + 1).min(n - 1)]);
    let x1 = frequency_hz[i];
    let full = || keep_best(brent_max(x0, x2, x1, y1, tolerance_hz, f));
    if at_grid_edge {
        return full();
    }
    let denom = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / denom;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / denom;
    if a.is_nan() || a >= 0.0 {
        return full();
    }
    let vertex = (-b / (2.0 * a)).clamp(x0, x2);
    let half = 0.05 * (x1 - x0).min(x2 - x1);
    let (lo, hi) = ((vertex - half).max(x0), (vertex + half).min(x2));
    let (x, v) = brent_max(lo, hi, vertex, f(vertex), tolerance_hz, f);
    let at_edge = |x: f64, edge: f64, outer: f64| (x - edge).abs() <= 2.0 * tolerance_hz && edge != outer;
    if at_edge(x, lo, x0) || at_edge(x, hi, x2) || v < y1 {
        return full();
    }
    keep_best((x, v))
}

/// (iω)^α near a reference frequency ω₀ whose (iω₀)^α is known: (iω)^α = (iω₀)^α · (1 + δ)^α,
/// δ = ω/ω₀ − 1, with (1 + δ)^α = exp(α·ln(1 + δ)) summed from the two series when |δ| ≤ 1/64
/// (terms to δ¹¹ and y⁸, y = α·ln(1 + δ): truncation below 1e-19, so the result is within a few
/// ulps of `powf`), and one `powf` otherwise. Every step of a peak search lies between the grid
/// neighbours of the grid maximum, within 1.5 % of it on the shipped grids.
#[derive(Debug, Clone, Copy)]
pub(super) struct NearPower {
    law: FractionalZener,
    omega_ref: f64,
    w_ref: Complex64,
}

impl NearPower {
    fn new(law: FractionalZener, omega_ref: f64) -> Self {
        Self {
            law,
            omega_ref,
            w_ref: law.power(omega_ref),
        }
    }

    fn at(&self, omega: f64) -> Complex64 {
        let d = omega / self.omega_ref - 1.0;
        let near = d.abs() <= 1.0 / 64.0; // false for NaN too
        if !near {
            return self.law.power(omega);
        }
        // ln(1 + d) = d·(1 − d/2 + d²/3 − … − d¹⁰/10 + d¹⁰·d/11) and exp(y) to y⁸/8!, both by
        // Estrin's scheme (pairs of terms combined with d², d⁴, d⁸): the pairs do not wait on one
        // another, so a step of the peak search, which waits on this, waits less than for Horner.
        let (d2, d4) = (d * d, d * d * (d * d));
        let pair = |lo: f64, hi: f64, x: f64| lo + hi * x;
        let ln = d
            * (pair(
                pair(pair(1.0, -1.0 / 2.0, d), pair(1.0 / 3.0, -1.0 / 4.0, d), d2),
                pair(pair(1.0 / 5.0, -1.0 / 6.0, d), pair(1.0 / 7.0, -1.0 / 8.0, d), d2),
                d4,
            ) + d4 * d4 * pair(pair(1.0 / 9.0, -1.0 / 10.0, d), 1.0 / 11.0, d2));
        let y = self.law.alpha() * ln;
        let (y2, y4) = (y * y, y * y * (y * y));
        let e = pair(
            pair(pair(1.0, 1.0, y), pair(1.0 / 2.0, 1.0 / 6.0, y), y2),
            pair(pair(1.0 / 24.0, 1.0 / 120.0, y), pair(1.0 / 720.0, 1.0 / 5040.0, y), y2),
            y4,
        ) + y4 * y4 / 40320.0;
        self.w_ref * e
    }
}

/// Peak apparent mass and peak transmissibility of a system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    /// max |M|, kg, and where.
    pub apparent_mass: Peak,
    /// max |T| and where (for the rigid seat, |T| = 1 everywhere and the peak is reported at the
    /// first grid frequency).
    pub transmissibility: Peak,
}

/// Tolerance of the peak refinement, Hz.
pub const PEAK_TOLERANCE_HZ: f64 = 1e-5;

impl Response {
    /// Locate the peaks of |M| and |T| of `system` from its curve on `grid`.
    pub fn locate<B: BodyModel>(system: &SeatSystem<B>, grid: &FrequencyGrid, curve: &Curve) -> Self {
        // Search on squared magnitudes (monotone in |·|, no square roots in the loop).
        let neighbours = |re: &[f64], im: &[f64], (i, v): (usize, f64)| {
            let sq = |j: usize| re[j] * re[j] + im[j] * im[j];
            let last = re.len() - 1;
            (i, (sq(i.saturating_sub(1)), v, sq((i + 1).min(last))))
        };
        let m = neighbours(
            &curve.apparent_mass_re_kg,
            &curve.apparent_mass_im_kg,
            argmax_sq(&curve.apparent_mass_re_kg, &curve.apparent_mass_im_kg),
        );
        let t = system.cushion().is_some().then(|| {
            neighbours(
                &curve.transmissibility_re,
                &curve.transmissibility_im,
                argmax_sq(&curve.transmissibility_re, &curve.transmissibility_im),
            )
        });
        Self::refine(system, grid.frequency_hz(), m, t)
    }

    /// [`Response::locate`] from the squared magnitudes |M|² and |T|² on `grid`
    /// ([`CurveKernel::magnitudes_sq`](super::CurveKernel::magnitudes_sq)) of a system with a cushion.
    pub fn locate_sq<B: BodyModel>(system: &SeatSystem<B>, grid: &FrequencyGrid, m_sq: &[f64], t_sq: &[f64]) -> Self {
        let neighbours = |x: &[f64]| {
            let (i, v) = argmax(x);
            (i, (x[i.saturating_sub(1)], v, x[(i + 1).min(x.len() - 1)]))
        };
        let t = system.cushion().is_some().then(|| neighbours(t_sq));
        Self::refine(system, grid.frequency_hz(), neighbours(m_sq), t)
    }

    /// Refine the grid maxima (index, squared values at i − 1, i, i + 1) of |M| and, with a
    /// cushion, |T|.
    fn refine<B: BodyModel>(
        system: &SeatSystem<B>,
        f_hz: &[f64],
        (i, values): (usize, (f64, f64, f64)),
        transmissibility: Option<(usize, (f64, f64, f64))>,
    ) -> Self {
        // (iω)^α from the grid maximum's, by series ([`NearPower`]), instead of a powf per step.
        let near = |i: usize| system.cushion().map(|c| NearPower::new(c.law, 2.0 * PI * f_hz[i]));
        let sq = move |near: Option<NearPower>, f: f64| {
            let omega = 2.0 * PI * f;
            match near {
                Some(p) => system.response_sq_with(omega, &|_| p.at(omega)),
                None => system.response_sq(omega),
            }
        };
        let m_near = near(i);
        let mut apparent_mass = refine_from_parabola(f_hz, values, i, PEAK_TOLERANCE_HZ, |f| sq(m_near, f).0);
        apparent_mass.value = apparent_mass.value.sqrt();
        let transmissibility = match transmissibility {
            None => Peak {
                frequency_hz: f_hz[0],
                value: 1.0,
                at_grid_edge: false,
            },
            Some((i, values)) => {
                let t_near = near(i);
                let mut p = refine_from_parabola(f_hz, values, i, PEAK_TOLERANCE_HZ, |f| sq(t_near, f).1);
                p.value = p.value.sqrt();
                p
            }
        };
        Self {
            apparent_mass,
            transmissibility,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{paper_body, paper_cushion};
    use super::*;
    use crate::body::{Branch, ParallelBody};
    use crate::seat::{CurveKernel, Spacing};

    proptest::proptest! {
        /// The lane-wise arg-max finds what a plain scan finds: the first largest value.
        #[test]
        fn argmax_is_the_first_largest(
            x in proptest::collection::vec(proptest::prop_oneof![
                proptest::strategy::Strategy::prop_map(-3i32..4, f64::from),
                proptest::num::f64::NORMAL,
                proptest::strategy::Just(f64::NAN),
                proptest::strategy::Just(f64::NEG_INFINITY),
            ], 0..70)
        ) {
            let mut expect = (0, x.first().copied().unwrap_or(f64::NAN));
            let mut found = false;
            for (j, &v) in x.iter().enumerate() {
                if v > expect.1 || (!found && !v.is_nan()) {
                    expect = (j, v);
                    found = true;
                }
            }
            let got = argmax(&x);
            proptest::prop_assert_eq!(got.0, expect.0);
            proptest::prop_assert!(got.1 == expect.1 || (got.1.is_nan() && expect.1.is_nan()), "{x:?}: {got:?} vs {expect:?}");
        }

        /// The interleaved maximum finds what a plain scan finds: the first largest re² + im².
        #[test]
        fn argmax_sq_is_the_first_largest(
            pairs in proptest::collection::vec((-4i8..4, -4i8..4), 1..40),
        ) {
            // Small integers: many ties, exact squares.
            let re: Vec<f64> = pairs.iter().map(|p| p.0 as f64).collect();
            let im: Vec<f64> = pairs.iter().map(|p| p.1 as f64).collect();
            let sq: Vec<f64> = re.iter().zip(&im).map(|(r, i)| r * r + i * i).collect();
            let mut expected = 0;
            for j in 1..sq.len() {
                if sq[j] > sq[expected] {
                    expected = j;
                }
            }
            proptest::prop_assert_eq!(argmax_sq(&re, &im), (expected, sq[expected]));
        }
    }

    /// The series for (iω)^α near a reference agrees with powf to a few ulps inside |δ| ≤ 1/64,
    /// and is powf outside.
    #[test]
    fn near_power_matches_powf() {
        let law = FractionalZener::new(40_000.0, 0.4, 0.02, 16_000.0, 4603.0).unwrap();
        for omega_ref in [3.0, 25.0, 31.4, 120.0] {
            let near = NearPower::new(law, omega_ref);
            for k in -40..=40 {
                let omega = omega_ref * (1.0 + f64::from(k) / 2000.0);
                let (got, want) = (near.at(omega), law.power(omega));
                assert!(
                    (got - want).norm() <= 8.0 * f64::EPSILON * want.norm(),
                    "{omega}: {got} vs {want}"
                );
            }
        }
    }

    /// model.md §4: the rigid-seat peak |ms + H| is about 97 kg near 4.3 Hz; the cushion peak |M|
    /// about 180 kg near 3.9 Hz at (ε0 0.5, amplitude 0.1) — "about twice, slightly lower frequency".
    #[test]
    fn representative_peaks_have_the_published_shape() {
        let grid = FrequencyGrid::new(0.5, 20.0, 40, Spacing::Linear).unwrap();
        let body = paper_body();
        let mut kernel = CurveKernel::new(grid.clone());
        let mut curve = Curve::default();
        let rigid = SeatSystem::new(body.clone(), 8.1, None).unwrap();
        kernel.evaluate(&body, 8.1, None, &mut curve);
        let r = Response::locate(&rigid, &grid, &curve);
        let cushion = paper_cushion(0.1);
        let soft = SeatSystem::new(body.clone(), 8.1, Some(cushion)).unwrap();
        kernel.evaluate(&body, 8.1, Some(&cushion), &mut curve);
        let c = Response::locate(&soft, &grid, &curve);
        assert!((r.apparent_mass.value - 97.0).abs() < 3.0, "{r:?}");
        assert!((r.apparent_mass.frequency_hz - 4.3).abs() < 0.2, "{r:?}");
        assert!((c.apparent_mass.value - 180.0).abs() < 8.0, "{c:?}");
        assert!((c.apparent_mass.frequency_hz - 3.9).abs() < 0.2, "{c:?}");
        let ratio = c.apparent_mass.value / r.apparent_mass.value;
        assert!((1.7..2.3).contains(&ratio) && c.apparent_mass.frequency_hz < r.apparent_mass.frequency_hz);
    }

    /// A coarse grid plus refinement finds the peak to 0.01 Hz: compare against a dense scan.
    #[test]
    fn peak_refinement_beats_grid_resolution() {
        let body = paper_body();
        let cushion = paper_cushion(0.1);
        let system = SeatSystem::new(body.clone(), 8.1, Some(cushion)).unwrap();
        let dense = FrequencyGrid::new(2.0, 6.0, 400_001, Spacing::Linear).unwrap();
        let (mut best_f, mut best_v) = (0.0, 0.0);
        for (&f, &w) in dense.frequency_hz().iter().zip(dense.omega_rad_s()) {
            let v = system.apparent_mass_kg(w).norm();
            if v > best_v {
                (best_f, best_v) = (f, v);
            }
        }
        for points in [12, 25, 64] {
            let grid = FrequencyGrid::new(0.5, 20.0, points, Spacing::Log).unwrap();
            let mut kernel = CurveKernel::new(grid.clone());
            let mut curve = Curve::default();
            kernel.evaluate(&body, 8.1, Some(&cushion), &mut curve);
            let peak = Response::locate(&system, &grid, &curve).apparent_mass;
            assert!(
                (peak.frequency_hz - best_f).abs() < 1e-4,
                "{points}: {peak:?} vs {best_f}"
            );
            assert!(peak.value >= best_v * (1.0 - 1e-12));
            assert!(!peak.at_grid_edge);
        }
    }

    #[test]
    fn parabola_started_refinement_agrees_with_the_full_golden_section() {
        // Bodies over a spread of resonances and dampings, on coarse linear and log grids.
        for (spacing, points) in [(Spacing::Linear, 64), (Spacing::Log, 256), (Spacing::Log, 40)] {
            let grid = FrequencyGrid::new(0.5, 20.0, points, spacing).unwrap();
            for (f1, z1) in [(3.5, 0.2), (5.0, 0.4), (6.5, 0.6), (4.2, 0.15)] {
                let body = ParallelBody::new(
                    8.0,
                    vec![
                        Branch::modal(42.0, f1, z1).unwrap(),
                        Branch::modal(12.0, 10.5, 0.35).unwrap(),
                    ],
                )
                .unwrap();
                let system = SeatSystem::new(body, 8.1, Some(paper_cushion(0.1))).unwrap();
                let mut kernel = CurveKernel::new(grid.clone());
                let mut curve = Curve::default();
                kernel.evaluate(system.body(), 8.1, system.cushion(), &mut curve);
                let fast = Response::locate(&system, &grid, &curve);
                let m_abs: Vec<f64> = (0..curve.len()).map(|i| curve.apparent_mass_abs_kg(i)).collect();
                let full = refine_peak(grid.frequency_hz(), &m_abs, PEAK_TOLERANCE_HZ, |f| {
                    system.apparent_mass_kg(2.0 * PI * f).norm()
                });
                assert!(
                    (fast.apparent_mass.frequency_hz - full.frequency_hz).abs() < 3.0 * PEAK_TOLERANCE_HZ,
                    "{f1} Hz, zeta {z1}, {points} points: {} vs {}",
                    fast.apparent_mass.frequency_hz,
                    full.frequency_hz
                );
                assert!((fast.apparent_mass.value - full.value).abs() < 1e-9 * full.value);
            }
        }
    }
}
