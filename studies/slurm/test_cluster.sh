#!/usr/bin/env bash
# Runs a monte-carlo study as a Slurm job array of 4 shards on a single-node cluster started here
# (Debian's slurm-wlm with munge), requeues one task after it finished (it must run again, find its
# shard already complete and leave its part as it was), merges the shards and checks that
# designs.parquet is identical to a single-process run. Where the cluster cannot be installed or
# started, it says so LOUDLY and runs the same 4 tasks (studies/slurm/array.sh) as local processes
# instead, so the sharding itself is still checked, with the requeue simulated: one task killed in
# its first second and started again, and one finished task run a second time.
#
# Then, when SEATOPT_MPI_BIN names a seatopt built with `--features mpi`, it runs the same study
# as one MPI job of 2 tasks through studies/slurm/mpi.sh and checks its bytes too.
#
# Usage (from the repository root, as root, after `cargo build --release`):
#     studies/slurm/test_cluster.sh
#     SEATOPT_MPI_BIN=target/release/seatopt studies/slurm/test_cluster.sh   # built with --features mpi
set -euo pipefail
cd "$(dirname "$0")/../.."
bin="$PWD/target/release/seatopt"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
study="$work/doe.toml"
# The copy lives elsewhere: its `from = "..."` (foam and population files) point back here.
sed -e 's/^size = 300/size = 120/' -e "s#^from = \"#from = \"$PWD/studies/#" studies/doe.toml > "$study"

"$bin" run "$study" --out "$work/single" --quiet >/dev/null

loud() {
    echo "################################################################################" >&2
    echo "## SLURM CLUSTER NOT AVAILABLE: $*" >&2
    echo "## The job-array test did NOT run on Slurm; running the 4 shards as local processes." >&2
    echo "################################################################################" >&2
}

start_cluster() {
    if ! command -v sbatch >/dev/null 2>&1; then
        if [[ $(id -u) -ne 0 ]] || ! command -v apt-get >/dev/null 2>&1; then
            echo "sbatch missing and cannot install slurm-wlm (need root and apt-get)"; return 1
        fi
        # A brand-new machine has no package lists yet.
        DEBIAN_FRONTEND=noninteractive timeout 300 apt-get update -qq >/dev/null 2>&1 || true
        DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1 \
            || { echo "apt-get install slurm-wlm munge failed"; return 1; }
    fi
    local host; host="$(hostname -s)"
    mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /etc/munge
    if [[ ! -s /etc/munge/munge.key ]]; then
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    fi
    chown -R munge:munge /etc/munge /run/munge 2>/dev/null || true
    chmod 400 /etc/munge/munge.key
    pgrep -x munged >/dev/null || sudo_munge
    cat > /etc/slurm/slurm.conf <<CONF
ClusterName=seatopt-test
SlurmctldHost=$host
MpiDefault=none
ProctrackType=proctrack/linuxproc
ReturnToService=2
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmdSpoolDir=/var/spool/slurmd
StateSaveLocation=/var/spool/slurmctld
SlurmUser=root
SwitchType=switch/none
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AuthType=auth/munge
CredType=cred/munge
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    pgrep -x slurmctld >/dev/null || slurmctld || { echo "slurmctld did not start"; return 1; }
    pgrep -x slurmd >/dev/null || slurmd || { echo "slurmd did not start"; return 1; }
    for _ in $(seq 1 30); do
        if sinfo -h -o %T 2>/dev/null | grep -qE 'idle|mixed|alloc'; then return 0; fi
        scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true
        sleep 1
    done
    echo "the node never became idle: $(sinfo -h 2>&1 | head -1)"; return 1
}

sudo_munge() {
    if id munge >/dev/null 2>&1; then
        su -s /bin/sh munge -c munged 2>/dev/null || munged --force 2>/dev/null
    else
        munged --force 2>/dev/null
    fi
}

# The part of task 1, before and after it runs a second time: same bytes, same modification time.
part="$work/sharded/samples/part-1-of-4.parquet"
remember_part() {
    cp -p "$part" "$work/part-1.before"
    stamp="$(stat -c %y "$part")"
}
check_part() {
    if ! cmp -s "$part" "$work/part-1.before" || [[ "$(stat -c %y "$part")" != "$stamp" ]]; then
        echo "slurm test: $1 rewrote $part" >&2
        exit 1
    fi
    echo "slurm test: $1 left its finished part untouched"
}

mode=slurm
if reason="$(start_cluster 2>&1)"; then
    echo "slurm: single-node cluster up ($(sinfo -h -o '%P %D %T' | head -1))"
    jobid="$(SEATOPT_BIN="$bin" sbatch --parsable --wait --array=0-3 --chdir="$PWD" --output="$work/slurm-%a.out" \
        studies/slurm/array.sh "$study" "$work/sharded")" \
        || { cat "$work"/slurm-*.out >&2 || true; echo "sbatch job array failed" >&2; exit 1; }
    jobid="${jobid%%$'\n'*}" && jobid="${jobid%%;*}"
    # Requeue task 1 after it finished, as a preempting scheduler would: it runs again and must end
    # COMPLETED with its part untouched.
    remember_part
    scontrol requeue "${jobid}_1" || { echo "scontrol requeue ${jobid}_1 failed" >&2; exit 1; }
    scontrol update jobid="${jobid}_1" StartTime=now >/dev/null 2>&1 || true
    state="" restarts=""
    for _ in $(seq 1 300); do
        info="$(scontrol -o show job "${jobid}_1" 2>/dev/null || true)"
        state="$(grep -o 'JobState=[A-Z_]*' <<<"$info" | head -1 || true)"
        restarts="$(grep -o 'Restarts=[0-9]*' <<<"$info" | head -1 || true)"
        if [[ -n "$restarts" && "$restarts" != Restarts=0 && "$state" != JobState=PENDING \
              && "$state" != JobState=RUNNING && "$state" != JobState=CONFIGURING ]]; then
            break
        fi
        sleep 1
    done
    if [[ "$state" != JobState=COMPLETED || -z "$restarts" || "$restarts" == Restarts=0 ]]; then
        cat "$work/slurm-1.out" >&2 || true
        echo "requeued task ${jobid}_1 did not run again to completion (${state:-no state}, ${restarts:-no restarts})" >&2
        exit 1
    fi
    check_part "requeued task ${jobid}_1"
else
    loud "$reason"
    mode=local
    export SLURM_ARRAY_TASK_COUNT=4 SEATOPT_BIN="$bin"
    # Task 3 preempted in its first second (kill -9), then started again with the others.
    SLURM_ARRAY_TASK_ID=3 studies/slurm/array.sh "$study" "$work/sharded" & victim=$!
    sleep 0.2
    kill -9 "$victim" 2>/dev/null || true
    wait "$victim" || true
    pids=()
    for i in 0 1 2 3; do
        SLURM_ARRAY_TASK_ID="$i" studies/slurm/array.sh "$study" "$work/sharded" & pids+=($!)
    done
    for p in "${pids[@]}"; do wait "$p"; done
    # Task 1 run a second time after it finished (a requeue): its part must stay as it was.
    remember_part
    SLURM_ARRAY_TASK_ID=1 studies/slurm/array.sh "$study" "$work/sharded"
    check_part "task 1 run again"
fi
"$bin" merge "$work/sharded" --quiet >/dev/null
if cmp -s "$work/single/designs.parquet" "$work/sharded/designs.parquet"; then
    echo "slurm test ($mode): merged designs.parquet of 4 shards is byte-identical to the single-process run"
else
    echo "slurm test ($mode): merged designs.parquet DIFFERS from the single-process run" >&2
    exit 1
fi

# The same study through MPI (studies/slurm/mpi.sh) with 2 tasks, when SEATOPT_MPI_BIN names a
# seatopt built with `--features mpi`: one allocation, rank 0 folding and writing, the bytes of the
# single-process run.
mpi_bin="${SEATOPT_MPI_BIN:-}"
if [[ -z "$mpi_bin" ]]; then
    echo "slurm test: SEATOPT_MPI_BIN not set, the MPI job (studies/slurm/mpi.sh) was not run"
    exit 0
fi
mpi_bin="$(cd "$(dirname "$mpi_bin")" && pwd)/$(basename "$mpi_bin")"
if [[ $(id -u) -eq 0 ]]; then
    # Open MPI refuses to run as root unless told (CI runs as root).
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
if [[ "$mode" == slurm ]]; then
    SEATOPT_BIN="$mpi_bin" sbatch --parsable --wait --nodes=1 --ntasks=2 --ntasks-per-node=2 --cpus-per-task=1 \
        --chdir="$PWD" --output="$work/mpi.out" studies/slurm/mpi.sh "$study" "$work/mpi" >/dev/null \
        || { cat "$work/mpi.out" >&2 || true; echo "sbatch studies/slurm/mpi.sh failed" >&2; exit 1; }
    launched="sbatch of studies/slurm/mpi.sh, 2 tasks (srun --mpi=pmix)"
else
    echo "## SLURM NOT AVAILABLE: studies/slurm/mpi.sh runs its mpirun launcher here, 2 ranks, without Slurm" >&2
    SLURM_JOB_ID=local SLURM_CPUS_PER_TASK=1 SEATOPT_BIN="$mpi_bin" SEATOPT_MPI_LAUNCH=mpirun \
        OMPI_MCA_rmaps_base_oversubscribe=1 studies/slurm/mpi.sh "$study" "$work/mpi" >"$work/mpi.out" 2>&1 \
        || { cat "$work/mpi.out" >&2; echo "studies/slurm/mpi.sh (mpirun) failed" >&2; exit 1; }
    launched="studies/slurm/mpi.sh with mpirun, 2 ranks (no Slurm)"
fi
if ! grep -q "^MPI: 2 ranks" "$work/mpi.out"; then
    cat "$work/mpi.out" >&2 || true
    echo "slurm test ($mode): the MPI job did not run as one job of 2 ranks" >&2
    exit 1
fi
for f in designs.parquet samples.parquet; do
    if ! cmp -s "$work/single/$f" "$work/mpi/$f"; then
        cat "$work/mpi.out" >&2 || true
        echo "slurm test ($mode): $f of the MPI job DIFFERS from the single-process run" >&2
        exit 1
    fi
done
echo "slurm test ($mode): $launched: designs.parquet and samples.parquet byte-identical to the single-process run"
