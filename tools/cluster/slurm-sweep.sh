#!/usr/bin/env bash
# Run a uavsim sweep as a Slurm job array, then merge the shards in a dependent job.
#
#   tools/cluster/slurm-sweep.sh [--wait] [--cpus N] [--tasks LIST] SWEEP.toml SHARDS [OUT_DIR]
#
# Run it on a login node, in a directory shared with the compute nodes. Before submitting
# anything it checks the sweep file and SHARDS with uavsim itself (`uavsim sweep --check`:
# a bad file exits 2 here, naming the file, key, value and rule, and nothing is submitted).
# Then it submits:
#   1. an array job of SHARDS tasks (--array=0-(SHARDS-1), or --tasks LIST); task K runs
#        UAVSIM sweep SWEEP.toml --shard K/SHARDS --out OUT_DIR/parts/K --resume
#      with RAYON_NUM_THREADS = its --cpus-per-task (--cpus N, default 1), so a task uses
#      the cores Slurm gave it and no more. --resume: a requeued, pre-empted or resubmitted
#      task continues from its journal; without one it starts afresh;
#   2. a merge job that starts once every task has succeeded (--dependency=afterok), and is
#      cancelled by Slurm when a task fails or is cancelled (--kill-on-invalid-dep=yes):
#        UAVSIM merge OUT_DIR/parts/0 ... OUT_DIR/parts/(SHARDS-1) --out OUT_DIR/merged
#      which refuses missing, unfinished or foreign parts (docs/sweep-format.md).
# The binary, the sweep file, SHARDS and OUT_DIR reach the jobs as arguments (absolute
# paths), so the jobs work with --export=NONE. Logs go to OUT_DIR/logs/shard-K.log and
# merge.log, appended (--open-mode=append): a requeued task adds to its log, each run
# starting with a "== task" line.
#
# Options:
#   --wait        wait for every task and the merge, then print each one's state and exit
#                 code (and the last line of a failed task's log); exit 0 only if all
#                 succeeded, else 1
#   --cpus N      cores per task (sbatch --cpus-per-task), default 1
#   --tasks LIST  submit only these array tasks (sbatch --array syntax: 1 or 0,2 or 1-3),
#                 with a new merge job: to redo failed or cancelled tasks. The other parts
#                 stay as they are; a rerun without --tasks redoes nothing that is finished.
# OUT_DIR defaults to recordings/sweeps/<sweep file stem>.
#
# Environment:
#   UAVSIM       the uavsim binary (default: uavsim on PATH), resolved here to an absolute path
#   SBATCH_ARGS  extra sbatch options for both jobs, after this script's own (so they win),
#                e.g. "--partition=short --time=02:00:00 --export=NONE"
#   POLL_S       seconds between two looks at the jobs with --wait (default 2)
#
# Exit codes: 0 submitted (with --wait: every job succeeded); 1 with --wait, a job failed;
# 2 bad usage or a bad sweep file (nothing submitted); sbatch's own code if it fails.
#
# This file is also the job script of both jobs: `--task UAVSIM SWEEP OUT_DIR SHARDS` and
# `--merge UAVSIM SHARDS OUT_DIR` are the modes sbatch runs; you do not call them yourself.
set -euo pipefail

case "${1:-}" in
  --task)
    uavsim="$2" sweep="$3" out="$4" shards="$5"
    : "${SLURM_ARRAY_TASK_ID:?--task runs inside a Slurm array job}"
    k="$SLURM_ARRAY_TASK_ID"
    export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
    echo "== task $k (shard $k/$shards), job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}," \
      "$RAYON_NUM_THREADS thread(s), $(date -u +%Y-%m-%dT%H:%M:%SZ) on $(hostname)"
    exec "$uavsim" sweep "$sweep" --shard "$k/$shards" --out "$out/parts/$k" --resume
    ;;
  --merge)
    uavsim="$2" shards="$3" out="$4"
    echo "== merge of $shards parts, job ${SLURM_JOB_ID:-?}, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    parts=()
    for ((k = 0; k < shards; k++)); do parts+=("$out/parts/$k"); done
    exec "$uavsim" merge "${parts[@]}" --out "$out/merged"
    ;;
esac

self="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/$(basename "${BASH_SOURCE[0]}")"
usage() {
  echo "usage: $0 [--wait] [--cpus N] [--tasks LIST] SWEEP.toml SHARDS [OUT_DIR]" >&2
  exit 2
}
wait_jobs=0 cpus=1 tasks=""
while [[ $# -gt 0 && "$1" == --* ]]; do
  case "$1" in
    --wait) wait_jobs=1 ;;
    --cpus | --tasks)
      [[ $# -ge 2 ]] || usage
      if [[ "$1" == --cpus ]]; then cpus="$2"; else tasks="$2"; fi
      shift
      ;;
    *) usage ;;
  esac
  shift
done
[[ $# -ge 2 && $# -le 3 ]] || usage
sweep="$1" shards="$2"
out="${3:-recordings/sweeps/$(basename "$sweep" .toml)}"
if ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  echo "$0: SHARDS must be a whole number >= 1, not '$shards'" >&2
  exit 2
fi
if ! [[ "$cpus" =~ ^[1-9][0-9]*$ ]]; then
  echo "$0: --cpus must be a whole number >= 1, not '$cpus'" >&2
  exit 2
fi
if [[ -n "$tasks" ]]; then
  if ! [[ "$tasks" =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]]; then
    echo "$0: --tasks must be a list like 1 or 0,2 or 1-3, not '$tasks'" >&2
    exit 2
  fi
  for k in ${tasks//[,-]/ }; do
    if ((10#$k >= shards)); then
      echo "$0: --tasks $tasks: task $k does not exist with $shards shards (0 to $((shards - 1)))" >&2
      exit 2
    fi
  done
fi
if [[ ! -f "$sweep" ]]; then
  echo "$0: no sweep file '$sweep'" >&2
  exit 2
fi
uavsim="$(command -v "${UAVSIM:-uavsim}" || true)"
if [[ -z "$uavsim" ]]; then
  echo "$0: no uavsim binary '${UAVSIM:-uavsim}' (set UAVSIM to its path)" >&2
  exit 2
fi
uavsim="$(realpath "$uavsim")"
# The sweep file and SHARDS, checked by uavsim before anything is submitted.
"$uavsim" sweep "$sweep" --check --shard "$((shards - 1))/$shards" >/dev/null
sweep="$(realpath "$sweep")"
mkdir -p "$out/logs"
out="$(realpath "$out")"

# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array_id="$(sbatch --parsable --job-name=uavsim-sweep --array="${tasks:-0-$((shards - 1))}" \
  --cpus-per-task="$cpus" --open-mode=append --output="$out/logs/shard-%a.log" ${SBATCH_ARGS:-} \
  "$self" --task "$uavsim" "$sweep" "$out" "$shards")"
array_id="${array_id%%;*}" # --parsable prints jobid[;cluster]
# shellcheck disable=SC2086
merge_id="$(sbatch --parsable --job-name=uavsim-sweep-merge \
  --dependency="afterok:$array_id" --kill-on-invalid-dep=yes \
  --open-mode=append --output="$out/logs/merge.log" ${SBATCH_ARGS:-} \
  "$self" --merge "$uavsim" "$shards" "$out")"
merge_id="${merge_id%%;*}"
echo "submitted array job $array_id (tasks ${tasks:-0-$((shards - 1))} of $shards shards) and merge job $merge_id; merged results in $out/merged"
echo "redo failed tasks with: $0 --tasks LIST $sweep $shards $out"
[[ "$wait_jobs" == 1 ]] || exit 0

# --wait: poll `scontrol show job` (there may be no accounting, hence no sacct) until every
# task and the merge job have ended, then report each.
terminal='^(COMPLETED|FAILED|CANCELLED|TIMEOUT|OUT_OF_MEMORY|NODE_FAIL|BOOT_FAIL|DEADLINE|PREEMPTED)$'
# One line per job record: "TASK STATE EXIT REASON" (TASK is - for a job that is no array).
records() {
  scontrol -o show job "$1" 2>/dev/null | while read -r line; do
    task=- state=UNKNOWN code='?' reason=None
    [[ "$line" =~ ArrayTaskId=([^ ]+) ]] && task="${BASH_REMATCH[1]}"
    [[ "$line" =~ JobState=([^ ]+) ]] && state="${BASH_REMATCH[1]}"
    [[ "$line" =~ \ ExitCode=([0-9]+) ]] && code="${BASH_REMATCH[1]}"
    [[ "$line" =~ Reason=([^ ]+) ]] && reason="${BASH_REMATCH[1]}"
    echo "$task $state $code $reason"
  done
}
all_ended() {
  local found=0
  while read -r _ state _ _; do
    found=1
    [[ "$state" =~ $terminal ]] || return 1
  done < <(records "$1")
  [[ "$found" == 1 ]]
}
while ! all_ended "$array_id" || ! all_ended "$merge_id"; do sleep "${POLL_S:-2}"; done

ok=1
while read -r task state code _; do
  line="task $task (shard $task/$shards): $state, exit $code, log $out/logs/shard-$task.log"
  if [[ "$state" != COMPLETED || "$code" != 0 ]]; then
    ok=0
    line+=": $(tail -n 1 "$out/logs/shard-$task.log" 2>/dev/null || echo '(no log)')"
  fi
  echo "$line"
done < <(records "$array_id" | sort -n)
read -r _ state code reason < <(records "$merge_id")
if [[ "$state" == COMPLETED && "$code" == 0 ]]; then
  echo "merge: COMPLETED, exit 0: $out/merged"
else
  ok=0
  echo "merge: $state, exit $code ($reason), log $out/logs/merge.log"
fi
if [[ "$ok" == 1 ]]; then
  echo "sweep done: every task and the merge succeeded"
else
  echo "sweep not done: redo the failed tasks with $0 --tasks LIST $sweep $shards $out" >&2
  exit 1
fi
