//! The batch kernel: Eq. 13 over a whole frequency grid in structure-of-arrays form, with one complex
//! division per point.
//!
//! Writing H = A/B (the body's apparent mass as a fraction on the grid, [`GridFraction`]) and
//! G = P/D with D = 1 + b w, P = k D + C1 + C2 w, w = (iω)^α ([`FractionalPowers`]):
//!
//! ```text
//!     Q = B·S·P − ω² h A D,     M = ms + A·S·P / Q,     T = B·S·P / Q
//! ```
//!
//! (iω)^α is computed once per frequency and shared by every body with the same α. A caller that
//! needs only the peaks takes [`CurveKernel::magnitudes_sq`]: the same operations in one pass that
//! keeps A, B, M and T in registers and stores |M|² and |T|². A caller that needs only the strain
//! and seat sums of an excitation takes [`CurveKernel::strain_and_seat_sums`].
//!
//! The kernel takes any [`BodyModel`]: the body fills A/B through
//! [`BodyModel::apparent_mass_on_grid`], point by point by default, branch by branch for a
//! [`ParallelBody`](crate::body::ParallelBody).
//!
//! Files: `fraction.rs` the body's side (A/B and what is kept of it), `passes.rs` the loops,
//! `simd.rs` their AVX2 + FMA and AVX-512 variants and the runtime dispatch.

mod fraction;
pub(in crate::seat) mod passes;
pub(in crate::seat) mod simd;

pub use fraction::GridFraction;

use self::fraction::{Filled, FractionBuffers, FusedMagnitudes};
use self::passes::{CoupledConstants, SumsBasis, SumsConstants, basis_pass, coupled_pass, lane_sums, sums_pass};
use self::simd::simd_dispatch;
use crate::body::BodyModel;
use crate::seat::{Cushion, FrequencyGrid};

/// w = (iω)^α over a grid, in split real/imaginary arrays.
#[derive(Debug, Clone, PartialEq)]
pub struct FractionalPowers {
    alpha: f64,
    re: Vec<f64>,
    im: Vec<f64>,
}

impl FractionalPowers {
    pub fn new(grid: &FrequencyGrid, alpha: f64) -> Self {
        let (s, c) = (alpha * std::f64::consts::FRAC_PI_2).sin_cos();
        let mag: Vec<f64> = grid.omega_rad_s.iter().map(|w| w.powf(alpha)).collect();
        Self {
            alpha,
            re: mag.iter().map(|m| m * c).collect(),
            im: mag.iter().map(|m| m * s).collect(),
        }
    }
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
}

/// M(ω) and T(ω) over a grid, split into real and imaginary parts. On a suspension
/// ([`CurveKernel::suspend`]) M and T are the floor's, and the factors T_s (floor → plate) and T_c
/// (plate → cushion top) are kept beside them; without one those two are empty.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curve {
    pub apparent_mass_re_kg: Vec<f64>,
    pub apparent_mass_im_kg: Vec<f64>,
    pub transmissibility_re: Vec<f64>,
    pub transmissibility_im: Vec<f64>,
    pub suspension_transmissibility_re: Vec<f64>,
    pub suspension_transmissibility_im: Vec<f64>,
    pub cushion_transmissibility_re: Vec<f64>,
    pub cushion_transmissibility_im: Vec<f64>,
}

impl Curve {
    /// |M| at grid point i, kg.
    pub fn apparent_mass_abs_kg(&self, i: usize) -> f64 {
        self.apparent_mass_re_kg[i].hypot(self.apparent_mass_im_kg[i])
    }
    /// |T| at grid point i.
    pub fn transmissibility_abs(&self, i: usize) -> f64 {
        self.transmissibility_re[i].hypot(self.transmissibility_im[i])
    }
    pub fn len(&self) -> usize {
        self.apparent_mass_re_kg.len()
    }
    pub fn is_empty(&self) -> bool {
        self.apparent_mass_re_kg.is_empty()
    }

    /// T_s at grid point i (1 without a suspension).
    pub fn suspension_transmissibility(&self, i: usize) -> num_complex::Complex64 {
        match self.suspension_transmissibility_re.get(i) {
            Some(re) => num_complex::Complex64::new(*re, self.suspension_transmissibility_im[i]),
            None => num_complex::Complex64::new(1.0, 0.0),
        }
    }

    /// T_c at grid point i (T itself without a suspension).
    pub fn cushion_transmissibility(&self, i: usize) -> num_complex::Complex64 {
        match self.cushion_transmissibility_re.get(i) {
            Some(re) => num_complex::Complex64::new(*re, self.cushion_transmissibility_im[i]),
            None => num_complex::Complex64::new(self.transmissibility_re[i], self.transmissibility_im[i]),
        }
    }

    /// Every array to `n` points (the values of a grown curve are overwritten by the kernel).
    fn resize(&mut self, n: usize) {
        for v in [
            &mut self.suspension_transmissibility_re,
            &mut self.suspension_transmissibility_im,
            &mut self.cushion_transmissibility_re,
            &mut self.cushion_transmissibility_im,
        ] {
            v.clear();
        }
        for v in [
            &mut self.apparent_mass_re_kg,
            &mut self.apparent_mass_im_kg,
            &mut self.transmissibility_re,
            &mut self.transmissibility_im,
        ] {
            v.resize(n, 0.0);
        }
    }
}

/// Reusable batch evaluator of Eq. 13 over one grid (scratch buffers kept between calls).
#[derive(Debug, Clone)]
pub struct CurveKernel {
    grid: FrequencyGrid,
    powers: Option<FractionalPowers>,
    /// H = A/B of the last body (re-used while the same body is evaluated on other cushions, as in
    /// the amplitude iteration).
    fraction: FractionBuffers,
    /// Per-point terms of [`CurveKernel::strain_and_seat_sums`].
    strain_terms: Vec<f64>,
    seat_terms: Vec<f64>,
    /// [`SumsBasis`] of the body in the buffers for the (α, h) of `sums_key` (bits), None when
    /// not computed for the current body.
    sums_key: Option<(u64, u64)>,
    sums_basis: SumsBasis,
    /// |M|² and |T|² of [`CurveKernel::magnitudes_sq`].
    m_sq: Vec<f64>,
    t_sq: Vec<f64>,
}

impl CurveKernel {
    pub fn new(grid: FrequencyGrid) -> Self {
        let n = grid.len();
        Self {
            grid,
            powers: None,
            fraction: FractionBuffers::zeros(n),
            strain_terms: vec![0.0; n],
            seat_terms: vec![0.0; n],
            sums_key: None,
            sums_basis: SumsBasis::zeros(n),
            m_sq: vec![0.0; n],
            t_sq: vec![0.0; n],
        }
    }

    pub fn grid(&self) -> &FrequencyGrid {
        &self.grid
    }

    /// Evaluate M and T of `body` on `plate_mass_kg` and `cushion` (None: rigid seat) into `out`.
    pub fn evaluate<B: BodyModel>(&mut self, body: &B, plate_mass_kg: f64, cushion: Option<&Cushion>, out: &mut Curve) {
        out.resize(self.grid.len());
        self.set_body(body);
        self.close(plate_mass_kg, cushion, out);
    }

    /// M and T into `out` (of the grid's length) from the H = A/B in the buffers.
    fn close(&mut self, plate_mass_kg: f64, cushion: Option<&Cushion>, out: &mut Curve) {
        let f = &self.fraction;
        match cushion {
            None => {
                // Rigid seat: M = ms + A/B, T = 1.
                let it = f.a_re.iter().zip(&f.a_im).zip(f.b_re.iter().zip(&f.b_im));
                for (((m_re, m_im), ((ar, ai), (br, bi))), (t_re, t_im)) in out
                    .apparent_mass_re_kg
                    .iter_mut()
                    .zip(out.apparent_mass_im_kg.iter_mut())
                    .zip(it)
                    .zip(
                        out.transmissibility_re
                            .iter_mut()
                            .zip(out.transmissibility_im.iter_mut()),
                    )
                {
                    let inv = 1.0 / (br * br + bi * bi);
                    *m_re = plate_mass_kg + (ar * br + ai * bi) * inv;
                    *m_im = (ai * br - ar * bi) * inv;
                    *t_re = 1.0;
                    *t_im = 0.0;
                }
            }
            Some(c) => {
                self.set_powers(c.law.alpha());
                let (f, powers) = (&self.fraction, self.powers.as_ref().expect("set above"));
                simd_dispatch!(coupled_pass(
                    &self.grid.omega_sq,
                    &powers.re,
                    &powers.im,
                    (&f.a_re, &f.a_im, &f.b_re, &f.b_im),
                    CoupledConstants::new(plate_mass_kg, c),
                    out,
                ));
            }
        }
    }

    /// Put the plate of an evaluated curve on a suspension: T_s = (k + iωc)/(k + iωc − ω² M_c) per
    /// point, M = T_s·M_c, T = T_s·T_c, with T_s and T_c kept in the curve. One complex division
    /// per point.
    pub fn suspend(&self, suspension: &crate::seat::LinearSuspension, out: &mut Curve) {
        let n = out.len();
        out.suspension_transmissibility_re.resize(n, 0.0);
        out.suspension_transmissibility_im.resize(n, 0.0);
        out.cushion_transmissibility_re.clear();
        out.cushion_transmissibility_re.extend_from_slice(&out.transmissibility_re);
        out.cushion_transmissibility_im.clear();
        out.cushion_transmissibility_im.extend_from_slice(&out.transmissibility_im);
        for (i, &w) in self.grid.omega_rad_s().iter().enumerate() {
            let m = num_complex::Complex64::new(out.apparent_mass_re_kg[i], out.apparent_mass_im_kg[i]);
            let t = num_complex::Complex64::new(out.transmissibility_re[i], out.transmissibility_im[i]);
            let ts = suspension.transmissibility(w, m);
            let (m, t) = (ts * m, ts * t);
            out.suspension_transmissibility_re[i] = ts.re;
            out.suspension_transmissibility_im[i] = ts.im;
            out.apparent_mass_re_kg[i] = m.re;
            out.apparent_mass_im_kg[i] = m.im;
            out.transmissibility_re[i] = t.re;
            out.transmissibility_im[i] = t.im;
        }
    }

    /// |M|² and |T|² of `body` on `plate_mass_kg` and `cushion` over the grid, for a caller that
    /// needs only the peaks: the arithmetic of [`CurveKernel::evaluate`] followed by re² + im², so
    /// the same bits, but for a parallel body of up to four branches in one pass that keeps
    /// H = A/B, M and T in registers (other bodies go through [`CurveKernel::evaluate`]'s steps).
    pub fn magnitudes_sq<B: BodyModel>(&mut self, body: &B, plate_mass_kg: f64, cushion: &Cushion) -> (&[f64], &[f64]) {
        self.set_powers(cushion.law.alpha());
        let powers = self.powers.as_ref().expect("set above");
        let mut batch = GridFraction::for_magnitudes(
            &self.grid,
            &mut self.fraction,
            FusedMagnitudes {
                powers: (&powers.re, &powers.im),
                constants: CoupledConstants::new(plate_mass_kg, cushion),
                out: (&mut self.m_sq, &mut self.t_sq),
            },
        );
        body.apparent_mass_on_grid(&mut batch);
        match batch.finish() {
            Filled::Magnitudes => {}
            filled => {
                if filled == Filled::Buffers {
                    self.sums_key = None;
                }
                let mut curve = Curve::default();
                curve.resize(self.grid.len());
                self.close(plate_mass_kg, Some(cushion), &mut curve);
                for i in 0..curve.len() {
                    let sq = |re: &[f64], im: &[f64]| re[i] * re[i] + im[i] * im[i];
                    self.m_sq[i] = sq(&curve.apparent_mass_re_kg, &curve.apparent_mass_im_kg);
                    self.t_sq[i] = sq(&curve.transmissibility_re, &curve.transmissibility_im);
                }
            }
        }
        (&self.m_sq, &self.t_sq)
    }

    /// The two quadrature sums of a cushion under an excitation, without storing the curve:
    /// (Σ w_strain·|1 − T|², Σ w_seat·|T|²) over the grid. With Q = B·S·P − ω²h·A·D,
    /// 1 − T = −ω²h·A·D / Q and T = B·S·P / Q, so each point needs |Q|² and no complex division.
    /// The sums use four interleaved partial sums in a fixed order (the same bits in every SIMD
    /// variant and on every thread count).
    pub fn strain_and_seat_sums<B: BodyModel>(
        &mut self,
        body: &B,
        cushion: &Cushion,
        strain_weights: &[f64],
        seat_weights: &[f64],
    ) -> (f64, f64) {
        assert!(strain_weights.len() == self.grid.len() && seat_weights.len() == self.grid.len());
        self.set_body(body);
        self.set_powers(cushion.law.alpha());
        let f = &self.fraction;
        let key = (cushion.law.alpha().to_bits(), cushion.thickness_m.to_bits());
        if self.sums_key != Some(key) {
            let powers = self.powers.as_ref().expect("set above");
            simd_dispatch!(basis_pass(
                &self.grid.omega_sq,
                (&powers.re, &powers.im),
                (&f.a_re, &f.a_im, &f.b_re, &f.b_im),
                cushion.thickness_m,
                &mut self.sums_basis,
            ));
            self.sums_key = Some(key);
        }
        let law = &cushion.law;
        let a = cushion.contact_area_m2;
        simd_dispatch!(sums_pass(
            (&f.b_re, &f.b_im),
            &self.sums_basis,
            SumsConstants {
                p: a * (law.k_pa() + law.c1_pa()),
                r: a * (law.k_pa() * law.b_s_alpha() + law.c2_pa_s_alpha()),
                b: law.b_s_alpha(),
            },
            (strain_weights, seat_weights),
            (&mut self.strain_terms, &mut self.seat_terms),
        ));
        (lane_sums(&self.strain_terms), lane_sums(&self.seat_terms))
    }

    /// H = A/B of `body` in the buffers ([`BodyModel::apparent_mass_on_grid`]; a parallel body's is
    /// kept while the same body is evaluated again).
    fn set_body<B: BodyModel>(&mut self, body: &B) {
        let mut batch = GridFraction::for_buffers(&self.grid, &mut self.fraction);
        body.apparent_mass_on_grid(&mut batch);
        if batch.finish() == Filled::Buffers {
            self.sums_key = None;
        }
    }

    /// (iω)^α over the grid in `self.powers` (kept while α does not change).
    fn set_powers(&mut self, alpha: f64) {
        if self.powers.as_ref().is_none_or(|p| p.alpha != alpha) {
            self.powers = Some(FractionalPowers::new(&self.grid, alpha));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{paper_body, paper_cushion};
    use super::*;
    use crate::body::{Branch, ParallelBody};
    use crate::foam::FractionalZener;
    use crate::seat::{SeatSystem, Spacing};
    use approx::assert_relative_eq;
    use num_complex::Complex64;

    /// The batch kernel (common-denominator form) against the direct Eq. 13 formula.
    #[test]
    fn kernel_matches_direct_formula() {
        let grid = FrequencyGrid::new(0.0, 40.0, 161, Spacing::Linear).unwrap();
        let body = paper_body();
        let mut kernel = CurveKernel::new(grid.clone());
        let mut curve = Curve::default();
        for cushion in [Some(paper_cushion(0.1)), Some(paper_cushion(0.0)), None] {
            let system = SeatSystem::new(body.clone(), 8.1, cushion).unwrap();
            kernel.evaluate(&body, 8.1, cushion.as_ref(), &mut curve);
            for (i, &w) in grid.omega_rad_s().iter().enumerate() {
                let (m, t) = system.response(w);
                let tol = 1e-12 * m.norm();
                assert!((curve.apparent_mass_re_kg[i] - m.re).abs() <= tol, "M re at {w}");
                assert!((curve.apparent_mass_im_kg[i] - m.im).abs() <= tol, "M im at {w}");
                assert!((curve.transmissibility_re[i] - t.re).abs() <= 1e-12 * t.norm());
                assert!((curve.transmissibility_im[i] - t.im).abs() <= 1e-12 * t.norm());
                // The peak search's squared magnitudes.
                let (m_sq, t_sq) = system.response_sq(w);
                assert!((m_sq - m.norm_sqr()).abs() <= 1e-12 * m.norm_sqr(), "|M|² at {w}");
                assert!((t_sq - t.norm_sqr()).abs() <= 1e-12 * t.norm_sqr(), "|T|² at {w}");
            }
        }
    }

    #[test]
    fn strain_and_seat_sums_equal_the_sums_over_the_curve() {
        // Weighted sums of |1 − T|² and |T|² from the stored curve (T by complex division) and
        // from the fused pass (|·|² over |Q|², no division): equal to rounding.
        let grid = FrequencyGrid::new(0.5, 80.0, 171, Spacing::Log).unwrap();
        let n = grid.len();
        let w1: Vec<f64> = (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let w2: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin().abs() + 0.1).collect();
        let body = paper_body();
        // One kernel for all: its per-body basis must follow the thickness and α.
        let mut kernel = CurveKernel::new(grid.clone());
        let other_alpha = |c: Cushion| {
            let l = c.law;
            let law = FractionalZener::new(l.k_pa(), 0.3, l.b_s_alpha(), l.c1_pa(), l.c2_pa_s_alpha()).unwrap();
            Cushion::new(c.thickness_m, c.contact_area_m2, law).unwrap()
        };
        for cushion in [0.05, 0.1, 0.15, 0.1]
            .into_iter()
            .flat_map(|h| [paper_cushion(h), other_alpha(paper_cushion(h))])
        {
            let mut curve = Curve::default();
            kernel.evaluate(&body, 8.1, Some(&cushion), &mut curve);
            let (mut strain, mut seat) = (0.0, 0.0);
            for i in 0..n {
                let (t_re, t_im) = (curve.transmissibility_re[i], curve.transmissibility_im[i]);
                strain += w1[i] * ((1.0 - t_re).powi(2) + t_im * t_im);
                seat += w2[i] * (t_re * t_re + t_im * t_im);
            }
            let (fused_strain, fused_seat) = kernel.strain_and_seat_sums(&body, &cushion, &w1, &w2);
            let mut fresh = CurveKernel::new(grid.clone());
            assert_eq!(
                fresh.strain_and_seat_sums(&body, &cushion, &w1, &w2),
                (fused_strain, fused_seat)
            );
            assert_relative_eq!(fused_strain, strain, max_relative = 1e-12);
            assert_relative_eq!(fused_seat, seat, max_relative = 1e-12);
        }
    }

    /// A body that offers H(ω) only (the trait's defaults for the fraction and the grid).
    struct ScalarOnly(ParallelBody);

    impl BodyModel for ScalarOnly {
        fn apparent_mass_kg(&self, omega_rad_s: f64) -> Complex64 {
            self.0.apparent_mass_kg(omega_rad_s)
        }
        fn static_mass_kg(&self) -> f64 {
            self.0.static_mass_kg()
        }
    }

    /// The default grid hook (H(ω) point by point, B = 1) against the parallel body's override
    /// (branch by branch, each term divided by its k): the same curve, magnitudes and sums to
    /// rounding, through one kernel shared in turns, so what it keeps of one body must not leak into
    /// the other.
    #[test]
    fn the_default_grid_hook_gives_the_parallel_curve() {
        let grid = FrequencyGrid::new(0.5, 80.0, 171, Spacing::Log).unwrap();
        let n = grid.len();
        let strain_weights: Vec<f64> = (0..n).map(|i| 1.0 / (1.0 + i as f64)).collect();
        let seat_weights: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin().abs() + 0.1).collect();
        // Five branches: past the fused pass of magnitudes_sq.
        let five = ParallelBody::new(
            4.0,
            (0..5)
                .map(|p| Branch::modal(10.0, 3.0 + 2.0 * p as f64, 0.3).unwrap())
                .collect(),
        )
        .unwrap();
        let close = |got: f64, want: f64, scale: f64| (got - want).abs() <= 1e-12 * scale;
        let mut kernel = CurveKernel::new(grid.clone());
        for body in [paper_body(), five] {
            let scalar = ScalarOnly(body.clone());
            for cushion in [Some(paper_cushion(0.1)), None] {
                let (mut fast, mut slow, mut again) = (Curve::default(), Curve::default(), Curve::default());
                kernel.evaluate(&body, 8.1, cushion.as_ref(), &mut fast);
                kernel.evaluate(&scalar, 8.1, cushion.as_ref(), &mut slow);
                kernel.evaluate(&body, 8.1, cushion.as_ref(), &mut again);
                assert_eq!(again, fast);
                for i in 0..n {
                    let (m, t) = (fast.apparent_mass_abs_kg(i), fast.transmissibility_abs(i));
                    assert!(
                        close(slow.apparent_mass_re_kg[i], fast.apparent_mass_re_kg[i], m),
                        "M re {i}"
                    );
                    assert!(
                        close(slow.apparent_mass_im_kg[i], fast.apparent_mass_im_kg[i], m),
                        "M im {i}"
                    );
                    assert!(
                        close(slow.transmissibility_re[i], fast.transmissibility_re[i], t),
                        "T re {i}"
                    );
                    assert!(
                        close(slow.transmissibility_im[i], fast.transmissibility_im[i], t),
                        "T im {i}"
                    );
                }
            }
            let cushion = paper_cushion(0.1);
            let (m, t) = kernel.magnitudes_sq(&body, 8.1, &cushion);
            let (m_fast, t_fast) = (m.to_vec(), t.to_vec());
            let (m_slow, t_slow) = kernel.magnitudes_sq(&scalar, 8.1, &cushion);
            for i in 0..n {
                assert!(close(m_slow[i], m_fast[i], m_fast[i]), "|M|² {i}");
                assert!(close(t_slow[i], t_fast[i], t_fast[i]), "|T|² {i}");
            }
            let fast = kernel.strain_and_seat_sums(&body, &cushion, &strain_weights, &seat_weights);
            let slow = kernel.strain_and_seat_sums(&scalar, &cushion, &strain_weights, &seat_weights);
            assert_relative_eq!(slow.0, fast.0, max_relative = 1e-12);
            assert_relative_eq!(slow.1, fast.1, max_relative = 1e-12);
            assert_eq!(
                kernel.strain_and_seat_sums(&body, &cushion, &strain_weights, &seat_weights),
                fast
            );
        }
    }
}
