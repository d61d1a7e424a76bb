#!/usr/bin/env bash
# The full Monte Carlo path of `seatopt run` (sampling, operating point with the "auto" amplitude
# iteration, kernel on 256 frequencies, peak refinement, SEAT, statistics, samples.parquet) for
# studies/population.toml at N = 100 000 occupants, on 1 and 2 threads, against the same work in
# numpy (benches/montecarlo_numpy.py), in the same run on this machine. The 1-thread run also has
# its I/O thread (which mostly waits on the disk); the run pinned to one core with taskset puts
# every thread of the process on that core. Peak memory (max RSS) at
# N = 100 000 and N = 400 000 shows that memory does not grow with the sample count.
#
# SEATOPT_BENCH_SMOKE=1 (as .ci/run does): N = 1000 by default and one run of each, a few seconds;
# it checks that the script, seatopt and the peer still run on the shipped study, not the speed.
set -euo pipefail
shopt -s inherit_errexit
cd "$(dirname "$0")/.."
smoke="${SEATOPT_BENCH_SMOKE:-0}"
if [ "$smoke" = 1 ]; then N="${1:-1000}"; REPEATS="${REPEATS:-1}"; else N="${1:-100000}"; fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet
seatopt="${CARGO_TARGET_DIR:-target}/release/seatopt"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
# The copy lives outside studies/: its includes (`from = "foams/pu40.toml"`, relative to the study
# file) are made absolute so that they still name the shipped library files.
study() {
    sed -e "s/^size = 2000/size = $1/" -e "s|^from = \"|from = \"$PWD/studies/|" studies/population.toml > "$work/pop-$1.toml"
    echo "$work/pop-$1.toml"
}
run() { # threads, size, [cpu list] -> "seconds max_rss_kb" (median of REPEATS runs, peak RSS)
    local s; s="$(study "$2")"
    local pin=(); [ -n "${3:-}" ] && pin=(taskset -c "$3")
    for _ in $(seq "$REPEATS"); do
        # Every run writes into an empty folder, as the numpy run does.
        rm -rf "$work/out-$1-$2"
        if ! /usr/bin/time -f "%e %M" -o "$work/time" "${pin[@]}" env RAYON_NUM_THREADS="$1" "$seatopt" \
            run "$s" --out "$work/out-$1-$2" --quiet --no-plots > /dev/null; then
            echo "seatopt run $s failed" >&2
            exit 1
        fi
        cat "$work/time"
    done | sort -n | awk '{ t[NR] = $1; if ($2 > m) m = $2 } END { print t[int((NR + 1) / 2)], m }'
}
# This VM's timings vary from run to run (other guests share the host): every figure is the median
# of REPEATS runs.
REPEATS="${REPEATS:-5}"
# (An assignment, so that a failed run stops the script: `read <<<"$(…)"` would hide its status.)
r="$(run 1 "$N")"; read -r t1 m1 <<<"$r"
r="$(run 2 "$N")"; read -r t2 m2 <<<"$r"
r="$(run 2 "$N" 0)"; read -r tc mc <<<"$r"
r="$(run 2 $((4 * N)))"; read -r t4 m4 <<<"$r"
# The peer reads the shipped study itself (benches/study_toml.py resolves its includes).
if ! py_out="$(python3 benches/montecarlo_numpy.py "$N" --out "$work/numpy" 2>&1)"; then
    echo "$py_out" >&2
    echo "benches/montecarlo_numpy.py failed" >&2
    exit 1
fi
tp="$(echo "$py_out" | awk '/^seconds/ {print $2; exit}')"
if [ -z "$tp" ]; then
    echo "$py_out" >&2
    echo "benches/montecarlo_numpy.py printed no time" >&2
    exit 1
fi
if [ "$smoke" = 1 ]; then
    # Both sides on the same occupants: the peer replays seatopt's samples and must agree with them.
    python3 benches/montecarlo_numpy.py --replay "$work/out-1-$N/samples.parquet" --strict
fi
python3 - "$N" "$t1" "$t2" "$t4" "$m1" "$m2" "$m4" "${tp:-nan}" "$tc" <<'PY'
import sys
n, t1, t2, t4, m1, m2, m4, tp, tc = sys.argv[1:]
n = int(n); t1, t2, t4, tp, tc = map(float, (t1, t2, t4, tp, tc)); m1, m2, m4 = (int(x) / 1024 for x in (m1, m2, m4))
print(f"seatopt, 1 thread : {t1:6.2f} s  {n / t1:9.0f} samples/s  max RSS {m1:6.1f} MiB")
print(f"seatopt, 2 threads: {t2:6.2f} s  {n / t2:9.0f} samples/s  max RSS {m2:6.1f} MiB  speed-up {t1 / t2:.2f}x")
print(f"seatopt, 2 threads pinned to 1 core (taskset): {tc:6.2f} s  (1 core -> 2 cores: {tc / t2:.2f}x)")
print(f"seatopt, 2 threads, N = {4 * n}: {t4:6.2f} s  max RSS {m4:6.1f} MiB (4x the samples)")
print(f"numpy             : {tp:6.2f} s  {n / tp:9.0f} samples/s")
print(f"seatopt (2 threads) / numpy: {tp / t2:.1f}x faster end to end")
PY
