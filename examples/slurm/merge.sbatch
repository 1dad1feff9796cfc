#!/usr/bin/env bash
# Joins the shards of a sweep (sweep.sbatch) into OUT_DIR/merged: its table.csv is
# byte-identical to the unsharded sweep's. Submit it to run after the array:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID examples/slurm/merge.sbatch OUT_DIR
#
# `rockjoint sweep merge` refuses an incomplete set of shards, naming what is missing.
#SBATCH --job-name=rockjoint-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=rockjoint-merge-%j.out
set -euo pipefail
out=${1:?usage: sbatch merge.sbatch OUT_DIR}
shopt -s nullglob
shards=("$out"/shard-*)
[ ${#shards[@]} -gt 0 ] || { echo "$out: no shard-* directories" >&2; exit 2; }
exec "${ROCKJOINT:-rockjoint}" sweep merge --out "$out/merged" "${shards[@]}"
