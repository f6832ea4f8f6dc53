#!/usr/bin/env bash
# Run the yardstick in its own venv: ${UAVSIM_VENV:-.venv-tools}, relative to the repo root.
# Usage: tools/yardstick/run.sh MISSION.toml [--set section.key=VALUE ...] --json OUT.json
#        tools/yardstick/run.sh --evaluate PLAN.json [--check]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${UAVSIM_VENV:-.venv-tools}"
case "$venv" in /*) ;; *) venv="$root/$venv" ;; esac
py="${PYTHON:-python3}"
if [ ! -x "$venv/bin/python" ]; then
    "$py" -m venv "$venv"
fi
stamp="$venv/.yardstick-requirements"
if ! cmp -s "$here/requirements.txt" "$stamp" 2>/dev/null; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
        -r "$here/requirements.txt"
    cp "$here/requirements.txt" "$stamp"
fi
exec "$venv/bin/python" "$here/yardstick.py" "$@"
