#!/usr/bin/env bash
# Submits a sweep plan as a Slurm job array of SHARDS tasks and a merge that runs when all
# of them have succeeded; prints the two job ids.
#
#   examples/slurm/submit.sh PLAN.toml OUT_DIR SHARDS [extra sbatch options...]
#
# The merged table: OUT_DIR/merged/table.csv. Extra options go to both sbatch calls (e.g.
# --partition=short --time=12:00:00).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
plan=${1:?usage: submit.sh PLAN.toml OUT_DIR SHARDS [sbatch options]}
out=${2:?usage: submit.sh PLAN.toml OUT_DIR SHARDS [sbatch options]}
shards=${3:?usage: submit.sh PLAN.toml OUT_DIR SHARDS [sbatch options]}
shift 3
case $shards in '' | *[!0-9]* | 0) echo "SHARDS: a whole number >= 1, got $shards" >&2; exit 2 ;; esac
array=$(sbatch --parsable "$@" --array=0-$((shards - 1)) "$here/sweep.sbatch" "$plan" "$out")
array=${array%%;*}
merge=$(sbatch --parsable "$@" --dependency=afterok:"$array" "$here/merge.sbatch" "$out")
echo "array $array, merge ${merge%%;*}"
