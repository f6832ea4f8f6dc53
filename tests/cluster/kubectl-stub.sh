#!/usr/bin/env bash
# A stand-in kubectl for tests/cluster/k8s.rs (no Kubernetes cluster runs in CI): it appends
# each call's arguments as one line to $STUB_LOG and plays the scenario $STUB_PLAY:
#   ok           both Jobs Complete
#   shards-fail  the shards Job Failed (FailedIndexes, indexes 1,3), its pods failed
#   merge-fail   the shards Job Complete, the merge Job Failed (PodFailurePolicy)
#   pending      the shards Job's pods stay Pending (a PVC that does not bind)
#   running      the shards Job runs and never ends
# Only the calls k8s-sweep.sh makes are known; any other exits 1, naming it.
set -euo pipefail
printf '%s\n' "$*" >>"${STUB_LOG:?}"
play="${STUB_PLAY:?}"
verb="$1"
case "$verb" in
  delete) echo "job.batch \"uavsim-sweep-shards\" deleted" ;;
  apply) echo "configmap/uavsim-sweep-config created"; echo "job.batch/uavsim-sweep-shards created"; echo "job.batch/uavsim-sweep-merge created" ;;
  patch) echo "job.batch/$3 patched" ;;
  get)
    kind="$2" name="${3:-}" jsonpath="${*: -1}"
    if [[ "$kind" == pods ]]; then
      case "$play" in
        pending) printf 'Pending uavsim-sweep-shards-0-abcde \nPending uavsim-sweep-shards-1-fghij \n' ;;
        shards-fail) printf 'Failed uavsim-sweep-shards-1-abcde \nSucceeded uavsim-sweep-shards-0-fghij \n' ;;
        *) printf 'Running uavsim-sweep-shards-0-abcde \n' ;;
      esac
      exit 0
    fi
    [[ "$kind" == job ]] || { echo "kubectl-stub: unknown call: $*" >&2; exit 1; }
    state=running
    case "$play:$name" in
      ok:*) state=complete ;;
      shards-fail:uavsim-sweep-shards) state=failed ;;
      merge-fail:uavsim-sweep-shards) state=complete ;;
      merge-fail:uavsim-sweep-merge) state=failed ;;
    esac
    case "$jsonpath" in
      *conditions*)
        case "$state:$name" in
          complete:*) echo "Complete|CompletionsReached|Reached expected number of succeeded pods" ;;
          failed:uavsim-sweep-shards) echo "Failed|FailedIndexes|Job has failed indexes" ;;
          failed:uavsim-sweep-merge) echo "Failed|PodFailurePolicy|Container merge for pod default/uavsim-sweep-merge-x failed with exit code 2 matching FailJob rule at index 0" ;;
        esac
        ;;
      *failedIndexes*) [[ "$state:$name" != failed:uavsim-sweep-shards ]] || printf '1,3' ;;
      *succeeded*) [[ "$state" == complete ]] && printf ' 4 ' || printf '2 1 1' ;;
      *) echo "kubectl-stub: unknown call: $*" >&2; exit 1 ;;
    esac
    ;;
  *) echo "kubectl-stub: unknown call: $*" >&2; exit 1 ;;
esac
