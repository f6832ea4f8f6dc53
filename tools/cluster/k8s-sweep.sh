#!/usr/bin/env bash
# Run the sweep of a k8s-sweep.yaml: apply it, wait for the Indexed Job's shards, release the
# merge Job (created suspended) and wait for it. See k8s-sweep.yaml for what to adapt.
#
#   tools/cluster/k8s-sweep.sh [MANIFEST.yaml]   (default: k8s-sweep.yaml beside this script)
# Environment: KUBECTL (default kubectl), SHARD_TIMEOUT (default 48h), MERGE_TIMEOUT (1h).
set -euo pipefail
manifest="${1:-$(dirname "${BASH_SOURCE[0]}")/k8s-sweep.yaml}"
kubectl="${KUBECTL:-kubectl}"
"$kubectl" apply -f "$manifest"
"$kubectl" wait --for=condition=complete --timeout="${SHARD_TIMEOUT:-48h}" job/uavsim-sweep-shards
"$kubectl" patch job uavsim-sweep-merge --type=merge -p '{"spec":{"suspend":false}}'
"$kubectl" wait --for=condition=complete --timeout="${MERGE_TIMEOUT:-1h}" job/uavsim-sweep-merge
echo "merged: see the merge pod's log (kubectl logs job/uavsim-sweep-merge) and \$OUT/merged on the volume"
