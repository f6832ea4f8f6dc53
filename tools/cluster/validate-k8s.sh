#!/usr/bin/env bash
# Validate a Kubernetes manifest (default: k8s-sweep.yaml beside this script) against the
# Kubernetes OpenAPI schemas, strictly (an unknown or misspelt field is an error), with PyPI's
# kubernetes-validate (pinned in requirements.txt beside this script) in the tools venv
# ${UAVSIM_VENV:-<repo>/.venv-tools}. CI runs it (.ci/run); no cluster is needed.
#
#   tools/cluster/validate-k8s.sh [MANIFEST.yaml]
#
# Checked against K8S_VERSIONS (default "1.29.0 1.37.0": the oldest Kubernetes the manifest
# supports and the newest schema the tool ships; backoffLimitPerIndex and podFailurePolicy's
# FailIndex are on by default since 1.29, GA in 1.33; Indexed and suspended Jobs since 1.24),
# then SHARDS against `completions` (k8s-sweep.sh --check). PYTHON (default python3) makes
# the venv. Exit 0 when every resource validates against every version and the shard counts
# agree, else the validator's code (2 for the shard counts).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
manifest="${1:-$here/k8s-sweep.yaml}"
venv="${UAVSIM_VENV:-$repo/.venv-tools}"

# One installer at a time (other tools share the venv).
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9
stamp="$venv/.cluster-requirements"
if ! cmp -s "$here/requirements.txt" "$stamp" 2>/dev/null; then
  [[ -x "$venv/bin/python" ]] || "${PYTHON:-python3}" -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
  cp "$here/requirements.txt" "$stamp"
fi
flock -u 9

for version in ${K8S_VERSIONS:-1.29.0 1.37.0}; do
  "$venv/bin/kubernetes-validate" --strict --quiet -k "$version" "$manifest"
  echo "validated $manifest against Kubernetes $version (strict)"
done
"$here/k8s-sweep.sh" --check "$manifest"
