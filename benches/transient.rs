//! Throughput of the cushion in time (`seat::transient`): the representative two-branch occupant of
//! model.md §4 on the 100 mm foam cushion, Newmark average acceleration with the branches condensed
//! onto the frame, exact Maxwell-mode update, safeguarded Newton on the nonlinear cushion.
//!
//! - `transient_em6_300s_2khz`: one 5-minute EM6 multisine at 2 kHz (600 000 samples, 1 substep,
//!   Δt = 0.5 ms) from rest (no pre-roll), one thread; throughput in elements = time steps. The
//!   nonlinear cushion (the target: ≥ 10 M steps/s, i.e. under 60 ms) and the linear one;
//!   then each on the seat suspension, side by side (issue 22 §1's target: the suspension keeps at
//!   least half the cushion-only step rate): `*_suspension_linear` (spring 9 kN/m and damper
//!   600 N·s/m, 8.1 kg plate, stops at ±50 mm: the direct 2×2 solve off the stops) and
//!   `*_suspension_full` (the same with a measured damper curve in place of the damper, 20 N
//!   friction and damped stops: Newton on every step).
//! - `population_2000x60s_1khz` (not a criterion group: one run takes seconds; it is timed with
//!   `Instant` and printed): 2 000 slightly different occupants × a 60 s EM6 multisine at 1 kHz,
//!   2 substeps (Δt = 0.5 ms, 240 M steps), nonlinear cushion, rayon over occupants; each
//!   simulation keeps only its max |seat acceleration| and sum of squares (flat memory). Target:
//!   under 15 s on 2 cores. `SEATOPT_POPULATION_RUNS` sets the number of timed runs (default 1);
//!   `SEATOPT_BENCH_SMOKE=1` (the smoke mode of `benches/compare_transient.sh`, run by `.ci/run`)
//!   takes 20 occupants instead of 2 000.
//!
//! Before timing, the exact inputs and the Rust output of the nonlinear EM6 case are written to
//! `target/transient_peer_input.json` (+ `transient_peer_floor.bin`, `transient_peer_seat.bin`,
//! raw little-endian f64) for `benches/transient_numpy.py`; `benches/compare_transient.sh` runs both.

use criterion::{Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use seatopt::body::{Branch, ParallelBody};
use seatopt::foam::{FractionalZener, ModeBand, SmoothCurve, StaticCurve};
use seatopt::iso2631::{SeatTestClass, Spectrum};
use seatopt::seat::{
    Cushion, CushionOperatingPoint, DamperCurve, FoamModel, RidePosition, STANDARD_GRAVITY_M_PER_S2, Simulator,
    Suspension, SuspensionSummary, TransientCushion, TransientSuspension, run_signal,
};
use seatopt::signal::multisine::multisine;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

const EM6_SECONDS: f64 = 300.0;
const EM6_RATE_HZ: f64 = 2000.0;
const EM6_SUBSTEPS: usize = 1;
const POPULATION: usize = 2000;
/// The population of the smoke mode (`SEATOPT_BENCH_SMOKE=1`): checks that it runs, in a second.
const SMOKE_POPULATION: usize = 20;
const POPULATION_SECONDS: f64 = 60.0;
const POPULATION_RATE_HZ: f64 = 1000.0;
const POPULATION_SUBSTEPS: usize = 2;
const SEED: u64 = 2014;
/// Samples of the Rust output written into the JSON for the peer's check.
const CHECK_SAMPLES: usize = 1000;

const CURVE_STRAIN: [f64; 10] = [0.0, 0.05, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80];
const CURVE_STRESS: [f64; 10] = [
    0.0, 1500.0, 2300.0, 3000.0, 3600.0, 4300.0, 5500.0, 8000.0, 13000.0, 26000.0,
];
const SEAT_LOAD_FRACTION: f64 = 0.83;
const BODY_MASS_KG: f64 = 75.0;

fn law() -> FractionalZener {
    FractionalZener::new(40_000.0, 0.40, 0.020, 16_000.0, 4603.0).unwrap()
}

fn static_curve() -> StaticCurve {
    StaticCurve::new(CURVE_STRAIN.to_vec(), CURVE_STRESS.to_vec()).unwrap()
}

/// The body of model.md §4, its masses × `scale`, branch frequencies and damping ratios × the factors.
fn body(scale: f64, f: [f64; 2], zeta: [f64; 2]) -> ParallelBody {
    ParallelBody::new(
        8.0 * scale,
        vec![
            Branch::modal(42.0 * scale, 5.0 * f[0], 0.40 * zeta[0]).unwrap(),
            Branch::modal(12.25 * scale, 10.5 * f[1], 0.35 * zeta[1]).unwrap(),
        ],
    )
    .unwrap()
}

fn paper_body() -> ParallelBody {
    body(1.0, [1.0, 1.0], [1.0, 1.0])
}

/// The cushion in time at seat stress `sigma0` and pre-strain `eps0` (model.md §4: σ0 = 0.83·75·g/S,
/// ε0 = 0.5), fixed foam constants, density factor 1.
fn cushion(model: FoamModel, sigma0: f64, eps0: f64) -> TransientCushion {
    let law = law();
    let cushion = Cushion::new(0.100, 0.111, law).unwrap();
    let op = CushionOperatingPoint {
        seat_stress_pa: sigma0,
        pre_strain: eps0,
        pre_strain_auto: true,
        strain_amplitude: 0.1,
        static_deflection_m: eps0 * 0.100,
        density_kg_per_m3: 40.0,
        constants: law,
        clamped: None,
        extrapolated: None,
    };
    TransientCushion::new(
        &cushion,
        &op,
        model,
        SmoothCurve::new(&static_curve(), 1.0),
        ModeBand::default(),
    )
}

fn paper_sigma0() -> f64 {
    SEAT_LOAD_FRACTION * BODY_MASS_KG * STANDARD_GRAVITY_M_PER_S2 / 0.111
}

fn paper_cushion(model: FoamModel) -> TransientCushion {
    cushion(model, paper_sigma0(), 0.5)
}

fn em6(seconds: f64, rate_hz: f64) -> Vec<f64> {
    multisine(
        "EM6",
        &Spectrum::seat_test(SeatTestClass::Em6),
        (0.5, 80.0),
        seconds,
        rate_hz,
        SEED,
    )
    .unwrap()
    .acceleration_m_s2
}

/// The plate on the suspension, kg.
const PLATE_KG: f64 = 8.1;

/// The bench's seat suspension: linear (spring and damper, stops), or with every nonlinear part.
fn suspension(full: bool) -> TransientSuspension {
    let (damping, friction, curve, stop_damping) = if full {
        let curve = DamperCurve::new(vec![-1.0, -0.1, 0.0, 0.1, 1.0], vec![-450.0, -60.0, 0.0, 80.0, 800.0]).unwrap();
        (0.0, 20.0, Some(curve), 2000.0)
    } else {
        (600.0, 0.0, None, 0.0)
    };
    let s = Suspension::new(
        9000.0,
        damping,
        0.1,
        RidePosition::MidTravel,
        2e5,
        stop_damping,
        friction,
        curve,
    )
    .unwrap();
    let clearances = s.clearances(0.0).unwrap();
    TransientSuspension::new(s, PLATE_KG, clearances).unwrap()
}

/// The metrics one simulation keeps: max |seat acceleration|, Σ seat acceleration², Newton iterations.
fn simulate_metrics(
    body: &ParallelBody,
    cushion: &TransientCushion,
    floor: &[f64],
    rate_hz: f64,
    substeps: usize,
) -> (f64, f64, u64) {
    simulate_suspended_metrics(body, cushion, None, floor, rate_hz, substeps)
}

/// [`simulate_metrics`] with the plate on `suspension`.
fn simulate_suspended_metrics(
    body: &ParallelBody,
    cushion: &TransientCushion,
    suspension: Option<&TransientSuspension>,
    floor: &[f64],
    rate_hz: f64,
    substeps: usize,
) -> (f64, f64, u64) {
    let mut sim = Simulator::with_suspension(body, Some(cushion.clone()), suspension.cloned(), rate_hz, substeps);
    let (mut peak, mut sum_sq) = (0.0f64, 0.0f64);
    run_signal(&mut sim, floor, 0, |s| {
        let a = s.seat_acceleration_m_s2;
        peak = peak.max(a.abs());
        sum_sq += a * a;
    });
    (peak, sum_sq, sim.newton_iterations)
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"))
}

fn write_f64s(path: &std::path::Path, values: &[f64]) {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(path, bytes).unwrap();
}

/// The exact inputs of the EM6 case and the Rust output, for `benches/transient_numpy.py`.
fn write_peer_input(floor: &[f64]) {
    let dir = target_dir();
    std::fs::create_dir_all(&dir).unwrap();
    let body = paper_body();
    let mut out = serde_json::Map::new();
    for model in [FoamModel::Nonlinear, FoamModel::Linear] {
        let c = paper_cushion(model);
        let mut sim = Simulator::new(&body, Some(c.clone()), EM6_RATE_HZ, EM6_SUBSTEPS);
        let mut seat = Vec::with_capacity(floor.len());
        let mut contact_lost = 0usize;
        let start = Instant::now();
        run_signal(&mut sim, floor, 0, |s| {
            seat.push(s.seat_acceleration_m_s2);
            contact_lost += usize::from(!s.in_contact);
        });
        let seconds = start.elapsed().as_secs_f64();
        let rms = (seat.iter().map(|v| v * v).sum::<f64>() / seat.len() as f64).sqrt();
        let name = model.as_str();
        let bin = format!("transient_peer_seat_{name}.bin");
        write_f64s(&dir.join(&bin), &seat);
        let stepper = c.series.stepper(sim.dt_s());
        out.insert(
            name.to_owned(),
            serde_json::json!({
                "seat_rms_m_s2": rms,
                "seat_first_m_s2": &seat[..CHECK_SAMPLES.min(seat.len())],
                "seat_bin": bin,
                "newton_iterations": sim.newton_iterations,
                "samples_without_contact": contact_lost,
                "instant_stiffness_pa": stepper.instant_stiffness_pa(),
                "untimed_run_s": seconds,
            }),
        );
        eprintln!(
            "peer reference {name}: seat r.m.s. {rms:.6} m/s², Newton iterations {} ({:.2}/step), {contact_lost} samples \
             without contact, {seconds:.3} s (one untimed run)",
            sim.newton_iterations,
            sim.newton_iterations as f64 / (floor.len() * EM6_SUBSTEPS) as f64
        );
    }
    let c = paper_cushion(FoamModel::Nonlinear);
    let modes: Vec<_> = c
        .series
        .modes()
        .iter()
        .map(|m| serde_json::json!({"weight_pa": m.weight_pa, "tau_s": m.tau_s}))
        .collect();
    write_f64s(&dir.join("transient_peer_floor.bin"), floor);
    let json = serde_json::json!({
        "what": "seatopt benches/transient.rs: the nonlinear and linear EM6 cases, from rest (no pre-roll)",
        "sample_rate_hz": EM6_RATE_HZ,
        "substeps": EM6_SUBSTEPS,
        "dt_s": 1.0 / (EM6_RATE_HZ * EM6_SUBSTEPS as f64),
        "body": {
            "m0_kg": body.frame_mass_kg(),
            "branches": body.branches().iter().map(|b| serde_json::json!({
                "m_kg": b.mass_kg(), "k_n_per_m": b.stiffness_n_per_m(), "c_n_s_per_m": b.damping_n_s_per_m()
            })).collect::<Vec<_>>(),
        },
        "cushion": {
            "thickness_m": c.thickness_m,
            "contact_area_m2": c.contact_area_m2,
            "seat_stress_pa": c.seat_stress_pa,
            "pre_strain": c.pre_strain,
            "end_strain": c.end_strain,
            "static_curve": {"strain": CURVE_STRAIN, "stress_pa": CURVE_STRESS, "density_factor": 1.0},
            "smooth_curve_at_rest": c.curve.as_ref().map(|s| s.stress_and_slope_pa(c.pre_strain)),
        },
        "modes": {"spring_pa": c.series.spring_pa(), "modes": modes},
        "floor_bin": "transient_peer_floor.bin",
        "floor_samples": floor.len(),
        "rust": out,
    });
    let path = dir.join("transient_peer_input.json");
    std::fs::write(&path, serde_json::to_string(&json).unwrap()).unwrap();
    eprintln!("peer input written to {}", path.display());
}

fn em6_group(c: &mut Criterion, floor: &[f64]) {
    let body = paper_body();
    let mut group = c.benchmark_group("transient_em6_300s_2khz");
    // The first sample is the state at rest (no step): n samples are (n − 1) · substeps steps.
    group.throughput(Throughput::Elements(((floor.len() - 1) * EM6_SUBSTEPS) as u64));
    group.sample_size(20);
    group.measurement_time(std::time::Duration::from_secs(8));
    for model in [FoamModel::Nonlinear, FoamModel::Linear] {
        let cushion = paper_cushion(model);
        for (name, suspension) in [
            ("", None),
            ("_suspension_linear", Some(suspension(false))),
            ("_suspension_full", Some(suspension(true))),
        ] {
            group.bench_function(format!("{}{name}_one_thread", model.as_str()), |b| {
                b.iter(|| {
                    black_box(simulate_suspended_metrics(
                        &body,
                        &cushion,
                        suspension.as_ref(),
                        black_box(floor),
                        EM6_RATE_HZ,
                        EM6_SUBSTEPS,
                    ))
                })
            });
        }
    }
    group.finish();
}

/// What the suspension cases do with the EM6 record (printed once, untimed): travel, stop
/// impacts, Newton iterations per step.
fn describe_suspension_cases(floor: &[f64]) {
    let body = paper_body();
    for full in [false, true] {
        let cushion = paper_cushion(FoamModel::Nonlinear);
        let mut sim =
            Simulator::with_suspension(&body, Some(cushion), Some(suspension(full)), EM6_RATE_HZ, EM6_SUBSTEPS);
        let mut states = Vec::with_capacity(floor.len());
        run_signal(&mut sim, floor, 0, |s| states.push(s));
        let summary = SuspensionSummary::of(states.iter().copied(), 1.0 / EM6_RATE_HZ);
        eprintln!(
            "nonlinear cushion on the {} suspension: max travel {:.4} m, {} stop impacts ({:.3} s on the stops, max \
             {:.0} N), {:.2} Newton iterations/step, dissipated {:.1} J",
            if full { "full" } else { "linear" },
            summary.max_suspension_travel_m,
            summary.end_stop_impacts,
            summary.end_stop_s,
            summary.max_end_stop_force_n,
            sim.newton_iterations as f64 / ((floor.len() - 1) * EM6_SUBSTEPS) as f64,
            sim.suspension_dissipated_j(),
        );
    }
}

/// 2 000 occupants: masses × U(0.9, 1.1), branch frequencies and damping ratios × U(0.9, 1.1); each
/// at its own seat stress (0.83 × its body mass × g / S) and the pre-strain of the static curve
/// there (the piecewise-linear inverse, as the operating point); the foam constants kept.
fn population_size() -> usize {
    if std::env::var("SEATOPT_BENCH_SMOKE").is_ok_and(|v| v == "1") {
        SMOKE_POPULATION
    } else {
        POPULATION
    }
}

fn population() -> Vec<(ParallelBody, TransientCushion)> {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let curve = static_curve();
    (0..population_size())
        .map(|_| {
            let scale = rng.random_range(0.9..1.1);
            let mut r = || rng.random_range(0.9..1.1);
            let b = body(scale, [r(), r()], [r(), r()]);
            let sigma0 = SEAT_LOAD_FRACTION * BODY_MASS_KG * scale * STANDARD_GRAVITY_M_PER_S2 / 0.111;
            let eps0 = curve.strain_at_stress(sigma0).unwrap();
            (b, cushion(FoamModel::Nonlinear, sigma0, eps0))
        })
        .collect()
}

fn population_run() {
    let runs: usize = std::env::var("SEATOPT_POPULATION_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let floor = em6(POPULATION_SECONDS, POPULATION_RATE_HZ);
    let occupants = population();
    let steps = (occupants.len() * (floor.len() - 1) * POPULATION_SUBSTEPS) as f64;
    let threads = rayon::current_num_threads();
    for run in 1..=runs {
        let start = Instant::now();
        let metrics: Vec<(f64, f64, u64)> = occupants
            .par_iter()
            .map(|(b, c)| simulate_metrics(b, c, &floor, POPULATION_RATE_HZ, POPULATION_SUBSTEPS))
            .collect();
        let seconds = start.elapsed().as_secs_f64();
        let n = floor.len() as f64;
        let rms: Vec<f64> = metrics.iter().map(|m| (m.1 / n).sqrt()).collect();
        let peak = metrics.iter().map(|m| m.0).fold(0.0, f64::max);
        let newton: u64 = metrics.iter().map(|m| m.2).sum();
        println!(
            "population_2000x60s_1khz/nonlinear_rayon run {run}/{runs}{}: {seconds:.3} s on {threads} threads \
             ({:.2} M steps/s total, {:.2} M steps/s per thread; seat r.m.s. {:.4}–{:.4} m/s², max |a| {peak:.3} \
             m/s², {:.2} Newton iterations/step)",
            if occupants.len() == POPULATION {
                String::new()
            } else {
                format!(" (smoke: {} occupants)", occupants.len())
            },
            steps / seconds / 1e6,
            steps / seconds / 1e6 / threads as f64,
            rms.iter().copied().fold(f64::INFINITY, f64::min),
            rms.iter().copied().fold(0.0, f64::max),
            newton as f64 / steps,
        );
        black_box(&metrics);
    }
}

/// Whether a benchmark id passes the positional filter of the command line (criterion's
/// substring match), and whether this is a real benchmark run (`cargo bench` passes `--bench`;
/// `cargo test --benches` does not, and then the population run is skipped).
fn selected(ids: &[&str]) -> bool {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if !args.iter().any(|a| a == "--bench") {
        return false;
    }
    let mut filters = Vec::new();
    let mut skip_value = false;
    for a in &args {
        if skip_value {
            skip_value = false;
        } else if a.starts_with("--") {
            // Criterion options that take a value.
            skip_value = matches!(
                a.as_str(),
                "--save-baseline"
                    | "--baseline"
                    | "--baseline-lenient"
                    | "--load-baseline"
                    | "--sample-size"
                    | "--warm-up-time"
                    | "--measurement-time"
                    | "--nresamples"
                    | "--noise-threshold"
                    | "--confidence-level"
                    | "--significance-level"
                    | "--profile-time"
                    | "--color"
                    | "--format"
                    | "--plotting-backend"
                    | "--output-format"
            );
        } else {
            filters.push(a.as_str());
        }
    }
    filters.is_empty() || filters.iter().any(|f| ids.iter().any(|id| id.contains(f)))
}

fn main() {
    let floor = em6(EM6_SECONDS, EM6_RATE_HZ);
    if selected(&[
        "transient_em6_300s_2khz/nonlinear_one_thread",
        "transient_em6_300s_2khz/linear_one_thread",
    ]) {
        write_peer_input(&floor);
    }
    if selected(&[
        "transient_em6_300s_2khz/nonlinear_suspension_linear_one_thread",
        "transient_em6_300s_2khz/nonlinear_suspension_full_one_thread",
        "transient_em6_300s_2khz/linear_suspension_linear_one_thread",
        "transient_em6_300s_2khz/linear_suspension_full_one_thread",
    ]) {
        describe_suspension_cases(&floor);
    }
    let mut criterion = Criterion::default().configure_from_args();
    em6_group(&mut criterion, &floor);
    if selected(&["population_2000x60s_1khz/nonlinear_rayon"]) {
        population_run();
    }
    criterion.final_summary();
}
