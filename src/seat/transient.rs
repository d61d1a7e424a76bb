//! The occupant on the cushion in time: a floor acceleration in, the seat (cushion-top)
//! acceleration, the cushion strain and the contact state out.
//!
//! Coordinates are relative to the seat plate, which moves with the floor unless it rides a
//! suspension (below; the plate's mass then carries no load path to the occupant, so the floor
//! acceleration a_s(t) is the plate's): u0 is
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
//!
//! **The suspension** ([`TransientSuspension`], [`Simulator::with_suspension`]). The plate (mass
//! m_s) rides the seat suspension ([`Suspension`]) on the floor, the cushion and occupant on the
//! plate. One more degree of freedom, z = x_plate − x_floor about the ride position (positive up;
//! the static load is carried at z = 0, so gravity drops out as above); the plate's absolute
//! acceleration a_p = a_s + z̈ takes the place of a_s in the equations above, and
//!
//! ```text
//!     m_s a_p = F(z, ż) − S (σ(ε) − σ0)                                              (plate)
//!     F(z, ż) = −k z − c ż − F_c tanh(ż/v_ε) − F_d(ż) − F_stop(z, ż)
//!     F_stop  = k_e δ + c_e ż  on a stop (δ = z − d_up > 0 or δ = z + d_down < 0), where it pushes
//! ```
//!
//! (model.md's suspension, [`Suspension`]'s module docs; the cushion's force S (σ − σ0) pushes the
//! frame up and the plate down). Without a cushion the frame sits rigidly on the plate. A stop
//! only pushes: where its damper would pull the plate back (leaving the stop faster than it
//! recoils) its force is 0. In the frequency domain, for a linear suspension and cushion, this is
//! T_s·T_c floor → cushion top ([`super::LinearSuspension`]).
//!
//! The step stays one Newmark step of the same stepper: the branches condense onto (u0, z), leaving
//! the frame equation R0(u0, z) and the total momentum equation R1(u0, z) = q u0 + p z + r1 − F.
//! R1 is affine in u0, so Newton solves it for u0(z) and iterates on the scalar Φ(z) = −R0(u0(z), z),
//! increasing (Φ' = det J / q > 0) and piecewise smooth, in the same safeguarded Newton. A linear
//! suspension with a linear cushion is solved directly (2×2) whenever the result lies off the
//! stops.
//!
//! **Friction** is regularised: F_c tanh(ż/v_ε) ([`TransientSuspension::with_friction_velocity`],
//! default v_ε = 1 mm/s). Its errors against exact Coulomb stick–slip: (1) a true stick becomes a
//! creep: under a net force f < F_c the plate slides at ż = v_ε artanh(f/F_c) (0.55 v_ε at half the
//! breakaway force), so over a stick of duration t it drifts by up to about v_ε·t; (2) near each
//! reversal the force is below F_c for |ż| ≲ 3 v_ε: the friction work of a reversal at acceleration
//! a falls short of F_c·path by F_c v_ε² π²/(12 a). For slip phases the friction force is F_c to
//! 1 − tanh(3) = 0.5 % once |ż| > 3 v_ε. Smaller v_ε is closer to Coulomb and stiffer for Newton
//! (the friction's viscous slope near rest is F_c/v_ε), not less stable (the step is implicit).
//! tanh is evaluated from one `exp` at the Newton's iterates, and at the accepted point, a Newton
//! step away from the last iterate, by its Taylor polynomial from there (within 5e-16 of tanh
//! either way: the same regularisation, to rounding).
//!
//! **Energy.** [`Simulator::suspension_dissipated_j`] is the trapezoidal rule on the power R_d·ż of
//! the resisting forces (the dampers, friction, the stops' dampers): each has R_d·ż ≥ 0, so it
//! never decreases. The trapezoidal (Newmark) step conserves kinetic plus linear-spring energy
//! exactly up to the resisting work ¼Δt (R_n + R_n+1)(ż_n + ż_n+1) per step; the reported dissipation
//! exceeds that by ¼Δt (R_n+1 − R_n)(ż_n+1 − ż_n) ≥ 0 per step (second order in Δt; for a viscous
//! damper c: ¼ c Δt³ z̈² per step). That form was not taken since it can fall over a step for an
//! asymmetric damper curve or a stop's damper engaging within the step. The stops' springs and the
//! cushion's static curve are nonlinear: their trapezoidal work differs from their potential energy
//! over the steps where a stop is entered or left (O(k_e Δt² ż²) per crossing).

use super::{Clearances, Cushion, CushionOperatingPoint, Suspension, SuspensionError};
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

/// The seat suspension as the time integrator needs it: the [`Suspension`] below a plate of mass
/// `plate_mass_kg`, the stroke left to each stop about the ride position, and the velocity scale
/// of the friction regularisation (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TransientSuspension {
    pub suspension: Suspension,
    /// The plate (suspended frame and cushion pan), kg (≥ 0; > 0 under a cushion).
    pub plate_mass_kg: f64,
    /// Stroke from the ride position to each stop ([`Suspension::clearances`]).
    pub clearances: Clearances,
    /// v_ε of the friction law F_c·tanh(v/v_ε), m/s (> 0).
    pub friction_velocity_m_s: f64,
}

impl TransientSuspension {
    /// The default v_ε of the friction regularisation, m/s (module docs: its errors).
    pub const DEFAULT_FRICTION_VELOCITY_M_S: f64 = 1e-3;

    /// `suspension` below a plate of `plate_mass_kg` (finite, ≥ 0), its stops `clearances` (finite,
    /// ≥ 0) away from the ride position; friction regularised with
    /// [`Self::DEFAULT_FRICTION_VELOCITY_M_S`].
    pub fn new(suspension: Suspension, plate_mass_kg: f64, clearances: Clearances) -> Result<Self, SuspensionError> {
        for (name, value) in [
            ("plate_mass_kg", plate_mass_kg),
            ("extension_m", clearances.extension_m),
            ("compression_m", clearances.compression_m),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(SuspensionError::Negative { name, value });
            }
        }
        Ok(TransientSuspension {
            suspension,
            plate_mass_kg,
            clearances,
            friction_velocity_m_s: Self::DEFAULT_FRICTION_VELOCITY_M_S,
        })
    }

    /// The same with another friction velocity scale v_ε, m/s (finite, > 0).
    pub fn with_friction_velocity(mut self, friction_velocity_m_s: f64) -> Result<Self, SuspensionError> {
        if !(friction_velocity_m_s.is_finite() && friction_velocity_m_s > 0.0) {
            return Err(SuspensionError::NotPositive {
                name: "friction_velocity_m_s",
                value: friction_velocity_m_s,
            });
        }
        self.friction_velocity_m_s = friction_velocity_m_s;
        Ok(self)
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
    /// Suspension travel z = x_plate − x_floor about the ride position, m, positive up (NaN
    /// without a suspension).
    pub suspension_travel_m: f64,
    /// Absolute plate acceleration, m/s² (the floor's without a suspension).
    pub plate_acceleration_m_s2: f64,
    /// Force of the end stop on the plate, N, positive up (the compression stop pushes up, the
    /// extension stop down); exactly 0 off the stops and without a suspension.
    pub end_stop_force_n: f64,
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
    /// Frame DOF (u0, v0, a0), relative to the plate.
    u0: f64,
    v0: f64,
    a0: f64,
    cushion: Option<CushionState>,
    suspension: Option<SuspensionState>,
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

impl CushionState {
    /// The nonlinear cushion's frame residual R0(u0) = lin·u0 + constant − S (σ(ε) − σ0),
    /// ε = −u0/h, its slope and the contact state (σ > 0).
    #[inline]
    fn nonlinear_residual(&self, curve: &SmoothCurve, lin: f64, constant: f64, u: f64) -> (f64, f64, bool) {
        let s = self.spec.contact_area_m2;
        let (inv_h, s_over_h) = (self.inv_h, self.s_over_h);
        let k_inst = self.stepper.instant_stiffness_pa();
        let history = self.stepper.history_pa();
        let sigma0 = self.spec.seat_stress_pa;
        let (c_rest, slope_rest) = self.curve_at_rest;
        let e0 = self.spec.pre_strain;
        let eps = -u * inv_h;
        // Total stress and its derivative in ε (before the contact clip).
        let (c, slope) = curve.stress_and_slope_near(e0 + eps, &self.segment);
        let sigma = sigma0 + (c - c_rest - slope_rest * eps) + k_inst * eps + history;
        let d_sigma = slope - slope_rest + k_inst;
        if sigma > 0.0 {
            (
                lin * u + constant - s * (sigma - sigma0),
                lin + s_over_h * d_sigma,
                true,
            )
        } else {
            (lin * u + constant + s * sigma0, lin, false)
        }
    }

    /// The linear cushion's frame residual (as [`Self::nonlinear_residual`]) and whether its
    /// stress stays ≥ 0.
    #[inline]
    fn linear_residual(&self, lin: f64, constant: f64, u: f64) -> (f64, f64, bool) {
        let k_inst = self.stepper.instant_stiffness_pa();
        let history = self.stepper.history_pa();
        let sigma0 = self.spec.seat_stress_pa;
        let d = -k_inst * u * self.inv_h + history;
        (
            lin * u + constant - self.spec.contact_area_m2 * d,
            lin + self.s_over_h * k_inst,
            sigma0 + d >= 0.0,
        )
    }

    /// R0(u0), its slope and the contact state, either law.
    #[inline]
    fn residual(&self, lin: f64, constant: f64, u: f64) -> (f64, f64, bool) {
        match &self.spec.curve {
            None => self.linear_residual(lin, constant, u),
            Some(curve) => self.nonlinear_residual(curve, lin, constant, u),
        }
    }
}

/// The suspension's plate DOF z (relative to the floor) and its fixed step coefficients.
#[derive(Debug, Clone)]
struct SuspensionState {
    spec: TransientSuspension,
    /// z, ż, z̈ (relative to the floor, about the ride position).
    z: f64,
    v: f64,
    a: f64,
    /// z̈ one step before (the Newton's predictor extrapolates the acceleration).
    a_prev: f64,
    a_prev2: f64,
    /// Total mass over the suspension (plate, frame, branches).
    m_total: f64,
    /// The coupling ∂R0/∂z = ∂R1/∂u0 = m0·A + Σ κ_p m_p A / D_p and ∂R1/∂z without the suspension
    /// force, M·A − Σ (m_p A)² / D_p (fixed by the step), and 1/q (the time step is a serial chain,
    /// so its divisions by q are taken out of it).
    q: f64,
    p: f64,
    inv_q: f64,
    /// The bound on the third derivative of the regularised friction along z, F_c (B/v_ε)³·2
    /// (|tanh‴| ≤ 2; fixed by the step): [`solve_monotone_bent`]'s c1.
    bend_slope: f64,
    /// For the direct solve of the linear parts off the stops: P = p + k + B·c, 1/P and, with a
    /// linear cushion, 1/(L0·P − q²), L0 its R0 slope.
    big_p: f64,
    inv_big_p: f64,
    inv_det: f64,
    /// No friction, no damper curve: the step is linear off the stops.
    linear_off_stops: bool,
    inv_v_eps: f64,
    /// The damper curve's segment of the last velocity (the search's hint).
    damper_segment: std::cell::Cell<usize>,
    /// Newton's scale for z, m.
    scale_m: f64,
    /// Resisting force R_d (F_d·v ≥ 0) of the dampers and friction at the current time, the
    /// end-stop force there and the energy they have dissipated.
    resisting_n: f64,
    stop_force_n: f64,
    dissipated_j: f64,
}

/// The suspension force at (z, v): F on the plate, dF/dz along v = B z + v̂ (dF/dz + B dF/dv),
/// the resisting part R_d = c v + F_c tanh(v/v_ε) + F_d(v) + c_e v (on a stop; R_d·v ≥ 0 term by
/// term) and the stop force.
struct SuspensionForce {
    force_n: f64,
    slope_n_per_m: f64,
    resisting_n: f64,
    stop_n: f64,
    /// |d²F/dz²| of the regularised friction at z, N/m² (0 without friction; the other parts are
    /// piecewise linear): F_c (B/v_ε)² |tanh″(ż/v_ε)|, tanh″ = −2 tanh (1 − tanh²).
    friction_curvature: f64,
    /// The friction's y = ż/v_ε and tanh y there (0 and 0 without friction): the start of
    /// [`tanh_near`] at a nearby point.
    friction_at: (f64, f64),
}

impl SuspensionState {
    /// The force at (z, v), the friction's tanh by [`tanh_by_exp`].
    #[inline(always)]
    fn force(&self, z: f64, v: f64, big_b: f64) -> SuspensionForce {
        self.force_with_tanh(z, v, big_b, tanh_by_exp)
    }

    /// The force at (z, v), the friction's tanh(y), y = v/v_ε, from `tanh_of(y)`.
    #[inline(always)]
    fn force_with_tanh(&self, z: f64, v: f64, big_b: f64, tanh_of: impl FnOnce(f64) -> f64) -> SuspensionForce {
        let s = &self.spec.suspension;
        let (k, c) = (s.stiffness_n_per_m, s.damping_n_s_per_m);
        let mut resisting = c * v;
        let mut d_resisting = c;
        let mut friction_curvature = 0.0;
        let mut friction_at = (0.0, 0.0);
        if s.friction_n > 0.0 {
            let y = v * self.inv_v_eps;
            let t = tanh_of(y);
            friction_at = (y, t);
            let bend = 1.0 - t * t;
            resisting += s.friction_n * t;
            d_resisting += s.friction_n * bend * self.inv_v_eps;
            let g = big_b * self.inv_v_eps;
            friction_curvature = s.friction_n * g * g * (2.0 * t * bend).abs();
        }
        if let Some(d) = &s.damper {
            let (f, slope) = d.force_and_slope_near(v, &self.damper_segment);
            resisting += f;
            d_resisting += slope;
        }
        let cl = &self.spec.clearances;
        let (ke, ce) = (s.end_stop_stiffness_n_per_m, s.end_stop_damping_n_s_per_m);
        let penetration = if z > cl.extension_m {
            z - cl.extension_m
        } else if z < -cl.compression_m {
            z + cl.compression_m
        } else {
            0.0
        };
        let (mut elastic, mut d_elastic, mut stop) = (k * z, k, 0.0);
        if penetration != 0.0 {
            // A Kelvin–Voigt stop: its spring is elastic, its damper resists with the others.
            let push = ke * penetration + ce * v;
            elastic += ke * penetration;
            if push * penetration > 0.0 {
                resisting += ce * v;
                d_resisting += ce;
                d_elastic += ke;
                stop = -push;
            } else {
                // A stop pushes, never pulls: where its damper would pull (leaving it faster than
                // it recoils) the plate has left the bumper and the stop's force is 0. Its spring's
                // energy ½k_e·δ² is then lost to its damper: −k_e·δ is counted as resisting.
                resisting -= ke * penetration;
            }
        }
        SuspensionForce {
            force_n: -elastic - resisting,
            slope_n_per_m: -d_elastic - big_b * d_resisting,
            resisting_n: resisting,
            stop_n: stop,
            friction_curvature,
            friction_at,
        }
    }
}

impl Simulator {
    /// A simulation at rest, stepping `substeps` times per sample interval of a signal sampled at
    /// `sample_rate_hz`, the plate moving with the floor. Without a cushion the seat is rigid: the
    /// seat acceleration is the floor's. (`with_suspension` without a suspension.)
    pub fn new(body: &ParallelBody, cushion: Option<TransientCushion>, sample_rate_hz: f64, substeps: usize) -> Self {
        Self::with_suspension(body, cushion, None, sample_rate_hz, substeps)
    }

    /// A simulation at rest at the ride position, the plate on `suspension` (None: the plate moves
    /// with the floor, [`Simulator::new`]). Without a cushion the body's frame sits rigidly on
    /// the plate and rides the suspension with it.
    pub fn with_suspension(
        body: &ParallelBody,
        cushion: Option<TransientCushion>,
        suspension: Option<TransientSuspension>,
        sample_rate_hz: f64,
        substeps: usize,
    ) -> Self {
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
        let suspension = suspension.map(|spec| {
            let (big_a, big_b) = (4.0 / (dt_s * dt_s), 2.0 / dt_s);
            let m_total = spec.plate_mass_kg + m0 + branches.iter().map(|b| b.m).sum::<f64>();
            let q = m0 * big_a + branches.iter().map(|b| b.kappa * b.m * big_a * b.inv_d).sum::<f64>();
            let p = m_total * big_a - branches.iter().map(|b| (b.m * big_a).powi(2) * b.inv_d).sum::<f64>();
            let s = &spec.suspension;
            let big_p = p + s.stiffness_n_per_m + big_b * s.damping_n_s_per_m;
            let inv_det = cushion
                .as_ref()
                .map_or(0.0, |c| 1.0 / (big_p / c.inv_linear_slope - q * q));
            let cl = spec.clearances;
            SuspensionState {
                z: 0.0,
                v: 0.0,
                a: 0.0,
                a_prev: 0.0,
                a_prev2: 0.0,
                m_total,
                q,
                p,
                inv_q: 1.0 / q,
                bend_slope: {
                    let g = big_b * (1.0 / spec.friction_velocity_m_s);
                    2.0 * s.friction_n * g * g * g
                },
                big_p,
                inv_big_p: 1.0 / big_p,
                inv_det,
                linear_off_stops: s.friction_n == 0.0 && s.damper.is_none(),
                inv_v_eps: 1.0 / spec.friction_velocity_m_s,
                damper_segment: std::cell::Cell::new(0),
                scale_m: (cl.extension_m + cl.compression_m).min(0.1),
                resisting_n: 0.0,
                stop_force_n: 0.0,
                dissipated_j: 0.0,
                spec,
            }
        });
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
            suspension,
            floor_now: 0.0,
            started: false,
            newton_iterations: 0,
        }
    }

    /// The integration step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The energy the suspension's dampers, friction and stop damping have dissipated since the
    /// start, J (0 without a suspension): the trapezoidal rule on their power R_d·ż, Σ ½Δt
    /// (R_d,n ż_n + R_d,n+1 ż_n+1), ≥ 0 and non-decreasing since every part has R·ż ≥ 0 (module
    /// docs: how it closes the integrator's energy balance).
    pub fn suspension_dissipated_j(&self) -> f64 {
        self.suspension.as_ref().map_or(0.0, |s| s.dissipated_j)
    }

    /// Start the plate at travel `travel_m` and velocity `velocity_m_s` (relative to the floor,
    /// about the ride position) instead of at rest, the body moving with it (at rest relative to
    /// the plate): a drop onto a stop, a free decay. Before the first [`Simulator::advance`] only
    /// (panics after it); no effect without a suspension.
    pub fn set_suspension_motion(&mut self, travel_m: f64, velocity_m_s: f64) {
        assert!(!self.started, "set_suspension_motion before the first sample");
        if let Some(s) = &mut self.suspension {
            (s.z, s.v) = (travel_m, velocity_m_s);
        }
    }

    /// Advance by one sample interval to floor acceleration `floor_next_m_s2`; the state at the
    /// new sample. The first call sets the floor acceleration at rest (no step is taken).
    pub fn advance(&mut self, floor_next_m_s2: f64) -> SampleState {
        if !self.started {
            self.started = true;
            self.floor_now = floor_next_m_s2;
            // The plate's absolute acceleration at the start: the floor's without a suspension;
            // with one, the suspension force over the mass it carries directly (the body being at
            // rest relative to the plate, the cushion at σ0).
            let plate = match &mut self.suspension {
                None => floor_next_m_s2,
                Some(s) => {
                    let f = s.force(s.z, s.v, 2.0 / self.dt_s);
                    let carried = s.spec.plate_mass_kg + if self.cushion.is_none() { self.m0 } else { 0.0 };
                    let plate = if carried > 0.0 { f.force_n / carried } else { 0.0 };
                    s.a = plate - floor_next_m_s2;
                    (s.resisting_n, s.stop_force_n) = (f.resisting_n, f.stop_n);
                    plate
                }
            };
            // At rest with the floor accelerating: every mass starts with zero absolute
            // acceleration, i.e. a relative acceleration of −a_s (the rigid seat's frame rides
            // the plate).
            self.a0 = if self.cushion.is_none() && self.suspension.is_some() {
                0.0
            } else {
                -plate
            };
            for b in &mut self.branches {
                b.a = -plate;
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
        let (travel, plate, stop) = match &self.suspension {
            None => (f64::NAN, floor, 0.0),
            Some(s) => (s.z, s.a + floor, s.stop_force_n),
        };
        match &self.cushion {
            None => SampleState {
                seat_acceleration_m_s2: plate,
                cushion_strain: f64::NAN,
                in_contact: true,
                suspension_travel_m: travel,
                plate_acceleration_m_s2: plate,
                end_stop_force_n: stop,
            },
            Some(c) => SampleState {
                seat_acceleration_m_s2: self.a0 + plate,
                cushion_strain: c.spec.pre_strain + c.strain,
                in_contact: c.in_contact,
                suspension_travel_m: travel,
                plate_acceleration_m_s2: plate,
                end_stop_force_n: stop,
            },
        }
    }

    /// One Newmark step to floor acceleration `a_s`.
    fn step(&mut self, a_s: f64) {
        if self.cushion.is_none() && self.suspension.is_none() {
            return; // the rigid seat on the floor: nothing moves relative to the plate
        }
        let dt = self.dt_s;
        let (big_a, big_b) = (4.0 / (dt * dt), 2.0 / dt);
        // Predictors: a_{n+1} = A u_{n+1} + â, v_{n+1} = B u_{n+1} + v̂.
        let hat_a0 = -big_a * (self.u0 + dt * self.v0) - self.a0;
        let hat_v0 = -big_b * self.u0 - self.v0;
        // The plate: its absolute acceleration is a_s + A z + â_z; `base` is its known part.
        let (hat_az, hat_vz, base) = match &self.suspension {
            None => (0.0, 0.0, a_s),
            Some(s) => {
                let hat_az = -big_a * (s.z + dt * s.v) - s.a;
                (hat_az, -big_b * s.z - s.v, a_s + hat_az)
            }
        };
        // Condense each branch onto (u0, z): u_p = α_p u0 − γ_p z + β_p, α_p = κ_p / D_p,
        // γ_p = m_p A / D_p; its force on the frame is f_p = κ_p (u_p − u0) + c_p (v̂_p − v̂0).
        // The slope of R0 in u0 is fixed by the step: m0·A + Σ κ_p (1 − α_p).
        let lin = self.lin;
        let with_suspension = self.suspension.is_some();
        let mut constant = self.m0 * (hat_a0 + base);
        // Σ m_p (â_p + A β_p): the branches' known part of the total momentum equation R1.
        let mut momentum = 0.0;
        for b in &mut self.branches {
            b.hat_a = -big_a * (b.u + dt * b.v) - b.a;
            b.hat_v = -big_b * b.u - b.v;
            let beta = (-b.m * (b.hat_a + base) - b.c * (b.hat_v - hat_v0)) * b.inv_d;
            // R gets −f_p.
            constant -= b.kappa * beta + b.c * (b.hat_v - hat_v0);
            if with_suspension {
                momentum += b.m * (b.hat_a + big_a * beta);
            }
        }
        let (u0, z) = match self.suspension.as_mut() {
            None => {
                let cushion = self.cushion.as_mut().expect("a cushion (checked above)");
                // R(u0) = lin·u0 + constant − S (σ(ε) − σ0),  ε = −u0/h.
                let u0 = match &cushion.spec.curve {
                    None => {
                        // σ − σ0 = K_inst ε + history: linear in u0.
                        let s = cushion.spec.contact_area_m2;
                        let k_inst = cushion.stepper.instant_stiffness_pa();
                        let history = cushion.stepper.history_pa();
                        let u0 = -(constant - s * history) * cushion.inv_linear_slope;
                        cushion.in_contact = cushion.spec.seat_stress_pa - k_inst * u0 * cushion.inv_h + history >= 0.0;
                        u0
                    }
                    Some(curve) => {
                        let residual = |u: f64| cushion.nonlinear_residual(curve, lin, constant, u);
                        // Start from the Taylor extrapolation of the last step: Newton then needs a
                        // correction of the order of Δt³, usually one step.
                        let guess = self.u0 + dt * self.v0 + 0.5 * dt * dt * self.a0;
                        let h = cushion.spec.thickness_m;
                        let (u, contact, iterations) = solve_monotone(residual, guess, h, 1e-7 * h);
                        self.newton_iterations += iterations;
                        cushion.in_contact = contact;
                        u
                    }
                };
                (u0, 0.0)
            }
            Some(s) => {
                // R1(u0, z) = q u0 + p z + r1 − F(z, B z + v̂_z), the total momentum equation.
                let (q, p) = (s.q, s.p);
                let r1 = s.m_total * base + self.m0 * hat_a0 + momentum;
                let cl = s.spec.clearances;
                let off_stops = |z: f64| z <= cl.extension_m && z >= -cl.compression_m;
                let c = s.spec.suspension.damping_n_s_per_m;
                // The linear parts off the stops: solved directly, kept if off the stops.
                let direct = if s.linear_off_stops {
                    let r1 = r1 + c * hat_vz;
                    match self.cushion.as_mut() {
                        None => Some((0.0, -r1 * s.inv_big_p)),
                        Some(cushion) if cushion.spec.curve.is_none() => {
                            let history = cushion.stepper.history_pa();
                            let r0 = constant - cushion.spec.contact_area_m2 * history;
                            let l0 = lin + cushion.s_over_h * cushion.stepper.instant_stiffness_pa();
                            Some(((q * r1 - s.big_p * r0) * s.inv_det, (q * r0 - l0 * r1) * s.inv_det))
                        }
                        Some(_) => None,
                    }
                    .filter(|&(_, z)| off_stops(z))
                } else {
                    None
                };
                // The Newton gives z alone: u0 follows from R1 (affine in u0) at the force at z,
                // below. `friction_last`: the friction's (y, tanh y) at the Newton's last iterate.
                let friction_last = std::cell::Cell::new((f64::NAN, f64::NAN));
                let (newton, z) = match direct {
                    Some((_, z)) => (false, z),
                    None => {
                        // The 2×2 Newton: R1 is affine in u0 (slope q > 0), so each iterate solves
                        // it exactly, u0(z) = −(p z + r1 − F)/q, leaving the scalar Φ(z) = −R0(u0(z), z),
                        // increasing (its slope is det J / q > 0) and piecewise smooth.
                        let state = &*s;
                        let cushion = self.cushion.as_ref();
                        // The regularised friction's bend: |Φ″| ≤ (|R0′|/q)·|F″|, and |F″| at z + s
                        // is at most its value at z plus F_c (B/v_ε)³·2|s| (|tanh‴| ≤ 2).
                        let (bend_slope, inv_q) = (state.bend_slope, state.inv_q);
                        let residual = |z: f64| {
                            let f = state.force(z, big_b * z + hat_vz, big_b);
                            friction_last.set(f.friction_at);
                            let h = p * z + r1 - f.force_n;
                            let dh = p - f.slope_n_per_m;
                            match cushion {
                                None => (h, dh, true, (f.friction_curvature, bend_slope)),
                                Some(cushion) => {
                                    let (g, dg, contact) = cushion.residual(lin, constant, -h * inv_q);
                                    let share = dg.abs() * inv_q;
                                    (
                                        -(g + q * z),
                                        dg * dh * inv_q - q,
                                        contact,
                                        (share * f.friction_curvature, share * bend_slope),
                                    )
                                }
                            }
                        };
                        // The guess: Newmark's z_n+1 = z + Δt ż + Δt²/4 (z̈ + z̈_n+1) with z̈_n+1
                        // extrapolated from the last two steps (2 z̈ − z̈_n−1), an error of order
                        // Δt⁴: the first Newton step is then usually below the friction's bend.
                        let guess = s.z + dt * s.v + 0.25 * dt * dt * (4.0 * s.a - 3.0 * s.a_prev + s.a_prev2);
                        // A first Newton step below 1e-7 of the scale is taken as converged (as for
                        // the cushion alone) when the friction's bend over it leaves an error
                        // below the tolerance (quadratic convergence: |Φ″|·s²/(2|Φ′|)).
                        let (z, contact, iterations) =
                            solve_monotone_bent(residual, guess, s.scale_m, 1e-7 * s.scale_m);
                        self.newton_iterations += iterations;
                        if let Some(cushion) = self.cushion.as_mut() {
                            cushion.in_contact = contact;
                        }
                        (true, z)
                    }
                };
                if let Some((u0, _)) = direct
                    && let Some(cushion) = self.cushion.as_mut()
                {
                    cushion.in_contact = cushion.spec.seat_stress_pa
                        - cushion.stepper.instant_stiffness_pa() * u0 * cushion.inv_h
                        + cushion.stepper.history_pa()
                        >= 0.0;
                }
                // The suspension's state and the work of its resisting force over the step. The
                // friction's tanh at z from the Newton's last iterate, a step away ([`tanh_near`]).
                let v = big_b * z + hat_vz;
                let f = s.force_with_tanh(z, v, big_b, |y| tanh_near(y, friction_last.get()));
                let u0 = match direct {
                    Some((u0, _)) => u0,
                    None if newton && self.cushion.is_some() => -(p * z + r1 - f.force_n) * s.inv_q,
                    None => 0.0,
                };
                s.dissipated_j += 0.5 * dt * (s.resisting_n * s.v + f.resisting_n * v);
                (s.resisting_n, s.stop_force_n) = (f.resisting_n, f.stop_n);
                s.a_prev2 = s.a_prev;
                s.a_prev = s.a;
                s.a = big_a * z + hat_az;
                s.v = v;
                s.z = z;
                (u0, z)
            }
        };
        // Update every DOF from the condensed solution.
        for b in &mut self.branches {
            let u = (b.kappa * u0 - b.m * (b.hat_a + base) - b.c * (b.hat_v - hat_v0) - b.m * big_a * z) * b.inv_d;
            b.a = big_a * u + b.hat_a;
            b.v = big_b * u + b.hat_v;
            b.u = u;
        }
        if let Some(cushion) = self.cushion.as_mut() {
            self.a0 = big_a * u0 + hat_a0;
            self.v0 = big_b * u0 + hat_v0;
            self.u0 = u0;
            cushion.strain = -u0 * cushion.inv_h;
            cushion.stepper.commit(cushion.strain);
        }
    }
}

/// tanh y from one `exp`: tanh |y| = (1 − e)/(1 + e), e = exp(−2|y|), with y's sign. The
/// rounding of e leaves it within 3e-16 of tanh y (absolute; the friction force within
/// 3e-16·F_c), cheaper than libm's tanh (which goes through expm1). From |y| = 19 on, e < 2⁻⁵⁴
/// and the quotient rounds to 1, so the exp is skipped there (sliding faster than 19 v_ε). The
/// regularisation (module docs) is the same function.
#[inline]
fn tanh_by_exp(y: f64) -> f64 {
    if y.abs() >= 19.0 {
        return 1.0f64.copysign(y);
    }
    let e = (-2.0 * y.abs()).exp();
    ((1.0 - e) / (1.0 + e)).copysign(y)
}

/// The largest |y − y_last| for which [`tanh_near`] continues tanh from y_last by its Taylor
/// polynomial: the remainder is then at most max|tanh⁽⁵⁾|·|d|⁵/5! = 16·10⁻¹⁵/120 < 1.4e-16.
const TANH_TAYLOR_REACH: f64 = 1e-3;

/// tanh y from (y_last, t = tanh y_last) nearby, d = y − y_last: when |d| ≤ [`TANH_TAYLOR_REACH`],
/// the fourth-order Taylor polynomial, with the derivatives of tanh written in t,
///
/// ```text
///     tanh y ≈ t + s d − t s d² − s (1 − 3t²) d³/3 + t s (2 − 3t²) d⁴/3,    s = 1 − t²
/// ```
///
/// (tanh′ = s, tanh″ = −2ts, tanh‴ = −2s(1 − 3t²), tanh⁗ = 8ts(2 − 3t²)), whose remainder is
/// below 1.4e-16 (so within about 5e-16 of libm's tanh with [`tanh_by_exp`]'s own 3e-16 in t),
/// without an exp or a division; [`tanh_by_exp`] otherwise (or when y_last is NaN: no iterate).
/// Like tanh it stays in [−1, 1] and has y's sign (0 where rounding would flip it, within 1e-16
/// of 0), so the friction F_c tanh(y) never exceeds F_c and never pushes with the motion.
#[inline]
fn tanh_near(y: f64, (y_last, t): (f64, f64)) -> f64 {
    let d = y - y_last;
    if d.abs() > TANH_TAYLOR_REACH || d.is_nan() {
        return tanh_by_exp(y);
    }
    let t2 = t * t;
    let s = 1.0 - t2;
    let third = 1.0 / 3.0;
    let (c1, c2) = (s, -t * s);
    let (c3, c4) = (-s * (1.0 - 3.0 * t2) * third, t * s * (2.0 - 3.0 * t2) * third);
    // Estrin's scheme: the two halves and d² in parallel (a shorter chain on the step).
    let d2 = d * d;
    let near = (t + c1 * d) + d2 * ((c2 + c3 * d) + d2 * c4);
    let near = near.clamp(-1.0, 1.0);
    if near * y < 0.0 { 0.0 } else { near }
}

/// Root of an increasing, piecewise smooth R (value, derivative, contact) near `guess`: Newton,
/// kept inside a bracket that is widened until it holds the root and shrunk by each iterate;
/// bisection when Newton would leave it. `scale_m` sets the tolerance (a step below 1e-12 of it);
/// a first Newton step below `first_step_m` is taken as converged (0: never).
#[inline]
fn solve_monotone(
    residual: impl Fn(f64) -> (f64, f64, bool),
    guess: f64,
    scale_m: f64,
    first_step_m: f64,
) -> (f64, bool, u64) {
    solve_monotone_bent(
        |x| {
            let (r, dr, contact) = residual(x);
            (r, dr, contact, (0.0, 0.0))
        },
        guess,
        scale_m,
        first_step_m,
    )
}

/// [`solve_monotone`] for an R whose curvature is not small everywhere (the regularised
/// friction): `residual` also gives (c0, c1) with |R″| ≤ c0 + c1·|s| between x and x − s, and the
/// first Newton step s is taken as converged only when, besides |s| ≤ `first_step_m`, the error it
/// leaves, (c0 + c1|s|)·s²/(2|R′|) (quadratic convergence), is below the tolerance.
#[inline]
fn solve_monotone_bent(
    residual: impl Fn(f64) -> (f64, f64, bool, (f64, f64)),
    guess: f64,
    scale_m: f64,
    first_step_m: f64,
) -> (f64, bool, u64) {
    let tolerance = 1e-12 * scale_m;
    let (mut x, mut iterations) = (guess, 0u64);
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    loop {
        let (r, dr, contact, (c0, c1)) = residual(x);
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
        // For the cushion alone, one Newton correction below 1e-7 of the scale leaves an error of
        // about (R''/2R')·step², far below the tolerance here: R' holds m0·4/Δt², orders of
        // magnitude above the cushion's curvature term (and a contact kink crossed by such a step
        // moves the root by less than the step times the cushion's share of R', ~1e-3). So it is
        // taken as is. (The regularised friction's curvature is not small: no such shortcut.)
        if step.abs() <= tolerance
            || (iterations == 1
                && step.abs() <= first_step_m
                && (c0 + c1 * step.abs()) * (step * step) <= 2.0 * dr.abs() * tolerance)
        {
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
        let mut fold = ContactFold::new(dt_s, end_strain);
        states.into_iter().for_each(|s| fold.push(&s));
        fold.finish()
    }
}

/// [`ContactSummary::of`] one sample at a time, as a simulation produces them (a population
/// sample keeps no record of its states): the same additions in the same order, so the same bits.
#[derive(Debug, Clone, Copy)]
pub struct ContactFold {
    out: ContactSummary,
    dt_s: f64,
    end_strain: f64,
    was_off: bool,
    was_bottomed: bool,
}

impl ContactFold {
    /// An empty fold over samples `dt_s` apart, bottoming at or beyond `end_strain`.
    pub fn new(dt_s: f64, end_strain: f64) -> Self {
        ContactFold {
            out: ContactSummary {
                max_cushion_strain: f64::NEG_INFINITY,
                ..ContactSummary::default()
            },
            dt_s,
            end_strain,
            was_off: false,
            was_bottomed: false,
        }
    }

    /// Fold the next sample.
    #[inline]
    pub fn push(&mut self, s: &SampleState) {
        let out = &mut self.out;
        let off = !s.in_contact;
        let bottomed = s.cushion_strain >= self.end_strain;
        if off {
            out.lift_off_s += self.dt_s;
            out.lift_off_events += u64::from(!self.was_off);
        }
        if bottomed {
            out.bottoming_s += self.dt_s;
            out.bottoming_events += u64::from(!self.was_bottomed);
        }
        out.max_cushion_strain = out.max_cushion_strain.max(s.cushion_strain);
        (self.was_off, self.was_bottomed) = (off, bottomed);
    }

    /// The summary of the samples folded so far.
    pub fn finish(&self) -> ContactSummary {
        self.out
    }
}

/// Suspension travel and end-stop events over a simulated record.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SuspensionSummary {
    /// Largest |z| about the ride position, m (0 without a suspension).
    pub max_suspension_travel_m: f64,
    /// Number of entries onto either stop (a sample on a stop after one off it).
    pub end_stop_impacts: u64,
    /// Largest |end-stop force|, N.
    pub max_end_stop_force_n: f64,
    /// Time on a stop, s.
    pub end_stop_s: f64,
}

impl SuspensionSummary {
    /// Fold the samples of one record (`dt_s` apart). A sample is on a stop when its end-stop
    /// force is not zero (it is exactly 0 off the stops).
    pub fn of(states: impl IntoIterator<Item = SampleState>, dt_s: f64) -> Self {
        let mut fold = SuspensionFold::new(dt_s);
        states.into_iter().for_each(|s| fold.push(&s));
        fold.finish()
    }
}

/// [`SuspensionSummary::of`] one sample at a time (as [`ContactFold`]; the same bits).
#[derive(Debug, Clone, Copy)]
pub struct SuspensionFold {
    out: SuspensionSummary,
    dt_s: f64,
    was_on: bool,
}

impl SuspensionFold {
    /// An empty fold over samples `dt_s` apart.
    pub fn new(dt_s: f64) -> Self {
        SuspensionFold {
            out: SuspensionSummary::default(),
            dt_s,
            was_on: false,
        }
    }

    /// Fold the next sample.
    #[inline]
    pub fn push(&mut self, s: &SampleState) {
        let out = &mut self.out;
        let on = s.end_stop_force_n != 0.0;
        if on {
            out.end_stop_s += self.dt_s;
            out.end_stop_impacts += u64::from(!self.was_on);
            out.max_end_stop_force_n = out.max_end_stop_force_n.max(s.end_stop_force_n.abs());
        }
        if s.suspension_travel_m.is_finite() {
            out.max_suspension_travel_m = out.max_suspension_travel_m.max(s.suspension_travel_m.abs());
        }
        self.was_on = on;
    }

    /// The summary of the samples folded so far.
    pub fn finish(&self) -> SuspensionSummary {
        self.out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::{Branch, ParallelBody};
    use crate::foam::{FractionalZener, StaticCurve};
    use crate::seat::{CushionOperatingPoint, DamperCurve, RidePosition, SeatSystem};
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
        periodic_response(floor, rate_hz, |w| system.transmissibility(w))
    }

    /// The exact periodic steady state IFFT(T(f_k) X_k) of the periodic `floor` through the
    /// frequency response `t(ω)` (T(0) taken as 1: the static limit of every T here).
    fn periodic_response(floor: &[f64], rate_hz: f64, t: impl Fn(f64) -> Complex64) -> Vec<f64> {
        let n = floor.len();
        let mut x: Vec<Complex64> = floor.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        let mut planner = FftPlanner::<f64>::new();
        planner.plan_fft_forward(n).process(&mut x);
        for (k, v) in x.iter_mut().enumerate() {
            let f = if k <= n / 2 { k as f64 } else { k as f64 - n as f64 } * rate_hz / n as f64;
            let t = if f == 0.0 {
                Complex64::new(1.0, 0.0)
            } else if f > 0.0 {
                t(std::f64::consts::TAU * f)
            } else {
                t(std::f64::consts::TAU * -f).conj()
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
        simulate_suspended(model, None, floor, rate, substeps, preroll)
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
            suspension_travel_m: f64::NAN,
            plate_acceleration_m_s2: 0.0,
            end_stop_force_n: 0.0,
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

    // ---- The suspension ----

    /// The plate of the frequency-domain tests, kg.
    const PLATE_KG: f64 = 8.1;

    /// A spring and damper of about 1.7 Hz and ζ ≈ 0.4 under the paper's occupant and plate
    /// (70 kg), 0.3 m travel mid-stroke (never reached by the small inputs here), stops 200 kN/m.
    fn soft_suspension(damping_n_s_per_m: f64, friction_n: f64, damper: Option<DamperCurve>) -> Suspension {
        Suspension::new(
            9000.0,
            damping_n_s_per_m,
            0.3,
            RidePosition::MidTravel,
            2e5,
            0.0,
            friction_n,
            damper,
        )
        .unwrap()
    }

    fn transient_suspension(s: Suspension, plate_kg: f64) -> TransientSuspension {
        let clearances = s.clearances(0.0).unwrap();
        TransientSuspension::new(s, plate_kg, clearances).unwrap()
    }

    /// The paper's occupant and cushion (`model`) on `suspension` (or on the floor: `None`),
    /// through `floor`.
    fn simulate_suspended(
        model: FoamModel,
        suspension: impl Into<Option<TransientSuspension>>,
        floor: &[f64],
        rate: f64,
        substeps: usize,
        preroll: usize,
    ) -> (Vec<SampleState>, Simulator) {
        let (body, cushion, op, curve) = paper();
        let transient = TransientCushion::new(&cushion, &op, model, SmoothCurve::new(&curve, 1.0), ModeBand::default());
        let mut sim = Simulator::with_suspension(&body, Some(transient), suspension.into(), rate, substeps);
        let mut out = Vec::with_capacity(floor.len());
        run_signal(&mut sim, floor, preroll, |s| out.push(s));
        (out, sim)
    }

    fn relative_rms_error(a: &[f64], reference: &[f64]) -> f64 {
        let e: Vec<f64> = a.iter().zip(reference).map(|(x, y)| x - y).collect();
        rms(&e) / rms(reference)
    }

    /// (a) Linear suspension and linear cushion against the exact periodic steady state of the
    /// frequency-domain model (independent: [`SeatSystem`] for M_c and T_c, [`LinearSuspension`]
    /// for T_s, an FFT): plate acceleration IFFT(T_s X) and seat acceleration IFFT(T_s T_c X),
    /// 0.5 % r.m.s. (the cushion-only test's tolerance) after 10 s of pre-roll; 1 kHz, Δt = 0.5 ms.
    ///
    /// [`LinearSuspension`]: crate::seat::LinearSuspension
    #[test]
    fn linear_suspension_equals_the_frequency_domain_steady_state() {
        let (body, cushion, _, _) = paper();
        let system = SeatSystem::new(body, PLATE_KG, Some(cushion)).unwrap();
        let suspension = soft_suspension(600.0, 0.0, None);
        let ts = |w: f64| suspension.linear_part().transmissibility(w, system.apparent_mass_kg(w));
        let (rate, n) = (1000.0, 20_000);
        let lines: Vec<(usize, f64, f64)> = (1..=40).map(|j| (j * 10, 0.2, 0.37 * j as f64)).collect(); // 0.5–20 Hz
        let floor = multisine(n, &lines);
        let plate_exact = periodic_response(&floor, rate, ts);
        let seat_exact = periodic_response(&floor, rate, |w| ts(w) * system.transmissibility(w));
        let (states, _) = simulate_suspended(
            FoamModel::Linear,
            transient_suspension(suspension.clone(), PLATE_KG),
            &floor,
            rate,
            2,
            10_000,
        );
        let plate: Vec<f64> = states.iter().map(|s| s.plate_acceleration_m_s2).collect();
        let seat: Vec<f64> = states.iter().map(|s| s.seat_acceleration_m_s2).collect();
        let (e_plate, e_seat) = (
            relative_rms_error(&plate, &plate_exact),
            relative_rms_error(&seat, &seat_exact),
        );
        assert!(e_plate < 5e-3, "plate vs T_s·X: {e_plate:.2e} r.m.s.");
        assert!(e_seat < 5e-3, "seat vs T_s·T_c·X: {e_seat:.2e} r.m.s.");
        // The suspension moved (T_s is not 1 here) and never reached a stop.
        assert!(relative_rms_error(&plate, &floor) > 0.1);
        let summary = SuspensionSummary::of(states.iter().copied(), 1.0 / rate);
        assert_eq!(summary.end_stop_impacts, 0, "{summary:?}");
        assert!(summary.max_suspension_travel_m > 1e-3, "{summary:?}");
    }

    /// (b) The nonlinear suspension at a small input tends to the linear one: the damper as a
    /// curve equal to the linear damper (the Newton path on the same equations: 1e-9), and with
    /// tiny friction (0.002 N, whose viscous slope near rest F_c/v_ε = 2 N·s/m is 0.3 % of c)
    /// under the nonlinear cushion at the cushion-only test's small input (0.5 % r.m.s.).
    #[test]
    fn nonlinear_suspension_tends_to_the_linear_one_for_small_inputs() {
        let (rate, n) = (1000.0, 10_000);
        let lines: Vec<(usize, f64, f64)> = (1..=20).map(|j| (j * 20, 0.05, 1.1 * j as f64)).collect();
        let floor = multisine(n, &lines);
        let curve = || DamperCurve::new(vec![-1.0, 0.0, 1.0], vec![-600.0, 0.0, 600.0]).unwrap();
        let run = |model, s| simulate_suspended(model, transient_suspension(s, PLATE_KG), &floor, rate, 2, 5000).0;
        let linear = run(FoamModel::Linear, soft_suspension(600.0, 0.0, None));
        let same_law = run(FoamModel::Linear, soft_suspension(0.0, 0.0, Some(curve())));
        let nonlinear = run(FoamModel::Nonlinear, soft_suspension(0.0, 0.002, Some(curve())));
        let seat = |st: &[SampleState]| st.iter().map(|s| s.seat_acceleration_m_s2).collect::<Vec<_>>();
        let plate = |st: &[SampleState]| st.iter().map(|s| s.plate_acceleration_m_s2).collect::<Vec<_>>();
        let e_same = relative_rms_error(&seat(&same_law), &seat(&linear));
        assert!(e_same < 1e-9, "damper curve = linear damper: {e_same:.2e}");
        let (e_seat, e_plate) = (
            relative_rms_error(&seat(&nonlinear), &seat(&linear)),
            relative_rms_error(&plate(&nonlinear), &plate(&linear)),
        );
        assert!(e_seat < 5e-3, "nonlinear vs linear, seat: {e_seat:.2e}");
        assert!(e_plate < 5e-3, "nonlinear vs linear, plate: {e_plate:.2e}");
        assert!(nonlinear.iter().all(|s| s.in_contact && s.end_stop_force_n == 0.0));
    }

    /// (z, ż, mechanical energy + dissipated, dissipated) at one sample.
    type TracePoint = (f64, f64, f64, f64);
    type Trace = Vec<TracePoint>;

    /// A rigid mass M (frame only, no cushion, plate 8.1 kg: 70 kg) on the spring k with stops
    /// k_e at ±d: per sample at 10 kHz (Δt = 0.1 ms) from z = `z0`, ż = `v0`, (z, ż, mechanical
    /// energy + dissipated, dissipated).
    fn rigid_mass_run(
        suspension: Suspension,
        friction_velocity_m_s: f64,
        z0: f64,
        v0: f64,
        seconds: f64,
    ) -> (Vec<SampleState>, Trace, f64) {
        let rate = 10_000.0;
        let body = ParallelBody::new(70.0 - PLATE_KG, vec![]).unwrap();
        let spec = transient_suspension(suspension.clone(), PLATE_KG)
            .with_friction_velocity(friction_velocity_m_s)
            .unwrap();
        let cl = spec.clearances;
        let mut sim = Simulator::with_suspension(&body, None, Some(spec), rate, 1);
        sim.set_suspension_motion(z0, v0);
        let (k, ke) = (suspension.stiffness_n_per_m(), suspension.end_stop_stiffness_n_per_m());
        let energy = |z: f64, v: f64| {
            let pen = (z - cl.extension_m).max(0.0) + (z + cl.compression_m).min(0.0);
            0.5 * 70.0 * v * v + 0.5 * k * z * z + 0.5 * ke * pen * pen
        };
        let (mut states, mut trace) = (Vec::new(), Vec::new());
        for _ in 0..(seconds * rate) as usize {
            states.push(sim.advance(0.0));
            let s = sim.suspension.as_ref().unwrap();
            let dissipated = sim.suspension_dissipated_j();
            trace.push((s.z, s.v, energy(s.z, s.v) + dissipated, dissipated));
        }
        (states, trace, rate)
    }

    /// Where (time, velocity) the trace crosses z = `level` the `nth` time (0-based), linearly
    /// interpolated between samples.
    fn crossing(trace: &[TracePoint], rate: f64, level: f64, nth: usize) -> (f64, f64) {
        let mut count = 0;
        for (i, w) in trace.windows(2).enumerate() {
            let (a, b) = (w[0].0 - level, w[1].0 - level);
            if a != 0.0 && a * b <= 0.0 {
                if count == nth {
                    let f = a / (a - b);
                    return ((i as f64 + f) / rate, w[0].1 + f * (w[1].1 - w[0].1));
                }
                count += 1;
            }
        }
        panic!("fewer than {} crossings of {level}", nth + 1);
    }

    /// (c) A free motion onto the end stops against the closed form of a rigid mass M on the
    /// spring k, then on k + k_e past the clearance d (undamped): it reaches the stop at
    /// t1 = asin(d ω_k/|v0|)/ω_k with |v_i| = √(v0² − ω_k² d²); on the stop it swings about
    /// z* = −k_e d/(k + k_e) at ω = √((k + k_e)/M), for (π − 2 asin(|δ|/R))/ω (δ = −d − z*,
    /// R = √(δ² + (v_i/ω)²); π/ω when k = 0), reaching the force k_e (R − |δ|), and leaves it at
    /// the impact speed, which it then brings to the other stop. Tolerances 0.1 % (Newmark at
    /// ωΔt = 0.005 and the kinks inside a step), energy 1e-4 of E0.
    #[test]
    fn a_free_motion_onto_the_end_stop_follows_the_closed_form() {
        let (m, k, ke, d, v0) = (70.0, 9000.0, 2e5, 0.02, -0.5);
        let s = Suspension::new(k, 0.0, 2.0 * d, RidePosition::MidTravel, ke, 0.0, 0.0, None).unwrap();
        let (states, trace, rate) = rigid_mass_run(s, 1e-3, 0.0, v0, 0.4);
        let wk = (k / m).sqrt();
        let vi = -(v0 * v0 - wk * wk * d * d).sqrt();
        let t1 = (d * wk / -v0).asin() / wk;
        let w = ((k + ke) / m).sqrt();
        let z_star = -ke * d / (k + ke);
        let delta = -d - z_star;
        let r = (delta * delta + (vi / w).powi(2)).sqrt();
        let duration = (std::f64::consts::PI - 2.0 * (delta.abs() / r).asin()) / w;
        let (t_in, v_in) = crossing(&trace, rate, -d, 0);
        let (t_out, v_out) = crossing(&trace, rate, -d, 1);
        assert_relative_eq!(t_in, t1, max_relative = 1e-3);
        assert_relative_eq!(v_in, vi, max_relative = 1e-3);
        assert_relative_eq!(t_out - t_in, duration, max_relative = 1e-3);
        assert_relative_eq!(v_out, -vi, max_relative = 1e-3);
        let (_, v_top) = crossing(&trace, rate, d, 0);
        assert_relative_eq!(v_top, -vi, max_relative = 1e-3);
        // The first contact's peak force, the summary of the record.
        let first: Vec<SampleState> = states[..(t_out * rate) as usize + 1].to_vec();
        let summary = SuspensionSummary::of(first.iter().copied(), 1.0 / rate);
        assert_eq!(summary.end_stop_impacts, 1, "{summary:?}");
        assert_relative_eq!(
            summary.max_end_stop_force_n,
            ke * (r - delta.abs()),
            max_relative = 1e-3
        );
        assert!((summary.end_stop_s - duration).abs() <= 1.5 / rate, "{summary:?}");
        assert_relative_eq!(
            summary.max_suspension_travel_m,
            d + r - delta.abs(),
            max_relative = 1e-3
        );
        // The compression stop pushes up, the extension stop down.
        assert!(states.iter().all(|s| s.end_stop_force_n * s.suspension_travel_m <= 0.0));
        assert!(SuspensionSummary::of(states.iter().copied(), 1.0 / rate).end_stop_impacts >= 2);
        let e0 = 0.5 * m * v0 * v0;
        assert!(trace.iter().all(|t| (t.2 - e0).abs() < 1e-4 * e0));
    }

    /// A damped stop: the rebound is slower than the impact, the stop never pulls, and the energy
    /// it takes is the dissipation reported (1e-4 of E0: the trapezoidal rule's surplus).
    #[test]
    fn a_damped_stop_dissipates_what_the_motion_loses() {
        let (m, k, ke, ce, d, v0) = (70.0, 9000.0, 2e5, 3000.0, 0.02, -0.5);
        let s = Suspension::new(k, 0.0, 2.0 * d, RidePosition::MidTravel, ke, ce, 0.0, None).unwrap();
        let (states, trace, rate) = rigid_mass_run(s, 1e-3, 0.0, v0, 0.4);
        let (_, v_in) = crossing(&trace, rate, -d, 0);
        let (_, v_out) = crossing(&trace, rate, -d, 1);
        assert!(v_out > 0.0 && v_out < 0.9 * -v_in, "impact {v_in}, rebound {v_out}");
        assert!(states.iter().all(|s| s.end_stop_force_n * s.suspension_travel_m <= 0.0));
        let e0 = 0.5 * m * v0 * v0;
        assert!(trace.iter().all(|t| (t.2 - e0).abs() < 1e-4 * e0));
        let dissipated = trace.last().unwrap().3;
        assert!(dissipated > 0.1 * e0, "dissipated {dissipated} J of {e0} J");
    }

    /// (d) A friction-only decay (rigid mass 70 kg, k = 9 kN/m, F_c = 30 N, v_ε = 0.1 mm/s) against
    /// Coulomb's closed form: turning points z_n = (−1)^n (z0 − 2n F_c/k) every π/ω_k until
    /// |z| < F_c/k, where it sticks (here z_5 = +2.33 mm). The friction work is F_c × the
    /// path length (measured Σ|Δz|, and the closed form's Σ|z_n − z_n+1|) to 1e-3, the turning
    /// points to 20 µm and 1e-3 of π/ω_k (the regularisation's creep and reversal deficit, module
    /// docs); mechanical energy + dissipated stays E0 to 1e-4 at every sample, and the dissipation
    /// never decreases.
    #[test]
    fn friction_decay_dissipates_friction_times_path_and_conserves_energy() {
        let (m, k, f, z0) = (70.0, 9000.0, 30.0, 0.031);
        let s = Suspension::new(k, 0.0, 0.2, RidePosition::MidTravel, 2e5, 0.0, f, None).unwrap();
        let (_, trace, rate) = rigid_mass_run(s, 1e-4, z0, 0.0, 1.5);
        let wk = (k / m).sqrt();
        let closed: Vec<f64> = (0..=5)
            .map(|n| {
                let a = z0 - 2.0 * n as f64 * f / k;
                if n % 2 == 0 { a } else { -a }
            })
            .collect();
        // Turning points: the extreme z between velocity sign changes.
        let mut turning = vec![(0usize, z0)];
        let mut i = 1;
        while i + 1 < trace.len() && turning.len() < 5 {
            if trace[i].1 * trace[i + 1].1 <= 0.0 && trace[i].1 != 0.0 {
                let j = if trace[i].0.abs() > trace[i + 1].0.abs() {
                    i
                } else {
                    i + 1
                };
                turning.push((j, trace[j].0));
            }
            i += 1;
        }
        assert_eq!(turning.len(), 5);
        for (n, &(sample, z)) in turning.iter().enumerate() {
            assert!((z - closed[n]).abs() < 2e-5, "turning point {n}: {z} vs {}", closed[n]);
            let t = sample as f64 / rate;
            let expected = n as f64 * std::f64::consts::PI / wk;
            assert!(
                (t - expected).abs() < 1e-3 * std::f64::consts::PI / wk + 1.0 / rate,
                "{n}: {t} vs {expected}"
            );
        }
        let (z_end, v_end, ..) = *trace.last().unwrap();
        assert!(
            (z_end - closed[5]).abs() < 2e-5 && v_end.abs() < 1e-3,
            "stuck at {z_end} ({v_end} m/s)"
        );
        let dissipated: Vec<f64> = trace.iter().map(|t| t.3).collect();
        let path: f64 = std::iter::once(z0)
            .chain(trace.iter().map(|t| t.0))
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .sum();
        let closed_path: f64 = closed.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
        let total = *dissipated.last().unwrap();
        assert_relative_eq!(total, f * path, max_relative = 1e-3);
        assert_relative_eq!(total, f * closed_path, max_relative = 1e-3);
        let e0 = 0.5 * k * z0 * z0;
        assert!(trace.iter().all(|t| (t.2 - e0).abs() < 1e-4 * e0));
        assert!(dissipated[0] >= 0.0 && dissipated.windows(2).all(|w| w[1] >= w[0]));
    }

    /// A hard shock through the nonlinear cushion on a suspension with every nonlinear part (a
    /// damper curve, friction, damped stops): it reaches a stop, every value is finite, the
    /// stops only push, and the dissipation is ≥ 0 and never decreases.
    #[test]
    fn a_big_shock_through_the_full_suspension_stays_physical() {
        let rate = 1000.0;
        let mut floor = vec![0.0; 4000];
        for (i, a) in floor.iter_mut().enumerate().skip(1000).take(100) {
            *a = 60.0 * (std::f64::consts::TAU * (i - 1000) as f64 / 100.0).sin();
        }
        let curve = DamperCurve::new(vec![-1.0, 0.0, 0.5, 1.0], vec![-300.0, 0.0, 500.0, 700.0]).unwrap();
        let s = Suspension::new(
            9000.0,
            100.0,
            0.08,
            RidePosition::MidTravel,
            2e5,
            2000.0,
            40.0,
            Some(curve),
        )
        .unwrap();
        let (body, cushion, op, static_curve) = paper();
        let transient = TransientCushion::new(
            &cushion,
            &op,
            FoamModel::Nonlinear,
            SmoothCurve::new(&static_curve, 1.0),
            ModeBand::default(),
        );
        let mut sim =
            Simulator::with_suspension(&body, Some(transient), Some(transient_suspension(s, PLATE_KG)), rate, 2);
        let (mut states, mut dissipated) = (Vec::new(), Vec::new());
        for &a in &floor {
            states.push(sim.advance(a));
            dissipated.push(sim.suspension_dissipated_j());
        }
        assert!(states.iter().all(|s| {
            s.seat_acceleration_m_s2.is_finite()
                && s.plate_acceleration_m_s2.is_finite()
                && s.suspension_travel_m.is_finite()
                && s.end_stop_force_n.is_finite()
        }));
        assert!(states.iter().all(|s| s.end_stop_force_n * s.suspension_travel_m <= 0.0));
        assert!(states.iter().any(|s| s.end_stop_force_n != 0.0));
        assert!(dissipated[0] >= 0.0 && dissipated.windows(2).all(|w| w[1] >= w[0]));
        assert!(*dissipated.last().unwrap() > 1.0);
        let summary = SuspensionSummary::of(states.iter().copied(), 1.0 / rate);
        assert!(
            summary.end_stop_impacts >= 1 && summary.max_suspension_travel_m > 0.04,
            "{summary:?}"
        );
    }

    /// Without a suspension the new fields say so, and `with_suspension(.., None, ..)` is `new`.
    #[test]
    fn without_a_suspension_the_plate_is_the_floor() {
        let floor: Vec<f64> = (0..500).map(|i| (i as f64 * 0.05).sin()).collect();
        let (states, _) = simulate(FoamModel::Nonlinear, &floor, 1000.0, 2, 0);
        for (s, &a) in states.iter().zip(&floor) {
            assert!(s.suspension_travel_m.is_nan());
            assert_eq!(s.plate_acceleration_m_s2, a);
            assert_eq!(s.end_stop_force_n, 0.0);
        }
    }

    #[test]
    fn suspension_summary_counts_impacts_and_durations() {
        let s = |z: f64, stop: f64| SampleState {
            seat_acceleration_m_s2: 0.0,
            cushion_strain: 0.5,
            in_contact: true,
            suspension_travel_m: z,
            plate_acceleration_m_s2: 0.0,
            end_stop_force_n: stop,
        };
        let states = [
            s(0.01, 0.0),
            s(-0.05, 300.0),
            s(-0.06, 900.0),
            s(0.0, 0.0),
            s(0.052, -50.0),
            s(0.03, 0.0),
        ];
        let c = SuspensionSummary::of(states, 0.01);
        assert_eq!(c.end_stop_impacts, 2);
        assert_relative_eq!(c.end_stop_s, 0.03, max_relative = 1e-12);
        assert_eq!(c.max_end_stop_force_n, 900.0);
        assert_eq!(c.max_suspension_travel_m, 0.06);
    }

    /// The friction's tanh by one exp ([`tanh_by_exp`]) against libm's tanh: within 3e-16
    /// absolute over the friction's range and beyond, odd, and exactly ±1 far out.
    #[test]
    fn tanh_by_exp_is_tanh_to_rounding() {
        let mut worst: f64 = 0.0;
        for i in -40_000..=40_000 {
            let y = i as f64 * 1e-3 + 1e-7;
            worst = worst.max((tanh_by_exp(y) - y.tanh()).abs());
            assert_eq!(tanh_by_exp(-y), -tanh_by_exp(y));
        }
        for y in [1e-300, 1e-12, 1e-6] {
            assert!((tanh_by_exp(y) - y.tanh()).abs() <= 3e-16, "{y}");
        }
        assert!(worst <= 3e-16, "{worst:e}");
        assert_eq!(tanh_by_exp(25.0), 1.0);
        // The shortcut from 19 on gives what the quotient gives there.
        for y in [19.0, 19.5, 30.0] {
            let e = (-2.0f64 * y).exp();
            assert_eq!((1.0 - e) / (1.0 + e), 1.0, "{y}");
            assert_eq!(tanh_by_exp(y), 1.0, "{y}");
            assert!((1.0 - y.tanh()).abs() <= 1.2e-16, "{y}");
        }
        assert_eq!(tanh_by_exp(-1e300), -1.0);
        assert_eq!(tanh_by_exp(0.0), 0.0);
    }

    /// The converged point's tanh from the Newton's last iterate ([`tanh_near`]): within 5e-16 of
    /// libm's tanh for steps up to its reach (the Taylor remainder below 1.4e-16 on top of
    /// [`tanh_by_exp`]'s 3e-16 at the iterate), [`tanh_by_exp`] itself beyond it, in [−1, 1] and
    /// of y's sign everywhere (the friction only dissipates).
    #[test]
    fn tanh_near_an_iterate_is_tanh_to_rounding() {
        let mut worst: f64 = 0.0;
        for i in -4_000..=4_000 {
            let y_last = i as f64 * 5e-3 + 3e-8;
            let at = (y_last, tanh_by_exp(y_last));
            for d in [0.0, 1e-12, -3e-9, 1e-6, -2e-5, 1e-4, -3e-4, 7e-4, -1e-3, 1e-3] {
                let y = y_last + d;
                let t = tanh_near(y, at);
                worst = worst.max((t - y.tanh()).abs());
                assert!(t.abs() <= 1.0 && t * y >= 0.0, "{y_last} {d}");
            }
            // Beyond the reach, and without an iterate: the exp.
            assert_eq!(tanh_near(y_last + 2e-3, at), tanh_by_exp(y_last + 2e-3));
            assert_eq!(tanh_near(y_last, (f64::NAN, f64::NAN)), tanh_by_exp(y_last));
        }
        assert!(worst <= 5e-16, "{worst:e}");
        // Crossing zero within rounding: never against y's sign; far out: ±1.
        for (y, y_last) in [
            (1e-300, -1e-4),
            (-1e-300, 1e-4),
            (0.0, 5e-4),
            (25.0, 25.0005),
            (-19.0, -19.0008),
        ] {
            let t = tanh_near(y, (y_last, tanh_by_exp(y_last)));
            assert!(t.abs() <= 1.0 && t * y >= 0.0, "{y} from {y_last}: {t}");
            assert!((t - y.tanh()).abs() <= 5e-16, "{y} from {y_last}: {t}");
        }
    }

    #[test]
    fn bad_transient_suspension_values_are_refused() {
        let s = soft_suspension(600.0, 0.0, None);
        let cl = s.clearances(0.0).unwrap();
        assert!(TransientSuspension::new(s.clone(), -1.0, cl).is_err());
        let t = TransientSuspension::new(s, PLATE_KG, cl).unwrap();
        let e = t.with_friction_velocity(0.0).unwrap_err();
        assert!(e.to_string().contains("friction_velocity_m_s"), "{e}");
    }
}
