//! Throughput of the Eq. 13 kernel: complex M(ω) (and T(ω)) over a 256-point frequency grid for a
//! batch of 1024 two-branch bodies on the representative cushion, reported as frequency points per
//! second (criterion "elements"). `benches/kernel_numpy.py` times the same work in numpy; run both
//! with `benches/compare_kernel.sh`.
//!
//! The group `frequency_suspension` times the same bodies and cushion with the plate on the floor
//! and on a linear suspension (20 kN/m, 1.2 kN·s/m) side by side, per frequency point: the grid's
//! |M|² and |T|² (the peak search's input), the peaks refined beyond the grid, the complex curve,
//! and the amplitude iteration's sums over an input's nodes, for a new body each call and for four
//! amplitude steps per body (`cargo bench --bench kernel -- frequency_suspension`).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use seatopt::body::{Branch, ParallelBody};
use seatopt::foam::FractionalZener;
use seatopt::seat::{Curve, CurveKernel, Cushion, FrequencyGrid, LinearSuspension, Response, SeatSystem, Spacing};
use std::hint::black_box;

const BODIES: usize = 1024;
const POINTS: usize = 256;

fn bodies() -> Vec<ParallelBody> {
    let mut rng = ChaCha8Rng::seed_from_u64(2014);
    (0..BODIES)
        .map(|_| {
            let scale = rng.random_range(0.8..1.2);
            ParallelBody::new(
                8.0 * scale,
                vec![
                    Branch::modal(42.0 * scale, rng.random_range(4.0..6.0), rng.random_range(0.3..0.5)).unwrap(),
                    Branch::modal(12.25 * scale, rng.random_range(9.0..12.0), rng.random_range(0.25..0.45)).unwrap(),
                ],
            )
            .unwrap()
        })
        .collect()
}

fn kernel(c: &mut Criterion) {
    let grid = FrequencyGrid::new(0.5, 20.0, POINTS, Spacing::Linear).unwrap();
    let cushion = Cushion::new(
        0.1,
        0.111,
        FractionalZener::new(40_000.0, 0.4, 0.02, 16_000.0, 4603.0).unwrap(),
    )
    .unwrap();
    let bodies = bodies();
    let mut group = c.benchmark_group("eq13_kernel");
    group.throughput(Throughput::Elements((BODIES * POINTS) as u64));
    group.bench_function("one_thread_1024_bodies_x_256_points", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        let mut curve = Curve::default();
        b.iter(|| {
            for body in &bodies {
                kernel.evaluate(body, 8.1, Some(&cushion), &mut curve);
                black_box(&curve);
            }
        })
    });
    group.bench_function("rayon_1024_bodies_x_256_points", |b| {
        b.iter(|| {
            bodies
                .par_chunks(BODIES / rayon::current_num_threads().max(1))
                .for_each(|chunk| {
                    let mut kernel = CurveKernel::new(grid.clone());
                    let mut curve = Curve::default();
                    for body in chunk {
                        kernel.evaluate(body, 8.1, Some(&cushion), &mut curve);
                        black_box(&curve);
                    }
                })
        })
    });
    group.finish();
}

/// Per point without and with a suspension below the plate, side by side (module docs).
fn frequency_suspension(c: &mut Criterion) {
    let grid = FrequencyGrid::new(0.5, 20.0, POINTS, Spacing::Log).unwrap();
    let cushion = Cushion::new(
        0.1,
        0.111,
        FractionalZener::new(40_000.0, 0.4, 0.02, 16_000.0, 4603.0).unwrap(),
    )
    .unwrap();
    let suspension = LinearSuspension {
        stiffness_n_per_m: 20_000.0,
        damping_n_s_per_m: 1200.0,
    };
    let bodies = bodies();
    let systems: Vec<_> = bodies
        .iter()
        .map(|b| SeatSystem::new(b.clone(), 8.1, Some(cushion)).unwrap())
        .collect();
    let suspended: Vec<_> = systems
        .iter()
        .map(|s| s.clone().with_suspension(Some(suspension)))
        .collect();
    // Input weights on the grid's nodes for the amplitude iteration's sums (any positive ones).
    let d: Vec<f64> = grid
        .frequency_hz()
        .iter()
        .map(|f| 1e-3 / (1.0 + f * f * f * f))
        .collect();
    let q: Vec<f64> = grid.frequency_hz().iter().map(|f| 0.1 / (1.0 + 0.01 * f * f)).collect();
    let mut group = c.benchmark_group("frequency_suspension");
    group.throughput(Throughput::Elements((BODIES * POINTS) as u64));
    group.bench_function("magnitudes_floor", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for body in &bodies {
                black_box(kernel.magnitudes_sq(body, 8.1, &cushion));
            }
        })
    });
    group.bench_function("magnitudes_suspended", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for body in &bodies {
                black_box(kernel.suspended_magnitudes_sq(body, 8.1, &cushion, &suspension));
            }
        })
    });
    group.bench_function("peaks_floor", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for s in &systems {
                let (m, t) = kernel.magnitudes_sq(s.body(), 8.1, &cushion);
                black_box(Response::locate_sq(s, &grid, m, t));
            }
        })
    });
    group.bench_function("peaks_suspended", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for s in &suspended {
                let (m, t) = kernel.suspended_magnitudes_sq(s.body(), 8.1, &cushion, &suspension);
                black_box(Response::locate_sq(s, &grid, m, t));
            }
        })
    });
    group.bench_function("curve_floor", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        let mut curve = Curve::default();
        b.iter(|| {
            for body in &bodies {
                kernel.evaluate(body, 8.1, Some(&cushion), &mut curve);
                black_box(&curve);
            }
        })
    });
    group.bench_function("curve_suspended", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        let mut curve = Curve::default();
        b.iter(|| {
            for body in &bodies {
                kernel.evaluate(body, 8.1, Some(&cushion), &mut curve);
                kernel.suspend(&suspension, &mut curve);
                black_box(&curve);
            }
        })
    });
    // One amplitude step per body: the kernel keeps each body's basis while its cushion changes,
    // so the body changes every call here (the basis is recomputed, as for a new occupant).
    group.bench_function("input_sums_floor", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for body in &bodies {
                black_box(kernel.strain_and_seat_sums(body, &cushion, &d, &q));
            }
        })
    });
    group.bench_function("input_sums_suspended", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for body in &bodies {
                black_box(kernel.mount_and_sum(body, 8.1, Some(&cushion), &suspension, (&d, &q)));
            }
        })
    });
    // Four amplitude steps per body (the cushion's constants change, the body's basis is kept):
    // throughput counts every step's points.
    let steps: Vec<Cushion> = [1.0, 1.05, 1.1, 1.15]
        .iter()
        .map(|f| {
            let law = FractionalZener::new(40_000.0 * f, 0.4, 0.02, 16_000.0 * f, 4603.0).unwrap();
            Cushion::new(0.1, 0.111, law).unwrap()
        })
        .collect();
    group.throughput(Throughput::Elements((steps.len() * BODIES * POINTS) as u64));
    group.bench_function("amplitude_steps_floor", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for body in &bodies {
                for c in &steps {
                    black_box(kernel.strain_and_seat_sums(body, c, &d, &q));
                }
            }
        })
    });
    group.bench_function("amplitude_steps_suspended", |b| {
        let mut kernel = CurveKernel::new(grid.clone());
        b.iter(|| {
            for body in &bodies {
                for c in &steps {
                    black_box(kernel.mount_and_sum(body, 8.1, Some(c), &suspension, (&d, &q)));
                }
            }
        })
    });
    group.finish();
}

criterion_group!(benches, kernel, frequency_suspension);
criterion_main!(benches);
