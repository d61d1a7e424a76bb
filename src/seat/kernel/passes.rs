//! The batch kernel's passes over a grid: `#[inline(always)]` loops that the SIMD variants
//! ([`super::simd`]) compile again with wider vectors.
//!
//! With w = (iω)^α, per grid point:
//!
//! ```text
//!     branch:   A ← A·d + n·B,  B ← B·d,     n = m (1 + iωc/k),  d = 1 − ω² m/k + iωc/k
//!     closing:  D = 1 + b·w,  S·P = S (k·D + C1 + C2·w),  Q = B·S·P − ω²h·A·D,
//!               M = ms + A·S·P / Q,  T = B·S·P / Q
//!     sums:     w_strain·|ω²h·A·D|² / |Q|²  (= w·|1 − T|²),   w_seat·|B·S·P|² / |Q|²  (= w·|T|²)
//! ```
//!
//! starting from A = m0, B = 1 (H = A/B, paper Eq. 1 with each branch term divided by its k). The
//! same closing step ([`closing_terms`]) gives the peak search's scalar |M(ω)|², so the kernel and
//! the peak search share one algebra.

use super::Curve;
use crate::body::Branch;
use crate::seat::Cushion;

/// One branch's constants, divided by its stiffness.
#[derive(Debug, Clone, Copy)]
pub(in crate::seat) struct BranchTerms {
    mass_kg: f64,
    m_over_k: f64,
    c_over_k: f64,
}

impl BranchTerms {
    pub(super) fn of(br: &Branch) -> Self {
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
pub(super) fn branch_step(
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

/// A ← A·d + n·B, B ← B·d over the grid, with n = m(1 + iωc/k), d = 1 − ω² m/k + iωc/k.
#[inline(always)]
pub(super) fn branch_pass(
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
pub(in crate::seat) struct CoupledConstants {
    plate_mass_kg: f64,
    thickness_m: f64,
    area_m2: f64,
    k: f64,
    b: f64,
    c1: f64,
    c2: f64,
}

impl CoupledConstants {
    pub(in crate::seat) fn new(plate_mass_kg: f64, c: &Cushion) -> Self {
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
pub(in crate::seat) struct ClosingTerms {
    /// S·P, P = k·D + C1 + C2·w, D = 1 + b·w, w = (iω)^α.
    pub(in crate::seat) sp: (f64, f64),
    /// B·S·P.
    pub(in crate::seat) bsp: (f64, f64),
    /// Q = B·S·P − ω²h·A·D (M = ms + A·S·P/Q, T = B·S·P/Q).
    pub(in crate::seat) q: (f64, f64),
}

/// [`ClosingTerms`] at one point, shared by [`coupled_pass`], [`magnitudes_pass`] and the peak
/// search (always inlined, so each SIMD variant compiles it with its own features).
#[inline(always)]
pub(in crate::seat) fn closing_terms(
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

/// [`coupled_pass`]'s M and T at one point, as ((M re, M im), (T re, T im)).
#[inline(always)]
pub(super) fn closing_step(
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

/// The per-frequency closing step of the kernel: one complex reciprocal per point.
#[inline(always)]
pub(super) fn coupled_pass(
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

/// [`branch_pass`] over every branch, then [`coupled_pass`], then re² + im² of M and T, per
/// point in registers (the same operations in the same order, so the same bits).
#[inline(always)]
pub(super) fn magnitudes_pass<const N: usize>(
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

/// The per-body vectors of [`CurveKernel::strain_and_seat_sums`](super::CurveKernel::strain_and_seat_sums) at one (α, h): with
/// w = (iω)^α and D = 1 + b·w, the closing step's B·S·P = S·((k + C1)·B + (k·b + C2)·B·w) and
/// ω²h·A·D = ω²h·A + b·ω²h·A·w are linear in the cushion's constants, so B·w, U = ω²h·A and
/// U·w are computed once per body and the amplitude iterates (which change k, b, C1, C2 only)
/// reuse them.
#[derive(Debug, Clone)]
pub(in crate::seat) struct SumsBasis {
    bw_re: Vec<f64>,
    bw_im: Vec<f64>,
    u_re: Vec<f64>,
    u_im: Vec<f64>,
    uw_re: Vec<f64>,
    uw_im: Vec<f64>,
}

impl SumsBasis {
    pub(super) fn zeros(n: usize) -> Self {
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
pub(in crate::seat) struct SumsConstants {
    /// S·(k + C1).
    pub(super) p: f64,
    /// S·(k·b + C2).
    pub(super) r: f64,
    /// b, s^α.
    pub(super) b: f64,
}

/// [`SumsBasis`] of the body (A, B) in the buffers.
#[inline(always)]
pub(super) fn basis_pass(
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

/// [`CurveKernel::strain_and_seat_sums`](super::CurveKernel::strain_and_seat_sums)'s pass: per point, B·S·P and ω²h·A·D from the
/// [`SumsBasis`], Q = B·S·P − ω²h·A·D, and the two weighted terms w_strain·|ω²h·A·D|² / |Q|²
/// (= w·|1 − T|²) and w_seat·|B·S·P|² / |Q|² (= w·|T|²), stored (a loop that stores vectorises;
/// the sums follow in [`lane_sums`]).
#[inline(always)]
pub(super) fn sums_pass(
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
pub(super) fn lane_sums(x: &[f64]) -> f64 {
    let (x4, tail) = x.as_chunks::<4>();
    let mut lanes = [0.0f64; 4];
    for v in x4 {
        for l in 0..4 {
            lanes[l] += v[l];
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail.iter().sum::<f64>()
}

/// A (linearised) suspension's spring k and damper c below the plate, in the mounted passes.
#[derive(Debug, Clone, Copy)]
pub(in crate::seat) struct SuspensionConstants {
    pub(in crate::seat) k: f64,
    pub(in crate::seat) c: f64,
}

impl SuspensionConstants {
    pub(in crate::seat) fn of(s: &crate::seat::LinearSuspension) -> Self {
        Self {
            k: s.stiffness_n_per_m,
            c: s.damping_n_s_per_m,
        }
    }
}

/// The floor's side of a suspended plate at one point: with M_c = N/Q the plate's apparent mass
/// and Z = k + iωc, T_s = Z/(Z − ω² M_c) = Z·Q/E with E = Z·Q − ω²N. Returns (|Z|², 1/|E|²) for
/// `wn` = ω²N: every magnitude at the floor is then a product with one real division shared.
#[inline(always)]
pub(in crate::seat) fn floor_terms(
    omega: f64,
    (wn_re, wn_im): (f64, f64),
    (q_re, q_im): (f64, f64),
    s: SuspensionConstants,
) -> (f64, f64) {
    let z_im = omega * s.c;
    let e_re = s.k * q_re - z_im * q_im - wn_re;
    let e_im = s.k * q_im + z_im * q_re - wn_im;
    (s.k * s.k + z_im * z_im, 1.0 / (e_re * e_re + e_im * e_im))
}

/// |M|² and |T|² at the floor of a plate on a suspension at one point, from the plate's
/// M_c = N/Q and T_c = B·S·P/Q: M = T_s·M_c = Z·N/E and T = T_s·T_c = Z·B·S·P/E
/// ([`floor_terms`]), so |M|² = |Z|²|N|²/|E|² and |T|² = |Z|²|B·S·P|²/|E|², one real division.
#[inline(always)]
pub(in crate::seat) fn suspended_sq(
    (omega, omega_sq): (f64, f64),
    (n_re, n_im): (f64, f64),
    q: (f64, f64),
    (bsp_re, bsp_im): (f64, f64),
    s: SuspensionConstants,
) -> (f64, f64) {
    let (zz, inv) = floor_terms(omega, (omega_sq * n_re, omega_sq * n_im), q, s);
    (
        zz * (n_re * n_re + n_im * n_im) * inv,
        zz * (bsp_re * bsp_re + bsp_im * bsp_im) * inv,
    )
}

/// N = ms·Q + A·S·P, the numerator of M_c = N/Q (Eq. 13: M_c = ms + A·S·P/Q).
#[inline(always)]
pub(in crate::seat) fn plate_numerator((a_re, a_im): (f64, f64), t: &ClosingTerms, plate_mass_kg: f64) -> (f64, f64) {
    let (sp_re, sp_im) = t.sp;
    (
        plate_mass_kg * t.q.0 + (a_re * sp_re - a_im * sp_im),
        plate_mass_kg * t.q.1 + (a_re * sp_im + a_im * sp_re),
    )
}

/// |M|² and |T|² at the floor of a suspended plate over the grid: [`closing_terms`], then
/// [`suspended_sq`] per point (no complex division).
#[inline(always)]
pub(super) fn suspended_magnitudes_pass(
    (omega, omega_sq): (&[f64], &[f64]),
    (w_re, w_im): (&[f64], &[f64]),
    (a_re, a_im, b_re, b_im): (&[f64], &[f64], &[f64], &[f64]),
    (c, s): (CoupledConstants, SuspensionConstants),
    (m_sq, t_sq): (&mut [f64], &mut [f64]),
) {
    let n = omega.len();
    let (omega, omega_sq, w_re, w_im) = (&omega[..n], &omega_sq[..n], &w_re[..n], &w_im[..n]);
    let (a_re, a_im, b_re, b_im) = (&a_re[..n], &a_im[..n], &b_re[..n], &b_im[..n]);
    let (m_sq, t_sq) = (&mut m_sq[..n], &mut t_sq[..n]);
    for i in 0..n {
        let a = (a_re[i], a_im[i]);
        let t = closing_terms(omega_sq[i], (w_re[i], w_im[i]), a, (b_re[i], b_im[i]), c);
        let num = plate_numerator(a, &t, c.plate_mass_kg);
        (m_sq[i], t_sq[i]) = suspended_sq((omega[i], omega_sq[i]), num, t.q, t.bsp, s);
    }
}

/// The per-node terms of a cushion on a suspended plate that do not depend on the suspension
/// ([`CurveKernel::mount`](super::CurveKernel::mount)): Q, ω²N (M_c = N/Q), |ω²h·A·D|²
/// (|1 − T_c|² = that over |Q|²) and |B·S·P|² (|T_c|² = that over |Q|²).
#[derive(Debug, Clone, Default)]
pub(in crate::seat) struct MountTerms {
    pub(super) q_re: Vec<f64>,
    pub(super) q_im: Vec<f64>,
    pub(super) wn_re: Vec<f64>,
    pub(super) wn_im: Vec<f64>,
    pub(super) strain_sq: Vec<f64>,
    pub(super) seat_sq: Vec<f64>,
}

impl MountTerms {
    pub(super) fn resize(&mut self, n: usize) {
        for v in [
            &mut self.q_re,
            &mut self.q_im,
            &mut self.wn_re,
            &mut self.wn_im,
            &mut self.strain_sq,
            &mut self.seat_sq,
        ] {
            v.resize(n, 0.0);
        }
    }
}

/// One node of a plate on a cushion, from the body's [`SumsBasis`]: B·S·P = p·B + r·B·w,
/// ω²h·A·D = U + b·U·w, Q = B·S·P − ω²h·A·D and, with S·P = p + r·w, N = ms·Q + p·A + r·A·w.
/// Returns (Q, ω²N, |ω²h·A·D|², |B·S·P|²).
#[inline(always)]
fn mount_step(
    omega_sq: f64,
    (w_re, w_im): (f64, f64),
    (a_re, a_im, b_re, b_im): (f64, f64, f64, f64),
    (bw_re, bw_im, u_re, u_im, uw_re, uw_im): (f64, f64, f64, f64, f64, f64),
    (c, plate_mass_kg): (SumsConstants, f64),
) -> ((f64, f64), (f64, f64), f64, f64) {
    let bsp_re = c.p * b_re + c.r * bw_re;
    let bsp_im = c.p * b_im + c.r * bw_im;
    let ad_re = u_re + c.b * uw_re;
    let ad_im = u_im + c.b * uw_im;
    let (q_re, q_im) = (bsp_re - ad_re, bsp_im - ad_im);
    let aw_re = a_re * w_re - a_im * w_im;
    let aw_im = a_re * w_im + a_im * w_re;
    let n_re = plate_mass_kg * q_re + (c.p * a_re + c.r * aw_re);
    let n_im = plate_mass_kg * q_im + (c.p * a_im + c.r * aw_im);
    (
        (q_re, q_im),
        (omega_sq * n_re, omega_sq * n_im),
        ad_re * ad_re + ad_im * ad_im,
        bsp_re * bsp_re + bsp_im * bsp_im,
    )
}

/// One node's four weighted terms under a suspension ([`floor_terms`]): with T_s − 1 = ω²N/E,
/// d·|T_s − 1|² (extension) and d·ω²|T_s − 1|² (velocity), d·|T_s|²|1 − T_c|² =
/// d·|Z|²|ω²h·A·D|²/|E|² (cushion strain) and q·|T_s T_c|² = q·|Z|²|B·S·P|²/|E|² (seat).
#[inline(always)]
fn mounted_step(
    omega: f64,
    (q, wn, strain_sq, seat_sq): ((f64, f64), (f64, f64), f64, f64),
    s: SuspensionConstants,
    (d, w_seat): (f64, f64),
) -> (f64, f64, f64, f64) {
    let (zz, inv) = floor_terms(omega, wn, q, s);
    let rel = d * ((wn.0 * wn.0 + wn.1 * wn.1) * inv);
    let zi = zz * inv;
    (
        rel,
        rel * (omega * omega),
        d * (zi * strain_sq),
        w_seat * (zi * seat_sq),
    )
}

/// [`MountTerms`] of the body (A, B) in the buffers on a cushion ([`mount_step`]).
#[inline(always)]
pub(super) fn mount_pass(
    omega_sq: &[f64],
    (w_re, w_im): (&[f64], &[f64]),
    (a_re, a_im, b_re, b_im): (&[f64], &[f64], &[f64], &[f64]),
    basis: &SumsBasis,
    c: (SumsConstants, f64),
    out: &mut MountTerms,
) {
    let n = omega_sq.len();
    let (omega_sq, w_re, w_im) = (&omega_sq[..n], &w_re[..n], &w_im[..n]);
    let (a_re, a_im, b_re, b_im) = (&a_re[..n], &a_im[..n], &b_re[..n], &b_im[..n]);
    let (bw_re, bw_im) = (&basis.bw_re[..n], &basis.bw_im[..n]);
    let (u_re, u_im) = (&basis.u_re[..n], &basis.u_im[..n]);
    let (uw_re, uw_im) = (&basis.uw_re[..n], &basis.uw_im[..n]);
    let (q_re, q_im) = (&mut out.q_re[..n], &mut out.q_im[..n]);
    let (wn_re, wn_im) = (&mut out.wn_re[..n], &mut out.wn_im[..n]);
    let (strain_sq, seat_sq) = (&mut out.strain_sq[..n], &mut out.seat_sq[..n]);
    for i in 0..n {
        ((q_re[i], q_im[i]), (wn_re[i], wn_im[i]), strain_sq[i], seat_sq[i]) = mount_step(
            omega_sq[i],
            (w_re[i], w_im[i]),
            (a_re[i], a_im[i], b_re[i], b_im[i]),
            (bw_re[i], bw_im[i], u_re[i], u_im[i], uw_re[i], uw_im[i]),
            c,
        );
    }
}

/// The four weighted terms per node of a suspended plate ([`MountTerms`]) under a suspension
/// ([`mounted_step`]), stored for [`lane_sums`].
#[inline(always)]
pub(super) fn mounted_terms_pass(
    omega: &[f64],
    terms: &MountTerms,
    s: SuspensionConstants,
    (d, q): (&[f64], &[f64]),
    (travel, velocity, strain, seat): (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
) {
    let n = omega.len();
    let (omega, d, q) = (&omega[..n], &d[..n], &q[..n]);
    let (q_re, q_im) = (&terms.q_re[..n], &terms.q_im[..n]);
    let (wn_re, wn_im) = (&terms.wn_re[..n], &terms.wn_im[..n]);
    let (strain_sq, seat_sq) = (&terms.strain_sq[..n], &terms.seat_sq[..n]);
    let (travel, velocity) = (&mut travel[..n], &mut velocity[..n]);
    let (strain, seat) = (&mut strain[..n], &mut seat[..n]);
    for i in 0..n {
        let node = ((q_re[i], q_im[i]), (wn_re[i], wn_im[i]), strain_sq[i], seat_sq[i]);
        (travel[i], velocity[i], strain[i], seat[i]) = mounted_step(omega[i], node, s, (d[i], q[i]));
    }
}

/// [`mount_pass`] and [`mounted_terms_pass`] in one, for a suspension taken once (a linear one:
/// nothing to linearise): the same steps, so the same bits, without storing [`MountTerms`].
#[inline(always)]
pub(super) fn mounted_sums_pass(
    (omega, omega_sq): (&[f64], &[f64]),
    (w_re, w_im): (&[f64], &[f64]),
    (a_re, a_im, b_re, b_im): (&[f64], &[f64], &[f64], &[f64]),
    basis: &SumsBasis,
    (c, s): ((SumsConstants, f64), SuspensionConstants),
    (d, q): (&[f64], &[f64]),
    (travel, velocity, strain, seat): (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
) {
    let n = omega.len();
    let (omega, omega_sq, w_re, w_im) = (&omega[..n], &omega_sq[..n], &w_re[..n], &w_im[..n]);
    let (a_re, a_im, b_re, b_im) = (&a_re[..n], &a_im[..n], &b_re[..n], &b_im[..n]);
    let (bw_re, bw_im) = (&basis.bw_re[..n], &basis.bw_im[..n]);
    let (u_re, u_im) = (&basis.u_re[..n], &basis.u_im[..n]);
    let (uw_re, uw_im) = (&basis.uw_re[..n], &basis.uw_im[..n]);
    let (d, q) = (&d[..n], &q[..n]);
    let (travel, velocity) = (&mut travel[..n], &mut velocity[..n]);
    let (strain, seat) = (&mut strain[..n], &mut seat[..n]);
    for i in 0..n {
        let node = mount_step(
            omega_sq[i],
            (w_re[i], w_im[i]),
            (a_re[i], a_im[i], b_re[i], b_im[i]),
            (bw_re[i], bw_im[i], u_re[i], u_im[i], uw_re[i], uw_im[i]),
            c,
        );
        (travel[i], velocity[i], strain[i], seat[i]) = mounted_step(omega[i], node, s, (d[i], q[i]));
    }
}

/// [`magnitudes_pass`] for a plate on a suspension: the branches, the closing step and
/// [`suspended_sq`] per point in registers.
#[inline(always)]
pub(super) fn suspended_fused_pass<const N: usize>(
    omega: &[f64],
    omega_sq: &[f64],
    (w_re, w_im): (&[f64], &[f64]),
    (frame_mass_kg, branches): (f64, &[BranchTerms; N]),
    c: CoupledConstants,
    s: SuspensionConstants,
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
        let a = (ab.0, ab.1);
        let t = closing_terms(omega_sq[i], (w_re[i], w_im[i]), a, (ab.2, ab.3), c);
        let num = plate_numerator(a, &t, c.plate_mass_kg);
        (m_sq[i], t_sq[i]) = suspended_sq((omega[i], omega_sq[i]), num, t.q, t.bsp, s);
    }
}
