#!/usr/bin/env bash
# Slurm job array: one seatopt shard per array task. Submit from the repository root:
#
#     sbatch --array=0-7 studies/slurm/array.sh studies/population.toml results/population
#     # when every task is done:
#     target/release/seatopt merge results/population
#
# Each task evaluates a deterministic, contiguous slice of the study's blocks
# (--shard I/N with I = SLURM_ARRAY_TASK_ID, N = SLURM_ARRAY_TASK_COUNT) and writes
# OUT/samples/part-I-of-N.parquet; `seatopt merge OUT` recomputes designs.parquet exactly as a
# single process would. Every task runs with --resume, which is idempotent: with nothing to resume
# it starts afresh, with a checkpoint it continues, and on a finished shard it exits 0 ("already
# complete") without touching its files. So a task that is preempted, hits its time limit or is
# requeued after it finished (the job asks for --requeue) simply runs again and ends with the same
# part; nothing has to be re-submitted by hand. (SEATOPT_RESUME, which once switched --resume on, is
# no longer needed and is ignored.)
#SBATCH --job-name=seatopt
#SBATCH --cpus-per-task=2
#SBATCH --requeue
#SBATCH --output=seatopt-%A_%a.out
set -euo pipefail
study="${1:?usage: array.sh STUDY.toml OUT_DIR}"
out="${2:?usage: array.sh STUDY.toml OUT_DIR}"
: "${SLURM_ARRAY_TASK_ID:?run this script as a Slurm job array (sbatch --array=0-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?run this script as a Slurm job array (sbatch --array=0-N)}"
bin="${SEATOPT_BIN:-target/release/seatopt}"
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-2}"
exec "$bin" run "$study" --out "$out" --quiet --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" --resume
