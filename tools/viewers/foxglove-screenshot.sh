#!/usr/bin/env bash
# Open a uavsim .mcap in the real Foxglove Studio 1.48 (npm's prebuilt @foxglove/studio-base in
# headless Chromium, software WebGL) with a layout, at a mission time, screenshot the layout's
# first tab and each TAB named, and read Foxglove's Problems panel.
#
#   tools/viewers/foxglove-screenshot.sh FILE.mcap LAYOUT.json OUT.png [TIME_S [TAB ...]]
#
# e.g. ... recordings/paper.mcap tools/foxglove-layout.json /tmp/fox.png 1.0 "GJT scene"
# Exit status 0 when the page had no error, the Problems panel was empty and every shot shows
# the schemes' colours (the MCAP's `<S>.colour` metadata; tools/viewers/check_png.py).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
usage="usage: foxglove-screenshot.sh FILE.mcap LAYOUT.json OUT.png [TIME_S [TAB ...]]"
mcap=$(realpath "${1:?$usage}"); layout=$(realpath "${2:?$usage}"); out=$(realpath -m "${3:?$usage}")
time_s=${4:-0}
shift $(( $# < 4 ? $# : 4 ))
ensure_venv
ensure_foxglove
py="$venv/bin/python"
work=$(mktemp -d)
spid=
cleanup() { [[ -n $spid ]] && kill "$spid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
# The page, the layout and the file in one served directory (links to the installed bundle).
for f in assets react.production.min.js react-dom.production.min.js; do
    ln -s "$cache/foxglove-web/$f" "$work/$f"
done
cp "$viewers_dir/foxglove/index.html" "$viewers_dir/foxglove/main.js" "$work/"
cp "$layout" "$work/layout.json"
ln -s "$mcap" "$work/file.mcap"
mkdir -p "$(dirname "$out")"
port=$(free_port)
node "$viewers_dir/foxglove/serve.js" "$work" "$port" >/dev/null 2>&1 &
spid=$!
for _ in $(seq 50); do (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break; sleep 0.1; done
status=0
NODE_PATH="$cache/node_modules" node "$viewers_dir/foxglove/shoot.js" "http://127.0.0.1:$port" "$out" "$time_s" "$@" \
    | tee "$out.log" || status=$?
colours=$("$py" -c '
import sys
from mcap.reader import make_reader
meta = {m.name: m.metadata for m in make_reader(open(sys.argv[1], "rb")).iter_metadata()}
print(",".join(v for k, v in sorted(meta.get("uavsim", {}).items()) if k.endswith(".colour")))
' "$mcap")
for shot in $(sed -n 's/^screenshot: //p' "$out.log"); do
    "$py" "$viewers_dir/check_png.py" "$shot" --colours "$colours" || status=1
done
exit "$status"
