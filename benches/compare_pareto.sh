#!/usr/bin/env bash
# One robust Pareto study — 100 designs × 100 generations × 200 occupants × 256 frequencies —
# in seatopt (studies/pareto.toml with that budget) and in pymoo's NSGA-II on the same objective
# computed in numpy (benches/pareto_pymoo.py, evaluating seatopt's own 200 occupants), in the same
# run. Both report the hypervolume of their final population's front at the reference point
# (300 kg, 1.2, 1.2 kg).
#
# SEATOPT_BENCH_SMOKE=1 (as .ci/run does): 8 designs × 3 generations on both sides, a few seconds,
# and the peer's objective checked against seatopt's front on the same occupants
# (pareto_pymoo.py --check-front); it checks that the script and both sides still run, not the speed.
set -euo pipefail
cd "$(dirname "$0")/.."
smoke="${SEATOPT_BENCH_SMOKE:-0}"
if [ "$smoke" = 1 ]; then POP="${POP:-8}"; GEN="${GEN:-3}"; else POP="${POP:-100}"; GEN="${GEN:-100}"; fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet
seatopt="${CARGO_TARGET_DIR:-target}/release/seatopt"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
# The copies live outside studies/: their includes (`from = "foams/pu40.toml"`, relative to the
# study file) are made absolute so that they still name the shipped library files.
absolute_includes="s|^from = \"|from = \"$PWD/studies/|"
sed -e "s/^population = 40/population = $POP/" -e "s/^generations = 25/generations = $GEN\nreference_point = [300.0, 1.2, 1.2]/" \
    -e "$absolute_includes" studies/pareto.toml > "$work/pareto.toml"
/usr/bin/time -f "%e" -o "$work/t" "$seatopt" run "$work/pareto.toml" --out "$work/seatopt" --quiet --no-plots > /dev/null
ts="$(cat "$work/t")"
hs="$(python3 -c "import polars as pl; print(pl.read_parquet('$work/seatopt/generations.parquet')['hypervolume'][-1])")"
# seatopt's first 200 occupants of the study seed are the pareto study's population.
sed -e 's/^size = 2000/size = 200/' -e "$absolute_includes" studies/population.toml > "$work/pop.toml"
"$seatopt" run "$work/pop.toml" --out "$work/pop" --quiet --no-plots > /dev/null
if ! /usr/bin/time -f "%e" -o "$work/tp" python3 benches/pareto_pymoo.py --pop "$POP" --gen "$GEN" --ref 300,1.2,1.2 \
    --occupants-from "$work/pop/samples.parquet" --out "$work/pymoo" > "$work/pymoo.log" 2>&1; then
    cat "$work/pymoo.log" >&2
    echo "benches/pareto_pymoo.py failed" >&2
    exit 1
fi
tp="$(cat "$work/tp")"
hp="$(awk '/^hypervolume/ {print $2; exit}' "$work/pymoo.log")"
if [ -z "$hp" ]; then
    cat "$work/pymoo.log" >&2
    echo "benches/pareto_pymoo.py printed no hypervolume" >&2
    exit 1
fi
echo "seatopt NSGA-II: $ts s, final front hypervolume $hs"
echo "pymoo NSGA-II  : $tp s, final front hypervolume $hp"
python3 -c "print(f'seatopt is {float($tp)/float($ts):.1f}x faster; hypervolume ratio seatopt/pymoo {float($hs)/float($hp):.4f}')"
if [ "$smoke" = 1 ]; then
    # The same objective on both sides: the peer evaluates seatopt's final front on seatopt's
    # occupants and must find seatopt's objectives (p95 to seatopt's quantile sketch, 1e-4).
    python3 benches/pareto_pymoo.py --occupants-from "$work/pop/samples.parquet" \
        --check-front "$work/seatopt/front.parquet" --strict
fi
