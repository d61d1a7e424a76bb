//! What `seatopt check STUDY` prints: the study as checked, what its kind will evaluate, and the
//! operating points it will start from, without running it.

use crate::study::montecarlo::MonteCarloSpec;
use crate::study::pareto::{ParetoSpec, SearchVariable};
use crate::study::sample::{DesignContext, PopulationSetup, Scratch, evaluate_sample};
use crate::study::sensitivity::SensitivitySpec;
use crate::study::{Study, StudyError, StudyKind, evaluate};
use std::fmt::Write as _;

/// The text of `seatopt check` for any kind of study.
pub fn check_text(study: &Study) -> Result<String, StudyError> {
    // A unit slip often causes an error itself: the warnings go with it.
    // They come first, as `seatopt run` prints them.
    let body = kind_text(study).map_err(|e| e.with_notes(&study.warnings))?;
    let mut text = String::new();
    for w in &study.warnings {
        let _ = writeln!(text, "warning: {w}");
    }
    text.push_str(&body);
    if let Some(e) = &study.exposure {
        let _ = writeln!(text, "working day: {}", crate::study::exposure::describe_day(e));
    }
    Ok(text)
}

fn kind_text(study: &Study) -> Result<String, StudyError> {
    Ok(match &study.kind {
        StudyKind::Evaluate(spec) => {
            let resolved = evaluate::resolve(study, spec)?;
            super::evaluate::check_text(study, &resolved)
        }
        StudyKind::MonteCarlo(spec) => monte_carlo(study, spec),
        StudyKind::Pareto(spec) => pareto(study, spec),
        StudyKind::Sensitivity(spec) => sensitivity(study, spec),
        StudyKind::Identify(spec) => format!("{}{spec:?}\n", header(study)),
        StudyKind::Simulate(spec) => super::simulate::check_text(study, spec)?,
        StudyKind::SeatTest(spec) => super::seat_test::check_text(study, spec)?,
    })
}

fn header(study: &Study) -> String {
    format!(
        "study \"{}\" ({}) from {}: OK\n",
        study.name,
        study.kind.as_str(),
        study.source.path.display()
    )
}

/// The median occupant and the excitation, shared by the population kinds.
fn population(study: &Study, setup: &PopulationSetup, s: &mut String) {
    let m = setup.population.median();
    let _ = writeln!(
        s,
        "median occupant: {:.1} kg, seat-load fraction {:.3}, seated mass {:.2} kg, frame {:.2} kg",
        m.body_mass_kg,
        m.seat_load_fraction,
        m.seated_mass_kg(),
        m.frame_mass_kg()
    );
    for (p, b) in m.branches.iter().enumerate() {
        let _ = writeln!(
            s,
            "  branch {}: mass fraction {:.3}, {:.2} Hz, damping ratio {:.3}",
            p + 1,
            b.0,
            b.1,
            b.2
        );
    }
    if let Some(e) = &study.excitation {
        let _ = writeln!(
            s,
            "excitation {}: weighting {}, band {}-{} Hz, floor a_w {:.4} m/s²",
            e.label,
            e.weighting,
            e.band_hz.0,
            e.band_hz.1,
            e.floor_weighted_rms_m_per_s2()
        );
        if let Some(line) = e.record_line() {
            let _ = writeln!(s, "  {line}");
        }
    }
    if let Some(td) = &setup.time_domain {
        let sig = &td.signal;
        let _ = writeln!(
            s,
            "every sample simulated in time: signal {} ({:.1} s at {} Hz, {}), {} cushion, pre-roll {} s, {} \
             integration step{} per sample, weighting {}",
            sig.label,
            sig.duration_s(),
            sig.sample_rate_hz,
            if sig.periodic { "periodic" } else { "a record" },
            td.settings.foam_model.as_str(),
            td.preroll_samples() as f64 / sig.sample_rate_hz,
            td.settings.substeps(sig.sample_rate_hz),
            if td.settings.substeps(sig.sample_rate_hz) == 1 {
                ""
            } else {
                "s"
            },
            td.settings.weighting
        );
        if setup.strain_amplitude == crate::study::Amplitude::Auto {
            let _ = writeln!(
                s,
                "strain amplitude \"auto\": the r.m.s. strain of each sample's response to the signal (its lines), \
                 not to an [excitation]"
            );
        }
    }
}

fn monte_carlo(study: &Study, spec: &MonteCarloSpec) -> String {
    let setup = &spec.setup;
    let mut s = header(study);
    let _ = writeln!(
        s,
        "{} designs × {} occupants = {} samples, seed {}, blocks of {}",
        spec.designs.len(),
        setup.population.size,
        spec.sample_count(),
        study.seed,
        setup.block_size
    );
    population(study, setup, &mut s);
    let _ = writeln!(s, "operating point of sample 0 on each design (first 10):");
    for d in spec.designs.iter().take(10) {
        match DesignContext::new(study, setup, d, spec.designs.len() != 1) {
            Ok(ctx) => {
                let mut scratch = Scratch::new(&ctx);
                let r = evaluate_sample(&ctx, 0, &mut scratch);
                let o = &r.operating_point;
                let _ = writeln!(
                    s,
                    "  {}: h {} m, rho {} kg/m³, S {} m², plate {} kg -> pre-strain {:.4}, amplitude {:.4}, deflection {:.1} mm, k {:.0} Pa, alpha {:.3} [{}{}]",
                    d.name,
                    d.thickness_m,
                    d.density_kg_per_m3,
                    d.contact_area_m2,
                    d.plate_mass_kg,
                    o.pre_strain,
                    o.strain_amplitude,
                    r.objectives.static_deflection_m * 1e3,
                    o.k_pa,
                    o.alpha,
                    r.status.as_str(),
                    r.reason.as_deref().map(|w| format!(": {w}")).unwrap_or_default()
                );
            }
            Err(e) => {
                let _ = writeln!(s, "  {}: {e}", d.name);
            }
        }
    }
    trial(study, setup, spec.designs.iter().take(10), &mut s);
    s
}

/// Occupants of the trial run of `seatopt check`.
const TRIAL_SAMPLES: u64 = 200;

/// The first [`TRIAL_SAMPLES`] occupants evaluated on each of `designs`: how many would be
/// infeasible, fail or be clamped, and why, before a long run finds out.
fn trial<'a>(
    study: &Study,
    setup: &PopulationSetup,
    designs: impl Iterator<Item = &'a crate::study::design::Design>,
    s: &mut String,
) {
    use crate::study::sample::{DesignSummary, accumulate, evaluate_block};
    let n = TRIAL_SAMPLES.min(setup.population.size);
    let _ = writeln!(s, "trial of the first {n} occupants (what a run would meet):");
    for d in designs {
        let ctx = match DesignContext::new(study, setup, d, false) {
            Ok(ctx) => ctx,
            Err(e) => {
                let _ = writeln!(s, "  {}: {e}", d.name);
                continue;
            }
        };
        let rows = evaluate_block(&ctx, 0..n);
        let mut summary = DesignSummary::new(d.clone());
        accumulate(&mut summary, &rows, &mut Default::default());
        let infeasible = summary.samples - summary.feasible - summary.failed;
        let _ = write!(
            s,
            "  {}: {} feasible, {infeasible} infeasible, {} failed, {} clamped to the table's edge, {} outside the table (constants continued)",
            d.name, summary.feasible, summary.failed, summary.clamped, summary.extrapolated
        );
        match &summary.top_reason {
            Some((why, count)) => {
                let _ = writeln!(s, "; most common problem: {why} ({count})");
            }
            None => {
                let _ = writeln!(s);
            }
        }
    }
}

fn pareto(study: &Study, spec: &ParetoSpec) -> String {
    let setup = &spec.setup;
    let n = spec.config.population_size as u64;
    let generations = spec.generations as u64;
    let mut s = header(study);
    let _ = writeln!(
        s,
        "NSGA-II: {n} candidates per generation × {generations} generations ({} candidate designs), each on {} occupants ({} samples), seed {}",
        n * generations,
        setup.population.size,
        n * generations * setup.population.size,
        study.seed
    );
    let searched: Vec<String> = spec
        .variables
        .iter()
        .filter_map(|(v, s)| match s {
            SearchVariable::Fixed(_) => None,
            SearchVariable::Real { min, max } => Some(format!("{} in [{min}, {max}]", v.column())),
            SearchVariable::Choice(xs) => Some(format!("{} one of {xs:?}", v.column())),
        })
        .collect();
    let _ = writeln!(s, "searched: {}", searched.join(", "));
    let objectives: Vec<String> = spec
        .objectives
        .iter()
        .map(|o| format!("{} {}", if o.maximise { "maximise" } else { "minimise" }, o.name()))
        .collect();
    let _ = writeln!(
        s,
        "objectives: {}; feasible when at least {:.0} % of the occupants are",
        objectives.join(", "),
        100.0 * spec.min_feasible_share
    );
    for (key, what, limit) in [
        (
            "max_extrapolated_share",
            "outside the foam's table",
            setup.constraints.max_extrapolated_share,
        ),
        (
            "max_clamped_share",
            "clamped to the foam table's edge",
            setup.constraints.max_clamped_share,
        ),
    ] {
        if let Some(m) = limit {
            let _ = writeln!(s, "and when at most {:.0} % of them are {what} ({key})", 100.0 * m);
        }
    }
    population(study, setup, &mut s);
    trial(study, setup, std::iter::once(&spec.centre_design()), &mut s);
    s
}

fn sensitivity(study: &Study, spec: &SensitivitySpec) -> String {
    let mut s = header(study);
    let _ = writeln!(
        s,
        "Saltelli design: {} base samples × ({} inputs + 2) = {} rows, one occupant each, seed {}; {} bootstrap resamples",
        spec.base_samples,
        spec.inputs.len(),
        spec.rows(),
        study.seed,
        spec.bootstrap
    );
    let _ = writeln!(s, "inputs: {}", spec.names.join(", "));
    population(study, &spec.setup, &mut s);
    s
}
