#!/usr/bin/env bash
# Run the sweep of a k8s-sweep.yaml: check it, replace the Jobs of an earlier run, apply it,
# wait for the Indexed Job's shards, release the merge Job (created suspended) and wait for it.
# See k8s-sweep.yaml for what to adapt.
#
#   tools/cluster/k8s-sweep.sh [--check] [MANIFEST.yaml]   (default: k8s-sweep.yaml beside this script)
#
# 1. The manifest's SHARDS (ConfigMap uavsim-sweep-config) must equal the `completions` of the
#    Job uavsim-sweep-shards: refused otherwise (exit 2, naming both values), before kubectl
#    is called. --check does only this (validate-k8s.sh runs it in CI).
# 2. The Jobs uavsim-sweep-shards and uavsim-sweep-merge of an earlier run are deleted, with
#    their pods (kubectl delete --cascade=foreground), so that a rerun runs again instead of
#    returning the old Jobs' results at once. The parts on the volume stay: the shards resume
#    from their journals (--resume), and a finished shard finishes at once.
# 3. Each Job is waited for until it is Complete or Failed (its conditions, read every POLL_S
#    seconds): a Failed Job ends the script at once with exit 1, its reason, message and
#    failed indexes, and the commands to read its pods' logs. So do pods that stay Pending
#    for PENDING_TIMEOUT (a PersistentVolumeClaim that does not bind, an image that cannot be
#    pulled, requests no node can meet) and a Job still running after its timeout.
#
# Environment: KUBECTL (default kubectl); SHARD_TIMEOUT (default 48h) and MERGE_TIMEOUT (1h):
# how long each Job may take; PENDING_TIMEOUT (15m): how long all of a Job's pods may stay
# Pending; POLL_S (10). Durations: seconds, or 90s, 30m, 12h, 2d.
# Exit codes: 0 merged; 1 a Job failed, its pods stayed Pending or it timed out; 2 a bad
# manifest or usage; kubectl's own code when kubectl fails.
set -euo pipefail
me="$0"
check_only=0
if [[ "${1:-}" == --check ]]; then
  check_only=1
  shift
fi
[[ $# -le 1 && "${1:-}" != -* ]] || {
  echo "usage: $me [--check] [MANIFEST.yaml]" >&2
  exit 2
}
manifest="${1:-$(dirname "${BASH_SOURCE[0]}")/k8s-sweep.yaml}"
kubectl="${KUBECTL:-kubectl}"
shards_job=uavsim-sweep-shards merge_job=uavsim-sweep-merge config=uavsim-sweep-config

die() { # CODE MESSAGE
  local code="$1"
  shift
  echo "$me: $*" >&2
  exit "$code"
}
duration_s() { # 90, 90s, 30m, 12h, 2d -> seconds; VARIABLE for the message
  [[ "$1" =~ ^([0-9]+)([smhd]?)$ ]] || die 2 "$2 must be seconds or a duration like 90s, 30m, 12h or 2d, not '$1'"
  local n=$((10#${BASH_REMATCH[1]}))
  case "${BASH_REMATCH[2]}" in
    m) n=$((n * 60)) ;;
    h) n=$((n * 3600)) ;;
    d) n=$((n * 86400)) ;;
  esac
  echo "$n"
}
shard_timeout="$(duration_s "${SHARD_TIMEOUT:-48h}" SHARD_TIMEOUT)"
merge_timeout="$(duration_s "${MERGE_TIMEOUT:-1h}" MERGE_TIMEOUT)"
pending_timeout="$(duration_s "${PENDING_TIMEOUT:-15m}" PENDING_TIMEOUT)"
poll_s="$(duration_s "${POLL_S:-10}" POLL_S)"

# --- 1. SHARDS = completions. The manifest's own shape (k8s-sweep.yaml): one document per
# resource, `name:` under metadata, SHARDS under the ConfigMap's data, `completions:` in the
# Job's spec. Prints "SHARDS_VALUE COMPLETIONS_VALUE" (- where missing).
[[ -f "$manifest" ]] || die 2 "no manifest '$manifest'"
read -r shards completions < <(awk -v config="$config" -v job="$shards_job" '
  function value(line) { sub(/^[^:]*:[ \t]*/, "", line); sub(/[ \t]+#.*$/, "", line)
    gsub(/["'\'']/, "", line); return line }
  /^---/ { kind = ""; name = ""; next }
  /^kind:/ { kind = value($0) }
  /^  name:/ && name == "" { name = value($0) }
  kind == "ConfigMap" && name == config && /^  SHARDS:/ { shards = value($0); ns++ }
  kind == "Job" && name == job && /^  completions:/ { completions = value($0); nc++ }
  END { if (ns != 1) shards = (ns ? "(" ns " times)" : "-")
        if (nc != 1) completions = (nc ? "(" nc " times)" : "-")
        print shards, completions }' "$manifest")
[[ "$shards" =~ ^[1-9][0-9]*$ ]] ||
  die 2 "$manifest: ConfigMap $config: data.SHARDS = $shards: must be one whole number >= 1 (the shard count)"
[[ "$completions" =~ ^[1-9][0-9]*$ ]] ||
  die 2 "$manifest: Job $shards_job: spec.completions = $completions: must be one whole number >= 1"
[[ "$shards" == "$completions" ]] ||
  die 2 "$manifest: ConfigMap $config: data.SHARDS = $shards but Job $shards_job: spec.completions = $completions: they must be equal (one pod per shard)"
if [[ "$check_only" == 1 ]]; then
  echo "checked $manifest: SHARDS = completions = $shards"
  exit 0
fi

# --- 2. Replace the Jobs of an earlier run, then apply.
"$kubectl" delete job "$shards_job" "$merge_job" --ignore-not-found --cascade=foreground --wait=true
"$kubectl" apply -f "$manifest"

# --- 3. Wait for a Job: until Complete or Failed, its pods Pending too long, or TIMEOUT.
wait_job() { # NAME TIMEOUT_S
  local job="$1" limit="$2" start=$SECONDS pending_since="" conditions type reason message
  local counts="" now_counts phases
  while :; do
    conditions="$("$kubectl" get job "$job" -o \
      'jsonpath={range .status.conditions[?(@.status=="True")]}{.type}{"|"}{.reason}{"|"}{.message}{"\n"}{end}')"
    while IFS='|' read -r type reason message; do
      case "$type" in
        Complete)
          echo "job $job: Complete"
          return 0
          ;;
        Failed)
          local failed_indexes
          failed_indexes="$("$kubectl" get job "$job" -o 'jsonpath={.status.failedIndexes}')"
          echo "$me: job $job failed: ${reason:-no reason}: ${message:-no message}${failed_indexes:+ (failed indexes: $failed_indexes)}" >&2
          echo "$me: its pods' logs: $kubectl logs -l job-name=$job --tail=20 --prefix; details: $kubectl describe job $job" >&2
          return 1
          ;;
      esac
    done <<<"$conditions"
    now_counts="$("$kubectl" get job "$job" -o \
      'jsonpath={.status.active}{" "}{.status.succeeded}{" "}{.status.failed}')"
    if [[ "$now_counts" != "$counts" ]]; then
      read -r active succeeded failed <<<"$now_counts "
      echo "job $job: ${active:-0} active, ${succeeded:-0} succeeded, ${failed:-0} failed pod(s)"
      counts="$now_counts"
    fi
    # Pods that all stay Pending (a PVC that does not bind, an image that cannot be pulled).
    phases="$("$kubectl" get pods -l "job-name=$job" -o \
      'jsonpath={range .items[*]}{.status.phase}{" "}{.metadata.name}{" "}{.status.containerStatuses[0].state.waiting.reason}{"\n"}{end}')"
    if [[ -n "$phases" ]] && ! grep -qv '^Pending ' <<<"$phases"; then
      pending_since="${pending_since:-$SECONDS}"
      if ((SECONDS - pending_since >= pending_timeout)); then
        read -r _ pod why <<<"$(head -n 1 <<<"$phases")"
        echo "$me: job $job: every pod has been Pending for $((SECONDS - pending_since)) s (PENDING_TIMEOUT ${PENDING_TIMEOUT:-15m})${why:+, e.g. $pod: $why}; see $kubectl describe pod $pod (a PersistentVolumeClaim that does not bind, an image that cannot be pulled, requests no node can meet)" >&2
        return 1
      fi
    else
      pending_since=""
    fi
    if ((SECONDS - start >= limit)); then
      echo "$me: job $job is neither Complete nor Failed after $((SECONDS - start)) s (its timeout); it goes on: $kubectl get job $job" >&2
      return 1
    fi
    sleep "$poll_s"
  done
}
wait_job "$shards_job" "$shard_timeout" || exit 1
"$kubectl" patch job "$merge_job" --type=merge -p '{"spec":{"suspend":false}}'
wait_job "$merge_job" "$merge_timeout" || exit 1
echo "merged: see the merge pod's log ($kubectl logs job/$merge_job) and \$OUT/merged on the volume"
