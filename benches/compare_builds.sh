#!/usr/bin/env bash
# Two builds of seatopt on the same work, interleaved, in one run on this machine: the Monte Carlo
# path of benches/compare_montecarlo.sh (studies/population.toml at N occupants, 2 threads, Parquet
# included) and the Pareto search of benches/compare_pareto.sh (100 designs × 100 generations ×
# 200 occupants). For checking that a change of structure costs no speed: run it with the binary
# from before the change and the one after; the runs alternate (A B A B …) so that a slow spell of
# the host hits both, and each figure is the median of REPEATS runs.
#
# Usage: benches/compare_builds.sh OLD_BINARY NEW_BINARY [N]
# SEATOPT_BENCH_SMOKE=1 (as .ci/run does, with the same binary twice): N = 1000, an 8 × 3 Pareto
# search and one run of each, a few seconds; it checks that the script still runs, not the speed.
set -euo pipefail
cd "$(dirname "$0")/.."
old="${1:?usage: compare_builds.sh OLD_BINARY NEW_BINARY [N]}"
new="${2:?usage: compare_builds.sh OLD_BINARY NEW_BINARY [N]}"
if [ "${SEATOPT_BENCH_SMOKE:-0}" = 1 ]; then
    N="${3:-1000}"; REPEATS="${REPEATS:-1}"; POP=8; GEN=3
else
    N="${3:-100000}"; REPEATS="${REPEATS:-7}"; POP=100; GEN=100
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
# The copies live outside studies/: their includes (`from = "foams/pu40.toml"`, relative to the
# study file) are made absolute so that they still name the shipped library files.
absolute_includes="s|^from = \"|from = \"$PWD/studies/|"
sed -e "s/^size = 2000/size = $N/" -e "$absolute_includes" studies/population.toml > "$work/mc.toml"
sed -e "s/^population = 40/population = $POP/" -e "s/^generations = 25/generations = $GEN\nreference_point = [300.0, 1.2, 1.2]/" \
    -e "$absolute_includes" studies/pareto.toml > "$work/pareto.toml"
once() { # binary, study -> seconds
    rm -rf "$work/out"
    if ! /usr/bin/time -f "%e" -o "$work/t" env RAYON_NUM_THREADS=2 "$1" run "$2" --out "$work/out" --quiet --no-plots > /dev/null; then
        echo "$1 run $2 failed" >&2
        exit 1
    fi
    cat "$work/t"
}
median() { sort -n | awk '{ t[NR] = $1 } END { print t[int((NR + 1) / 2)] }'; }
for study in mc pareto; do
    : > "$work/old-$study"; : > "$work/new-$study"
    for _ in $(seq "$REPEATS"); do
        t="$(once "$old" "$work/$study.toml")"; echo "$t" >> "$work/old-$study"
        t="$(once "$new" "$work/$study.toml")"; echo "$t" >> "$work/new-$study"
    done
    a="$(median < "$work/old-$study")"; b="$(median < "$work/new-$study")"
    python3 -c "print(f'$study: old {float($a):.3f} s, new {float($b):.3f} s (medians of $REPEATS), new/old {float($b)/float($a):.3f}')"
done
