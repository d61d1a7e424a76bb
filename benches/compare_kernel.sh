#!/usr/bin/env bash
# Times the Eq. 13 kernel in seatopt (criterion) and in numpy, in the same run, on this machine.
# SEATOPT_BENCH_SMOKE=1 (as .ci/run does): criterion's --quick, a few seconds; it checks that the
# bench and the peer still run, not the speed.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores"
crit_args=(--noplot)
[ "${SEATOPT_BENCH_SMOKE:-0}" = 1 ] && crit_args+=(--quick --nresamples 1000)
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
# The Eq. 13 group only (the group frequency_suspension compares the suspended passes, not numpy).
if ! cargo bench --bench kernel -- eq13_kernel "${crit_args[@]}" >"$log" 2>&1; then
    tail -30 "$log"
    echo "cargo bench --bench kernel failed" >&2
    exit 1
fi
grep -E "eq13_kernel|thrpt" "$log"
python3 benches/kernel_numpy.py
