#!/bin/bash
# One shard of a floecrack ensemble per task of a SLURM job array.
#
#   sbatch --array=0-(K-1) examples/slurm/ensemble.sbatch CONFIG SAMPLES SEED OUTDIR [floecrack arguments...]
#
# Task t of K runs `floecrack ensemble CONFIG --samples SAMPLES --seed SEED --shard (t+1)/K`
# into OUTDIR/shard-t. CONFIG is a TOML file, or `-` for the paper's section 3.3 setup; the
# extra arguments go to floecrack as they are (e.g. --set mesh.nx=100 --variant most-vertical).
# When every task has finished, combine the shards:
#
#   floecrack merge OUTDIR/shard-* --out OUTDIR/merged
#
# The floecrack binary: $FLOECRACK if set (sbatch passes the submitting shell's environment
# on by default), else `floecrack` on the PATH (e.g. after `cargo install --path .`).
#
# K is the number of tasks of the array (SLURM_ARRAY_TASK_COUNT). To rerun some tasks of a
# K-task array alone (say task 3 of 10 after a node failure), give K explicitly:
#   FLOECRACK_SHARDS=10 sbatch --array=3 examples/slurm/ensemble.sbatch ...
# A rerun continues the shard where it stopped: finished floes are kept.
#
# Each task computes its floes on --cpus-per-task threads (one floe per thread).
#SBATCH --job-name=floecrack-ensemble
#SBATCH --cpus-per-task=1
#SBATCH --output=floecrack-ensemble-%A_%a.log
set -euo pipefail

if [ $# -lt 4 ]; then
    echo "usage: sbatch --array=0-(K-1) $0 CONFIG SAMPLES SEED OUTDIR [floecrack arguments...]" >&2
    exit 2
fi
config=$1 samples=$2 seed=$3 outdir=$4
shift 4

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    echo "error: not a task of a job array; submit with sbatch --array=0-(K-1)" >&2
    exit 2
fi
task=$SLURM_ARRAY_TASK_ID
if [ -n "${FLOECRACK_SHARDS:-}" ]; then
    shards=$FLOECRACK_SHARDS
else
    shards=${SLURM_ARRAY_TASK_COUNT:?SLURM did not set SLURM_ARRAY_TASK_COUNT}
    if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != $((shards - 1)) ]; then
        echo "error: the array must be 0-$((shards - 1)) (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?});" \
             "to rerun single tasks set FLOECRACK_SHARDS to the full number of shards" >&2
        exit 2
    fi
fi
if [ "$task" -ge "$shards" ]; then
    echo "error: task $task does not exist in an ensemble of $shards shards" >&2
    exit 2
fi

floecrack=${FLOECRACK:-$(command -v floecrack || true)}
if [ -z "$floecrack" ] || [ ! -x "$floecrack" ]; then
    echo "error: no floecrack binary: set FLOECRACK=/path/to/floecrack or put floecrack on the PATH" >&2
    exit 2
fi

config_args=()
if [ "$config" != "-" ]; then
    config_args=("$config")
fi

echo "floecrack shard $((task + 1))/$shards of $samples floes (seed $seed) on $(hostname), ${SLURM_CPUS_PER_TASK:-1} threads"
exec "$floecrack" ensemble "${config_args[@]}" \
    --samples "$samples" --seed "$seed" \
    --shard "$((task + 1))/$shards" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --out "$outdir/shard-$task" \
    "$@"
