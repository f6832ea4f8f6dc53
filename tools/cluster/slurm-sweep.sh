#!/usr/bin/env bash
# Run a uavsim sweep as a Slurm job array, then merge the shards in a dependent job.
#
#   tools/cluster/slurm-sweep.sh SWEEP.toml SHARDS [OUT_DIR]
#
# Run it on a login node, from a directory shared with the compute nodes (jobs start in the
# submission directory, so relative paths work). It submits:
#   1. an array job of SHARDS tasks (--array=0-(SHARDS-1)); task K runs
#        uavsim sweep SWEEP.toml --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT \
#                               --out OUT_DIR/parts/$SLURM_ARRAY_TASK_ID --resume
#      (--resume: a requeued, pre-empted or re-submitted task continues from its journal;
#      without a journal it starts afresh);
#   2. a merge job that starts once every task has succeeded (--dependency=afterok):
#        uavsim merge OUT_DIR/parts/0 ... OUT_DIR/parts/(SHARDS-1) --out OUT_DIR/merged
#      which refuses missing, unfinished or foreign parts (docs/sweep-format.md).
# OUT_DIR defaults to recordings/sweeps/<sweep file stem>; logs go to OUT_DIR/logs/.
#
# Environment:
#   UAVSIM       the uavsim binary (default: uavsim on PATH)
#   SBATCH_ARGS  extra sbatch options for both jobs, e.g.
#                "--partition=short --time=02:00:00 --cpus-per-task=8"
# Each task uses SLURM_CPUS_PER_TASK threads when set (RAYON_NUM_THREADS).
#
# This file is also the job script of both jobs: `--task SWEEP OUT_DIR` and
# `--merge SHARDS OUT_DIR` are the modes sbatch runs; you do not call them yourself.
set -euo pipefail

self="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/$(basename "${BASH_SOURCE[0]}")"
uavsim="${UAVSIM:-uavsim}"

case "${1:-}" in
  --task)
    sweep="$2" out="$3"
    : "${SLURM_ARRAY_TASK_ID:?--task runs inside a Slurm array job}"
    : "${SLURM_ARRAY_TASK_COUNT:?--task runs inside a Slurm array job}"
    if [[ -n "${SLURM_CPUS_PER_TASK:-}" ]]; then
      export RAYON_NUM_THREADS="$SLURM_CPUS_PER_TASK"
    fi
    exec "$uavsim" sweep "$sweep" \
      --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" \
      --out "$out/parts/$SLURM_ARRAY_TASK_ID" --resume
    ;;
  --merge)
    shards="$2" out="$3"
    parts=()
    for ((k = 0; k < shards; k++)); do parts+=("$out/parts/$k"); done
    exec "$uavsim" merge "${parts[@]}" --out "$out/merged"
    ;;
esac

if [[ $# -lt 2 || $# -gt 3 ]]; then
  echo "usage: $0 SWEEP.toml SHARDS [OUT_DIR]" >&2
  exit 2
fi
sweep="$1" shards="$2"
out="${3:-recordings/sweeps/$(basename "$sweep" .toml)}"
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "$0: SHARDS must be a whole number >= 1, not '$shards'" >&2
  exit 2
fi
if [[ ! -f "$sweep" ]]; then
  echo "$0: no sweep file '$sweep'" >&2
  exit 2
fi
mkdir -p "$out/logs"

# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array_id="$(sbatch --parsable ${SBATCH_ARGS:-} --job-name=uavsim-sweep \
  --array="0-$((shards - 1))" --output="$out/logs/shard-%a.log" \
  "$self" --task "$sweep" "$out")"
array_id="${array_id%%;*}" # --parsable prints jobid[;cluster]
# shellcheck disable=SC2086
merge_id="$(sbatch --parsable ${SBATCH_ARGS:-} --job-name=uavsim-sweep-merge \
  --dependency="afterok:$array_id" --output="$out/logs/merge.log" \
  "$self" --merge "$shards" "$out")"
merge_id="${merge_id%%;*}"
echo "submitted array job $array_id ($shards shards) and merge job $merge_id; merged results in $out/merged"
