#!/usr/bin/env bash
# 1 -> 2 MPI ranks of one thread each, in the same run, on this machine: a time-domain monte-carlo
# (studies/suspension_exposure.toml: 6 designs x 300 occupants, suspension, exposure) and a
# time-domain pareto search (studies/pareto_pothole.toml: 20 candidates x 10 generations x 48
# occupants, nonlinear cushion, shocks). Runs alternate (1, 2, 1, 2, ...), each into an empty
# folder; it prints each run's wall time (mpirun included) and rank 0's time ("done in"), the
# medians, the speed-up, and rank 0's traffic line of the last 2-rank run (pieces or candidates
# handed out, bytes per message each way, seconds in MPI calls), and checks that the 2-rank
# results are the bytes of the 1-rank ones.
#
# Needs: seatopt built with MPI (`cargo build --release --features mpi`; Debian: openmpi-bin,
# libopenmpi-dev, libclang-dev) and mpirun on PATH. Environment: SEATOPT_MPI_BIN (default
# target/release/seatopt), MPI_BENCH_RUNS (runs per rank count, default 3), SEATOPT_BENCH_SMOKE=1
# (as .ci/run does: tiny copies of the studies, one run each; checks that the script works and the
# bytes agree, not the speed).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
bin="${SEATOPT_MPI_BIN:-target/release/seatopt}"
bin="$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")"
runs="${MPI_BENCH_RUNS:-3}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
if [[ $(id -u) -eq 0 ]]; then
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; $(mpirun --version | head -1)"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

# A copy of a shipped study (its includes made absolute), sizes replaced in smoke mode.
copy() {
    local name="$1"; shift
    sed -e "s#^from = \"#from = \"$root/studies/#" "$@" "studies/$name.toml" > "$work/$name.toml"
}
if [[ "${SEATOPT_BENCH_SMOKE:-0}" = 1 ]]; then
    runs=1
    copy suspension_exposure -e 's/^size = 300/size = 12/'
    copy pareto_pothole -e 's/^size = 48/size = 6/' -e 's/^generations = 10/generations = 2/' -e 's/^population = 20/population = 8/'
else
    copy suspension_exposure
    copy pareto_pothole
fi

median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

bench() {
    local name="$1"; shift
    local files=("$@")
    : >"$work/$name.1.times"; : >"$work/$name.2.times"
    for run in $(seq 1 "$runs"); do
        for n in 1 2; do
            local out="$work/$name-n$n"
            rm -rf "$out"
            local t0 t1
            t0=$(date +%s.%N)
            RAYON_NUM_THREADS=1 mpirun --oversubscribe --bind-to none -n "$n" "$bin" run "$work/$name.toml" \
                --out "$out" --no-plots >"$work/$name-n$n.log" 2>&1 \
                || { cat "$work/$name-n$n.log"; echo "mpirun -n $n of $name failed"; exit 1; }
            t1=$(date +%s.%N)
            local wall done_s
            wall=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
            done_s=$(tr '\r' '\n' <"$work/$name-n$n.log" | grep -o 'done in [0-9.]* s' | tail -1 | awk '{ print $3 }')
            echo "$name run $run, $n rank(s) x 1 thread: wall ${wall} s, rank 0 ${done_s:-?} s"
            echo "$wall" >>"$work/$name.$n.times"
        done
        for f in "${files[@]}"; do
            cmp -s "$work/$name-n1/$f" "$work/$name-n2/$f" \
                || { echo "$name: $f of 2 ranks differs from 1 rank"; exit 1; }
        done
    done
    local m1 m2
    m1=$(median <"$work/$name.1.times")
    m2=$(median <"$work/$name.2.times")
    echo "$name: median wall 1 rank ${m1} s, 2 ranks ${m2} s: $(awk -v a="$m1" -v b="$m2" 'BEGIN { printf "%.2f", a / b }')x" \
        "(results byte-identical in every run)"
    tr '\r' '\n' <"$work/$name-n2.log" | grep '^MPI:' | sed "s/^/$name, last 2-rank run: /" || true
}

bench suspension_exposure samples.parquet designs.parquet
bench pareto_pothole front.parquet archive.parquet generations.parquet
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
