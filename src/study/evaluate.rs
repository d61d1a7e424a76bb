//! `kind = "evaluate"`: the apparent mass M(ω) and transmissibility T(ω) of every case on the
//! study's frequency grid, with their peaks located beyond the grid resolution.
//!
//! Each case is resolved first (operating point: seat stress σ0 = seat load / contact area,
//! pre-strain on the static curve, foam constants interpolated and density-scaled), then evaluated
//! with the batch kernel of [`crate::seat`].

use super::amplitude::{self, AmplitudeError, AmplitudeScratch, StrainInput};
use super::{Amplitude, Case, ExcitationMetrics, PreStrain, Study, StudyError};
use crate::body::ParallelBody;
use crate::foam::FoamError;
use crate::seat::{
    Curve, CurveKernel, Cushion, CushionInputs, CushionOperatingPoint, Response, SeatSystem, resolve_operating_point,
};

/// The cases of an evaluate study.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateSpec {
    /// The `[[case]]` tables, or the single case of `[seat]`.
    pub cases: Vec<Case>,
}

/// A case with its operating point resolved and its seat system built.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedCase {
    pub case: Case,
    /// `None` for the rigid seat.
    pub operating_point: Option<CushionOperatingPoint>,
    /// The system; on a `[suspension]` with its linearised suspension.
    pub system: SeatSystem<ParallelBody>,
    /// The suspension linearised under the case's input (`None` without a `[suspension]`).
    pub suspension: Option<super::suspension::Linearised>,
    /// The name of the cushion's foam (the case's own, else the study's); `None`: the rigid seat.
    pub foam: Option<String>,
}

/// The result of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    pub resolved: ResolvedCase,
    pub curve: Curve,
    pub response: Response,
    /// SEAT, weighted r.m.s., comfort and eVDV when the case has an excitation.
    pub iso: Option<ExcitationMetrics>,
    /// A(8) of the frequency-domain seat a_w under the case's excitation, with `[exposure]`
    /// (its quantities `None` for a case without an excitation; no daily VDV in the frequency
    /// domain).
    pub exposure: Option<super::exposure::CaseExposure>,
}

/// The result of an evaluate study.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateResult {
    pub study_name: String,
    pub frequency_hz: Vec<f64>,
    pub cases: Vec<CaseResult>,
}

/// Resolve the operating point of every case; an error names the case's key and the rule.
pub fn resolve(study: &Study, spec: &EvaluateSpec) -> Result<Vec<ResolvedCase>, StudyError> {
    spec.cases.iter().map(|case| resolve_case(study, case)).collect()
}

pub(crate) fn resolve_case(study: &Study, case: &Case) -> Result<ResolvedCase, StudyError> {
    resolve_case_on(study, case, case.excitation.as_ref())
}

/// [`resolve_case`] with `strain_amplitude = "auto"` solved on `auto_input` (a simulate study: the
/// lines of its signal, [`amplitude::SignalLines`]) instead of the case's excitation.
pub(crate) fn resolve_case_on<I: StrainInput + ?Sized>(
    study: &Study,
    case: &Case,
    auto_input: Option<&I>,
) -> Result<ResolvedCase, StudyError> {
    let occupant = study
        .occupant
        .as_ref()
        .expect("checked at load: an evaluate study has an occupant");
    let body = occupant.body.clone();
    let wrap = |e: crate::seat::SeatError| study.error(&case.key, format!("case \"{}\": {e}", case.name));
    let suspension_error = |why: String| {
        study.error(
            &super::KeyPath::root().key("suspension"),
            format!("case \"{}\": {why}", case.name),
        )
    };
    let mount = study
        .suspension
        .as_ref()
        .filter(|_| case.suspended)
        .map(|s| amplitude::Mount::new(s, case.plate_mass_kg, &body))
        .transpose()
        .map_err(|e| suspension_error(e.to_string()))?;
    // A mount without an input to linearise about: its linear part (the load refuses friction and
    // damper curves then; end stops are not felt).
    let linear_only = |m: &amplitude::Mount| super::suspension::Linearised {
        equivalent: m.suspension.linear_part(),
        rms_travel_m: f64::NAN,
        rms_velocity_m_s: f64::NAN,
        iterations: 0,
        clearances: m.clearances,
    };
    let Some(design) = case.cushion else {
        let system = SeatSystem::new(body, case.plate_mass_kg, None).map_err(wrap)?;
        let suspension = match (&mount, auto_input) {
            (None, _) => None,
            (Some(m), None) => Some(linear_only(m)),
            (Some(m), Some(input)) => Some(
                super::suspension::linearise_on(m.suspension, &m.clearances, input, |w| system.apparent_mass_kg(w))
                    .map_err(suspension_error)?,
            ),
        };
        let system = system.with_suspension(suspension.map(|l| l.equivalent));
        return Ok(ResolvedCase {
            case: case.clone(),
            operating_point: None,
            system,
            suspension,
            foam: None,
        });
    };
    let foam = case.foam(study).expect("checked at load: a cushion case has a foam");
    let inputs = CushionInputs {
        thickness_m: design.thickness_m,
        contact_area_m2: design.contact_area_m2,
        density_kg_per_m3: design.density_kg_per_m3,
        pre_strain: match design.pre_strain {
            PreStrain::Auto => None,
            PreStrain::Given(e) => Some(e),
        },
        strain_amplitude: match design.strain_amplitude {
            Amplitude::Given(a) => a,
            Amplitude::Auto => f64::NAN,
        },
    };
    let load = occupant.seat_load_n();
    let foam_error = |e: FoamError| {
        let (key, why) = super::locate::foam_error_key(&study.source.text, case, &design, foam, load, &e);
        study.error(&key, format!("case \"{}\": {why}", case.name))
    };
    let (op, mut suspension) = match design.strain_amplitude {
        Amplitude::Given(_) => (
            resolve_operating_point(foam, load, &inputs, study.outside_table).map_err(foam_error)?,
            None,
        ),
        Amplitude::Auto => {
            let excitation = auto_input.expect("checked at load: auto amplitude has an excitation or a signal");
            let mut scratch = AmplitudeScratch::new(excitation);
            let solution = amplitude::solve(
                foam,
                load,
                &inputs,
                study.outside_table,
                &body,
                excitation,
                &mut scratch,
                mount.as_ref(),
            )
            .map_err(|e| match e {
                AmplitudeError::Foam(f) => foam_error(f),
                AmplitudeError::Suspension(why) => suspension_error(why),
                other => study.error(
                    &case.key.key("strain_amplitude"),
                    format!("case \"{}\": strain_amplitude = \"auto\": {other}", case.name),
                ),
            })?;
            (solution.operating_point, solution.suspension)
        }
    };
    let cushion = Cushion::new(design.thickness_m, design.contact_area_m2, op.constants).map_err(wrap)?;
    let system = SeatSystem::new(body, case.plate_mass_kg, Some(cushion)).map_err(wrap)?;
    if suspension.is_none()
        && let Some(m) = &mount
    {
        suspension = Some(match auto_input {
            None => linear_only(m),
            Some(input) => {
                super::suspension::linearise_on(m.suspension, &m.clearances, input, |w| system.apparent_mass_kg(w))
                    .map_err(suspension_error)?
            }
        });
    }
    let system = system.with_suspension(suspension.map(|l| l.equivalent));
    Ok(ResolvedCase {
        case: case.clone(),
        operating_point: Some(op),
        system,
        suspension,
        foam: Some(foam.name().to_owned()),
    })
}

/// Run an evaluate study.
pub fn run(study: &Study, spec: &EvaluateSpec) -> Result<EvaluateResult, StudyError> {
    let resolved = resolve(study, spec)?;
    let mut kernel = CurveKernel::new(study.grid.clone());
    let cases = resolved
        .into_iter()
        .map(|r| -> Result<CaseResult, StudyError> {
            let mut curve = Curve::default();
            kernel.evaluate(
                r.system.body(),
                r.system.plate_mass_kg(),
                r.system.cushion(),
                &mut curve,
            );
            if let Some(s) = r.system.suspension() {
                kernel.suspend(s, &mut curve);
            }
            let response = Response::locate(&r.system, &study.grid, &curve);
            let iso = r
                .case
                .excitation
                .as_ref()
                .map(|e| {
                    let t_sq: Vec<f64> = e
                        .nodes_hz()
                        .iter()
                        .map(|&f| r.system.transmissibility(2.0 * std::f64::consts::PI * f).norm_sqr())
                        .collect();
                    e.metrics(&t_sq).map_err(|err| {
                        study.error(
                            &r.case.key,
                            format!("case \"{}\": ISO metrics failed: {err}", r.case.name),
                        )
                    })
                })
                .transpose()?;
            let exposure = study.exposure.as_ref().map(|e| {
                let a_w = iso.as_ref().map_or(f64::NAN, |m| m.value.seat_weighted_rms_m_per_s2);
                super::exposure::CaseExposure::with_own_inputs(
                    e,
                    &crate::iso2631::exposure::SeatVibration::frequency_domain(a_w),
                    &super::exposure::own_input_seats(&study.exposure_inputs, &r.system),
                    false,
                )
            });
            Ok(CaseResult {
                resolved: r,
                curve,
                response,
                iso,
                exposure,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(EvaluateResult {
        study_name: study.name.clone(),
        frequency_hz: study.grid.frequency_hz().to_vec(),
        cases,
    })
}
