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
use self::passes::{
    CoupledConstants, MountTerms, SumsBasis, SumsConstants, SuspensionConstants, basis_pass, coupled_pass, lane_sums,
    mount_pass, mounted_sums_pass, mounted_terms_pass, sums_pass, suspended_magnitudes_pass,
};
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
    /// The plate's terms of [`CurveKernel::mount`] and the per-node extension and velocity terms
    /// of [`CurveKernel::mounted_sums`] (its strain and seat terms go to `strain_terms` and
    /// `seat_terms`).
    mount_terms: MountTerms,
    travel_terms: Vec<f64>,
    velocity_terms: Vec<f64>,
}

/// The weighted sums over an input's nodes of a cushion on a suspended plate
/// ([`CurveKernel::mounted_sums`]), with d the floor-displacement weights and q the seat weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountedSums {
    /// Σ d·|T_s − 1|²: the suspension's mean-square extension, m².
    pub travel_sq: f64,
    /// Σ d·ω²·|T_s − 1|²: its mean-square velocity, m²/s².
    pub velocity_sq: f64,
    /// Σ d·|T_s|²·|1 − T_c|²: the cushion's mean-square compression, m².
    pub strain_sq: f64,
    /// Σ q·|T_s·T_c|²: the seat's weighted mean square, m²/s⁴.
    pub seat_sq: f64,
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
            mount_terms: MountTerms::default(),
            travel_terms: Vec::new(),
            velocity_terms: Vec::new(),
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
        out.cushion_transmissibility_re
            .extend_from_slice(&out.transmissibility_re);
        out.cushion_transmissibility_im.clear();
        out.cushion_transmissibility_im
            .extend_from_slice(&out.transmissibility_im);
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
                suspension: None,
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

    /// |M|² and |T|² at the floor of `body` on `plate_mass_kg` and `cushion`, the plate on
    /// `suspension`, over the grid: the closing step's Q, B·S·P and N = ms·Q + A·S·P (M_c = N/Q)
    /// per point, then |M|² = |Z|²|N|²/|E|² and |T|² = |Z|²|B·S·P|²/|E|² with Z = k + iωc and
    /// E = Z·Q − ω²N, one real division per point ([`SeatSystem::response_sq`](crate::seat::SeatSystem::response_sq)'s
    /// algebra); for a parallel body of up to four branches in one pass that keeps A, B and the
    /// closing terms in registers, as [`CurveKernel::magnitudes_sq`]. Equal to the magnitudes of
    /// [`CurveKernel::evaluate`] then [`CurveKernel::suspend`] to rounding.
    pub fn suspended_magnitudes_sq<B: BodyModel>(
        &mut self,
        body: &B,
        plate_mass_kg: f64,
        cushion: &Cushion,
        suspension: &crate::seat::LinearSuspension,
    ) -> (&[f64], &[f64]) {
        self.set_powers(cushion.law.alpha());
        let powers = self.powers.as_ref().expect("set above");
        let mut batch = GridFraction::for_magnitudes(
            &self.grid,
            &mut self.fraction,
            FusedMagnitudes {
                powers: (&powers.re, &powers.im),
                constants: CoupledConstants::new(plate_mass_kg, cushion),
                suspension: Some(SuspensionConstants::of(suspension)),
                out: (&mut self.m_sq, &mut self.t_sq),
            },
        );
        body.apparent_mass_on_grid(&mut batch);
        match batch.finish() {
            Filled::Magnitudes => return (&self.m_sq, &self.t_sq),
            Filled::Buffers => self.sums_key = None,
            Filled::Kept | Filled::Nothing => {}
        }
        let f = &self.fraction;
        simd_dispatch!(suspended_magnitudes_pass(
            (&self.grid.omega_rad_s, &self.grid.omega_sq),
            (&powers.re, &powers.im),
            (&f.a_re, &f.a_im, &f.b_re, &f.b_im),
            (
                CoupledConstants::new(plate_mass_kg, cushion),
                SuspensionConstants::of(suspension)
            ),
            (&mut self.m_sq, &mut self.t_sq),
        ));
        (&self.m_sq, &self.t_sq)
    }

    /// The plate's side of `body` on `plate_mass_kg` and `cushion` (None: the rigid seat), for
    /// [`CurveKernel::mounted_sums`] under one suspension or several (the linearisation's steps):
    /// per node Q and N (M_c = N/Q), |ω²h·A·D|² and |B·S·P|², from the body's `SumsBasis` as in
    /// [`CurveKernel::strain_and_seat_sums`] (kept while the body, α and h stay).
    pub fn mount<B: BodyModel>(&mut self, body: &B, plate_mass_kg: f64, cushion: Option<&Cushion>) {
        let n = self.grid.len();
        self.set_body(body);
        self.mount_terms.resize(n);
        let Some(cushion) = cushion else {
            // Rigid seat: M_c = ms + A/B = (ms·B + A)/B, T_c = 1.
            let (f, t) = (&self.fraction, &mut self.mount_terms);
            for i in 0..n {
                let w2 = self.grid.omega_sq[i];
                (t.q_re[i], t.q_im[i]) = (f.b_re[i], f.b_im[i]);
                t.wn_re[i] = w2 * (plate_mass_kg * f.b_re[i] + f.a_re[i]);
                t.wn_im[i] = w2 * (plate_mass_kg * f.b_im[i] + f.a_im[i]);
                t.strain_sq[i] = 0.0;
                t.seat_sq[i] = f.b_re[i] * f.b_re[i] + f.b_im[i] * f.b_im[i];
            }
            return;
        };
        self.set_powers(cushion.law.alpha());
        self.set_sums_basis(cushion);
        let (f, powers) = (&self.fraction, self.powers.as_ref().expect("set above"));
        simd_dispatch!(mount_pass(
            &self.grid.omega_sq,
            (&powers.re, &powers.im),
            (&f.a_re, &f.a_im, &f.b_re, &f.b_im),
            &self.sums_basis,
            (Self::sums_constants(cushion), plate_mass_kg),
            &mut self.mount_terms,
        ));
    }

    /// The weighted sums of the plate of the last [`CurveKernel::mount`] on `suspension`, under
    /// the floor-displacement weights `d` and seat weights `q` of the grid's nodes: with
    /// Z = k + iωc and E = Z·Q − ω²N, T_s − 1 = ω²N/E, |T_s|²|1 − T_c|² = |Z|²|ω²h·A·D|²/|E|² and
    /// |T_s T_c|² = |Z|²|B·S·P|²/|E|², one real division per node and no complex one. The sums
    /// use `lane_sums`' fixed order.
    pub fn mounted_sums(&mut self, suspension: &crate::seat::LinearSuspension, d: &[f64], q: &[f64]) -> MountedSums {
        let n = self.grid.len();
        assert!(d.len() == n && q.len() == n && self.mount_terms.q_re.len() == n);
        self.travel_terms.resize(n, 0.0);
        self.velocity_terms.resize(n, 0.0);
        simd_dispatch!(mounted_terms_pass(
            &self.grid.omega_rad_s,
            &self.mount_terms,
            SuspensionConstants::of(suspension),
            (d, q),
            (
                &mut self.travel_terms,
                &mut self.velocity_terms,
                &mut self.strain_terms,
                &mut self.seat_terms
            ),
        ));
        self.mounted_sums_of_terms()
    }

    /// The four sums of the per-node terms the mounted passes left (fixed lane order).
    fn mounted_sums_of_terms(&self) -> MountedSums {
        MountedSums {
            travel_sq: lane_sums(&self.travel_terms),
            velocity_sq: lane_sums(&self.velocity_terms),
            strain_sq: lane_sums(&self.strain_terms),
            seat_sq: lane_sums(&self.seat_terms),
        }
    }

    /// [`CurveKernel::mount`] then [`CurveKernel::mounted_sums`] under one `suspension` in one
    /// pass (the same bits): for a suspension taken as it is (a linear one, which has nothing to
    /// linearise), as [`CurveKernel::strain_and_seat_sums`] is for the plate on the floor.
    pub fn mount_and_sum<B: BodyModel>(
        &mut self,
        body: &B,
        plate_mass_kg: f64,
        cushion: Option<&Cushion>,
        suspension: &crate::seat::LinearSuspension,
        (d, q): (&[f64], &[f64]),
    ) -> MountedSums {
        let Some(cushion) = cushion else {
            self.mount(body, plate_mass_kg, None);
            return self.mounted_sums(suspension, d, q);
        };
        let n = self.grid.len();
        assert!(d.len() == n && q.len() == n);
        self.set_body(body);
        self.set_powers(cushion.law.alpha());
        self.set_sums_basis(cushion);
        self.travel_terms.resize(n, 0.0);
        self.velocity_terms.resize(n, 0.0);
        let (f, powers) = (&self.fraction, self.powers.as_ref().expect("set above"));
        simd_dispatch!(mounted_sums_pass(
            (&self.grid.omega_rad_s, &self.grid.omega_sq),
            (&powers.re, &powers.im),
            (&f.a_re, &f.a_im, &f.b_re, &f.b_im),
            &self.sums_basis,
            (
                (Self::sums_constants(cushion), plate_mass_kg),
                SuspensionConstants::of(suspension)
            ),
            (d, q),
            (
                &mut self.travel_terms,
                &mut self.velocity_terms,
                &mut self.strain_terms,
                &mut self.seat_terms
            ),
        ));
        self.mounted_sums_of_terms()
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
        self.set_sums_basis(cushion);
        let f = &self.fraction;
        simd_dispatch!(sums_pass(
            (&f.b_re, &f.b_im),
            &self.sums_basis,
            Self::sums_constants(cushion),
            (strain_weights, seat_weights),
            (&mut self.strain_terms, &mut self.seat_terms),
        ));
        (lane_sums(&self.strain_terms), lane_sums(&self.seat_terms))
    }

    /// The [`SumsBasis`] of the body in the buffers at the cushion's (α, h), unless already there
    /// (the powers set for its α).
    fn set_sums_basis(&mut self, cushion: &Cushion) {
        let key = (cushion.law.alpha().to_bits(), cushion.thickness_m.to_bits());
        if self.sums_key != Some(key) {
            let (f, powers) = (&self.fraction, self.powers.as_ref().expect("set by the caller"));
            simd_dispatch!(basis_pass(
                &self.grid.omega_sq,
                (&powers.re, &powers.im),
                (&f.a_re, &f.a_im, &f.b_re, &f.b_im),
                cushion.thickness_m,
                &mut self.sums_basis,
            ));
            self.sums_key = Some(key);
        }
    }

    /// The cushion's scalars of the sums passes: B·S·P = p·B + r·B·w, ω²h·A·D = U + b·U·w.
    fn sums_constants(cushion: &Cushion) -> SumsConstants {
        let law = &cushion.law;
        let a = cushion.contact_area_m2;
        SumsConstants {
            p: a * (law.k_pa() + law.c1_pa()),
            r: a * (law.k_pa() * law.b_s_alpha() + law.c2_pa_s_alpha()),
            b: law.b_s_alpha(),
        }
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

    /// The suspended passes (|M|², |T|² at the floor; the plate's terms and the input sums)
    /// against the direct formula with complex T_s = (k + iωc)/(k + iωc − ω²M_c): equal to
    /// rounding (1e-12), for the fused parallel body, a five-branch one (the buffers' path) and the
    /// rigid seat; the fused sums give the two-pass sums' bits.
    #[test]
    fn suspended_passes_match_the_direct_formula() {
        use crate::seat::LinearSuspension;
        let grid = FrequencyGrid::new(0.3, 40.0, 157, Spacing::Log).unwrap();
        let n = grid.len();
        let d: Vec<f64> = grid.frequency_hz().iter().map(|f| 1e-3 / (1.0 + f.powi(4))).collect();
        let q: Vec<f64> = grid.frequency_hz().iter().map(|f| 0.1 / (1.0 + 0.01 * f * f)).collect();
        let five = ParallelBody::new(
            4.0,
            (0..5)
                .map(|p| Branch::modal(10.0, 3.0 + 2.0 * p as f64, 0.3).unwrap())
                .collect(),
        )
        .unwrap();
        let suspension = LinearSuspension {
            stiffness_n_per_m: 18_000.0,
            damping_n_s_per_m: 900.0,
        };
        let other = LinearSuspension {
            stiffness_n_per_m: 30_000.0,
            damping_n_s_per_m: 250.0,
        };
        let mut kernel = CurveKernel::new(grid.clone());
        let close = |got: f64, want: f64| (got - want).abs() <= 1e-12 * want.abs();
        for body in [paper_body(), five] {
            for cushion in [Some(paper_cushion(0.1)), None] {
                let plate = SeatSystem::new(body.clone(), 12.0, cushion).unwrap();
                let seat = plate.clone().with_suspension(Some(suspension));
                if let Some(c) = &cushion {
                    let (m_sq, t_sq) = kernel.suspended_magnitudes_sq(&body, 12.0, c, &suspension);
                    let (m_sq, t_sq) = (m_sq.to_vec(), t_sq.to_vec());
                    for (i, &w) in grid.omega_rad_s().iter().enumerate() {
                        let (m, t) = seat.response(w);
                        assert!(close(m_sq[i], m.norm_sqr()), "|M|² at {w}");
                        assert!(close(t_sq[i], t.norm_sqr()), "|T|² at {w}");
                        let (m1, t1) = seat.response_sq(w);
                        assert!(close(m1, m.norm_sqr()) && close(t1, t.norm_sqr()), "response_sq at {w}");
                    }
                } else {
                    for &w in grid.omega_rad_s() {
                        let (m, t) = seat.response(w);
                        let (m1, t1) = seat.response_sq(w);
                        assert!(close(m1, m.norm_sqr()) && close(t1, t.norm_sqr()), "rigid at {w}");
                    }
                }
                for s in [suspension, other] {
                    // The sums by complex T_s and T_c.
                    let (mut z2, mut v2, mut strain, mut seat_sum) = (0.0, 0.0, 0.0, 0.0);
                    for (i, &w) in grid.omega_rad_s().iter().enumerate() {
                        let parts = plate.response_parts(w);
                        let ts = s.transmissibility(w, parts.plate_apparent_mass_kg);
                        let tc = parts.cushion_transmissibility;
                        let rel = (ts - 1.0).norm_sqr() * d[i];
                        z2 += rel;
                        v2 += rel * w * w;
                        strain += d[i] * ts.norm_sqr() * (1.0 - tc).norm_sqr();
                        seat_sum += q[i] * (ts * tc).norm_sqr();
                    }
                    kernel.mount(&body, 12.0, cushion.as_ref());
                    let two = kernel.mounted_sums(&s, &d, &q);
                    let one = kernel.mount_and_sum(&body, 12.0, cushion.as_ref(), &s, (&d, &q));
                    assert_eq!(one, two);
                    assert_relative_eq!(two.travel_sq, z2, max_relative = 1e-12);
                    assert_relative_eq!(two.velocity_sq, v2, max_relative = 1e-12);
                    assert_relative_eq!(two.seat_sq, seat_sum, max_relative = 1e-12);
                    if cushion.is_some() {
                        assert_relative_eq!(two.strain_sq, strain, max_relative = 1e-12);
                    } else {
                        assert_eq!(two.strain_sq, 0.0);
                    }
                }
            }
        }
        assert_eq!(kernel.grid().len(), n);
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
