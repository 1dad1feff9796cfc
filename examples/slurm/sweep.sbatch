#!/usr/bin/env bash
# One shard of a rockjoint sweep, as a task of a Slurm job array:
#
#   sbatch --array=0-7 examples/slurm/sweep.sbatch PLAN.toml OUT_DIR
#
# Task i runs shard i+1 of SLURM_ARRAY_TASK_COUNT into OUT_DIR/shard-(i+1) (`rockjoint
# sweep --shard K/N`: every N-th chain of cycles or specimen's direct tests, in plan order).
# A task that was stopped (cancelled, pre-empted, out of time) resumes where it stopped
# when it runs again: finished runs are kept in OUT_DIR/shard-K/results and not redone. To
# rerun one task of an array of N alone, give the count: ROCKJOINT_SHARDS=N sbatch
# --array=i ... (a one-task array has a task count of 1). merge.sbatch joins the shards.
# ROCKJOINT names the binary (default: rockjoint on PATH).
#SBATCH --job-name=rockjoint-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=rockjoint-sweep-%A_%a.out
set -euo pipefail
plan=${1:?usage: sbatch --array=0-N1 sweep.sbatch PLAN.toml OUT_DIR}
out=${2:?usage: sbatch --array=0-N1 sweep.sbatch PLAN.toml OUT_DIR}
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=0-(N-1)}"
k=$((SLURM_ARRAY_TASK_ID + 1))
n=${ROCKJOINT_SHARDS:-$SLURM_ARRAY_TASK_COUNT}
mkdir -p "$out"
exec "${ROCKJOINT:-rockjoint}" sweep --plan "$plan" --out "$out/shard-$k" --shard "$k/$n" \
    --threads "${SLURM_CPUS_PER_TASK:-1}"
