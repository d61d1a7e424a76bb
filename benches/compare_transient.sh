#!/usr/bin/env bash
# Times the cushion in time (nonlinear and linear, one 5-minute EM6 record at 2 kHz) in seatopt
# (criterion, benches/transient.rs) and in a numpy peer of the same scheme
# (benches/transient_numpy.py), in the same run, on this machine, and prints the ratio of time steps
# per second. The Rust bench also times the 2 000-occupant × 60 s population (rayon) and writes
# the peer's inputs to target/transient_peer_input.json.
#
# Environment: PEER_STEPS (time steps the numpy peer runs, a prefix of the record; default 60000,
# 0 = all 600 000), NUMBA_PYTHON (a python with numba installed: adds the numba peer, reported
# separately as an extra peer), SEATOPT_POPULATION_RUNS (timed population runs, default 1),
# SEATOPT_BENCH_SMOKE=1 (as .ci/run does: criterion's --quick, 20 occupants instead of 2 000 and
# 2 000 peer steps, some seconds; it checks that the bench and the peer still run and agree, not
# the speed).
# Needs: python3 with numpy (pip install numpy).
set -euo pipefail
cd "$(dirname "$0")/.."
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
rust_log=$(mktemp)
peer_log=$(mktemp)
trap 'rm -f "$rust_log" "$peer_log"' EXIT
crit_args=(--noplot)
peer_args=()
peer_steps="${PEER_STEPS:-60000}"
if [ "${SEATOPT_BENCH_SMOKE:-0}" = 1 ]; then
    crit_args+=(--quick --nresamples 1000)
    peer_steps="${PEER_STEPS:-2000}"
    peer_args+=(--max-rel-diff 1e-8)
fi
status=0
cargo bench --bench transient -- "${crit_args[@]}" >"$rust_log" 2>&1 || status=$?
grep -E "^transient_em6|^population|thrpt|time:|peer reference|peer input" "$rust_log" || true
if [ "$status" -ne 0 ]; then
    echo "cargo bench failed (exit $status):"
    tail -30 "$rust_log"
    exit "$status"
fi
python3 benches/transient_numpy.py --steps "$peer_steps" --model both "${peer_args[@]}" | tee "$peer_log"
numba_python="${NUMBA_PYTHON:-}"
if [ -z "$numba_python" ] && python3 -c "import numba" 2>/dev/null; then
    numba_python=python3
fi
if [ -n "$numba_python" ]; then
    "$numba_python" benches/transient_numpy.py --steps 1000 --model both --numba | grep -E "EXTRA PEER|agreement with seatopt \(numba\)|whole-record|RESULT numba" \
        | sed 's/^/[extra peer] /' | tee -a "$peer_log"
else
    echo "(no numba: set NUMBA_PYTHON to a python with numba to add the extra, compiled peer)"
fi
# criterion's median throughput ("thrpt: [low median high]"), in elements/s.
rust_rate() {
    awk -v id="transient_em6_300s_2khz/$1_one_thread" '
        $0 ~ "^" id { found = 1 }
        found && /thrpt:/ {
            gsub(/[\[\]]/, ""); v = $4; u = $5
            f = (u ~ /^Gelem/) ? 1e9 : (u ~ /^Melem/) ? 1e6 : (u ~ /^Kelem/) ? 1e3 : 1
            printf "%.6e\n", v * f; exit }' "$rust_log"
}
peer_rate() { awk -v k="RESULT $1_steps_per_s" 'index($0, k) { print $NF; exit }' "$peer_log"; }
echo
echo "summary (time steps per second, one thread):"
for model in nonlinear linear; do
    rust=$(rust_rate "$model")
    numpy=$(peer_rate "numpy_$model")
    numba=$(peer_rate "numba_$model")
    line=$(awk -v r="$rust" -v p="$numpy" -v m="$model" \
        'BEGIN { printf "  %-9s seatopt %.3f M/s, numpy peer %.4f M/s: seatopt/numpy = %.0fx", m, r / 1e6, p / 1e6, r / p }')
    if [ -n "$numba" ]; then
        line+=$(awk -v r="$rust" -v p="$numba" 'BEGIN { printf "; extra peer numba %.3f M/s: seatopt/numba = %.2fx", p / 1e6, r / p }')
    fi
    echo "$line"
done
grep -E "^population" "$rust_log" | sed 's/^/  /' || true
