//! The occupant on the cushion in time: a floor acceleration in, the seat (cushion-top)
//! acceleration, the cushion strain and the contact state out.
//!
//! Coordinates are relative to the seat plate, which moves with the floor (the plate's mass
//! carries no load path to the occupant, so the floor acceleration a_s(t) is the plate's): u0 is
//! the cushion top and frame mass m0, u_p the mass m_p of body branch p (paper Eq. 1). About the
//! static equilibrium (gravity balanced by the static seat stress σ0 = load / S):
//!
//! ```text
//!     m_p (ü_p + a_s) = −k_p (u_p − u0) − c_p (u̇_p − u̇0)                       (each branch)
//!     m0  (ü0 + a_s)  =  S (σ(ε) − σ0) + Σ_p [k_p (u_p − u0) + c_p (u̇_p − u̇0)]  (frame)
//!     ε = −u0 / h        (dynamic compression strain; the cushion strain is ε0 + ε)
//! ```
//!
//! In the frequency domain these give T = Z0/Zs of Eq. 13 exactly: the linear model is Eq. 13 in
//! time. The cushion stress σ is
//! - **linear**: σ = σ0 + σ_Z(ε), σ_Z the fractional Zener response to ε (its mode series,
//!   [`crate::foam::modes`]);
//! - **nonlinear**: σ = max(0, σ0 + [C(ε0 + ε) − C(ε0) − C'(ε0) ε] + σ_Z(ε)), C the smooth static
//!   curve ([`crate::foam::SmoothCurve`], density-scaled). The bracket vanishes to second order in ε,
//!   so small inputs give the linear model; it stiffens as the static curve does toward bottoming;
//!   and the cushion never pulls (unilateral contact: σ = 0 while the occupant is lifted off).
//!   During lift-off the foam's modes keep following the occupant's strain (the foam surface is
//!   taken to recover with the occupant, a simplification of a free foam surface).
//!
//! Integration: Newmark's average-acceleration rule (β = ¼, γ = ½: implicit, unconditionally
//! stable, second order, no numerical damping) at a fixed step Δt = 1/(fs · substeps), the floor
//! acceleration linear between samples. With the modes updated exactly for a strain linear over the
//! step, σ_Z(ε_{n+1}) = K_inst ε_{n+1} + history, so the branches condense onto u0 and each step is
//! one scalar equation R(u0) = 0, linear (solved directly) for the linear model, monotone and
//! piecewise smooth for the nonlinear one (Newton, kept inside a bracket that bisection shrinks
//! when Newton would leave it). Newmark's period error is about (ωΔt)²/12: 0.03 % at 10 Hz and 0.8 %
//! at 80 Hz for Δt = 0.5 ms.
//!
//! Reported per sample: the seat acceleration ü0 + a_s, the cushion strain ε0 + ε and whether the
//! cushion carries the occupant (σ > 0; for the linear model, whether its stress would stay ≥ 0).
//! Bottoming is a strain at or beyond the static curve's last point.

use super::{Cushion, CushionOperatingPoint};
use crate::body::ParallelBody;
use crate::foam::{ModeBand, ModeSeries, ModeStepper, SmoothCurve};

/// Which cushion law a simulation uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FoamModel {
    /// The linear fractional Zener cushion about the operating point (Eq. 13 in time).
    Linear,
    /// Nonlinear elastic part from the static curve, unilateral contact.
    Nonlinear,
}

impl FoamModel {
    /// The name in study files.
    pub fn as_str(self) -> &'static str {
        match self {
            FoamModel::Linear => "linear",
            FoamModel::Nonlinear => "nonlinear",
        }
    }

    /// The model named `name` in a study file.
    pub fn parse(name: &str) -> Option<FoamModel> {
        [FoamModel::Linear, FoamModel::Nonlinear]
            .into_iter()
            .find(|m| m.as_str() == name)
    }
}

/// The cushion as the time integrator needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientCushion {
    pub thickness_m: f64,
    pub contact_area_m2: f64,
    /// Static seat stress σ0, Pa.
    pub seat_stress_pa: f64,
    pub pre_strain: f64,
    pub series: ModeSeries,
    /// The smooth static curve (nonlinear model only).
    pub curve: Option<SmoothCurve>,
    /// Strain of the static curve's last point (bottoming at or beyond it).
    pub end_strain: f64,
}

impl TransientCushion {
    /// The cushion of `cushion` at operating point `op`; `curve` is the density-scaled smooth static
    /// curve, used by the nonlinear model.
    pub fn new(
        cushion: &Cushion,
        op: &CushionOperatingPoint,
        model: FoamModel,
        curve: SmoothCurve,
        band: ModeBand,
    ) -> Self {
        TransientCushion {
            thickness_m: cushion.thickness_m(),
            contact_area_m2: cushion.contact_area_m2(),
            seat_stress_pa: op.seat_stress_pa,
            pre_strain: op.pre_strain,
            series: ModeSeries::new(cushion.law(), band),
            end_strain: curve.end_strain(),
            curve: (model == FoamModel::Nonlinear).then_some(curve),
        }
    }
}

/// One body branch in Newmark form.
#[derive(Debug, Clone, Copy)]
struct BranchState {
    m: f64,
    c: f64,
    /// κ = k + c·B and 1/(m·A + κ), fixed by the step (A = 4/Δt², B = 2/Δt).
    kappa: f64,
    inv_d: f64,
    /// This step's predictors â and v̂ (set by the condensation, used by the update).
    hat_a: f64,
    hat_v: f64,
    u: f64,
    v: f64,
    a: f64,
}

/// What one output sample reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleState {
    /// Absolute cushion-top (seat) acceleration, m/s².
    pub seat_acceleration_m_s2: f64,
    /// Cushion strain ε0 + ε (NaN on the rigid seat).
    pub cushion_strain: f64,
    /// Whether the cushion carries the occupant.
    pub in_contact: bool,
}

/// A stepping simulation of one occupant on one seat.
#[derive(Debug, Clone)]
pub struct Simulator {
    dt_s: f64,
    substeps: usize,
    m0: f64,
    /// dR/du0 of the condensed step without the cushion: m0·A + Σ κ_p (1 − κ_p/D_p).
    lin: f64,
    branches: Vec<BranchState>,
    /// Frame DOF (u0, v0, a0).
    u0: f64,
    v0: f64,
    a0: f64,
    cushion: Option<CushionState>,
    /// Floor acceleration at the current time.
    floor_now: f64,
    started: bool,
    /// Newton iterations over all steps (diagnostics).
    pub newton_iterations: u64,
}

#[derive(Debug, Clone)]
struct CushionState {
    spec: TransientCushion,
    stepper: ModeStepper,
    /// C(ε0) and C'(ε0) of the smooth curve (nonlinear model).
    curve_at_rest: (f64, f64),
    strain: f64,
    in_contact: bool,
    /// The static curve's segment of the last evaluation (a search hint).
    segment: std::cell::Cell<usize>,
    /// 1/h, S/h and, for the linear model, 1/(dR/du0) (fixed by the step: the time step is a
    /// serial chain, so its divisions are taken out of it).
    inv_h: f64,
    s_over_h: f64,
    inv_linear_slope: f64,
}

impl Simulator {
    /// A simulation at rest, stepping `substeps` times per sample interval of a signal sampled at
    /// `sample_rate_hz`. Without a cushion the seat is rigid: the seat acceleration is the floor's.
    pub fn new(body: &ParallelBody, cushion: Option<TransientCushion>, sample_rate_hz: f64, substeps: usize) -> Self {
        let substeps = substeps.max(1);
        let dt_s = 1.0 / (sample_rate_hz * substeps as f64);
        let branch_slope: f64 = body
            .branches()
            .iter()
            .map(|b| {
                let (m, k, c) = (b.mass_kg(), b.stiffness_n_per_m(), b.damping_n_s_per_m());
                let kappa = k + c * 2.0 / dt_s;
                kappa * (1.0 - kappa / (m * 4.0 / (dt_s * dt_s) + kappa))
            })
            .sum();
        let lin = body.frame_mass_kg() * 4.0 / (dt_s * dt_s) + branch_slope;
        let cushion = cushion.map(|spec| {
            let stepper = spec.series.stepper(dt_s);
            let (inv_h, s_over_h) = (1.0 / spec.thickness_m, spec.contact_area_m2 / spec.thickness_m);
            let inv_linear_slope = 1.0 / (lin + s_over_h * stepper.instant_stiffness_pa());
            let curve_at_rest = spec
                .curve
                .as_ref()
                .map_or((0.0, 0.0), |c| c.stress_and_slope_pa(spec.pre_strain));
            CushionState {
                stepper,
                curve_at_rest,
                strain: 0.0,
                in_contact: true,
                segment: std::cell::Cell::new(usize::MAX),
                inv_h,
                s_over_h,
                inv_linear_slope,
                spec,
            }
        });
        let branches: Vec<BranchState> = body
            .branches()
            .iter()
            .map(|b| {
                let (m, k, c) = (b.mass_kg(), b.stiffness_n_per_m(), b.damping_n_s_per_m());
                let kappa = k + c * 2.0 / dt_s;
                BranchState {
                    m,
                    c,
                    kappa,
                    inv_d: 1.0 / (m * 4.0 / (dt_s * dt_s) + kappa),
                    hat_a: 0.0,
                    hat_v: 0.0,
                    u: 0.0,
                    v: 0.0,
                    a: 0.0,
                }
            })
            .collect();
        let m0 = body.frame_mass_kg();
        Simulator {
            dt_s,
            substeps,
            m0,
            lin,
            branches,
            u0: 0.0,
            v0: 0.0,
            a0: 0.0,
            cushion,
            floor_now: 0.0,
            started: false,
            newton_iterations: 0,
        }
    }

    /// The integration step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Advance by one sample interval to floor acceleration `floor_next_m_s2`; the state at the
    /// new sample. The first call sets the floor acceleration at rest (no step is taken).
    pub fn advance(&mut self, floor_next_m_s2: f64) -> SampleState {
        if !self.started {
            self.started = true;
            self.floor_now = floor_next_m_s2;
            // At rest with the floor accelerating: every mass starts with zero absolute
            // acceleration, i.e. a relative acceleration of −a_s.
            self.a0 = -floor_next_m_s2;
            for b in &mut self.branches {
                b.a = -floor_next_m_s2;
            }
            return self.state(floor_next_m_s2);
        }
        let from = self.floor_now;
        for j in 1..=self.substeps {
            let a_s = from + (floor_next_m_s2 - from) * j as f64 / self.substeps as f64;
            self.step(a_s);
        }
        self.floor_now = floor_next_m_s2;
        self.state(floor_next_m_s2)
    }

    fn state(&self, floor: f64) -> SampleState {
        match &self.cushion {
            None => SampleState {
                seat_acceleration_m_s2: floor,
                cushion_strain: f64::NAN,
                in_contact: true,
            },
            Some(c) => SampleState {
                seat_acceleration_m_s2: self.a0 + floor,
                cushion_strain: c.spec.pre_strain + c.strain,
                in_contact: c.in_contact,
            },
        }
    }

    /// One Newmark step to floor acceleration `a_s`.
    fn step(&mut self, a_s: f64) {
        let Some(cushion) = self.cushion.as_mut() else {
            return; // the rigid seat: nothing moves relative to the plate
        };
        let dt = self.dt_s;
        let (big_a, big_b) = (4.0 / (dt * dt), 2.0 / dt);
        // Predictors: a_{n+1} = A u_{n+1} + â, v_{n+1} = B u_{n+1} + v̂.
        let hat_a0 = -big_a * (self.u0 + dt * self.v0) - self.a0;
        let hat_v0 = -big_b * self.u0 - self.v0;
        // Condense each branch onto u0: u_p = α_p u0 + β_p; its force on the frame is
        // f_p = κ_p (u_p − u0) + c_p (v̂_p − v̂0) = slope_p u0 + offset_p.
        // The slope of R in u0 is fixed by the step: m0·A + Σ κ_p (1 − α_p), α_p = κ_p / D_p.
        let lin = self.lin;
        let mut constant = self.m0 * (hat_a0 + a_s);
        for b in &mut self.branches {
            b.hat_a = -big_a * (b.u + dt * b.v) - b.a;
            b.hat_v = -big_b * b.u - b.v;
            let beta = (-b.m * (b.hat_a + a_s) - b.c * (b.hat_v - hat_v0)) * b.inv_d;
            // R gets −f_p.
            constant -= b.kappa * beta + b.c * (b.hat_v - hat_v0);
        }
        // R(u0) = lin·u0 + constant − S (σ(ε) − σ0),  ε = −u0/h.
        let s = cushion.spec.contact_area_m2;
        let h = cushion.spec.thickness_m;
        let (inv_h, s_over_h) = (cushion.inv_h, cushion.s_over_h);
        let k_inst = cushion.stepper.instant_stiffness_pa();
        let history = cushion.stepper.history_pa();
        let sigma0 = cushion.spec.seat_stress_pa;
        let u0 = match &cushion.spec.curve {
            None => {
                // σ − σ0 = K_inst ε + history: linear in u0.
                let u0 = -(constant - s * history) * cushion.inv_linear_slope;
                cushion.in_contact = sigma0 - k_inst * u0 * inv_h + history >= 0.0;
                u0
            }
            Some(curve) => {
                let (c_rest, slope_rest) = cushion.curve_at_rest;
                let e0 = cushion.spec.pre_strain;
                // Total stress and its derivative in ε (before the contact clip).
                let segment = &cushion.segment;
                let total = |eps: f64| {
                    let (c, slope) = curve.stress_and_slope_near(e0 + eps, segment);
                    (
                        sigma0 + (c - c_rest - slope_rest * eps) + k_inst * eps + history,
                        slope - slope_rest + k_inst,
                    )
                };
                let residual = |u: f64| {
                    let (sigma, d_sigma) = total(-u * inv_h);
                    if sigma > 0.0 {
                        (
                            lin * u + constant - s * (sigma - sigma0),
                            lin + s_over_h * d_sigma,
                            true,
                        )
                    } else {
                        (lin * u + constant + s * sigma0, lin, false)
                    }
                };
                // Start from the Taylor extrapolation of the last step: Newton then needs a
                // correction of the order of Δt³, usually one step.
                let guess = self.u0 + dt * self.v0 + 0.5 * dt * dt * self.a0;
                let (u, contact, iterations) = solve_monotone(residual, guess, h);
                self.newton_iterations += iterations;
                cushion.in_contact = contact;
                u
            }
        };
        // Update every DOF from the condensed solution.
        for b in &mut self.branches {
            let u = (b.kappa * u0 - b.m * (b.hat_a + a_s) - b.c * (b.hat_v - hat_v0)) * b.inv_d;
            b.a = big_a * u + b.hat_a;
            b.v = big_b * u + b.hat_v;
            b.u = u;
        }
        self.a0 = big_a * u0 + hat_a0;
        self.v0 = big_b * u0 + hat_v0;
        self.u0 = u0;
        cushion.strain = -u0 * inv_h;
        cushion.stepper.commit(cushion.strain);
    }
}

/// Root of an increasing, piecewise smooth R (value, derivative, contact) near `guess`: Newton,
/// kept inside a bracket that is widened until it holds the root and shrunk by each iterate;
/// bisection when Newton would leave it. `scale_m` sets the tolerance (a step below 1e-12 of it).
fn solve_monotone(residual: impl Fn(f64) -> (f64, f64, bool), guess: f64, scale_m: f64) -> (f64, bool, u64) {
    let tolerance = 1e-12 * scale_m;
    let (mut x, mut iterations) = (guess, 0u64);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    loop {
        let (r, dr, contact) = residual(x);
        iterations += 1;
        if r == 0.0 {
            return (x, contact, iterations);
        }
        if r > 0.0 {
            hi = x;
        } else {
            lo = x;
        }
        let step = r / dr;
        // One Newton correction below 1e-7 of the scale leaves an error of about (R''/2R')·step²,
        // far below the tolerance here: R' holds m0·4/Δt², orders of magnitude above the
        // cushion's curvature term (and a contact kink crossed by such a step moves the root by
        // less than the step times the cushion's share of R', ~1e-3). So it is taken as is.
        if step.abs() <= tolerance || (iterations == 1 && step.abs() <= 1e-7 * scale_m) {
            // Converged: the Newton step is below the tolerance (it may round to x itself, which
            // the bracket test below would take for a step outside the bracket).
            return (x - step, contact, iterations);
        }
        let mut next = x - step;
        if !(next > lo && next < hi && next.is_finite()) {
            next = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => 0.5 * (lo + hi),
                (true, false) => lo + scale_m.max((x - lo).abs() * 2.0),
                (false, true) => hi - scale_m.max((hi - x).abs() * 2.0),
                (false, false) => unreachable!("x lies on one side of the root"),
            };
        }
        if iterations >= 200 {
            return (next, contact, iterations);
        }
        x = next;
    }
}

/// A whole signal through a simulator: `preroll_samples` of the signal's own tail first when it
/// is periodic (the periodic steady state), then every sample, each reported to `sink`.
pub fn run_signal(sim: &mut Simulator, floor_m_s2: &[f64], preroll_samples: usize, mut sink: impl FnMut(SampleState)) {
    let n = floor_m_s2.len();
    if n == 0 {
        return;
    }
    // The pre-roll ends on the sample before the first one, so the signal continues seamlessly.
    for i in 0..preroll_samples {
        let index = (n - preroll_samples % n + i) % n;
        sim.advance(floor_m_s2[index]);
    }
    for &a in floor_m_s2 {
        sink(sim.advance(a));
    }
}

/// Contact events over a simulated record.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactSummary {
    /// Time without contact, s.
    pub lift_off_s: f64,
    /// Number of separate lift-offs.
    pub lift_off_events: u64,
    /// Time at or beyond the static curve's last strain, s.
    pub bottoming_s: f64,
    pub bottoming_events: u64,
    /// Largest cushion strain ε0 + ε.
    pub max_cushion_strain: f64,
}

impl ContactSummary {
    /// Fold the samples of one record (`dt_s` apart) with the cushion's bottoming strain.
    pub fn of(states: impl IntoIterator<Item = SampleState>, dt_s: f64, end_strain: f64) -> Self {
        let mut out = ContactSummary {
            max_cushion_strain: f64::NEG_INFINITY,
            ..ContactSummary::default()
        };
        let (mut was_off, mut was_bottomed) = (false, false);
        for s in states {
            let off = !s.in_contact;
            let bottomed = s.cushion_strain >= end_strain;
            if off {
                out.lift_off_s += dt_s;
                out.lift_off_events += u64::from(!was_off);
            }
            if bottomed {
                out.bottoming_s += dt_s;
                out.bottoming_events += u64::from(!was_bottomed);
            }
            out.max_cushion_strain = out.max_cushion_strain.max(s.cushion_strain);
            (was_off, was_bottomed) = (off, bottomed);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{Branch, ParallelBody};
    use crate::foam::{FractionalZener, StaticCurve};
    use crate::seat::{CushionOperatingPoint, SeatSystem};
    use approx::assert_relative_eq;
    use num_complex::Complex64;
    use rustfft::FftPlanner;

    /// The representative occupant and cushion of model.md §4 (ε0 = 0.5, amplitude 0.10).
    fn paper() -> (ParallelBody, Cushion, CushionOperatingPoint, StaticCurve) {
        let body = ParallelBody::new(
            8.0,
            vec![
                Branch::modal(42.0, 5.0, 0.40).unwrap(),
                Branch::modal(12.25, 10.5, 0.35).unwrap(),
            ],
        )
        .unwrap();
        let law = FractionalZener::new(40_000.0, 0.40, 0.020, 16_000.0, 4603.0).unwrap();
        let cushion = Cushion::new(0.100, 0.111, law).unwrap();
        let load = 0.83 * 75.0 * crate::seat::STANDARD_GRAVITY_M_PER_S2;
        let op = CushionOperatingPoint {
            seat_stress_pa: load / 0.111,
            pre_strain: 0.5,
            pre_strain_auto: true,
            strain_amplitude: 0.1,
            static_deflection_m: 0.05,
            density_kg_per_m3: 40.0,
            constants: law,
            clamped: None,
            extrapolated: None,
        };
        let curve = StaticCurve::new(
            vec![0.0, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80],
            vec![
                0.0, 1500.0, 2300.0, 3000.0, 3600.0, 4300.0, 5500.0, 8000.0, 13000.0, 26000.0,
            ],
        )
        .unwrap();
        (body, cushion, op, curve)
    }

    /// A periodic multisine of `lines` (k, amplitude, phase) on `n` samples.
    fn multisine(n: usize, lines: &[(usize, f64, f64)]) -> Vec<f64> {
        (0..n)
            .map(|i| {
                lines
                    .iter()
                    .map(|&(k, a, p)| a * (std::f64::consts::TAU * (k * i) as f64 / n as f64 + p).cos())
                    .sum()
            })
            .collect()
    }

    /// The exact periodic steady state IFFT(T(f_k) X_k), T from Eq. 13 ([`SeatSystem::transmissibility`]).
    fn exact_steady_state(system: &SeatSystem<ParallelBody>, floor: &[f64], rate_hz: f64) -> Vec<f64> {
        let n = floor.len();
        let mut x: Vec<Complex64> = floor.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        let mut planner = FftPlanner::<f64>::new();
        planner.plan_fft_forward(n).process(&mut x);
        for (k, v) in x.iter_mut().enumerate() {
            let f = if k <= n / 2 { k as f64 } else { k as f64 - n as f64 } * rate_hz / n as f64;
            let t = if f == 0.0 {
                Complex64::new(1.0, 0.0)
            } else if f > 0.0 {
                system.transmissibility(std::f64::consts::TAU * f)
            } else {
                system.transmissibility(std::f64::consts::TAU * -f).conj()
            };
            *v *= t / n as f64;
        }
        planner.plan_fft_inverse(n).process(&mut x);
        x.iter().map(|c| c.re).collect()
    }

    fn rms(x: &[f64]) -> f64 {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }

    fn simulate(
        model: FoamModel,
        floor: &[f64],
        rate: f64,
        substeps: usize,
        preroll: usize,
    ) -> (Vec<SampleState>, Simulator) {
        let (body, cushion, op, curve) = paper();
        let transient = TransientCushion::new(&cushion, &op, model, SmoothCurve::new(&curve, 1.0), ModeBand::default());
        let mut sim = Simulator::new(&body, Some(transient), rate, substeps);
        let mut out = Vec::with_capacity(floor.len());
        run_signal(&mut sim, floor, preroll, |s| out.push(s));
        (out, sim)
    }

    /// Linear model against the exact periodic steady state of Eq. 13: 0.5 % r.m.s. of the
    /// waveform after 10 s of pre-roll (the issue's tolerance), for a multisine spread over 1–20 Hz
    /// sampled at 1 kHz with two substeps (Δt = 0.5 ms).
    #[test]
    fn linear_model_equals_the_eq13_steady_state() {
        let (body, cushion, _, _) = paper();
        let system = SeatSystem::new(body, 8.1, Some(cushion)).unwrap();
        let (rate, n) = (1000.0, 20_000); // 20 s, lines 0.05 Hz apart
        let lines: Vec<(usize, f64, f64)> = (1..=40).map(|j| (j * 10, 0.2, 0.37 * j as f64)).collect(); // 0.5–20 Hz
        let floor = multisine(n, &lines);
        let exact = exact_steady_state(&system, &floor, rate);
        let (states, _) = simulate(FoamModel::Linear, &floor, rate, 2, 10_000);
        let seat: Vec<f64> = states.iter().map(|s| s.seat_acceleration_m_s2).collect();
        let error: Vec<f64> = seat.iter().zip(&exact).map(|(a, b)| a - b).collect();
        let relative = rms(&error) / rms(&exact);
        assert!(relative < 5e-3, "linear vs Eq. 13 steady state: {relative:.2e} r.m.s.");
    }

    /// The nonlinear model at 1 % of a large input tends to the linear one (0.5 % r.m.s.).
    #[test]
    fn nonlinear_model_tends_to_the_linear_one_for_small_inputs() {
        let (rate, n) = (1000.0, 10_000);
        let lines: Vec<(usize, f64, f64)> = (1..=20).map(|j| (j * 20, 0.05, 1.1 * j as f64)).collect();
        let floor = multisine(n, &lines);
        let (lin, _) = simulate(FoamModel::Linear, &floor, rate, 2, 5000);
        let (nl, _) = simulate(FoamModel::Nonlinear, &floor, rate, 2, 5000);
        let a: Vec<f64> = lin.iter().map(|s| s.seat_acceleration_m_s2).collect();
        let b: Vec<f64> = nl.iter().map(|s| s.seat_acceleration_m_s2).collect();
        let diff: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
        let relative = rms(&diff) / rms(&a);
        assert!(relative < 5e-3, "nonlinear vs linear at small input: {relative:.2e}");
        assert!(nl.iter().all(|s| s.in_contact));
    }

    /// At rest with no input nothing moves and the strain stays ε0 (static equilibrium).
    #[test]
    fn at_rest_the_cushion_stays_at_its_pre_strain() {
        let floor = vec![0.0; 2000];
        for model in [FoamModel::Linear, FoamModel::Nonlinear] {
            let (states, _) = simulate(model, &floor, 1000.0, 1, 0);
            for s in &states {
                assert_eq!(s.seat_acceleration_m_s2, 0.0);
                assert_relative_eq!(s.cushion_strain, 0.5, max_relative = 1e-15);
            }
        }
    }

    /// A hard shock lifts the occupant off the nonlinear cushion and bottoms it out: reported,
    /// every value finite, and the contact force never negative.
    #[test]
    fn a_big_shock_lifts_off_and_bottoms_out_without_nans() {
        let rate = 1000.0;
        let mut floor = vec![0.0; 4000];
        for (i, a) in floor.iter_mut().enumerate().skip(1000).take(60) {
            *a = 120.0 * (std::f64::consts::PI * (i - 1000) as f64 / 60.0).sin();
        }
        let (states, sim) = simulate(FoamModel::Nonlinear, &floor, rate, 2, 0);
        assert!(
            states
                .iter()
                .all(|s| s.seat_acceleration_m_s2.is_finite() && s.cushion_strain.is_finite())
        );
        let summary = ContactSummary::of(states.iter().copied(), 1.0 / rate, 0.8);
        assert!(summary.lift_off_events >= 1 && summary.lift_off_s > 0.0, "{summary:?}");
        assert!(
            summary.bottoming_events >= 1 && summary.max_cushion_strain >= 0.8,
            "{summary:?}"
        );
        // The safeguarded Newton converges in a few iterations even through the contact kinks.
        assert!(
            sim.newton_iterations < 20 * 2 * 4000,
            "Newton iterations: {}",
            sim.newton_iterations
        );
    }

    #[test]
    fn the_rigid_seat_passes_the_floor_through() {
        let (body, ..) = paper();
        let mut sim = Simulator::new(&body, None, 500.0, 3);
        let floor: Vec<f64> = (0..100).map(|i| (i as f64 * 0.1).sin()).collect();
        let mut out = Vec::new();
        run_signal(&mut sim, &floor, 0, |s| out.push(s.seat_acceleration_m_s2));
        assert_eq!(out, floor);
    }

    #[test]
    fn contact_summary_counts_events_and_durations() {
        let s = |contact: bool, strain: f64| SampleState {
            seat_acceleration_m_s2: 0.0,
            cushion_strain: strain,
            in_contact: contact,
        };
        let states = [
            s(true, 0.5),
            s(false, 0.1),
            s(false, 0.1),
            s(true, 0.85),
            s(true, 0.9),
            s(false, 0.2),
        ];
        let c = ContactSummary::of(states, 0.01, 0.8);
        assert_eq!(c.lift_off_events, 2);
        assert_relative_eq!(c.lift_off_s, 0.03, max_relative = 1e-12);
        assert_eq!(c.bottoming_events, 1);
        assert_relative_eq!(c.bottoming_s, 0.02, max_relative = 1e-12);
        assert_eq!(c.max_cushion_strain, 0.9);
    }
}
