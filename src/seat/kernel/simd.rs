//! Runtime dispatch of the grid passes to the widest instruction set this CPU runs.
//!
//! Each pass of [`super::passes`] (and the peak search's arg-max scans) is one `#[inline(always)]`
//! function body compiled three times: as is (baseline x86-64, SSE2), and inside
//! `#[target_feature]` wrappers for AVX2 + FMA and for AVX-512F. [`simd_dispatch!`] calls the
//! widest one; std caches the feature detection. Rust never contracts `a * b + c` into a fused
//! multiply-add on its own, so every variant gives bit-identical results and only the vector width
//! changes (the kernel's tests compare them).

/// Calls the widest compiled variant of a kernel pass this CPU runs (AVX-512, AVX2 + FMA, or the
/// baseline). The variants are one function body compiled three times; Rust never contracts
/// `a * b + c` into a fused multiply-add on its own, so every variant gives bit-identical results
/// and only the vector width changes. The baseline `$f` is the one in scope where the macro is
/// called.
macro_rules! simd_dispatch {
    ($f:ident ( $($arg:expr),* $(,)? )) => {{
        #[cfg(target_arch = "x86_64")]
        {
            use $crate::seat::kernel::simd;
            if simd::simd_level() >= 2 {
                // SAFETY: the CPU supports AVX-512F (checked by simd_level).
                unsafe { simd::avx512::$f($($arg),*) }
            } else if simd::simd_level() == 1 {
                // SAFETY: the CPU supports AVX2 and FMA (checked by simd_level).
                unsafe { simd::avx2::$f($($arg),*) }
            } else {
                $f($($arg),*)
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            $f($($arg),*)
        }
    }};
}
pub(in crate::seat) use simd_dispatch;

/// 2: AVX-512F, 1: AVX2 + FMA, 0: baseline (cached by std's feature detection).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(in crate::seat) fn simd_level() -> u8 {
    if std::is_x86_feature_detected!("avx512f") {
        2
    } else if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        1
    } else {
        0
    }
}

#[cfg(target_arch = "x86_64")]
macro_rules! variants {
    ($name:ident, $features:literal) => {
        pub(in crate::seat) mod $name {
            use crate::seat::kernel::Curve;
            use crate::seat::kernel::passes::{
                self, BranchTerms, CoupledConstants, MountTerms, SumsBasis, SumsConstants, SuspensionConstants,
            };
            use crate::seat::peak;
            #[target_feature(enable = $features)]
            pub unsafe fn branch_pass(
                w: &[f64],
                w2: &[f64],
                acc: (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
                t: BranchTerms,
            ) {
                passes::branch_pass(w, w2, acc, t)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn coupled_pass(
                omega_sq: &[f64],
                w_re: &[f64],
                w_im: &[f64],
                ab: (&[f64], &[f64], &[f64], &[f64]),
                c: CoupledConstants,
                out: &mut Curve,
            ) {
                passes::coupled_pass(omega_sq, w_re, w_im, ab, c, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn basis_pass(
                omega_sq: &[f64],
                w: (&[f64], &[f64]),
                ab: (&[f64], &[f64], &[f64], &[f64]),
                thickness_m: f64,
                out: &mut SumsBasis,
            ) {
                passes::basis_pass(omega_sq, w, ab, thickness_m, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn sums_pass(
                b: (&[f64], &[f64]),
                basis: &SumsBasis,
                c: SumsConstants,
                weights: (&[f64], &[f64]),
                terms: (&mut [f64], &mut [f64]),
            ) {
                passes::sums_pass(b, basis, c, weights, terms)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn argmax_sq_in(re: &[f64], im: &[f64]) -> (usize, f64) {
                peak::argmax_sq_in(re, im)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn magnitudes_pass<const N: usize>(
                omega: &[f64],
                omega_sq: &[f64],
                w: (&[f64], &[f64]),
                body: (f64, &[BranchTerms; N]),
                c: CoupledConstants,
                out: (&mut [f64], &mut [f64]),
            ) {
                passes::magnitudes_pass::<N>(omega, omega_sq, w, body, c, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn suspended_magnitudes_pass(
                omega: (&[f64], &[f64]),
                w: (&[f64], &[f64]),
                ab: (&[f64], &[f64], &[f64], &[f64]),
                cs: (CoupledConstants, SuspensionConstants),
                out: (&mut [f64], &mut [f64]),
            ) {
                passes::suspended_magnitudes_pass(omega, w, ab, cs, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn mount_pass(
                omega_sq: &[f64],
                w: (&[f64], &[f64]),
                ab: (&[f64], &[f64], &[f64], &[f64]),
                basis: &SumsBasis,
                c: (SumsConstants, f64),
                out: &mut MountTerms,
            ) {
                passes::mount_pass(omega_sq, w, ab, basis, c, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn mounted_terms_pass(
                omega: &[f64],
                terms: &MountTerms,
                s: SuspensionConstants,
                weights: (&[f64], &[f64]),
                out: (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
            ) {
                passes::mounted_terms_pass(omega, terms, s, weights, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn suspended_fused_pass<const N: usize>(
                omega: &[f64],
                omega_sq: &[f64],
                w: (&[f64], &[f64]),
                body: (f64, &[BranchTerms; N]),
                c: CoupledConstants,
                s: SuspensionConstants,
                out: (&mut [f64], &mut [f64]),
            ) {
                passes::suspended_fused_pass::<N>(omega, omega_sq, w, body, c, s, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn mounted_sums_pass(
                omega: (&[f64], &[f64]),
                w: (&[f64], &[f64]),
                ab: (&[f64], &[f64], &[f64], &[f64]),
                basis: &SumsBasis,
                cs: ((SumsConstants, f64), SuspensionConstants),
                weights: (&[f64], &[f64]),
                out: (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
            ) {
                passes::mounted_sums_pass(omega, w, ab, basis, cs, weights, out)
            }
            #[target_feature(enable = $features)]
            pub unsafe fn argmax_in(x: &[f64]) -> (usize, f64) {
                peak::argmax_in(x)
            }
        }
    };
}
#[cfg(target_arch = "x86_64")]
variants!(avx2, "avx2,fma");
#[cfg(target_arch = "x86_64")]
variants!(avx512, "avx512f,avx2,fma");

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::super::super::fixtures::{paper_body, paper_cushion};
    use super::super::passes::{
        self, BranchTerms, CoupledConstants, MountTerms, SumsBasis, SumsConstants, SuspensionConstants,
    };
    use super::super::{Curve, FractionalPowers};
    use super::*;
    use crate::seat::peak;
    use crate::seat::{FrequencyGrid, Spacing};

    /// Calls the baseline (0), AVX2 + FMA (1) or AVX-512 (2) variant of a pass.
    macro_rules! at_level {
        ($level:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
            match $level {
                0 => passes_or_peak!($f)($($arg),*),
                // SAFETY: only levels up to simd_level() are run.
                1 => unsafe { avx2::$f($($arg),*) },
                _ => unsafe { avx512::$f($($arg),*) },
            }
        };
    }
    macro_rules! passes_or_peak {
        (argmax_sq_in) => {
            peak::argmax_sq_in
        };
        (argmax_in) => {
            peak::argmax_in
        };
        ($f:ident) => {
            passes::$f
        };
    }

    /// Every variant this CPU runs gives the baseline's bits, pass by pass (an odd grid length, so
    /// the vector loops' tails run too).
    #[test]
    fn every_variant_gives_the_baseline_bits() {
        let grid = FrequencyGrid::new(0.5, 80.0, 203, Spacing::Log).unwrap();
        let n = grid.len();
        let (w, w2) = (&grid.omega_rad_s[..], &grid.omega_sq[..]);
        let body = paper_body();
        let cushion = paper_cushion(0.1);
        let powers = FractionalPowers::new(&grid, cushion.law.alpha());
        let p = (&powers.re[..], &powers.im[..]);
        let terms: [BranchTerms; 2] = std::array::from_fn(|i| BranchTerms::of(&body.branches()[i]));
        let c = CoupledConstants::new(8.1, &cushion);
        let weights: Vec<f64> = (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let run = |level: u8| {
            let (mut a_re, mut a_im, mut b_re, mut b_im) = (vec![8.0; n], vec![0.0; n], vec![1.0; n], vec![0.0; n]);
            for t in terms {
                at_level!(
                    level,
                    branch_pass(w, w2, (&mut a_re, &mut a_im, &mut b_re, &mut b_im), t)
                );
            }
            let ab = (&a_re[..], &a_im[..], &b_re[..], &b_im[..]);
            let mut curve = Curve::default();
            curve.resize(n);
            at_level!(level, coupled_pass(w2, p.0, p.1, ab, c, &mut curve));
            let (mut m_sq, mut t_sq) = (vec![0.0; n], vec![0.0; n]);
            at_level!(
                level,
                magnitudes_pass(w, w2, p, (8.0, &terms), c, (&mut m_sq, &mut t_sq))
            );
            let mut basis = SumsBasis::zeros(n);
            at_level!(level, basis_pass(w2, p, ab, 0.1, &mut basis));
            let (mut strain, mut seat) = (vec![0.0; n], vec![0.0; n]);
            let k = SumsConstants {
                p: 5e3,
                r: 600.0,
                b: 0.02,
            };
            at_level!(
                level,
                sums_pass(
                    (&b_re, &b_im),
                    &basis,
                    k,
                    (&weights, &weights),
                    (&mut strain, &mut seat)
                )
            );
            // The suspended passes.
            let s = SuspensionConstants { k: 18_000.0, c: 900.0 };
            let (mut sm, mut st) = (vec![0.0; n], vec![0.0; n]);
            at_level!(
                level,
                suspended_magnitudes_pass((w, w2), p, ab, (c, s), (&mut sm, &mut st))
            );
            let (mut fm, mut ft) = (vec![0.0; n], vec![0.0; n]);
            at_level!(
                level,
                suspended_fused_pass(w, w2, p, (8.0, &terms), c, s, (&mut fm, &mut ft))
            );
            let mut mount = MountTerms::default();
            mount.resize(n);
            at_level!(level, mount_pass(w2, p, ab, &basis, (k, 8.1), &mut mount));
            let mut four: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
            let [a1, a2, a3, a4] = &mut four;
            at_level!(
                level,
                mounted_terms_pass(w, &mount, s, (&weights, &weights), (a1, a2, a3, a4))
            );
            let mut fused: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
            let [b1, b2, b3, b4] = &mut fused;
            at_level!(
                level,
                mounted_sums_pass(
                    (w, w2),
                    p,
                    ab,
                    &basis,
                    ((k, 8.1), s),
                    (&weights, &weights),
                    (b1, b2, b3, b4)
                )
            );
            assert!(
                four == fused,
                "level {level}: the fused mounted pass differs from the two passes"
            );
            let suspended = (sm, st, fm, ft, four);
            let peaks = (
                at_level!(
                    level,
                    argmax_sq_in(&curve.apparent_mass_re_kg, &curve.apparent_mass_im_kg)
                ),
                at_level!(level, argmax_in(&m_sq)),
            );
            (curve, m_sq, t_sq, strain, seat, peaks, suspended)
        };
        let baseline = run(0);
        for level in 1..=simd_level() {
            assert!(run(level) == baseline, "level {level} differs from the baseline");
        }
    }
}
