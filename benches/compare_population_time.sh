#!/usr/bin/env bash
# The time-domain population as `seatopt run` does it, whole process (sampling, operating point
# with the "auto" amplitude on the signal's lines, Eq. 13 on 256 frequencies, the simulation in time
# with its pre-roll, the seat weighting by FFT, the ISO 2631-1 metrics, statistics, Parquet), on one
# thread, against the stepper alone (criterion, `cargo bench --bench transient --
# nonlinear_one_thread`: one 5-minute EM6 record at 2 kHz, nothing but the steps), in the same run
# on this machine. Prints both rates in time steps per second and their ratio (the target of the
# README's "Time domain in a population" row: the whole process at >= 0.5x the stepper's rate).
#
# The study is studies/population_time.toml (2 000 occupants, a 60 s EM6 multisine at 1 kHz, 2
# substeps, 10 s pre-roll, nonlinear cushion), copied outside studies/ with its includes made
# absolute. Steps = simulated occupants x (record + pre-roll samples) x substeps, read from the
# study and, for the occupants, from samples.parquet (rows with a seat VDV; with no pyarrow, the
# population size).
#
# Environment: RUNS (timed `seatopt run`s, default 3; the median is reported and every run
# printed), SEATOPT_BIN (time this seatopt binary instead of the tree's target/release/seatopt, e.g.
# a copy of the build before a change, to compare builds in one session), POPULATION_STEPPER=1
# (also time the stepper-only population of benches/transient.rs, `population_2000x60s_1khz`, on
# one thread: the same 2 000 × 60 s at 1 kHz with 2 substeps, from rest, no pre-roll, 240 M steps;
# about 15 s), SEATOPT_BENCH_SMOKE=1 (as .ci/run does: criterion's --quick, 8 occupants on a 4 s
# record with a 1 s pre-roll, one run, some seconds; it checks that the script and the study still
# run, not the speed).
set -euo pipefail
shopt -s inherit_errexit
cd "$(dirname "$0")/.."
smoke="${SEATOPT_BENCH_SMOKE:-0}"
runs="${RUNS:-3}"
crit_args=(--noplot)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
study="$work/population_time.toml"
sed -e "s|^from = \"|from = \"$PWD/studies/|" studies/population_time.toml > "$study"
if [ "$smoke" = 1 ]; then
    runs=1
    crit_args+=(--quick --nresamples 1000)
    sed -i -e 's/^size = 2000/size = 8/' -e 's/^duration_s = 60.0/duration_s = 4.0/' \
        -e 's/^preroll_s = 10.0/preroll_s = 1.0/' "$study"
fi
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
cargo build --release --quiet
seatopt="${SEATOPT_BIN:-${CARGO_TARGET_DIR:-target}/release/seatopt}"

# The stepper alone.
crit_log="$work/criterion.log"
if ! cargo bench --bench transient -- nonlinear_one_thread "${crit_args[@]}" > "$crit_log" 2>&1; then
    tail -30 "$crit_log"
    echo "cargo bench failed" >&2
    exit 1
fi
stepper_rate="$(awk '
    /^transient_em6_300s_2khz\/nonlinear_one_thread/ { found = 1 }
    found && /thrpt:/ {
        gsub(/[\[\]]/, ""); v = $4; u = $5
        f = (u ~ /^Gelem/) ? 1e9 : (u ~ /^Melem/) ? 1e6 : (u ~ /^Kelem/) ? 1e3 : 1
        printf "%.6e\n", v * f; exit }' "$crit_log")"
if [ -z "$stepper_rate" ]; then
    cat "$crit_log"
    echo "no criterion throughput for transient_em6_300s_2khz/nonlinear_one_thread" >&2
    exit 1
fi
grep -E "^transient_em6_300s_2khz/nonlinear_one_thread|thrpt|time:" "$crit_log" | sed 's/^/  /'
population_rate=""
if [ "${POPULATION_STEPPER:-0}" = 1 ]; then
    pop_log="$work/population.log"
    if ! RAYON_NUM_THREADS=1 cargo bench --bench transient -- population_2000x60s_1khz > "$pop_log" 2>&1; then
        tail -30 "$pop_log"
        echo "cargo bench (population) failed" >&2
        exit 1
    fi
    grep -E "^population_" "$pop_log" | sed 's/^/  /'
    population_rate="$(awk '/^population_2000x60s_1khz/ { for (i = 1; i < NF; i++) if ($(i + 1) == "M" && $(i + 2) == "steps/s" && $(i + 3) == "per") { print $i * 1e6; exit } }' "$pop_log")"
fi

# The whole process, one thread, each run into an empty folder.
for r in $(seq "$runs"); do
    rm -rf "$work/out"
    if ! /usr/bin/time -f "%e %M" -o "$work/time" env RAYON_NUM_THREADS=1 "$seatopt" \
        run "$study" --out "$work/out" --quiet --no-plots > "$work/run.log" 2>&1; then
        cat "$work/run.log"
        echo "seatopt run $study failed" >&2
        exit 1
    fi
    read -r seconds rss < "$work/time"
    echo "seatopt run, 1 thread, run $r/$runs: $seconds s, max RSS $((rss / 1024)) MiB"
    echo "$seconds" >> "$work/seconds"
done
python3 - "$study" "$work/out/samples.parquet" "$stepper_rate" "$work/seconds" "$population_rate" <<'PY'
import math, sys, tomllib
study_path, samples_path, stepper_rate, seconds_path, population_rate = sys.argv[1:]
study = tomllib.load(open(study_path, "rb"))
signal, sim = study["signal"], study.get("simulation", {})
rate = signal["sample_rate_hz"]
samples = round(signal["duration_s"] * rate)
preroll_s = sim.get("preroll_s", "auto")
preroll = round((10.0 if preroll_s == "auto" else preroll_s) * rate)  # a multisine is periodic
substeps = max(1, math.ceil((1.0 / rate) / sim.get("max_step_s", 0.0005)))
occupants = study["population"]["size"]
try:
    import pyarrow.parquet as pq
    vdv = pq.read_table(samples_path, columns=["seat_vdv_m_s1_75"]).column(0).to_pylist()
    occupants = sum(1 for v in vdv if v is not None and math.isfinite(v))
    counted = "occupants with a seat VDV in samples.parquet"
except ImportError:
    counted = "the population size (no pyarrow to read samples.parquet)"
steps = occupants * (samples + preroll) * substeps
times = sorted(float(t) for t in open(seconds_path))
median = times[(len(times) - 1) // 2] if len(times) % 2 else 0.5 * (times[len(times) // 2 - 1] + times[len(times) // 2])
whole = steps / median
stepper = float(stepper_rate)
print(f"steps: {occupants} occupants ({counted}) x ({samples} + {preroll} pre-roll samples) x {substeps} substeps = {steps / 1e6:.1f} M")
print(f"stepper alone (criterion, 1 thread): {stepper / 1e6:.2f} M steps/s")
print(f"seatopt run, whole process, 1 thread: median {median:.2f} s of {len(times)} ({', '.join(f'{t:.2f}' for t in times)}): "
      f"{whole / 1e6:.2f} M steps/s, {median / occupants * 1e3:.2f} ms per occupant")
record_only = occupants * samples * substeps / median
print(f"whole process / stepper = {whole / stepper:.2f}x (target >= 0.5x); counting only the record's steps "
      f"(no pre-roll): {record_only / 1e6:.2f} M steps/s, {record_only / stepper:.2f}x")
if population_rate:
    population = float(population_rate)
    print(f"stepper-only population (benches/transient.rs, 1 thread): {population / 1e6:.2f} M steps/s; "
          f"whole process / it = {whole / population:.2f}x")
PY
if [ "$smoke" = 1 ]; then
    echo "(smoke mode: tiny sizes; the figures above check that the script runs, not the speed)"
fi
