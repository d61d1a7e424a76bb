//! The coupled occupant–cushion–seat-plate system (Hou 2014, §4, Eqs. 8–13) and its response
//! metrics.
//!
//! A seat plate of mass ms is driven by F(t); a foam cushion of thickness h and contact area S sits
//! on it; the occupant, of apparent mass H(ω), sits on the cushion. With Zs the plate and Z0 the
//! cushion-top displacement, the cushion force is V = S·G(ω)·(Zs − Z0)/h and the body force is
//! −ω² H Z0. Eliminating Z0 gives the apparent mass at the plate and the plate-to-cushion-top
//! transmissibility:
//!
//! ```text
//!     M(ω) = ms + H(ω) / (1 − ω² h H(ω) / (S G(ω)))          [kg]       (Eq. 13)
//!     T(ω) = Z0 / Zs = 1 / (1 − ω² h H(ω) / (S G(ω)))
//! ```
//!
//! M(0) = ms + H(0); as h → 0 (or without a cushion, the rigid seat) M = ms + H and T = 1.
//!
//! **Batch kernel.** [`CurveKernel`] evaluates M and T over a frequency grid in structure-of-arrays
//! form with one complex division per point. Writing H = A/B (accumulated branch by branch with
//! normalised terms, no division) and G = P/D with D = 1 + b w, P = k D + C1 + C2 w, w = (iω)^α:
//!
//! ```text
//!     Q = B·S·P − ω² h A D,     M = ms + A·S·P / Q,     T = B·S·P / Q
//! ```
//!
//! (iω)^α is computed once per frequency and shared by every body with the same α. A caller that
//! needs only the peaks takes [`CurveKernel::magnitudes_sq`]: the same operations in one pass that
//! keeps A, B, M and T in registers and stores |M|² and |T|².
//!
//! **Peaks** are located beyond the grid: the grid maximum of |M| (or |T|) brackets the peak between
//! its neighbours, and Brent's method (parabolic steps safeguarded by golden section) on the exact
//! scalar |M(ω)|² ([`SeatSystem::response_sq`], the kernel's algebra for one frequency) refines it
//! to 1e-5 Hz.

use crate::body::{BodyModel, ParallelBody};
use crate::foam::{Foam, FoamError, FractionalZener, OutsideTable};
use num_complex::Complex64;
use std::f64::consts::PI;
use thiserror::Error;

/// Standard acceleration of gravity, m/s² (CGPM 1901; ISO 80000-3).
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;

/// A seat-geometry value that breaks a rule.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SeatError {
    #[error("{name} must be a finite number > 0, got {value}")]
    NotPositive { name: &'static str, value: f64 },
    #[error("{name} must be a finite number >= 0, got {value}")]
    Negative { name: &'static str, value: f64 },
}

/// The foam layer at its operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cushion {
    thickness_m: f64,
    contact_area_m2: f64,
    law: FractionalZener,
}

impl Cushion {
    /// A cushion of thickness h (≥ 0; h = 0 is the rigid limit) and contact area S (> 0).
    pub fn new(thickness_m: f64, contact_area_m2: f64, law: FractionalZener) -> Result<Self, SeatError> {
        if !(thickness_m.is_finite() && thickness_m >= 0.0) {
            return Err(SeatError::Negative {
                name: "thickness_m",
                value: thickness_m,
            });
        }
        if !(contact_area_m2.is_finite() && contact_area_m2 > 0.0) {
            return Err(SeatError::NotPositive {
                name: "contact_area_m2",
                value: contact_area_m2,
            });
        }
        Ok(Self {
            thickness_m,
            contact_area_m2,
            law,
        })
    }
    pub fn thickness_m(&self) -> f64 {
        self.thickness_m
    }
    pub fn contact_area_m2(&self) -> f64 {
        self.contact_area_m2
    }
    pub fn law(&self) -> &FractionalZener {
        &self.law
    }
}

/// Body on an optional cushion on a seat plate.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatSystem<B> {
    body: B,
    plate_mass_kg: f64,
    cushion: Option<Cushion>,
}

impl<B: BodyModel> SeatSystem<B> {
    /// `cushion = None` is the rigid seat: M = ms + H, T = 1.
    pub fn new(body: B, plate_mass_kg: f64, cushion: Option<Cushion>) -> Result<Self, SeatError> {
        if !(plate_mass_kg.is_finite() && plate_mass_kg >= 0.0) {
            return Err(SeatError::Negative {
                name: "plate_mass_kg",
                value: plate_mass_kg,
            });
        }
        Ok(Self {
            body,
            plate_mass_kg,
            cushion,
        })
    }

    pub fn body(&self) -> &B {
        &self.body
    }
    pub fn plate_mass_kg(&self) -> f64 {
        self.plate_mass_kg
    }
    pub fn cushion(&self) -> Option<&Cushion> {
        self.cushion.as_ref()
    }

    /// Apparent mass M(ω) at the plate (Eq. 13) and transmissibility T(ω), by the direct formula.
    pub fn response(&self, omega_rad_s: f64) -> (Complex64, Complex64) {
        let h = self.body.apparent_mass_kg(omega_rad_s);
        let t = match &self.cushion {
            None => Complex64::new(1.0, 0.0),
            Some(c) => {
                let g = c.law.modulus_pa(omega_rad_s);
                let coupling = h * (omega_rad_s * omega_rad_s * c.thickness_m) / (g * c.contact_area_m2);
                (Complex64::new(1.0, 0.0) - coupling).inv()
            }
        };
        (h * t + self.plate_mass_kg, t)
    }

    /// (|M(ω)|², |T(ω)|²), what the peak search maximises, in the batch kernel's algebra: with
    /// H = A/B ([`BodyModel::apparent_mass_fraction`]), P = k·D + C1 + C2·w, D = 1 + b·w,
    /// w = (iω)^α and Q = B·S·P − ω²h·A·D, M = (ms·Q + A·S·P)/Q and T = B·S·P/Q, so each
    /// magnitude costs one real division and no complex one. Equal to [`SeatSystem::response`]'s
    /// magnitudes to rounding (a test checks 1e-12).
    pub fn response_sq(&self, omega_rad_s: f64) -> (f64, f64) {
        self.response_sq_with(omega_rad_s, &|c: &Cushion| c.law.power(omega_rad_s))
    }

    /// [`SeatSystem::response_sq`] with (iω)^α from `power` (the peak search computes it from a
    /// nearby grid point's, [`NearPower`]).
    fn response_sq_with(&self, omega_rad_s: f64, power: &dyn Fn(&Cushion) -> Complex64) -> (f64, f64) {
        let (a, b) = self.body.apparent_mass_fraction(omega_rad_s);
        match &self.cushion {
            None => ((a + b * self.plate_mass_kg).norm_sqr() / b.norm_sqr(), 1.0),
            Some(c) => {
                let w = power(c);
                let t = closing_terms(
                    omega_rad_s * omega_rad_s,
                    (w.re, w.im),
                    (a.re, a.im),
                    (b.re, b.im),
                    CoupledConstants::new(self.plate_mass_kg, c),
                );
                let (q, sp, bsp) = (
                    Complex64::new(t.q.0, t.q.1),
                    Complex64::new(t.sp.0, t.sp.1),
                    Complex64::new(t.bsp.0, t.bsp.1),
                );
                let q_sq = q.norm_sqr();
                (
                    (q * self.plate_mass_kg + a * sp).norm_sqr() / q_sq,
                    bsp.norm_sqr() / q_sq,
                )
            }
        }
    }

    /// Apparent mass M(ω) in kg (Eq. 13).
    pub fn apparent_mass_kg(&self, omega_rad_s: f64) -> Complex64 {
        self.response(omega_rad_s).0
    }

    /// Transmissibility T(ω) = Z0/Zs, plate to cushion top.
    pub fn transmissibility(&self, omega_rad_s: f64) -> Complex64 {
        self.response(omega_rad_s).1
    }
}

/// The resolved operating point of a cushion under its occupant.
#[derive(Debug, Clone, PartialEq)]
pub struct CushionOperatingPoint {
    /// Static contact stress σ0 = seat load / contact area, Pa.
    pub seat_stress_pa: f64,
    /// Pre-strain ε0 (from σ0 on the static curve, or as given).
    pub pre_strain: f64,
    /// Whether ε0 was derived from the seat load.
    pub pre_strain_auto: bool,
    /// Dynamic strain amplitude εa.
    pub strain_amplitude: f64,
    /// Static deflection ε0 · h, m.
    pub static_deflection_m: f64,
    /// Foam density of the design, kg/m³.
    pub density_kg_per_m3: f64,
    /// Interpolated and density-scaled foam constants.
    pub constants: FractionalZener,
    /// Set when the point was outside the foam table and clamped to its edge.
    pub clamped: Option<crate::foam::Clamped>,
}

/// The inputs that fix a cushion's operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CushionInputs {
    pub thickness_m: f64,
    pub contact_area_m2: f64,
    pub density_kg_per_m3: f64,
    /// `None`: derive ε0 from the seat load.
    pub pre_strain: Option<f64>,
    pub strain_amplitude: f64,
}

/// Resolve a cushion's operating point under a static seat load (N): σ0 = load / S,
/// ε0 = inverse static curve at σ0 (density-scaled), constants interpolated at (ε0, εa).
pub fn resolve_operating_point(
    foam: &Foam,
    seat_load_n: f64,
    inputs: &CushionInputs,
    policy: OutsideTable,
) -> Result<CushionOperatingPoint, FoamError> {
    let seat_stress_pa = seat_load_n / inputs.contact_area_m2;
    let pre_strain = match inputs.pre_strain {
        Some(e) => e,
        None => foam.pre_strain(seat_stress_pa, inputs.density_kg_per_m3)?,
    };
    let op = foam.operating_point(pre_strain, inputs.strain_amplitude, inputs.density_kg_per_m3, policy)?;
    Ok(CushionOperatingPoint {
        seat_stress_pa,
        pre_strain,
        pre_strain_auto: inputs.pre_strain.is_none(),
        strain_amplitude: inputs.strain_amplitude,
        static_deflection_m: pre_strain * inputs.thickness_m,
        density_kg_per_m3: inputs.density_kg_per_m3,
        constants: op.constants,
        clamped: op.clamped,
    })
}

/// Grid spacing of a frequency grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    Linear,
    Log,
}

/// A frequency grid with ω and ω² precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyGrid {
    frequency_hz: Vec<f64>,
    omega_rad_s: Vec<f64>,
    omega_sq: Vec<f64>,
}

impl FrequencyGrid {
    /// `points` ≥ 2 frequencies from `min_hz` to `max_hz` inclusive (0 ≤ min < max; log needs min > 0).
    pub fn new(min_hz: f64, max_hz: f64, points: usize, spacing: Spacing) -> Result<Self, SeatError> {
        if !(min_hz.is_finite() && min_hz >= 0.0) {
            return Err(SeatError::Negative {
                name: "min_hz",
                value: min_hz,
            });
        }
        if !(max_hz.is_finite() && max_hz > min_hz) {
            return Err(SeatError::NotPositive {
                name: "max_hz - min_hz",
                value: max_hz - min_hz,
            });
        }
        if points < 2 {
            return Err(SeatError::NotPositive {
                name: "points - 1",
                value: points as f64 - 1.0,
            });
        }
        let n = (points - 1) as f64;
        let frequency_hz: Vec<f64> = match spacing {
            Spacing::Linear => (0..points).map(|i| min_hz + (max_hz - min_hz) * i as f64 / n).collect(),
            Spacing::Log => {
                if min_hz <= 0.0 {
                    return Err(SeatError::NotPositive {
                        name: "min_hz (log spacing)",
                        value: min_hz,
                    });
                }
                let ratio = (max_hz / min_hz).ln();
                (0..points).map(|i| min_hz * (ratio * i as f64 / n).exp()).collect()
            }
        };
        Ok(Self::from_frequencies(frequency_hz))
    }

    /// A grid from given frequencies (Hz, ascending, ≥ 0; not checked beyond debug builds).
    pub fn from_frequencies(frequency_hz: Vec<f64>) -> Self {
        debug_assert!(frequency_hz.windows(2).all(|w| w[1] > w[0]));
        let omega_rad_s: Vec<f64> = frequency_hz.iter().map(|f| 2.0 * PI * f).collect();
        let omega_sq = omega_rad_s.iter().map(|w| w * w).collect();
        Self {
            frequency_hz,
            omega_rad_s,
            omega_sq,
        }
    }

    pub fn frequency_hz(&self) -> &[f64] {
        &self.frequency_hz
    }
    pub fn omega_rad_s(&self) -> &[f64] {
        &self.omega_rad_s
    }
    pub fn len(&self) -> usize {
        self.frequency_hz.len()
    }
    pub fn is_empty(&self) -> bool {
        self.frequency_hz.is_empty()
    }
}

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

/// M(ω) and T(ω) over a grid, split into real and imaginary parts.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Curve {
    pub apparent_mass_re_kg: Vec<f64>,
    pub apparent_mass_im_kg: Vec<f64>,
    pub transmissibility_re: Vec<f64>,
    pub transmissibility_im: Vec<f64>,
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
}

/// Reusable batch evaluator of Eq. 13 over one grid (scratch buffers kept between calls).
#[derive(Debug, Clone)]
pub struct CurveKernel {
    grid: FrequencyGrid,
    powers: Option<FractionalPowers>,
    /// The body whose H = A/B is in the buffers (re-used while the same body is evaluated on
    /// other cushions, as in the amplitude iteration).
    body: Option<ParallelBody>,
    a_re: Vec<f64>,
    a_im: Vec<f64>,
    b_re: Vec<f64>,
    b_im: Vec<f64>,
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
            body: None,
            a_re: vec![0.0; n],
            a_im: vec![0.0; n],
            b_re: vec![0.0; n],
            b_im: vec![0.0; n],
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
    pub fn evaluate(&mut self, body: &ParallelBody, plate_mass_kg: f64, cushion: Option<&Cushion>, out: &mut Curve) {
        let n = self.grid.len();
        for v in [
            &mut out.apparent_mass_re_kg,
            &mut out.apparent_mass_im_kg,
            &mut out.transmissibility_re,
            &mut out.transmissibility_im,
        ] {
            v.resize(n, 0.0);
        }
        self.set_body(body);
        match cushion {
            None => {
                // Rigid seat: M = ms + A/B, T = 1.
                let it = self.a_re.iter().zip(&self.a_im).zip(self.b_re.iter().zip(&self.b_im));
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
                let powers = self.powers.as_ref().expect("set above");
                simd_dispatch!(coupled_pass(
                    &self.grid.omega_sq,
                    &powers.re,
                    &powers.im,
                    (&self.a_re, &self.a_im, &self.b_re, &self.b_im),
                    CoupledConstants::new(plate_mass_kg, c),
                    out,
                ));
            }
        }
    }

    /// |M|² and |T|² of `body` on `plate_mass_kg` and `cushion` over the grid, for a caller that
    /// needs only the peaks: the arithmetic of [`CurveKernel::evaluate`] followed by re² + im², so
    /// the same bits, but in one pass that keeps H = A/B, M and T in registers (for bodies of up to
    /// four branches; others go through [`CurveKernel::evaluate`]).
    pub fn magnitudes_sq(&mut self, body: &ParallelBody, plate_mass_kg: f64, cushion: &Cushion) -> (&[f64], &[f64]) {
        self.set_powers(cushion.law.alpha());
        let c = CoupledConstants::new(plate_mass_kg, cushion);
        let branches = body.branches();
        let m0 = body.frame_mass_kg();
        let powers = self.powers.as_ref().expect("set above");
        let (w, w2, p_re, p_im) = (&self.grid.omega_rad_s, &self.grid.omega_sq, &powers.re, &powers.im);
        let out = (&mut self.m_sq[..], &mut self.t_sq[..]);
        macro_rules! fused {
            ($n:literal) => {{
                let t: [BranchTerms; $n] = std::array::from_fn(|p| BranchTerms::of(&branches[p]));
                simd_dispatch!(magnitudes_pass(w, w2, (p_re, p_im), (m0, &t), c, out))
            }};
        }
        match branches.len() {
            0 => fused!(0),
            1 => fused!(1),
            2 => fused!(2),
            3 => fused!(3),
            4 => fused!(4),
            _ => {
                let mut curve = Curve::default();
                self.evaluate(body, plate_mass_kg, Some(cushion), &mut curve);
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
    pub fn strain_and_seat_sums(
        &mut self,
        body: &ParallelBody,
        cushion: &Cushion,
        strain_weights: &[f64],
        seat_weights: &[f64],
    ) -> (f64, f64) {
        assert!(strain_weights.len() == self.grid.len() && seat_weights.len() == self.grid.len());
        self.set_body(body);
        self.set_powers(cushion.law.alpha());
        let key = (cushion.law.alpha().to_bits(), cushion.thickness_m.to_bits());
        if self.sums_key != Some(key) {
            let powers = self.powers.as_ref().expect("set above");
            simd_dispatch!(basis_pass(
                &self.grid.omega_sq,
                (&powers.re, &powers.im),
                (&self.a_re, &self.a_im, &self.b_re, &self.b_im),
                cushion.thickness_m,
                &mut self.sums_basis,
            ));
            self.sums_key = Some(key);
        }
        let law = &cushion.law;
        let a = cushion.contact_area_m2;
        simd_dispatch!(sums_pass(
            (&self.b_re, &self.b_im),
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

    /// H = A/B of `body` in the buffers (kept while the same body is evaluated again).
    fn set_body(&mut self, body: &ParallelBody) {
        if self.body.as_ref() != Some(body) {
            self.accumulate_body(body);
            self.sums_key = None;
            // Into the kept body's allocation (one body per sample: no allocation per sample).
            match &mut self.body {
                Some(kept) => kept.clone_from(body),
                None => self.body = Some(body.clone()),
            }
        }
    }

    /// (iω)^α over the grid in `self.powers` (kept while α does not change).
    fn set_powers(&mut self, alpha: f64) {
        if self.powers.as_ref().is_none_or(|p| p.alpha != alpha) {
            self.powers = Some(FractionalPowers::new(&self.grid, alpha));
        }
    }

    /// H = A/B: start from A = m0, B = 1, then per branch A ← A·d + n·B, B ← B·d with the branch
    /// term's numerator n = m(1 + iωc/k) and denominator d = 1 − ω² m/k + iωc/k (both divided by k).
    fn accumulate_body(&mut self, body: &ParallelBody) {
        self.a_re.fill(body.frame_mass_kg());
        self.a_im.fill(0.0);
        self.b_re.fill(1.0);
        self.b_im.fill(0.0);
        for br in body.branches() {
            let branch = BranchTerms::of(br);
            simd_dispatch!(branch_pass(
                &self.grid.omega_rad_s,
                &self.grid.omega_sq,
                (&mut self.a_re, &mut self.a_im, &mut self.b_re, &mut self.b_im),
                branch
            ));
        }
    }
}

/// Calls the widest compiled variant of a kernel pass this CPU runs (AVX-512, AVX2 + FMA, or the
/// baseline). The variants are one function body compiled three times; Rust never contracts
/// `a * b + c` into a fused multiply-add on its own, so every variant gives bit-identical results
/// and only the vector width changes.
macro_rules! simd_dispatch {
    ($f:ident ( $($arg:expr),* $(,)? )) => {{
        #[cfg(target_arch = "x86_64")]
        {
            if simd_level() >= 2 {
                // SAFETY: the CPU supports AVX-512F (checked by simd_level).
                unsafe { simd::avx512::$f($($arg),*) }
            } else if simd_level() == 1 {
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
use simd_dispatch;

/// 2: AVX-512F, 1: AVX2 + FMA, 0: baseline (cached by std's feature detection).
#[cfg(target_arch = "x86_64")]
#[inline]
fn simd_level() -> u8 {
    if std::is_x86_feature_detected!("avx512f") {
        2
    } else if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        1
    } else {
        0
    }
}

#[cfg(target_arch = "x86_64")]
mod simd {
    macro_rules! variants {
        ($name:ident, $features:literal) => {
            pub mod $name {
                use super::super::{BranchTerms, CoupledConstants, Curve, SumsBasis, SumsConstants};
                #[target_feature(enable = $features)]
                pub unsafe fn branch_pass(
                    w: &[f64],
                    w2: &[f64],
                    acc: (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
                    t: BranchTerms,
                ) {
                    super::super::branch_pass(w, w2, acc, t)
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
                    super::super::coupled_pass(omega_sq, w_re, w_im, ab, c, out)
                }
                #[target_feature(enable = $features)]
                pub unsafe fn basis_pass(
                    omega_sq: &[f64],
                    w: (&[f64], &[f64]),
                    ab: (&[f64], &[f64], &[f64], &[f64]),
                    thickness_m: f64,
                    out: &mut SumsBasis,
                ) {
                    super::super::basis_pass(omega_sq, w, ab, thickness_m, out)
                }
                #[target_feature(enable = $features)]
                pub unsafe fn sums_pass(
                    b: (&[f64], &[f64]),
                    basis: &SumsBasis,
                    c: SumsConstants,
                    weights: (&[f64], &[f64]),
                    terms: (&mut [f64], &mut [f64]),
                ) {
                    super::super::sums_pass(b, basis, c, weights, terms)
                }
                #[target_feature(enable = $features)]
                pub unsafe fn argmax_sq_in(re: &[f64], im: &[f64]) -> (usize, f64) {
                    super::super::argmax_sq_in(re, im)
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
                    super::super::magnitudes_pass::<N>(omega, omega_sq, w, body, c, out)
                }
                #[target_feature(enable = $features)]
                pub unsafe fn argmax_in(x: &[f64]) -> (usize, f64) {
                    super::super::argmax_in(x)
                }
            }
        };
    }
    variants!(avx2, "avx2,fma");
    variants!(avx512, "avx512f,avx2,fma");
}

/// One branch's constants, divided by its stiffness.
#[derive(Debug, Clone, Copy)]
struct BranchTerms {
    mass_kg: f64,
    m_over_k: f64,
    c_over_k: f64,
}

impl BranchTerms {
    fn of(br: &crate::body::Branch) -> Self {
        let m = br.mass_kg();
        Self {
            mass_kg: m,
            m_over_k: m / br.stiffness_n_per_m(),
            c_over_k: br.damping_n_s_per_m() / br.stiffness_n_per_m(),
        }
    }
}

/// [`branch_pass`]'s update at one point: (A, B) ← (A·d + n·B, B·d).
#[inline(always)]
fn branch_step(
    omega: f64,
    omega_sq: f64,
    (a_r, a_i, b_r, b_i): (f64, f64, f64, f64),
    t: BranchTerms,
) -> (f64, f64, f64, f64) {
    let d_re = 1.0 - omega_sq * t.m_over_k;
    let d_im = omega * t.c_over_k;
    let n_re = t.mass_kg;
    let n_im = t.mass_kg * d_im;
    (
        a_r * d_re - a_i * d_im + n_re * b_r - n_im * b_i,
        a_r * d_im + a_i * d_re + n_re * b_i + n_im * b_r,
        b_r * d_re - b_i * d_im,
        b_r * d_im + b_i * d_re,
    )
}

/// [`coupled_pass`]'s M and T at one point, as ((M re, M im), (T re, T im)).
#[inline(always)]
fn closing_step(
    omega_sq: f64,
    w: (f64, f64),
    (a_re, a_im): (f64, f64),
    b: (f64, f64),
    c: CoupledConstants,
) -> ((f64, f64), (f64, f64)) {
    let ClosingTerms {
        sp: (sp_re, sp_im),
        bsp: (bsp_re, bsp_im),
        q: (q_re, q_im),
        ..
    } = closing_terms(omega_sq, w, (a_re, a_im), b, c);
    let inv = 1.0 / (q_re * q_re + q_im * q_im);
    let (qi_re, qi_im) = (q_re * inv, -q_im * inv);
    // A·SP / Q
    let asp_re = a_re * sp_re - a_im * sp_im;
    let asp_im = a_re * sp_im + a_im * sp_re;
    (
        (
            c.plate_mass_kg + asp_re * qi_re - asp_im * qi_im,
            asp_re * qi_im + asp_im * qi_re,
        ),
        (bsp_re * qi_re - bsp_im * qi_im, bsp_re * qi_im + bsp_im * qi_re),
    )
}

/// [`branch_pass`] over every branch, then [`coupled_pass`], then re² + im² of M and T, per
/// point in registers (the same operations in the same order, so the same bits).
#[inline(always)]
fn magnitudes_pass<const N: usize>(
    omega: &[f64],
    omega_sq: &[f64],
    (w_re, w_im): (&[f64], &[f64]),
    (frame_mass_kg, branches): (f64, &[BranchTerms; N]),
    c: CoupledConstants,
    (m_sq, t_sq): (&mut [f64], &mut [f64]),
) {
    let n = omega.len();
    let (omega, omega_sq, w_re, w_im) = (&omega[..n], &omega_sq[..n], &w_re[..n], &w_im[..n]);
    let (m_sq, t_sq) = (&mut m_sq[..n], &mut t_sq[..n]);
    for i in 0..n {
        let mut ab = (frame_mass_kg, 0.0, 1.0, 0.0);
        for t in branches {
            ab = branch_step(omega[i], omega_sq[i], ab, *t);
        }
        let ((m_re, m_im), (t_re, t_im)) = closing_step(omega_sq[i], (w_re[i], w_im[i]), (ab.0, ab.1), (ab.2, ab.3), c);
        m_sq[i] = m_re * m_re + m_im * m_im;
        t_sq[i] = t_re * t_re + t_im * t_im;
    }
}

/// A ← A·d + n·B, B ← B·d over the grid, with n = m(1 + iωc/k), d = 1 − ω² m/k + iωc/k.
#[inline(always)]
fn branch_pass(
    omega: &[f64],
    omega_sq: &[f64],
    (a_re, a_im, b_re, b_im): (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
    t: BranchTerms,
) {
    let n = omega.len();
    let (omega, omega_sq) = (&omega[..n], &omega_sq[..n]);
    let (a_re, a_im, b_re, b_im) = (&mut a_re[..n], &mut a_im[..n], &mut b_re[..n], &mut b_im[..n]);
    for i in 0..n {
        (a_re[i], a_im[i], b_re[i], b_im[i]) =
            branch_step(omega[i], omega_sq[i], (a_re[i], a_im[i], b_re[i], b_im[i]), t);
    }
}

#[derive(Debug, Clone, Copy)]
struct CoupledConstants {
    plate_mass_kg: f64,
    thickness_m: f64,
    area_m2: f64,
    k: f64,
    b: f64,
    c1: f64,
    c2: f64,
}

impl CoupledConstants {
    fn new(plate_mass_kg: f64, c: &Cushion) -> Self {
        Self {
            plate_mass_kg,
            thickness_m: c.thickness_m,
            area_m2: c.contact_area_m2,
            k: c.law.k_pa(),
            b: c.law.b_s_alpha(),
            c1: c.law.c1_pa(),
            c2: c.law.c2_pa_s_alpha(),
        }
    }
}

/// The closing step's products at one point (complex numbers as (re, im)).
#[derive(Debug, Clone, Copy)]
struct ClosingTerms {
    /// S·P, P = k·D + C1 + C2·w, D = 1 + b·w, w = (iω)^α.
    sp: (f64, f64),
    /// B·S·P.
    bsp: (f64, f64),
    /// Q = B·S·P − ω²h·A·D (M = ms + A·S·P/Q, T = B·S·P/Q).
    q: (f64, f64),
}

/// [`ClosingTerms`] at one point, shared by [`coupled_pass`], [`magnitudes_pass`] and the peak
/// search (always inlined, so each SIMD variant compiles it with its own features).
#[inline(always)]
fn closing_terms(
    omega_sq: f64,
    (w_re, w_im): (f64, f64),
    (a_re, a_im): (f64, f64),
    (b_re, b_im): (f64, f64),
    c: CoupledConstants,
) -> ClosingTerms {
    let d_re = 1.0 + c.b * w_re;
    let d_im = c.b * w_im;
    let sp_re = c.area_m2 * (c.k * d_re + c.c1 + c.c2 * w_re);
    let sp_im = c.area_m2 * (c.k * d_im + c.c2 * w_im);
    let s = omega_sq * c.thickness_m;
    let ad_re = s * (a_re * d_re - a_im * d_im);
    let ad_im = s * (a_re * d_im + a_im * d_re);
    let bsp_re = b_re * sp_re - b_im * sp_im;
    let bsp_im = b_re * sp_im + b_im * sp_re;
    ClosingTerms {
        sp: (sp_re, sp_im),
        bsp: (bsp_re, bsp_im),
        q: (bsp_re - ad_re, bsp_im - ad_im),
    }
}

/// The per-frequency closing step of the kernel: one complex reciprocal per point.
#[inline(always)]
fn coupled_pass(
    omega_sq: &[f64],
    w_re: &[f64],
    w_im: &[f64],
    (a_re, a_im, b_re, b_im): (&[f64], &[f64], &[f64], &[f64]),
    c: CoupledConstants,
    out: &mut Curve,
) {
    let n = omega_sq.len();
    let (omega_sq, w_re, w_im) = (&omega_sq[..n], &w_re[..n], &w_im[..n]);
    let (a_re, a_im, b_re, b_im) = (&a_re[..n], &a_im[..n], &b_re[..n], &b_im[..n]);
    let m_re = &mut out.apparent_mass_re_kg[..n];
    let m_im = &mut out.apparent_mass_im_kg[..n];
    let t_re = &mut out.transmissibility_re[..n];
    let t_im = &mut out.transmissibility_im[..n];
    for i in 0..n {
        ((m_re[i], m_im[i]), (t_re[i], t_im[i])) = closing_step(
            omega_sq[i],
            (w_re[i], w_im[i]),
            (a_re[i], a_im[i]),
            (b_re[i], b_im[i]),
            c,
        );
    }
}

/// The per-body vectors of [`CurveKernel::strain_and_seat_sums`] at one (α, h): with
/// w = (iω)^α and D = 1 + b·w, the closing step's B·S·P = S·((k + C1)·B + (k·b + C2)·B·w) and
/// ω²h·A·D = ω²h·A + b·ω²h·A·w are linear in the cushion's constants, so B·w, U = ω²h·A and
/// U·w are computed once per body and the amplitude iterates (which change k, b, C1, C2 only)
/// reuse them.
#[derive(Debug, Clone)]
struct SumsBasis {
    bw_re: Vec<f64>,
    bw_im: Vec<f64>,
    u_re: Vec<f64>,
    u_im: Vec<f64>,
    uw_re: Vec<f64>,
    uw_im: Vec<f64>,
}

impl SumsBasis {
    fn zeros(n: usize) -> Self {
        Self {
            bw_re: vec![0.0; n],
            bw_im: vec![0.0; n],
            u_re: vec![0.0; n],
            u_im: vec![0.0; n],
            uw_re: vec![0.0; n],
            uw_im: vec![0.0; n],
        }
    }
}

/// The cushion's scalars in [`sums_pass`]: B·S·P = p·B + r·B·w, ω²h·A·D = U + b·U·w.
#[derive(Debug, Clone, Copy)]
struct SumsConstants {
    /// S·(k + C1).
    p: f64,
    /// S·(k·b + C2).
    r: f64,
    /// b, s^α.
    b: f64,
}

/// [`SumsBasis`] of the body (A, B) in the buffers.
#[inline(always)]
fn basis_pass(
    omega_sq: &[f64],
    (w_re, w_im): (&[f64], &[f64]),
    (a_re, a_im, b_re, b_im): (&[f64], &[f64], &[f64], &[f64]),
    thickness_m: f64,
    out: &mut SumsBasis,
) {
    let n = omega_sq.len();
    let (omega_sq, w_re, w_im) = (&omega_sq[..n], &w_re[..n], &w_im[..n]);
    let (a_re, a_im, b_re, b_im) = (&a_re[..n], &a_im[..n], &b_re[..n], &b_im[..n]);
    let (bw_re, bw_im) = (&mut out.bw_re[..n], &mut out.bw_im[..n]);
    let (u_re, u_im) = (&mut out.u_re[..n], &mut out.u_im[..n]);
    let (uw_re, uw_im) = (&mut out.uw_re[..n], &mut out.uw_im[..n]);
    for i in 0..n {
        bw_re[i] = b_re[i] * w_re[i] - b_im[i] * w_im[i];
        bw_im[i] = b_re[i] * w_im[i] + b_im[i] * w_re[i];
        let s = omega_sq[i] * thickness_m;
        let (ur, ui) = (s * a_re[i], s * a_im[i]);
        u_re[i] = ur;
        u_im[i] = ui;
        uw_re[i] = ur * w_re[i] - ui * w_im[i];
        uw_im[i] = ur * w_im[i] + ui * w_re[i];
    }
}

/// [`CurveKernel::strain_and_seat_sums`]'s pass: per point, B·S·P and ω²h·A·D from the
/// [`SumsBasis`], Q = B·S·P − ω²h·A·D, and the two weighted terms w_strain·|ω²h·A·D|² / |Q|²
/// (= w·|1 − T|²) and w_seat·|B·S·P|² / |Q|² (= w·|T|²), stored (a loop that stores vectorises;
/// the sums follow in [`lane_sums`]).
#[inline(always)]
fn sums_pass(
    (b_re, b_im): (&[f64], &[f64]),
    basis: &SumsBasis,
    c: SumsConstants,
    (strain_weights, seat_weights): (&[f64], &[f64]),
    (strain_terms, seat_terms): (&mut [f64], &mut [f64]),
) {
    let n = b_re.len();
    let (b_re, b_im) = (&b_re[..n], &b_im[..n]);
    let (bw_re, bw_im) = (&basis.bw_re[..n], &basis.bw_im[..n]);
    let (u_re, u_im) = (&basis.u_re[..n], &basis.u_im[..n]);
    let (uw_re, uw_im) = (&basis.uw_re[..n], &basis.uw_im[..n]);
    let (strain_weights, seat_weights) = (&strain_weights[..n], &seat_weights[..n]);
    let (strain_terms, seat_terms) = (&mut strain_terms[..n], &mut seat_terms[..n]);
    for i in 0..n {
        let bsp_re = c.p * b_re[i] + c.r * bw_re[i];
        let bsp_im = c.p * b_im[i] + c.r * bw_im[i];
        let ad_re = u_re[i] + c.b * uw_re[i];
        let ad_im = u_im[i] + c.b * uw_im[i];
        let (q_re, q_im) = (bsp_re - ad_re, bsp_im - ad_im);
        let inv = 1.0 / (q_re * q_re + q_im * q_im);
        strain_terms[i] = strain_weights[i] * ((ad_re * ad_re + ad_im * ad_im) * inv);
        seat_terms[i] = seat_weights[i] * ((bsp_re * bsp_re + bsp_im * bsp_im) * inv);
    }
}

/// Σ x over a slice with four interleaved partial sums, in a fixed order (the lanes' additions do
/// not wait on one another; the result does not depend on the machine).
fn lane_sums(x: &[f64]) -> f64 {
    let (x4, tail) = x.as_chunks::<4>();
    let mut lanes = [0.0f64; 4];
    for v in x4 {
        for l in 0..4 {
            lanes[l] += v[l];
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail.iter().sum::<f64>()
}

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
fn argmax_sq_in(re: &[f64], im: &[f64]) -> (usize, f64) {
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
fn argmax_in(x: &[f64]) -> (usize, f64) {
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

/// Maximum of `f` on [lo, hi] by Brent's method (R. P. Brent, *Algorithms for Minimization
/// without Derivatives*, 1973, ch. 5): successive parabolic interpolation through the best three
/// points, with a golden-section step whenever the parabola is not trusted, so it never does worse
/// than golden section and converges superlinearly on a smooth peak. Starts from `x0` (inside the
/// bracket) whose value `f0` is known. Stops when the bracket around the best point is within
/// `tolerance` of it on both sides, i.e. the returned abscissa is within `tolerance` of the
/// bracketed maximum.
fn brent_max(lo: f64, hi: f64, x0: f64, f0: f64, tolerance: f64, f: impl Fn(f64) -> f64) -> (f64, f64) {
    const GOLDEN: f64 = 0.381_966_011_250_105_1; // (3 − √5) / 2
    // Minimise g = −f; the bracket [a, b] always holds the best point x.
    let (mut a, mut b) = (lo.min(hi), lo.max(hi));
    let mut x = x0.clamp(a, b);
    let (mut w, mut v) = (x, x);
    let mut gx = -f0;
    let (mut gw, mut gv) = (gx, gx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    // Half the requested tolerance per side, plus a relative floor at the precision of f64.
    let absolute = 0.5 * tolerance;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let tol1 = absolute + 4.0 * f64::EPSILON * x.abs();
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol1 {
            // Parabola through (x, gx), (w, gw), (v, gv).
            let r = (x - w) * (gx - gv);
            let mut q = (x - v) * (gx - gw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let previous = e;
            e = d;
            if p.abs() < (0.5 * q * previous).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = if x < m { tol1 } else { -tol1 };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol1 { x + d } else { x + tol1.copysign(d) };
        let gu = -f(u);
        if gu <= gx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, gv) = (w, gw);
            (w, gw) = (x, gx);
            (x, gx) = (u, gu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if gu <= gw || w == x {
                (v, gv) = (w, gw);
                (w, gw) = (u, gu);
            } else if gu <= gv || v == x || v == w {
                (v, gv) = (u, gu);
            }
        }
    }
    (x, -gx)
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
struct NearPower {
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
    /// ([`CurveKernel::magnitudes_sq`]) of a system with a cushion.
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
    use super::*;
    use crate::body::Branch;
    use approx::assert_relative_eq;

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

    fn paper_body() -> ParallelBody {
        ParallelBody::new(
            8.0,
            vec![
                Branch::modal(42.0, 5.0, 0.40).unwrap(),
                Branch::modal(12.25, 10.5, 0.35).unwrap(),
            ],
        )
        .unwrap()
    }
    fn paper_cushion(thickness_m: f64) -> Cushion {
        Cushion::new(
            thickness_m,
            0.111,
            FractionalZener::new(40_000.0, 0.4, 0.02, 16_000.0, 4603.0).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn static_limit_is_plate_plus_body_mass() {
        let s = SeatSystem::new(paper_body(), 8.1, Some(paper_cushion(0.1))).unwrap();
        let (m, t) = s.response(0.0);
        assert_relative_eq!(m.re, 8.1 + 62.25, max_relative = 1e-14);
        assert!(m.im.abs() < 1e-12);
        assert_relative_eq!(t.re, 1.0, max_relative = 1e-14);
    }

    #[test]
    fn zero_thickness_is_the_rigid_seat() {
        let body = paper_body();
        let thin = SeatSystem::new(body.clone(), 8.1, Some(paper_cushion(0.0))).unwrap();
        let thinner = SeatSystem::new(body.clone(), 8.1, Some(paper_cushion(1e-9))).unwrap();
        let rigid = SeatSystem::new(body.clone(), 8.1, None).unwrap();
        for f in [0.5, 3.0, 4.3, 9.0, 20.0] {
            let w = 2.0 * PI * f;
            let expected = body.apparent_mass_kg(w) + 8.1;
            for s in [&thin, &rigid] {
                let (m, t) = s.response(w);
                assert_relative_eq!(m.re, expected.re, max_relative = 1e-14);
                assert_relative_eq!(m.im, expected.im, max_relative = 1e-14);
                assert_eq!(t, Complex64::new(1.0, 0.0));
            }
            let (m, _) = thinner.response(w);
            assert_relative_eq!(m.re, expected.re, max_relative = 1e-6);
        }
    }

    /// The batch kernel (common-denominator form) against the direct Eq. 13 formula.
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
    fn bad_geometry_is_rejected() {
        let law = FractionalZener::new(1.0, 0.4, 0.02, 1.0, 1.0).unwrap();
        assert!(Cushion::new(-0.1, 0.1, law).is_err());
        assert!(Cushion::new(0.1, 0.0, law).is_err());
        assert!(SeatSystem::new(paper_body(), f64::NAN, None).is_err());
        assert!(FrequencyGrid::new(0.0, 10.0, 5, Spacing::Log).is_err());
        assert!(FrequencyGrid::new(5.0, 1.0, 5, Spacing::Linear).is_err());
        assert!(FrequencyGrid::new(1.0, 5.0, 1, Spacing::Linear).is_err());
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

    #[test]
    fn brent_finds_smooth_and_kinked_maxima_within_the_tolerance() {
        use std::cell::Cell;
        let tolerance = 1e-5;
        for peak in [4.0123456, 4.05, 4.0999] {
            let calls = Cell::new(0);
            // Smooth, asymmetric peak (a resonance-like Lorentzian times a slope).
            let smooth = |x: f64| {
                calls.set(calls.get() + 1);
                (1.0 + 0.1 * x) / (1.0 + 400.0 * (x - peak).powi(2))
            };
            // The maximiser of (1 + 0.1x)/(1 + 400(x − p)²) solves a quadratic.
            let (c, k) = (0.1, 400.0);
            let root = {
                // d/dx: c(1 + k(x−p)²) − (1 + cx)·2k(x−p) = 0 → with y = x − p:
                // −ck y² − 2k(1 + cp) y + c = 0
                let (qa, qb, qc) = (-c * k, -2.0 * k * (1.0 + c * peak), c);
                let y = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
                peak + y
            };
            // Within 1e-5 of the maximiser, f is within ½·|f"|·(1e-5)² ≈ 6e-8 of the maximum.
            for (lo, hi, start, most) in [(3.9, 4.1, 4.0, 30), (root - 0.004, root + 0.006, root + 0.001, 9)] {
                calls.set(0);
                let (x, v) = brent_max(lo, hi, start, smooth(start), tolerance, smooth);
                assert!((x - root).abs() <= tolerance, "{x} vs {root}");
                assert!((v - smooth(root)).abs() < 1e-7, "{v}");
                // On the narrow bracket golden section needs ln(0.01 / 1e-5) / ln(1.618) ≈ 15
                // evaluations.
                assert!(calls.get() <= most, "{} evaluations on [{lo}, {hi}]", calls.get());
            }
            // A kink (no parabola fits) still converges, through the golden-section steps.
            let kink = |x: f64| -(x - peak).abs();
            let (x, _) = brent_max(3.9, 4.1, 3.95, kink(3.95), tolerance, kink);
            assert!((x - peak).abs() <= tolerance, "{x} vs {peak}");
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
