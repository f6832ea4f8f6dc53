#!/usr/bin/env bash
# Run a uavsim sweep as a Slurm job array, then merge the shards in a dependent job.
#
#   tools/cluster/slurm-sweep.sh [OPTIONS] SWEEP.toml SHARDS [OUT_DIR]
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
#      cancelled by Slurm when a task fails or is cancelled (--kill-on-invalid-dep=yes; Slurm
#      decides once the array's other tasks have ended):
#        UAVSIM merge OUT_DIR/parts/0 ... OUT_DIR/parts/(SHARDS-1) --out OUT_DIR/merged
#      which refuses missing, unfinished or foreign parts (docs/sweep-format.md).
# The jobs are named uavsim-NAME and uavsim-NAME-merge, NAME being OUT_DIR's last component
# (squeue -n uavsim-NAME). The binary, the sweep file, SHARDS and OUT_DIR reach the jobs as
# arguments (absolute paths), so the jobs work with --export=NONE. Logs go to
# OUT_DIR/logs/shard-K.log and merge.log, appended (--open-mode=append): a requeued task adds
# to its log, each run starting with a "== task K (shard K/N), job ARRAY_K ..." line.
#
# One submission at a time per OUT_DIR: the jobs submitted into it are recorded in
# OUT_DIR/slurm/submissions, and while one of them is still in the queue (squeue) a plain
# submission is refused (exit 2, naming the jobs). --tasks and --merge-only work beside the
# jobs still queued: see below.
#
# Options:
#   --wait        wait for every task and the merge, then print each one's state and exit
#                 code (and the last line its run wrote to its log when it failed); exit 0
#                 only if all succeeded, 1 if one did not, 3 if --wait-limit ran out. While
#                 waiting it reports on stderr each change of state (with more than 20 tasks,
#                 only failures), and every WAIT_REPORT_S seconds (default 60) how many tasks
#                 ended and what is still pending and why (Slurm's reason, in words: a
#                 requeued task is held about two minutes; a job that cannot start as
#                 submitted says so).
#   --wait-limit DURATION
#                 how long --wait waits at most (seconds, or with a unit: 90s, 30m, 12h, 2d;
#                 default 24h); then it reports what it knows and exits 3: the jobs go on
#   --cpus N      cores per task (sbatch --cpus-per-task), default 1
#   --throttle N  run at most N tasks at once (sbatch --array=...%N)
#   --tasks LIST  submit only these array tasks (sbatch --array syntax: 1 or 0,2 or 1-3),
#                 with a new merge job: to redo failed or cancelled tasks. Allowed while
#                 other tasks of OUT_DIR still run, not while a listed task is still queued;
#                 the new merge waits for the new tasks and for every other task still
#                 queued; any other task must have a finished part (OUT_DIR/parts/K with
#                 its manifest.json, its task's last run completed), else it is refused. A
#                 pending merge job of an earlier submission is cancelled (the new one
#                 replaces it); while one runs, --tasks is refused.
#   --merge-only  submit only a merge job, with the same rules as --tasks (for a merge that
#                 was cancelled or failed, or a merged output removed)
# OUT_DIR defaults to recordings/sweeps/<sweep file stem>.
#
# Environment (sbatch options: words separated by spaces, no quoting):
#   UAVSIM             the uavsim binary (default: uavsim on PATH), resolved to an absolute path
#   SBATCH_ARGS        extra sbatch options for both jobs, e.g.
#                      "--partition=short --export=NONE --account=proj"
#   SBATCH_ARRAY_ARGS  extra sbatch options for the array job only, e.g. "--time=02:00:00
#                      --mem=2G" (a --dependency here delays the whole sweep)
#   SBATCH_MERGE_ARGS  extra sbatch options for the merge job only, e.g. "--time=00:10:00"
#   Options the script sets itself are refused in these (exit 2, naming the variable, the
#   option and what to use instead): --array (use --tasks, --throttle), --output, --error,
#   --open-mode, --parsable and --wait everywhere; --cpus-per-task in SBATCH_ARGS and
#   SBATCH_ARRAY_ARGS (use --cpus); --dependency and --kill-on-invalid-dep in SBATCH_ARGS and
#   SBATCH_MERGE_ARGS (the merge's afterok). --job-name may be given per job.
#   POLL_S             seconds between two looks at the jobs with --wait (default 2)
#
# --wait reads the jobs' states with `scontrol show job` while Slurm lists them. Slurm forgets
# a finished job after MinJobAge (300 s by default), and there may be no accounting (sacct)
# to ask afterwards; so each task and the merge also write their own state file,
# OUT_DIR/slurm/JOBID.K.state and JOBID.merge.state (RUNNING at their start, then COMPLETED or
# FAILED with the exit code, or TERMINATED when Slurm signalled them: cancelled, timed out,
# pre-empted), on the shared file system. A job that Slurm no longer lists is reported from
# that file, and said so; one that left no final state (killed without a signal it could
# catch, or dropped while pending) is reported as such, never as a success.
#
# Exit codes: 0 submitted (with --wait: every job succeeded); 1 with --wait, a job did not
# succeed; 2 bad usage, a bad sweep file, a refused option or a busy OUT_DIR (nothing
# submitted); 3 with --wait, --wait-limit ran out; sbatch's own code if it fails.
#
# This file is also the job script of both jobs: `--task UAVSIM SWEEP OUT_DIR SHARDS` and
# `--merge UAVSIM SHARDS OUT_DIR` are the modes sbatch runs; you do not call them yourself.
set -euo pipefail

now() { date -u +%Y-%m-%dT%H:%M:%SZ; }

# Write KEY=VALUE lines into FILE atomically (a reader sees the old or the new file).
write_state() {
  local file="$1"
  shift
  mkdir -p "$(dirname "$file")"
  printf '%s\n' "$@" >"$file.tmp.$$"
  mv -f "$file.tmp.$$" "$file"
}

# The job modes: run COMMAND, recording its state in STATE_FILE: RUNNING, then COMPLETED or
# FAILED with its exit code and the last line of LOG, or TERMINATED when Slurm signals the
# job (scancel, time limit, pre-emption, requeue: SIGTERM, then SIGKILL after KillWait).
run_recorded() { # STATE_FILE LOG COMMAND...
  local file="$1" log="$2" child="" code signal="" state last
  shift 2
  local common=("job=$job" "restart=${SLURM_RESTART_COUNT:-0}" "host=$(hostname)")
  write_state "$file" state=RUNNING exit=- "${common[@]}" "start=$(now)"
  trap 'signal=TERM; kill -TERM "$child" 2>/dev/null || true' TERM
  trap 'signal=INT; kill -INT "$child" 2>/dev/null || true' INT
  trap 'signal=HUP; kill -HUP "$child" 2>/dev/null || true' HUP
  "$@" &
  child=$!
  code=0
  wait "$child" || code=$?
  # A trapped signal interrupts `wait` (code > 128) while the child still runs: wait again.
  while [[ "$code" -gt 128 ]] && kill -0 "$child" 2>/dev/null; do
    code=0
    wait "$child" || code=$?
  done
  state=COMPLETED
  [[ "$code" == 0 ]] || state=FAILED
  [[ -z "$signal" ]] || state=TERMINATED
  last="$(tail -n 1 "$log" 2>/dev/null || true)"
  write_state "$file" "state=$state" "exit=$code" "signal=${signal:--}" "${common[@]}" \
    "end=$(now)" "last=$last"
  exit "$code"
}

case "${1:-}" in
  --task)
    uavsim="$2" sweep="$3" out="$4" shards="$5"
    : "${SLURM_ARRAY_TASK_ID:?--task runs inside a Slurm array job}"
    k="$SLURM_ARRAY_TASK_ID"
    array="${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-local}}"
    job="${array}_$k"
    export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-1}"
    echo "== task $k (shard $k/$shards), job $job (id ${SLURM_JOB_ID:-?})," \
      "restart ${SLURM_RESTART_COUNT:-0}, $RAYON_NUM_THREADS thread(s), $(now) on $(hostname)"
    run_recorded "$out/slurm/$array.$k.state" "$out/logs/shard-$k.log" \
      "$uavsim" sweep "$sweep" --shard "$k/$shards" --out "$out/parts/$k" --resume
    ;;
  --merge)
    uavsim="$2" shards="$3" out="$4"
    job="${SLURM_JOB_ID:-local}"
    echo "== merge of $shards parts, job $job, $(now) on $(hostname)"
    parts=()
    for ((k = 0; k < shards; k++)); do parts+=("$out/parts/$k"); done
    run_recorded "$out/slurm/$job.merge.state" "$out/logs/merge.log" \
      "$uavsim" merge "${parts[@]}" --out "$out/merged"
    ;;
esac

self="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/$(basename "${BASH_SOURCE[0]}")"
me="$0"
usage() {
  echo "usage: $me [--wait] [--wait-limit DURATION] [--cpus N] [--throttle N]" \
    "[--tasks LIST | --merge-only] SWEEP.toml SHARDS [OUT_DIR]" >&2
  exit 2
}
refuse() { # MESSAGE: exit 2, nothing submitted
  echo "$me: $*" >&2
  exit 2
}

# One id per line from an array index list: 3, 0-2, 1,3-5, 0-8:2, with an optional %N.
expand_tasks() {
  local list="${1%%\%*}" part from to step i
  local -a parts
  IFS=, read -r -a parts <<<"$list"
  for part in "${parts[@]}"; do
    step=1
    if [[ "$part" == *:* ]]; then step="${part#*:}" part="${part%%:*}"; fi
    if [[ "$part" == *-* ]]; then from="${part%-*}" to="${part#*-}"; else from="$part" to="$part"; fi
    for ((i = 10#$from; i <= 10#$to; i += 10#$step)); do echo "$i"; done
  done
}
join_by() { # SEPARATOR WORDS...
  local sep="$1" out=""
  shift
  for w in "$@"; do out+="${out:+$sep}$w"; done
  echo "$out"
}
# Seconds from 90, 90s, 30m, 12h, 2d.
duration_s() {
  [[ "$1" =~ ^([0-9]+)([smhd]?)$ ]] || return 1
  local n=$((10#${BASH_REMATCH[1]}))
  case "${BASH_REMATCH[2]}" in
    m) n=$((n * 60)) ;;
    h) n=$((n * 3600)) ;;
    d) n=$((n * 86400)) ;;
  esac
  echo "$n"
}
hms() { printf '%d:%02d:%02d' $(($1 / 3600)) $(($1 % 3600 / 60)) $(($1 % 60)); }

wait_jobs=0 wait_limit=24h cpus=1 throttle="" tasks="" merge_only=0
while [[ $# -gt 0 && "$1" == --* ]]; do
  case "$1" in
    --wait) wait_jobs=1 ;;
    --merge-only) merge_only=1 ;;
    --cpus | --tasks | --throttle | --wait-limit)
      [[ $# -ge 2 ]] || usage
      case "$1" in
        --cpus) cpus="$2" ;;
        --tasks) tasks="$2" ;;
        --throttle) throttle="$2" ;;
        --wait-limit) wait_limit="$2" ;;
      esac
      shift
      ;;
    *) usage ;;
  esac
  shift
done
[[ $# -ge 2 && $# -le 3 ]] || usage
sweep="$1" shards="$2"
out="${3:-recordings/sweeps/$(basename "$sweep" .toml)}"
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || refuse "SHARDS must be a whole number >= 1, not '$shards'"
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || refuse "--cpus must be a whole number >= 1, not '$cpus'"
if [[ -n "$throttle" && ! "$throttle" =~ ^[1-9][0-9]*$ ]]; then
  refuse "--throttle must be a whole number >= 1, not '$throttle'"
fi
wait_limit_s="$(duration_s "$wait_limit")" ||
  refuse "--wait-limit must be seconds or a duration like 90s, 30m, 12h or 2d, not '$wait_limit'"
((wait_limit_s > 0)) || refuse "--wait-limit must be more than 0, not '$wait_limit'"
[[ "${POLL_S:-2}" =~ ^[1-9][0-9]*$ ]] || refuse "POLL_S must be a whole number of seconds >= 1, not '$POLL_S'"
if [[ "$merge_only" == 1 ]]; then
  [[ -z "$tasks" ]] || refuse "--merge-only and --tasks exclude each other (--tasks submits a merge too)"
  [[ -z "$throttle" ]] || refuse "--throttle applies to tasks; --merge-only submits none"
fi
if [[ -n "$tasks" ]]; then
  if ! [[ "$tasks" =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]]; then
    refuse "--tasks must be a list like 1 or 0,2 or 1-3, not '$tasks'"
  fi
  for k in ${tasks//[,-]/ }; do
    if ((10#$k >= shards)); then
      refuse "--tasks $tasks: task $k does not exist with $shards shards (0 to $((shards - 1)))"
    fi
  done
fi

# The sbatch options of the environment, each checked against the options the script owns.
declare -A owned_hint=(
  [array]="the array is the script's (SHARDS or --tasks LIST); to run at most N tasks at once use --throttle N"
  [output]="the logs are the script's: OUT_DIR/logs/shard-K.log and merge.log"
  [error]="the logs are the script's: OUT_DIR/logs/shard-K.log and merge.log"
  [open-mode]="the logs are appended (--open-mode=append), so a requeued task keeps its earlier runs"
  [parsable]="the script reads the job ids itself"
  [wait]="sbatch --wait would block before the merge is submitted; use the script's --wait"
  [cpus-per-task]="use the script's --cpus N (it also sets the tasks' thread count)"
  [dependency]="the merge's dependency (afterok on the tasks) is the script's; a dependency for the whole sweep goes in SBATCH_ARRAY_ARGS"
  [kill-on-invalid-dep]="the script sets it on the merge (=yes: a failed task cancels the merge)"
)
declare -A short_of=([a]=array [o]=output [e]=error [W]=wait [c]=cpus-per-task [d]=dependency)
check_options() { # VARIABLE OWNED...: the words of $VARIABLE, refused if they set an owned option
  local var="$1" word name o
  shift
  local -a words
  read -r -a words <<<"${!var:-}"
  for word in "${words[@]}"; do
    name=""
    if [[ "$word" =~ ^--([^=]+) ]]; then
      # sbatch takes any unambiguous prefix of a long option (--dep for --dependency).
      for o in "$@"; do
        if [[ ${#BASH_REMATCH[1]} -ge 3 && "$o" == "${BASH_REMATCH[1]}"* ]]; then name="$o"; fi
      done
    elif [[ "$word" =~ ^-([a-zA-Z]) ]]; then
      o="${short_of[${BASH_REMATCH[1]}]:-}"
      for owned in "$@"; do [[ "$o" != "$owned" ]] || name="$o"; done
    fi
    if [[ -n "$name" ]]; then
      refuse "$var: '$word' sets --$name, which this script sets itself: ${owned_hint[$name]}"
    fi
  done
}
always=(array output error open-mode parsable wait)
check_options SBATCH_ARGS "${always[@]}" cpus-per-task dependency kill-on-invalid-dep
check_options SBATCH_ARRAY_ARGS "${always[@]}" cpus-per-task
check_options SBATCH_MERGE_ARGS "${always[@]}" dependency kill-on-invalid-dep
read -r -a both_args <<<"${SBATCH_ARGS:-}"
read -r -a array_args <<<"${SBATCH_ARRAY_ARGS:-}"
read -r -a merge_args <<<"${SBATCH_MERGE_ARGS:-}"

[[ -f "$sweep" ]] || refuse "no sweep file '$sweep'"
uavsim="$(command -v "${UAVSIM:-uavsim}" || true)"
[[ -n "$uavsim" ]] || refuse "no uavsim binary '${UAVSIM:-uavsim}' (set UAVSIM to its path)"
uavsim="$(realpath "$uavsim")"
# The sweep file and SHARDS, checked by uavsim before anything is submitted.
"$uavsim" sweep "$sweep" --check --shard "$((shards - 1))/$shards" >/dev/null
sweep="$(realpath "$sweep")"
mkdir -p "$out/logs" "$out/slurm"
out="$(realpath "$out")"
name="$(basename "$out" | tr -c 'A-Za-z0-9._\n-' '_')"
record="$out/slurm/submissions"

# One submission at a time into OUT_DIR (a lock on the shared file system, held until the
# jobs are recorded).
exec 8>"$out/slurm/.lock"
flock -n 8 || refuse "another slurm-sweep.sh is submitting into $out right now"

# The jobs of earlier submissions still in the queue: active_task[K] = ARRAY_K and its state,
# active_merge = "ID STATE".
declare -A active_task=() active_state=()
active_merge="" active_merge_state=""
if [[ -s "$record" ]]; then
  mapfile -t earlier < <(grep -o '\(array\|merge\)=[0-9]*' "$record" | cut -d= -f2 | sort -u)
  if [[ ${#earlier[@]} -gt 0 ]]; then
    # squeue -j with only ids Slurm has forgotten: "Invalid job id specified", exit 1.
    queue="$(squeue -h -r -j "$(join_by , "${earlier[@]}")" -o '%F|%K|%i|%T' 2>&1)" ||
      [[ "$queue" == *"Invalid job id specified"* ]] ||
      { echo "$me: cannot read the queue (squeue): $queue" >&2; exit 1; }
    [[ "$queue" != *"Invalid job id specified"* ]] || queue=""
    while IFS='|' read -r array_job task id state; do
      [[ -n "$array_job" ]] || continue
      if [[ "$task" =~ ^[0-9]+$ ]]; then
        active_task[$task]="${array_job}_$task" active_state[$task]="$state"
      else
        active_merge="$id" active_merge_state="$state"
      fi
    done <<<"$queue"
  fi
fi
busy=()
for k in $(printf '%s\n' "${!active_task[@]}" | sort -n); do busy+=("task $k as job ${active_task[$k]} (${active_state[$k]})"); done
[[ -z "$active_merge" ]] || busy+=("the merge as job $active_merge ($active_merge_state)")

# What to submit: the tasks, and what the merge waits for.
submit_tasks=()
if [[ "$merge_only" == 0 ]]; then mapfile -t submit_tasks < <(expand_tasks "${tasks:-0-$((shards - 1))}"); fi
if [[ -z "$tasks" && "$merge_only" == 0 ]]; then
  if [[ ${#busy[@]} -gt 0 ]]; then
    refuse "$out is busy: an earlier submission still has $(join_by ', ' "${busy[@]}") in the" \
      "queue. Wait for it, cancel it (scancel), redo some tasks beside it with --tasks LIST," \
      "or use another OUT_DIR"
  fi
else
  for k in "${submit_tasks[@]}"; do
    if [[ -n "${active_task[$k]:-}" ]]; then
      refuse "task $k is still queued as job ${active_task[$k]} (${active_state[$k]}): wait" \
        "for it, or cancel it first (scancel ${active_task[$k]})"
    fi
  done
  if [[ -n "$active_merge" && "$active_merge_state" != PENDING ]]; then
    refuse "the merge job $active_merge of an earlier submission is $active_merge_state: wait for it"
  fi
fi
# A part is finished when it holds its manifest.json, and the last run of its task (its
# newest state file) completed, or the part is newer than that run (redone by hand).
part_finished() { # K
  local m="$out/parts/$1/manifest.json" latest="" f
  [[ -f "$m" ]] || return 1
  for f in "$out"/slurm/*."$1".state; do
    [[ -f "$f" ]] || continue
    if [[ -z "$latest" || "$f" -nt "$latest" ]]; then latest="$f"; fi
  done
  [[ -n "$latest" && ! "$m" -nt "$latest" ]] || return 0
  grep -qx 'state=COMPLETED' "$latest" && grep -qx 'exit=0' "$latest"
}
declare -A submitting=()
for k in "${submit_tasks[@]}"; do submitting[$k]=1; done
after=() earlier_done=() missing=()
for ((k = 0; k < shards; k++)); do
  [[ -z "${submitting[$k]:-}" ]] || continue
  if [[ -n "${active_task[$k]:-}" ]]; then
    after+=("${active_task[$k]}")
  elif part_finished "$k"; then
    earlier_done+=("$k")
  else
    missing+=("$k")
  fi
done
if [[ ${#missing[@]} -gt 0 ]]; then
  list="$(join_by , "${missing[@]}")"
  if [[ "$merge_only" == 1 ]]; then
    refuse "cannot merge: task(s) $list have no finished part (no $out/parts/K/manifest.json," \
      "or the task's last run did not complete) and no job of $out runs them; redo them with" \
      "--tasks $list"
  fi
  refuse "--tasks $tasks: task(s) $list have no finished part (no $out/parts/K/manifest.json," \
    "or the task's last run did not complete) and no job of $out runs them; add them:" \
    "--tasks $tasks,$list"
fi
if [[ -n "$active_merge" ]]; then
  scancel "$active_merge"
  echo "cancelled the pending merge job $active_merge of an earlier submission: the new merge replaces it"
fi

# Submit. sbatch reads some options from SBATCH_* variables too: not these two.
sbatch_() { env -u SBATCH_WAIT -u SBATCH_ARRAY_INX sbatch --parsable "$@"; }
array_id=""
if [[ ${#submit_tasks[@]} -gt 0 ]]; then
  array_spec="${tasks:-0-$((shards - 1))}${throttle:+%$throttle}"
  array_id="$(sbatch_ --job-name="uavsim-$name" --array="$array_spec" \
    --cpus-per-task="$cpus" --open-mode=append --output="$out/logs/shard-%a.log" \
    "${both_args[@]}" "${array_args[@]}" "$self" --task "$uavsim" "$sweep" "$out" "$shards")"
  array_id="${array_id%%;*}" # --parsable prints jobid[;cluster]
fi
after_earlier=("${after[@]}")
[[ -z "$array_id" ]] || after=("$array_id" "${after[@]}")
dependency=()
if [[ ${#after[@]} -gt 0 ]]; then
  dependency=("--dependency=afterok:$(join_by : "${after[@]}")" --kill-on-invalid-dep=yes)
fi
merge_id="$(sbatch_ --job-name="uavsim-$name-merge" "${dependency[@]}" \
  --open-mode=append --output="$out/logs/merge.log" \
  "${both_args[@]}" "${merge_args[@]}" "$self" --merge "$uavsim" "$shards" "$out")" || {
  code=$?
  if [[ -n "$array_id" ]]; then
    echo "$(now) array=$array_id tasks=${tasks:-0-$((shards - 1))}" >>"$record"
    echo "$me: the merge job was not submitted (sbatch exit $code); the tasks (array job" \
      "$array_id) run: submit the merge with $me --merge-only $sweep $shards $out" >&2
  fi
  exit "$code"
}
merge_id="${merge_id%%;*}"
echo "$(now) ${array_id:+array=$array_id tasks=${tasks:-0-$((shards - 1))} }merge=$merge_id" >>"$record"
flock -u 8
if [[ -n "$array_id" ]]; then
  echo "submitted array job $array_id (tasks ${tasks:-0-$((shards - 1))} of $shards shards) and merge job $merge_id; merged results in $out/merged"
else
  echo "submitted merge job $merge_id${after[0]:+ (after ${after[*]})}; merged results in $out/merged"
fi
if [[ ${#after_earlier[@]} -gt 0 ]]; then
  echo "the merge also waits for the tasks still queued from an earlier submission: ${after_earlier[*]}"
fi
if [[ ${#earlier_done[@]} -gt 0 ]]; then
  echo "task(s) $(join_by , "${earlier_done[@]}") finished earlier: their parts are kept"
fi
if [[ "$wait_jobs" == 0 ]]; then
  echo "follow with: squeue -n uavsim-$name,uavsim-$name-merge (logs in $out/logs), or wait with --wait next time"
  exit 0
fi

# --wait. watched[K] = the array job running task K (this submission's or an earlier one's).
declare -A watched=() seen=() seen_reason=() final=() final_code=() src=()
for k in "${submit_tasks[@]}"; do watched[$k]="$array_id"; done
for id in "${after[@]}"; do [[ "$id" != *_* ]] || watched[${id#*_}]="${id%_*}"; done
terminal='^(COMPLETED|FAILED|CANCELLED|TIMEOUT|OUT_OF_MEMORY|NODE_FAIL|BOOT_FAIL|DEADLINE)$'
tasks_sorted() { printf '%s\n' "${!watched[@]}" | sort -n; }

# Parse `scontrol -o show job` lines into "TASK STATE EXIT REASON" (TASK: an index list, or -).
parse_records() {
  local line task state code reason
  while read -r line; do
    [[ "$line" == JobId=* ]] || continue
    task=- state=UNKNOWN code='?' reason=None
    [[ "$line" =~ ArrayTaskId=([^ ]+) ]] && task="${BASH_REMATCH[1]}"
    [[ "$line" =~ JobState=([^ ]+) ]] && state="${BASH_REMATCH[1]}"
    [[ "$line" =~ \ ExitCode=([0-9]+) ]] && code="${BASH_REMATCH[1]}"
    [[ "$line" =~ Reason=([^ ]+) ]] && reason="${BASH_REMATCH[1]}"
    echo "$task $state $code $reason"
  done
}
# Record a look at KEY (a task index, or merge): its state, exit code and reason.
note() { # KEY STATE CODE REASON
  local key="$1" state="$2" what="task $1 (job ${watched[$1]:-}_$1)"
  [[ "$key" != merge ]] || what="merge (job $merge_id)"
  # Each change of state; with more than 20 tasks only the merge's and the tasks' failures
  # (the minute's summary tells the rest).
  if [[ "${seen[$key]:-}" != "$state" || ("$state" == PENDING && "${seen_reason[$key]:-}" != "$4") ]] &&
    [[ ${#watched[@]} -le 20 || "$key" == merge || ("$state" =~ $terminal && "$state" != COMPLETED) ]]; then
    echo "wait: $(hms $((SECONDS - t0))) $what: $state$([[ "$state" != PENDING ]] || echo " ($4$(explain "$4"))")" >&2
  fi
  seen[$key]="$state" seen_reason[$key]="$4"
  if [[ "$state" =~ $terminal ]]; then
    final[$key]="$state" final_code[$key]="$3" src[$key]="slurm"
  fi
}
explain() { # REASON: what a pending job waits for, in words
  case "$1" in
    BeginTime) echo ": held until its begin time; a requeued task waits about 2 minutes" ;;
    Dependency) echo ": waiting for the tasks" ;;
    Resources | Priority | None) echo ": waiting for free cores" ;;
    JobHeld* | *Hold*) echo ": held; release it with scontrol release" ;;
    DependencyNeverSatisfied) echo ": a job it waits for failed" ;;
    PartitionTimeLimit | PartitionNodeLimit | PartitionDown | PartitionInactive | ReqNodeNotAvail* | BadConstraints | InvalidAccount | InvalidQOS | *Limit*)
      echo ": it cannot start as submitted (check its options: scontrol show job)" ;;
    *) echo "" ;;
  esac
}
# The job's state file, for one Slurm no longer lists: sets final, final_code and src for KEY.
from_state_file() { # KEY FILE
  local key="$1" file="$2" state="" code="?" signal=""
  if [[ -f "$file" ]]; then
    state="$(sed -n 's/^state=//p' "$file")" code="$(sed -n 's/^exit=//p' "$file")"
    signal="$(sed -n 's/^signal=//p' "$file")"
  fi
  src[$key]="file"
  [[ -f "$file" ]] || src[$key]="gone"
  case "$state" in
    COMPLETED | FAILED) final[$key]="$state" ;;
    TERMINATED) final[$key]="TERMINATED by SIG$signal (cancelled, timed out or pre-empted)" ;;
    RUNNING) final[$key]="ENDED without a final state (killed: out of memory, node failure, or SIGKILL)" ;;
    *)
      if [[ -z "${seen[$key]:-}" || "${seen[$key]}" == PENDING ]]; then
        final[$key]="NOT RUN (Slurm dropped it before it started: cancelled while pending)"
      else
        final[$key]="UNKNOWN (last seen ${seen[$key]}; no state file $file)"
      fi
      ;;
  esac
  final_code[$key]="$code"
}
# One look at JOB (an array job, or the merge): KEYS are what it runs.
look() { # JOB KEY...
  local job="$1" out_ rc=0 task state code reason t key task_out
  shift
  out_="$(scontrol -o show job "$job" 2>&1)" || rc=$?
  if [[ "$rc" != 0 && "$out_" != *"Invalid job id"* ]]; then
    if ((SECONDS - last_warning >= 60)); then
      echo "wait: cannot read job $job (scontrol: $out_); trying again" >&2
      last_warning=$SECONDS
    fi
    return 0
  fi
  declare -A listed=()
  while read -r task state code reason; do
    if [[ "$task" == - ]]; then
      listed[merge]=1
      [[ -n "${final[merge]:-}" ]] || note merge "$state" "$code" "$reason"
      continue
    fi
    while read -r t; do
      [[ "${watched[$t]:-}" == "$job" ]] || continue
      listed[$t]=1
      [[ -n "${final[$t]:-}" ]] || note "$t" "$state" "$code" "$reason"
    done < <(expand_tasks "$task")
  done < <(parse_records <<<"$out_")
  for key in "$@"; do
    [[ -z "${final[$key]:-}" && -z "${listed[$key]:-}" ]] || continue
    if [[ "$key" == merge ]]; then
      from_state_file merge "$out/slurm/$merge_id.merge.state"
    else
      # Not in the array's records: ask for the task itself, then read its state file.
      task_out="$(scontrol -o show job "${job}_$key" 2>/dev/null)" || task_out=""
      if [[ -n "$task_out" ]]; then
        read -r _ state code reason < <(parse_records <<<"$task_out")
        note "$key" "$state" "$code" "$reason"
      else
        from_state_file "$key" "$out/slurm/$job.$key.state"
      fi
    fi
  done
}
all_final() {
  local k
  for k in "${!watched[@]}" merge; do [[ -n "${final[$k]:-}" ]] || return 1; done
}
heartbeat() {
  local k running=() pending=() done_=0 line
  for k in $(tasks_sorted); do
    if [[ -n "${final[$k]:-}" ]]; then
      done_=$((done_ + 1))
    elif [[ "${seen[$k]:-}" == PENDING ]]; then
      pending+=("$k (${seen_reason[$k]}$(explain "${seen_reason[$k]}"))")
    else
      running+=("$k")
    fi
  done
  line="wait: $(hms $((SECONDS - t0))) of at most $(hms "$wait_limit_s"): $done_ of ${#watched[@]} task(s) ended;"
  if [[ ${#running[@]} -gt 10 ]]; then
    line+=" ${#running[@]} running;"
  elif [[ ${#running[@]} -gt 0 ]]; then
    line+=" task(s) $(join_by , "${running[@]}") running;"
  fi
  if [[ ${#pending[@]} -gt 5 ]]; then
    line+=" ${#pending[@]} pending, e.g. task $(join_by '; task ' "${pending[@]:0:5}");"
  elif [[ ${#pending[@]} -gt 0 ]]; then
    line+=" pending: task $(join_by '; task ' "${pending[@]}");"
  fi
  line+=" merge ${seen[merge]:-not listed yet}"
  [[ "${seen[merge]:-}" != PENDING ]] || line+=" (${seen_reason[merge]}$(explain "${seen_reason[merge]}"))"
  echo "$line" >&2
}

t0=$SECONDS last_warning=-60 last_beat=$SECONDS timed_out=0
while :; do
  declare -A by_job=()
  for k in "${!watched[@]}"; do by_job[${watched[$k]}]+=" $k"; done
  for job in "${!by_job[@]}"; do
    # shellcheck disable=SC2086 # the list of task indexes
    look "$job" ${by_job[$job]}
  done
  look "$merge_id" merge
  all_final && break
  if ((SECONDS - t0 >= wait_limit_s)); then
    timed_out=1
    break
  fi
  if ((SECONDS - last_beat >= ${WAIT_REPORT_S:-60})); then
    heartbeat
    last_beat=$SECONDS
  fi
  sleep "${POLL_S:-2}"
done

# The last line run JOB wrote to LOG (its section begins with a "== ... job JOB " line).
last_line_of() { # LOG JOB
  [[ -f "$1" ]] || { echo "(no log)"; return; }
  awk -v job="job $2 " 'index($0, "== ") == 1 { mine = index($0, job) > 0; next }
    mine { last = $0 } END { print (last == "" ? "(nothing logged)" : last) }' "$1"
}
state_last() { sed -n 's/^last=//p' "$1" 2>/dev/null || true; }
declare -A forgotten=([slurm]="" [file]=" (Slurm no longer lists the job: from its state file)"
  [gone]=" (Slurm no longer lists the job, and it left no state file)")
queued() { # KEY: the state of a job still queued at the wait limit
  local state="${seen[$1]:-UNKNOWN}" reason="${seen_reason[$1]:-None}"
  [[ "$state" != PENDING || "$reason" == None ]] || state+=" ($reason$(explain "$reason"))"
  echo "still $state at the wait limit"
}
ok=1 failed=() late=()
for k in $(tasks_sorted); do
  job="${watched[$k]}_$k" log="$out/logs/shard-$k.log"
  if [[ -z "${final[$k]:-}" ]]; then
    ok=0 late+=("$k")
    echo "task $k (shard $k/$shards): $(queued "$k"), log $log"
    continue
  fi
  state="${final[$k]}" code="${final_code[$k]}"
  line="task $k (shard $k/$shards): $state, exit $code, log $log"
  line+="${forgotten[${src[$k]:-slurm}]}"
  if [[ "$state" != COMPLETED || "$code" != 0 ]]; then
    ok=0
    failed+=("$k")
    last="$(state_last "$out/slurm/${watched[$k]}.$k.state")"
    [[ -n "$last" && "$state" == FAILED* ]] || last="$(last_line_of "$log" "$job")"
    line+=": $last"
  fi
  echo "$line"
done
if [[ ${#earlier_done[@]} -gt 0 ]]; then
  echo "task(s) $(join_by , "${earlier_done[@]}"): finished before this submission (parts kept)"
fi
merge_state="$out/slurm/$merge_id.merge.state"
if [[ -z "${final[merge]:-}" ]]; then
  ok=0
  echo "merge: $(queued merge)"
elif [[ "${final[merge]}" == COMPLETED && "${final_code[merge]}" == 0 ]]; then
  line="merge: COMPLETED, exit 0: $out/merged"
  line+="${forgotten[${src[merge]:-slurm}]}"
  echo "$line"
else
  ok=0
  line="merge: ${final[merge]}, exit ${final_code[merge]}"
  reason="${seen_reason[merge]:-None}"
  # A later --tasks or --merge-only submission cancels a pending merge and records its own.
  replaced="$(sed -n "/merge=$merge_id\$/,\$ s/.*merge=\([0-9]*\)\$/\1/p" "$record" | tail -n +2 | tail -n 1)"
  if [[ -n "$replaced" ]]; then
    line+=" (replaced by merge job $replaced of a later submission)"
  elif [[ "$reason" == DependencyNeverSatisfied ]]; then
    line+=" ($reason$(explain "$reason"))"
  fi
  line+="${forgotten[${src[merge]:-slurm}]}"
  if [[ -f "$merge_state" ]]; then
    line+=", log $out/logs/merge.log: $(state_last "$merge_state")"
  else
    line+=": it never ran (no log)"
  fi
  echo "$line"
fi
if [[ "$timed_out" == 1 ]]; then
  echo "sweep not done: --wait-limit $wait_limit ran out with task(s) $(join_by , "${late[@]}")${late[0]:+ and} the merge unfinished; the jobs go on (squeue -n uavsim-$name,uavsim-$name-merge)" >&2
  exit 3
fi
if [[ "$ok" == 1 ]]; then
  echo "sweep done: every task and the merge succeeded"
elif [[ ${#failed[@]} -gt 0 ]]; then
  echo "sweep not done: redo the failed tasks with $me --wait --tasks $(join_by , "${failed[@]}") $sweep $shards $out" >&2
  exit 1
else
  echo "sweep not done: every task succeeded but the merge did not; merge again with $me --wait --merge-only $sweep $shards $out" >&2
  exit 1
fi
