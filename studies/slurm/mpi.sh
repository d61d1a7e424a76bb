#!/usr/bin/env bash
# One seatopt study on one Slurm allocation of several nodes, through MPI. seatopt must be built
# with the MPI feature (`cargo build --release --features mpi`; Debian: openmpi-bin,
# libopenmpi-dev, libclang-dev). Submit from the repository root:
#
#     sbatch --nodes=16 studies/slurm/mpi.sh studies/pareto.toml results/pareto
#
# One rank per node using all of the node's cores (--ntasks-per-node=1 and --cpus-per-task: set
# them to your nodes, e.g. --cpus-per-task=64). Rank 0 runs the study as one process would
# (folds, writes results/..., checkpoints, prints the summary and a line on the MPI traffic to
# the job's output); the other ranks evaluate the pieces it hands out.
# The results are the bytes of a single-process run whatever the number of nodes.
#
# Every start is `--resume`, which is idempotent: with nothing to resume it starts afresh, with a
# checkpoint it continues (with however many nodes this allocation has), and on a finished run it
# exits 0 without touching the results. So a job that is preempted, reaches its time limit or is
# requeued (the job asks for --requeue) simply continues when it runs again. scancel and the time
# limit send SIGTERM to every rank: rank 0 checkpoints and exits 130 well within Slurm's KillWait.
#
# Launcher: `srun --mpi=pmix` (Slurm's PMIx plugin), or Open MPI's `mpirun`, which reads the
# allocation itself, with SEATOPT_MPI_LAUNCH=mpirun (where srun has no PMIx). SEATOPT_BIN names
# the seatopt binary (default target/release/seatopt).
#SBATCH --job-name=seatopt-mpi
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=2
#SBATCH --requeue
#SBATCH --output=seatopt-mpi-%j.out
set -euo pipefail
study="${1:?usage: mpi.sh STUDY.toml OUT_DIR}"
out="${2:?usage: mpi.sh STUDY.toml OUT_DIR}"
: "${SLURM_JOB_ID:?run this script with sbatch (it needs a Slurm allocation)}"
bin="${SEATOPT_BIN:-target/release/seatopt}"
# Each rank's threads: the cores Slurm gave its task.
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
args=(run "$study" --out "$out" --resume)
case "${SEATOPT_MPI_LAUNCH:-srun}" in
    srun) exec srun --mpi=pmix --kill-on-bad-exit=1 "$bin" "${args[@]}" ;;
    mpirun) exec mpirun --bind-to none "$bin" "${args[@]}" ;;
    *) echo "SEATOPT_MPI_LAUNCH must be srun or mpirun, not ${SEATOPT_MPI_LAUNCH}" >&2; exit 64 ;;
esac
