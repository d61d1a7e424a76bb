#!/usr/bin/env bash
# The full Monte Carlo path of `seatopt run` (sampling, operating point with the "auto" amplitude
# iteration, kernel on 256 frequencies, peak refinement, SEAT, statistics, samples.parquet) for
# studies/population.toml at N = 100 000 occupants, on 1 and 2 threads, against the same work in
# numpy (benches/montecarlo_numpy.py), in the same run on this machine. The 1-thread run also has
# its I/O thread (which mostly waits on the disk); the run pinned to one core with taskset puts
# every thread of the process on that core. Peak memory (max RSS) at
# N = 100 000 and N = 400 000 shows that memory does not grow with the sample count.
set -euo pipefail
cd "$(dirname "$0")/.."
N="${1:-100000}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
study() { sed -e "s/^size = 2000/size = $1/" studies/population.toml > "$work/pop-$1.toml"; echo "$work/pop-$1.toml"; }
run() { # threads, size, [cpu list] -> "seconds max_rss_kb" (median of REPEATS runs, peak RSS)
    local s; s="$(study "$2")"
    local pin=(); [ -n "${3:-}" ] && pin=(taskset -c "$3")
    for _ in $(seq "$REPEATS"); do
        # Every run writes into an empty folder, as the numpy run does.
        rm -rf "$work/out-$1-$2"
        /usr/bin/time -f "%e %M" -o "$work/time" "${pin[@]}" env RAYON_NUM_THREADS="$1" target/release/seatopt \
            run "$s" --out "$work/out-$1-$2" --quiet --no-plots > /dev/null
        cat "$work/time"
    done | sort -n | awk '{ t[NR] = $1; if ($2 > m) m = $2 } END { print t[int((NR + 1) / 2)], m }'
}
# This VM's timings vary from run to run (other guests share the host): every figure is the median
# of REPEATS runs.
REPEATS="${REPEATS:-5}"
read -r t1 m1 <<<"$(run 1 "$N")"
read -r t2 m2 <<<"$(run 2 "$N")"
read -r tc mc <<<"$(run 2 "$N" 0)"
read -r t4 m4 <<<"$(run 2 $((4 * N)))"
py_out="$(python3 benches/montecarlo_numpy.py "$N" --out "$work/numpy" 2>&1 || true)"
tp="$(echo "$py_out" | awk '/^seconds/ {print $2; exit}')"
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
