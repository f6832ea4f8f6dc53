#!/usr/bin/env bash
# Run the recording checker in its own venv: ${UAVSIM_VENV:-<repo>/.venv-tools}.
# Installs the pinned Python requirements and, with npm, the official Foxglove JSON Schemas
# (@foxglove/schemas) into the venv, once; then runs check.py with the given arguments.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${UAVSIM_VENV:-$repo/.venv-tools}"
python="${PYTHON:-python3}"
schemas_version="2.1.0"

# One installer at a time (tests may call this script in parallel).
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9

stamp="$venv/.check_recordings-installed"
want="$(cat "$here/requirements.txt"; echo "@foxglove/schemas@$schemas_version")"
if [[ ! -f "$stamp" ]] || [[ "$(cat "$stamp")" != "$want" ]]; then
    [[ -x "$venv/bin/python" ]] || "$python" -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
    npm install --silent --no-audit --no-fund --prefix "$venv/npm" "@foxglove/schemas@$schemas_version" >/dev/null
    # The package ships its JSON Schemas as JavaScript objects: write them out as JSON.
    (cd "$venv/npm" && node -e '
        const s = require("@foxglove/schemas/jsonschema");
        process.stdout.write(JSON.stringify(s));
    ') >"$venv/foxglove-jsonschema.json.tmp"
    mv "$venv/foxglove-jsonschema.json.tmp" "$venv/foxglove-jsonschema.json"
    # The Rerun CLI asks about analytics on first use; keep it quiet.
    "$venv/bin/python" -m rerun analytics disable >/dev/null 2>&1 || true
    printf '%s' "$want" >"$stamp"
fi
flock -u 9

export FOXGLOVE_JSON_SCHEMAS="$venv/foxglove-jsonschema.json"
exec "$venv/bin/python" "$here/check.py" "$@"
