//! `strain_amplitude = "auto"`: the cushion's dynamic strain amplitude from the excitation itself.
//!
//! The foam constants depend on the amplitude εa (the table's second axis), and the amplitude
//! depends on the constants through the response. With Zs the plate and Z0 the cushion-top
//! displacement, the compression is Zs − Z0 = Zs (1 − T), and the plate displacement PSD is the
//! floor acceleration PSD over (2πf)⁴, so
//!
//! ```text
//!     εa = g(εa) = (1/h) · √( ∫ G(f) / (2πf)⁴ · |1 − T(f; εa)|² df )     (r.m.s. dynamic strain)
//! ```
//!
//! on the excitation's own integration grid. seatopt solves εa = g(εa) from the geometric middle of
//! the table's amplitudes: a plain fixed-point step first, then secant steps on h(εa) = g(εa) − εa
//! through the last two iterates (superlinear, where plain iteration only gains a constant factor
//! per step), falling back to the plain step when the secant is unusable. It stops when
//! |g(εa) − εa| ≤ [`TOLERANCE`]·εa and returns that εa. After [`RELAX_AFTER`] steps it averages
//! successive iterates (damped iteration) to settle oscillation, and gives up after
//! [`MAX_ITERATIONS`], reporting non-convergence instead of a number.
//!
//! Note that the integral runs over the excitation band only (default 0.5–80 Hz): below 0.5 Hz a
//! seat-test spectrum carries almost no displacement, but a flat acceleration PSD down to very low
//! frequencies would make the displacement (and so εa) large.
//!
//! **Under a `[signal]`** (a simulate study, or a population study simulated in time) the amplitude
//! is that of the response to the signal itself, not to a different `[excitation]`: the same
//! iteration runs on the signal's own lines ([`SignalLines`]). A signal of N samples at fs has the
//! one-sided periodogram P_k = 2|X_k|²/N² at f_k = k·fs/N (k = 1 … N/2, X the DFT; Σ P_k is the
//! signal's mean square), so
//!
//! ```text
//!     εa² = (1/h²) Σ_k P_k / (2πf_k)⁴ · |1 − T(f_k; εa)|²
//! ```
//!
//! For a synthetic (periodic) signal this is exactly the mean square of the dynamic strain of the
//! linear cushion's periodic steady state, IFFT(T·X): the r.m.s. a simulation reports after its
//! pre-roll, up to Newmark's period error and the pre-roll's leftover transient (a test compares
//! them). Every line counts, below and above the comfort band (shocks put power at the train's
//! period and its harmonics); lines carrying less than 1e-14 of the signal's power are dropped. For
//! a record, simulated from rest, it treats the record as one period: the start-up transient is not
//! in it. For the nonlinear cushion it is the linear estimate at the operating point (the
//! simulated r.m.s. strain is reported beside it).

use crate::body::ParallelBody;
use crate::foam::{Foam, FoamError, OutsideTable};
use crate::iso2631::Weighting;
use crate::seat::{CurveKernel, Cushion, CushionInputs, CushionOperatingPoint, resolve_operating_point};
use crate::signal::Signal;
use crate::study::Excitation;

/// Relative change of εa at which the iteration stops.
pub const TOLERANCE: f64 = 1e-6;
/// Plain fixed-point steps before damping starts.
pub const RELAX_AFTER: usize = 20;
/// Steps before the iteration is declared non-convergent.
pub const MAX_ITERATIONS: usize = 200;

/// The converged operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct AmplitudeSolution {
    pub operating_point: CushionOperatingPoint,
    pub iterations: usize,
    /// a_wS of the returned cushion under the excitation, m/s² (from the same node pass as its
    /// strain).
    pub seat_weighted_rms_m_per_s2: f64,
    /// The suspension linearised with the returned cushion (on a [`Mount`]).
    pub suspension: Option<super::suspension::Linearised>,
}

/// A plate on a suspension, as the amplitude iteration needs it: the compression is then
/// Zp − Z0 = T_s·(1 − T_c)·Zf and the seat T_s·T_c ([`super::suspension`]).
#[derive(Debug, Clone, Copy)]
pub struct Mount<'a> {
    pub suspension: &'a crate::seat::Suspension,
    pub clearances: crate::seat::Clearances,
    pub plate_mass_kg: f64,
}

impl<'a> Mount<'a> {
    /// The mount of `body` on a plate of `plate_mass_kg`: the clearances from the static load
    /// (plate and the body's static mass).
    pub fn new(
        suspension: &'a crate::seat::Suspension,
        plate_mass_kg: f64,
        body: &ParallelBody,
    ) -> Result<Self, crate::seat::SuspensionError> {
        use crate::body::BodyModel;
        let static_mass = plate_mass_kg + body.apparent_mass_kg(0.0).re;
        Ok(Mount {
            suspension,
            clearances: suspension.clearances(super::suspension::static_load_n(static_mass))?,
            plate_mass_kg,
        })
    }
}

/// Why no amplitude was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AmplitudeError {
    #[error(transparent)]
    Foam(#[from] FoamError),
    #[error("the cushion is not valid at strain amplitude {strain_amplitude}: {reason}")]
    Cushion { strain_amplitude: f64, reason: String },
    #[error("the amplitude iteration did not converge in {iterations} steps (last two values {previous} and {last})")]
    NotConverged {
        iterations: usize,
        previous: f64,
        last: f64,
    },
    #[error("the r.m.s. strain is not finite ({value})")]
    NotFinite { value: f64 },
    #[error("suspension: {0}")]
    Suspension(String),
}

/// What the amplitude iteration sums over: frequencies (Hz) and at each the weight of the plate
/// displacement (m², so that the r.m.s. compression is √(Σ d·|1 − T|²)) and of the weighted floor
/// acceleration ((m/s²)², so that a_wS = √(Σ q·|T|²)). An [`Excitation`]'s quadrature nodes, or a
/// signal's periodogram lines ([`SignalLines`]).
pub trait StrainInput {
    fn nodes_hz(&self) -> &[f64];
    fn displacement_weights(&self) -> &[f64];
    fn seat_weights(&self) -> &[f64];
}

impl StrainInput for Excitation {
    fn nodes_hz(&self) -> &[f64] {
        Excitation::nodes_hz(self)
    }
    fn displacement_weights(&self) -> &[f64] {
        Excitation::displacement_weights(self)
    }
    fn seat_weights(&self) -> &[f64] {
        Excitation::seat_weights(self)
    }
}

/// Lines carrying less than this share of a signal's power are left out of [`SignalLines`].
pub const LINE_POWER_FLOOR: f64 = 1e-14;

/// A signal's one-sided periodogram as a [`StrainInput`] (module docs): the amplitude iteration
/// on it gives the r.m.s. dynamic strain of the linear cushion's response to that very signal.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalLines {
    nodes_hz: Vec<f64>,
    displacement_weights: Vec<f64>,
    seat_weights: Vec<f64>,
    /// Mean square of the lines kept, (m/s²)².
    pub mean_square_m2_s4: f64,
}

impl SignalLines {
    /// The lines of `signal`, the seat weights under `weighting`.
    pub fn new(signal: &Signal, weighting: Weighting) -> Self {
        use num_complex::Complex64;
        use rustfft::FftPlanner;
        let x = &signal.acceleration_m_s2;
        let n = x.len();
        let mut bins: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        if n > 0 {
            FftPlanner::<f64>::new().plan_fft_forward(n).process(&mut bins);
        }
        let scale = 1.0 / (n as f64 * n as f64);
        let power: Vec<(f64, f64)> = (1..=n / 2)
            .map(|k| {
                // The Nyquist line of an even N has no mirror image.
                let both = if 2 * k == n { 1.0 } else { 2.0 };
                (
                    k as f64 * signal.sample_rate_hz / n as f64,
                    both * bins[k].norm_sqr() * scale,
                )
            })
            .collect();
        let total: f64 = power.iter().map(|(_, p)| p).sum();
        let mut lines = Self {
            nodes_hz: Vec::new(),
            displacement_weights: Vec::new(),
            seat_weights: Vec::new(),
            mean_square_m2_s4: 0.0,
        };
        for (f, p) in power {
            if p <= LINE_POWER_FLOOR * total {
                continue;
            }
            lines.nodes_hz.push(f);
            lines
                .displacement_weights
                .push(p / (2.0 * std::f64::consts::PI * f).powi(4));
            lines.seat_weights.push(p * weighting.factor_sq(f));
            lines.mean_square_m2_s4 += p;
        }
        lines
    }

    /// The same lines for the signal scaled by `factor` (every weight by factor²).
    pub fn scaled(&self, factor: f64) -> Self {
        let f2 = factor * factor;
        Self {
            nodes_hz: self.nodes_hz.clone(),
            displacement_weights: self.displacement_weights.iter().map(|w| w * f2).collect(),
            seat_weights: self.seat_weights.iter().map(|w| w * f2).collect(),
            mean_square_m2_s4: self.mean_square_m2_s4 * f2,
        }
    }
}

impl StrainInput for SignalLines {
    fn nodes_hz(&self) -> &[f64] {
        &self.nodes_hz
    }
    fn displacement_weights(&self) -> &[f64] {
        &self.displacement_weights
    }
    fn seat_weights(&self) -> &[f64] {
        &self.seat_weights
    }
}

/// Buffers reused across calls (one per worker thread).
#[derive(Debug, Clone)]
pub struct AmplitudeScratch {
    pub kernel: CurveKernel,
}

impl AmplitudeScratch {
    /// Scratch for an excitation's integration grid (or a signal's lines).
    pub fn new<I: StrainInput + ?Sized>(input: &I) -> Self {
        Self {
            kernel: CurveKernel::new(crate::seat::FrequencyGrid::from_frequencies(input.nodes_hz().to_vec())),
        }
    }
}

/// The r.m.s. dynamic strain of a cushion under `excitation` ([`strain_and_seat`]).
pub fn rms_strain<I: StrainInput + ?Sized>(
    body: &ParallelBody,
    cushion: &Cushion,
    excitation: &I,
    scratch: &mut AmplitudeScratch,
) -> f64 {
    strain_and_seat(body, cushion, excitation, scratch).0
}

/// The r.m.s. dynamic strain of a cushion under `excitation` and the seat weighted r.m.s. a_wS
/// (m/s²), from one pass over the excitation's nodes: εa = √(Σ d·|1 − T|²) / h and
/// a_wS = √(Σ q·|T|²) ([`CurveKernel::strain_and_seat_sums`]). T, and so both, do not depend on
/// the plate mass.
pub fn strain_and_seat<I: StrainInput + ?Sized>(
    body: &ParallelBody,
    cushion: &Cushion,
    excitation: &I,
    scratch: &mut AmplitudeScratch,
) -> (f64, f64) {
    let (strain_sum, seat_sum) = scratch.kernel.strain_and_seat_sums(
        body,
        cushion,
        excitation.displacement_weights(),
        excitation.seat_weights(),
    );
    (strain_sum.sqrt() / cushion.thickness_m(), seat_sum.sqrt())
}

/// [`strain_and_seat`] on a suspension: the plate's terms on the nodes by the kernel
/// ([`CurveKernel::mount`]), the suspension linearised under the input for that M_c
/// ([`super::suspension::linearise_with`]), then εa = √(Σ d·|T_s|²·|1 − T_c|²) / h and
/// a_wS = √(Σ q·|T_s·T_c|²), from the same kernel pass as the linearisation's last step
/// ([`CurveKernel::mounted_sums`]: one real division per node; a linear suspension takes one
/// fused pass, [`CurveKernel::mount_and_sum`]). `cushion = None`: the rigid seat (T_c = 1, no strain).
pub fn mounted_strain_and_seat<I: StrainInput + ?Sized>(
    body: &ParallelBody,
    cushion: Option<&Cushion>,
    mount: &Mount,
    input: &I,
    scratch: &mut AmplitudeScratch,
) -> Result<(f64, f64, super::suspension::Linearised), AmplitudeError> {
    let kernel = &mut scratch.kernel;
    let (d, q) = (input.displacement_weights(), input.seat_weights());
    let mut last = None;
    let lin = if mount.suspension.is_linear() {
        // Nothing to linearise: one fused pass under the given spring and damper.
        super::suspension::linearise_with(mount.suspension, &mount.clearances, |s| {
            let sums = kernel.mount_and_sum(body, mount.plate_mass_kg, cushion, s, (d, q));
            last = Some(sums);
            (sums.travel_sq.sqrt(), sums.velocity_sq.sqrt())
        })
    } else {
        kernel.mount(body, mount.plate_mass_kg, cushion);
        super::suspension::linearise_with(mount.suspension, &mount.clearances, |s| {
            let sums = kernel.mounted_sums(s, d, q);
            last = Some(sums);
            (sums.travel_sq.sqrt(), sums.velocity_sq.sqrt())
        })
    }
    .map_err(AmplitudeError::Suspension)?;
    let sums = last.expect("the linearisation takes at least one step");
    let h = cushion.map_or(f64::NAN, |c| c.thickness_m());
    Ok((sums.strain_sq.sqrt() / h, sums.seat_sq.sqrt(), lin))
}

/// Solve εa = g(εa) (module docs), starting from `inputs.strain_amplitude` when it is a positive
/// number (a guess, e.g. the solution for a similar occupant), else from the table's geometric
/// middle amplitude.
///
/// The pre-strain does not depend on the amplitude: it is resolved once, before the iteration.
/// The returned operating point is the last iterate εa, the one whose response passed the
/// convergence test, so its constants, its amplitude and
/// its a_wS all belong to the same cushion (|g(εa) − εa| ≤ [`TOLERANCE`]·εa).
#[allow(clippy::too_many_arguments)]
pub fn solve<I: StrainInput + ?Sized>(
    foam: &Foam,
    seat_load_n: f64,
    inputs: &CushionInputs,
    policy: OutsideTable,
    body: &ParallelBody,
    excitation: &I,
    scratch: &mut AmplitudeScratch,
    mount: Option<&Mount>,
) -> Result<AmplitudeSolution, AmplitudeError> {
    let amps = foam.table().amplitudes();
    let mut amp = if inputs.strain_amplitude.is_finite() && inputs.strain_amplitude > 0.0 {
        inputs.strain_amplitude
    } else {
        (amps[0] * amps[amps.len() - 1]).sqrt()
    };
    let pre_strain_auto = inputs.pre_strain.is_none();
    let mut inputs = *inputs;
    if pre_strain_auto {
        let seat_stress_pa = seat_load_n / inputs.contact_area_m2;
        inputs.pre_strain = Some(foam.pre_strain(seat_stress_pa, inputs.density_kg_per_m3)?);
    }
    // The last two iterates and their g, for the secant step.
    let mut last: Option<(f64, f64)> = None;
    let mut previous = amp;
    for iteration in 1..=MAX_ITERATIONS {
        inputs.strain_amplitude = amp;
        let mut op = resolve_operating_point(foam, seat_load_n, &inputs, policy)?;
        let cushion = Cushion::new(inputs.thickness_m, inputs.contact_area_m2, op.constants).map_err(|e| {
            AmplitudeError::Cushion {
                strain_amplitude: amp,
                reason: e.to_string(),
            }
        })?;
        let (g, seat, suspension) = match mount {
            None => {
                let (g, seat) = strain_and_seat(body, &cushion, excitation, scratch);
                (g, seat, None)
            }
            Some(m) => {
                let (g, seat, lin) = mounted_strain_and_seat(body, Some(&cushion), m, excitation, scratch)?;
                (g, seat, Some(lin))
            }
        };
        if !(g.is_finite() && g > 0.0) {
            return Err(AmplitudeError::NotFinite { value: g });
        }
        if (g - amp).abs() <= TOLERANCE * amp {
            op.pre_strain_auto = pre_strain_auto;
            return Ok(AmplitudeSolution {
                operating_point: op,
                iterations: iteration,
                seat_weighted_rms_m_per_s2: seat,
                suspension,
            });
        }
        previous = amp;
        let next = if iteration >= RELAX_AFTER {
            0.5 * (amp + g)
        } else {
            match last {
                Some((a0, g0)) => secant(a0, g0 - a0, amp, g - amp).unwrap_or(g),
                None => g,
            }
        };
        last = Some((amp, g));
        amp = next;
    }
    Err(AmplitudeError::NotConverged {
        iterations: MAX_ITERATIONS,
        previous,
        last: amp,
    })
}

/// The root of the line through (a0, h0) and (a1, h1), h(a) = g(a) − a, when it is a usable
/// amplitude: finite, positive, and no further from a1 than ten plain steps (a flat secant far from
/// the root would throw the iteration out of the table).
fn secant(a0: f64, h0: f64, a1: f64, h1: f64) -> Option<f64> {
    let slope = (h1 - h0) / (a1 - a0);
    let next = a1 - h1 / slope;
    (next.is_finite() && next > 0.0 && (next - a1).abs() <= 10.0 * h1.abs()).then_some(next)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::Study;
    use std::path::Path;

    /// The paper study with amplitude "auto" under EM6 at a given r.m.s.
    fn study(rms: f64) -> Study {
        let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/paper.toml")).unwrap();
        let (head, seat) = text.split_once("[seat]").unwrap();
        let text = format!(
            "{head}[seat]{}",
            seat.replacen("strain_amplitude = 0.10\n", "strain_amplitude = \"auto\"\n", 1)
        )
        .replace(
            "spectrum = \"EM6\"\n",
            &format!("spectrum = \"EM6\"\nrms_ms2 = {rms}\nrms_kind = \"unweighted\"\n"),
        );
        // Keep only the study-wide [seat] case: drop the explicit cases.
        let text = text.split("[[case]]").next().unwrap().to_owned();
        // Beside the shipped study, so that its `from` keys find the library.
        Study::from_toml(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/paper-auto.toml"),
            &text,
        )
        .unwrap()
    }

    #[test]
    fn fixed_point_is_consistent_and_grows_with_the_excitation() {
        let mut last = 0.0;
        for rms in [0.5, 1.0, 2.0] {
            let s = study(rms);
            let foam = s.foam.as_ref().unwrap();
            let crate::study::StudyKind::Evaluate(spec) = &s.kind else {
                panic!("an evaluate study")
            };
            let case = &spec.cases[0];
            let d = case.cushion.unwrap();
            let ex = case.excitation.as_ref().unwrap();
            let inputs = CushionInputs {
                thickness_m: d.thickness_m,
                contact_area_m2: d.contact_area_m2,
                density_kg_per_m3: d.density_kg_per_m3,
                pre_strain: None,
                strain_amplitude: f64::NAN,
            };
            let mut scratch = AmplitudeScratch::new(ex);
            let sol = solve(
                foam,
                s.occupant.as_ref().unwrap().seat_load_n(),
                &inputs,
                OutsideTable::Clamp,
                &s.occupant.as_ref().unwrap().body,
                ex,
                &mut scratch,
                None,
            )
            .unwrap();
            let op = &sol.operating_point;
            // The returned amplitude reproduces itself through the response.
            let cushion = Cushion::new(d.thickness_m, d.contact_area_m2, op.constants).unwrap();
            let g = rms_strain(&s.occupant.as_ref().unwrap().body, &cushion, ex, &mut scratch);
            assert!(
                (g - op.strain_amplitude).abs() <= TOLERANCE * op.strain_amplitude,
                "{g} vs {}",
                op.strain_amplitude
            );
            // The a_wS of the same pass is the returned cushion's.
            let (_, seat) = strain_and_seat(&s.occupant.as_ref().unwrap().body, &cushion, ex, &mut scratch);
            assert_eq!(seat, sol.seat_weighted_rms_m_per_s2);
            assert!(op.pre_strain_auto);
            assert!(op.strain_amplitude > last, "amplitude must grow with the excitation");
            last = op.strain_amplitude;
        }
    }

    /// The signal's lines hold its power (Parseval): their mean square is the signal's, less the
    /// lines below [`LINE_POWER_FLOOR`].
    #[test]
    fn signal_lines_hold_the_signal_power() {
        let signal = crate::signal::shock::HalfSineTrain {
            peak_ms2: 30.0,
            pulse_s: 0.05,
            period_s: 2.0,
            duration_s: 8.0,
            sample_rate_hz: 400.0,
        }
        .signal("shocks")
        .unwrap();
        let lines = SignalLines::new(&signal, Weighting::Wk);
        let ms = signal.rms_m_s2().powi(2);
        assert!(
            (lines.mean_square_m2_s4 / ms - 1.0).abs() < 1e-10,
            "{} vs {ms}",
            lines.mean_square_m2_s4
        );
        let scaled = lines.scaled(3.0);
        assert!((scaled.mean_square_m2_s4 / lines.mean_square_m2_s4 - 9.0).abs() < 1e-12);
        assert!(lines.nodes_hz().iter().all(|&f| f > 0.0 && f <= 200.0));
    }

    /// The choice behind "auto" under a [signal] (module docs): the iteration on the signal's own
    /// lines. Against the r.m.s. of the dynamic strain simulated in time (the shipped simulate
    /// studies, their linear cushion, periodic steady state after the pre-roll), it agrees to
    /// 0.5 %, the error of the time stepping and of the pre-roll's leftover transient. Measured:
    /// EM6 multisine +0.05 % (0.009594 vs 0.009589), pothole shocks on the road +0.008 %
    /// (0.023378 vs 0.023377). The nonlinear cushion, which the estimate does not model, is
    /// reported and kept inside the 2× of the flag: +0.28 % under EM6, +4.4 % under the potholes
    /// (lift-off and the stiffening static curve).
    #[test]
    fn signal_lines_give_the_simulated_rms_strain_of_the_linear_cushion() {
        use crate::seat::FoamModel;
        use crate::study::simulate;
        for name in ["simulate_em6.toml", "pothole.toml"] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies").join(name);
            let s = Study::from_toml(&path, &std::fs::read_to_string(&path).unwrap()).unwrap();
            let crate::study::StudyKind::Simulate(spec) = &s.kind else {
                panic!("a simulate study")
            };
            let mut spec = spec.clone();
            spec.cases.retain(|c| c.case.cushion.is_some());
            let result = simulate::run(&s, &spec).unwrap();
            for c in &result.cases {
                let auto = c.resolved.operating_point.as_ref().unwrap().strain_amplitude;
                let error = auto / c.simulated_rms_strain - 1.0;
                eprintln!(
                    "{name} {}: auto {auto:.6}, simulated r.m.s. strain {:.6}, {:+.3} %",
                    c.resolved.case.name,
                    c.simulated_rms_strain,
                    100.0 * error
                );
                if c.foam_model == FoamModel::Linear {
                    assert!(error.abs() < 5e-3, "{name}: {auto} vs {}", c.simulated_rms_strain);
                }
                assert_eq!(c.amplitude_mismatch(), Some(false));
            }
        }
    }
}
