//! The body's side of the batch kernel: H(ω) = A/B at every grid frequency, in split arrays
//! ([`GridFraction`]), filled by the body through
//! [`BodyModel::apparent_mass_on_grid`](crate::body::BodyModel::apparent_mass_on_grid).
//!
//! A parallel body (paper Eq. 1) is accumulated branch by branch over the whole grid, one SIMD pass
//! per branch ([`super::passes::branch_pass`]), and kept while the same body is evaluated again.
//! When the kernel wants only |M|² and |T|²
//! ([`CurveKernel::magnitudes_sq`](super::CurveKernel::magnitudes_sq)) of a body of at most
//! [`FUSED_MAX_BRANCHES`] branches, the branches, the closing step and the squares run as one pass
//! that keeps A, B, M and T in registers ([`super::passes::magnitudes_pass`]); the buffers are then
//! left as they were.

use super::passes::{
    BranchTerms, CoupledConstants, SuspensionConstants, branch_pass, magnitudes_pass, suspended_fused_pass,
};
use super::simd::simd_dispatch;
use crate::body::Branch;
use crate::seat::FrequencyGrid;
use num_complex::Complex64;

/// Parallel bodies of up to this many branches get the fused |M|², |T|² pass (the branch loop is
/// unrolled for each count).
pub(super) const FUSED_MAX_BRANCHES: usize = 4;

/// The kernel's A/B accumulators.
#[derive(Debug, Clone)]
pub(super) struct FractionBuffers {
    pub(super) a_re: Vec<f64>,
    pub(super) a_im: Vec<f64>,
    pub(super) b_re: Vec<f64>,
    pub(super) b_im: Vec<f64>,
    /// The parallel body (frame mass, branches) whose H = A/B is in the buffers; `None` when a body
    /// filled them point by point (it has no parameters the kernel could compare, so it is
    /// evaluated afresh on every call).
    kept: Option<(f64, Vec<Branch>)>,
}

impl FractionBuffers {
    pub(super) fn zeros(n: usize) -> Self {
        Self {
            a_re: vec![0.0; n],
            a_im: vec![0.0; n],
            b_re: vec![0.0; n],
            b_im: vec![0.0; n],
            kept: None,
        }
    }

    /// Whether the buffers hold H = A/B of the parallel body (`frame_mass_kg`, `branches`).
    fn holds(&self, frame_mass_kg: f64, branches: &[Branch]) -> bool {
        matches!(&self.kept, Some((m0, kept)) if *m0 == frame_mass_kg && kept[..] == branches[..])
    }

    /// H = A/B: start from A = m0, B = 1, then per branch A ← A·d + n·B, B ← B·d with the branch
    /// term's numerator n = m(1 + iωc/k) and denominator d = 1 − ω² m/k + iωc/k (both divided by k).
    fn accumulate(&mut self, grid: &FrequencyGrid, frame_mass_kg: f64, branches: &[Branch]) {
        self.a_re.fill(frame_mass_kg);
        self.a_im.fill(0.0);
        self.b_re.fill(1.0);
        self.b_im.fill(0.0);
        for br in branches {
            let branch = BranchTerms::of(br);
            simd_dispatch!(branch_pass(
                &grid.omega_rad_s,
                &grid.omega_sq,
                (&mut self.a_re, &mut self.a_im, &mut self.b_re, &mut self.b_im),
                branch
            ));
        }
        // Into the kept allocation (one body per sample: no allocation per sample).
        match &mut self.kept {
            Some((m0, kept)) => {
                *m0 = frame_mass_kg;
                kept.clear();
                kept.extend_from_slice(branches);
            }
            None => self.kept = Some((frame_mass_kg, branches.to_vec())),
        }
    }
}

/// What a body wrote through a [`GridFraction`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Filled {
    /// Nothing (a [`BodyModel::apparent_mass_on_grid`](crate::body::BodyModel::apparent_mass_on_grid)
    /// that called neither method).
    Nothing,
    /// The buffers already held this body's H = A/B.
    Kept,
    /// New A/B in the buffers.
    Buffers,
    /// |M|² and |T|² directly, by the fused pass; the buffers are untouched.
    Magnitudes,
}

/// The fused pass's inputs and outputs, when the kernel wants |M|² and |T|² only.
#[derive(Debug)]
pub(super) struct FusedMagnitudes<'k> {
    pub(super) powers: (&'k [f64], &'k [f64]),
    pub(super) constants: CoupledConstants,
    /// The plate's suspension: |M|² and |T|² at the floor ([`suspended_fused_pass`]).
    pub(super) suspension: Option<SuspensionConstants>,
    pub(super) out: (&'k mut [f64], &'k mut [f64]),
}

/// H(ω) = A/B of a body at every frequency of the batch kernel's grid: the
/// [`CurveKernel`](crate::seat::CurveKernel)'s accumulators, handed to
/// [`BodyModel::apparent_mass_on_grid`](crate::body::BodyModel::apparent_mass_on_grid).
///
/// A body calls exactly one of
/// - [`GridFraction::fill_pointwise`]: (A, B) from a function of ω, point by point (the trait's
///   default, from the scalar
///   [`BodyModel::apparent_mass_fraction`](crate::body::BodyModel::apparent_mass_fraction));
/// - [`GridFraction::accumulate_parallel`]: the body is a frame mass plus parallel branches
///   (paper Eq. 1), which the kernel accumulates over the whole grid with vector instructions and
///   keeps while the same body is evaluated again (on other cushions, as in the amplitude
///   iteration).
#[derive(Debug)]
pub struct GridFraction<'k> {
    grid: &'k FrequencyGrid,
    buffers: &'k mut FractionBuffers,
    fused: Option<FusedMagnitudes<'k>>,
    filled: Filled,
}

impl<'k> GridFraction<'k> {
    /// A request for A/B in `buffers`.
    pub(super) fn for_buffers(grid: &'k FrequencyGrid, buffers: &'k mut FractionBuffers) -> Self {
        Self {
            grid,
            buffers,
            fused: None,
            filled: Filled::Nothing,
        }
    }

    /// A request for |M|² and |T|² by the fused pass where the body allows it, else for A/B in
    /// `buffers`.
    pub(super) fn for_magnitudes(
        grid: &'k FrequencyGrid,
        buffers: &'k mut FractionBuffers,
        fused: FusedMagnitudes<'k>,
    ) -> Self {
        Self {
            fused: Some(fused),
            ..Self::for_buffers(grid, buffers)
        }
    }

    /// What the body wrote.
    pub(super) fn finish(self) -> Filled {
        assert!(
            self.filled != Filled::Nothing,
            "BodyModel::apparent_mass_on_grid filled nothing (it must call GridFraction::fill_pointwise \
             or GridFraction::accumulate_parallel)"
        );
        self.filled
    }

    /// (A, B) with H(ω) = A/B at each grid frequency from `fraction(ω)` (ω in rad/s), e.g.
    /// (H(ω), 1).
    pub fn fill_pointwise(&mut self, fraction: impl Fn(f64) -> (Complex64, Complex64)) {
        let b = &mut *self.buffers;
        for (i, &omega) in self.grid.omega_rad_s.iter().enumerate() {
            let (num, den) = fraction(omega);
            (b.a_re[i], b.a_im[i]) = (num.re, num.im);
            (b.b_re[i], b.b_im[i]) = (den.re, den.im);
        }
        b.kept = None;
        self.filled = Filled::Buffers;
    }

    /// H(ω) = m0 + Σp mp (kp + iωcp) / (kp − mp ω² + iωcp) (paper Eq. 1) of a frame mass
    /// `frame_mass_kg` (kg) plus parallel `branches`, accumulated over the whole grid with each branch
    /// term divided by its kp, without a division:
    ///
    /// ```text
    ///     A = m0, B = 1;   per branch  A ← A·d + n·B,  B ← B·d,
    ///     n = m (1 + iωc/k),  d = 1 − ω² m/k + iωc/k
    /// ```
    ///
    /// Kept while the same body (equal frame mass and branches) is evaluated again.
    pub fn accumulate_parallel(&mut self, frame_mass_kg: f64, branches: &[Branch]) {
        if branches.len() <= FUSED_MAX_BRANCHES
            && let Some(fused) = &mut self.fused
        {
            fused_pass(self.grid, frame_mass_kg, branches, fused);
            self.filled = Filled::Magnitudes;
            return;
        }
        self.filled = if self.buffers.holds(frame_mass_kg, branches) {
            Filled::Kept
        } else {
            self.buffers.accumulate(self.grid, frame_mass_kg, branches);
            Filled::Buffers
        };
    }
}

/// |M|² and |T|² of the parallel body (`m0`, `branches`) by [`magnitudes_pass`] into `fused.out`,
/// for up to [`FUSED_MAX_BRANCHES`] branches.
fn fused_pass(grid: &FrequencyGrid, m0: f64, branches: &[Branch], fused: &mut FusedMagnitudes<'_>) {
    let (w, w2) = (&grid.omega_rad_s, &grid.omega_sq);
    let (p_re, p_im) = fused.powers;
    let c = fused.constants;
    let out = (&mut fused.out.0[..], &mut fused.out.1[..]);
    macro_rules! fused {
        ($n:literal) => {{
            let t: [BranchTerms; $n] = std::array::from_fn(|p| BranchTerms::of(&branches[p]));
            match fused.suspension {
                None => simd_dispatch!(magnitudes_pass(w, w2, (p_re, p_im), (m0, &t), c, out)),
                Some(s) => simd_dispatch!(suspended_fused_pass(w, w2, (p_re, p_im), (m0, &t), c, s, out)),
            }
        }};
    }
    match branches.len() {
        0 => fused!(0),
        1 => fused!(1),
        2 => fused!(2),
        3 => fused!(3),
        4 => fused!(4),
        n => unreachable!("{n} branches: the fused pass takes at most {FUSED_MAX_BRANCHES}"),
    }
}
