#!/usr/bin/env bash
# Validate a Kubernetes manifest (default: k8s-sweep.yaml beside this script) against the
# Kubernetes OpenAPI schemas, strictly (an unknown or misspelt field is an error), with PyPI's
# kubernetes-validate in a virtual environment. CI runs it (.ci/run); no cluster is needed.
#
#   tools/cluster/validate-k8s.sh [MANIFEST.yaml]
#
# Checked against K8S_VERSIONS (default "1.25.0 1.37.0": the oldest and newest schemas the
# tool ships; Indexed Jobs and suspended Jobs are GA since 1.24). Environment: VENV (default
# target/cluster-venv in the repository), PYTHON (default python3). Exit 0 when every
# resource validates against every version, else the validator's code.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
manifest="${1:-$here/k8s-sweep.yaml}"
venv="${VENV:-$here/../../target/cluster-venv}"
tool_version=1.37.0
if [[ "$("$venv/bin/kubernetes-validate" --version 2>/dev/null)" != *"$tool_version"* ]]; then
  "${PYTHON:-python3}" -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check "kubernetes-validate==$tool_version"
fi
for version in ${K8S_VERSIONS:-1.25.0 1.37.0}; do
  "$venv/bin/kubernetes-validate" --strict --quiet -k "$version" "$manifest"
  echo "validated $manifest against Kubernetes $version (strict)"
done
