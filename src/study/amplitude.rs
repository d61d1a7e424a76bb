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

use crate::body::ParallelBody;
use crate::foam::{Foam, FoamError, OutsideTable};
use crate::seat::{CurveKernel, Cushion, CushionInputs, CushionOperatingPoint, resolve_operating_point};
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
}

/// Buffers reused across calls (one per worker thread).
#[derive(Debug, Clone)]
pub struct AmplitudeScratch {
    pub kernel: CurveKernel,
}

impl AmplitudeScratch {
    /// Scratch for an excitation's integration grid.
    pub fn new(excitation: &Excitation) -> Self {
        Self {
            kernel: CurveKernel::new(crate::seat::FrequencyGrid::from_frequencies(
                excitation.nodes_hz().to_vec(),
            )),
        }
    }
}

/// The r.m.s. dynamic strain of a cushion under `excitation` ([`strain_and_seat`]).
pub fn rms_strain(
    body: &ParallelBody,
    cushion: &Cushion,
    excitation: &Excitation,
    scratch: &mut AmplitudeScratch,
) -> f64 {
    strain_and_seat(body, cushion, excitation, scratch).0
}

/// The r.m.s. dynamic strain of a cushion under `excitation` and the seat weighted r.m.s. a_wS
/// (m/s²), from one pass over the excitation's nodes: εa = √(Σ d·|1 − T|²) / h and
/// a_wS = √(Σ q·|T|²) ([`CurveKernel::strain_and_seat_sums`]). T, and so both, do not depend on
/// the plate mass.
pub fn strain_and_seat(
    body: &ParallelBody,
    cushion: &Cushion,
    excitation: &Excitation,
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

/// Solve εa = g(εa) (module docs), starting from `inputs.strain_amplitude` when it is a positive
/// number (a guess, e.g. the solution for a similar occupant), else from the table's geometric
/// middle amplitude.
///
/// The pre-strain does not depend on the amplitude: it is resolved once, before the iteration.
/// The returned operating point is the last iterate εa, the one whose response passed the
/// convergence test, so its constants, its amplitude and
/// its a_wS all belong to the same cushion (|g(εa) − εa| ≤ [`TOLERANCE`]·εa).
#[allow(clippy::too_many_arguments)]
pub fn solve(
    foam: &Foam,
    seat_load_n: f64,
    inputs: &CushionInputs,
    policy: OutsideTable,
    body: &ParallelBody,
    excitation: &Excitation,
    scratch: &mut AmplitudeScratch,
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
        let (g, seat) = strain_and_seat(body, &cushion, excitation, scratch);
        if !(g.is_finite() && g > 0.0) {
            return Err(AmplitudeError::NotFinite { value: g });
        }
        if (g - amp).abs() <= TOLERANCE * amp {
            op.pre_strain_auto = pre_strain_auto;
            return Ok(AmplitudeSolution {
                operating_point: op,
                iterations: iteration,
                seat_weighted_rms_m_per_s2: seat,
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
}
