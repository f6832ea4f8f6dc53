#!/usr/bin/env bash
# Regenerate the screenshots of docs/viewing.md: plan, fly and record the paper mission (its
# own method, 3 runs per scheme), then open the recordings in the real viewers at the mission's
# start and middle and save small copies under docs/viewing/.
#
#   tools/viewers/screenshots.sh
#
# Builds uavsim (release, default features: the Rerun recorder; CARGO_TARGET_DIR is honoured)
# first. Every shot is judged
# as in the viewer tests (tools/viewers/check_png.py, Foxglove's Problems panel); the script
# fails when one fails.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
# Width of the docs' copies (pixels).
DOC_WIDTH=${UAVSIM_DOC_WIDTH:-1200}
docs="$repo/docs/viewing"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$docs"

cargo build --release --quiet --manifest-path "$repo/Cargo.toml"
"${CARGO_TARGET_DIR:-$repo/target}/release/uavsim" plan-and-fly --out "$work/rec" >"$work/plan-and-fly.log"
rrd="$work/rec/paper.rrd"
mcap="$work/rec/paper.mcap"
half=$("$venv/bin/python" -c "import json,sys; m=json.load(open(sys.argv[1]))['mission']['time']; print(m['duration_s']/2)" "$work/rec/paper.plan.json")

small() { "$venv/bin/python" "$viewers_dir/check_png.py" "$1" --small "$docs/$2" "$DOC_WIDTH" >/dev/null; }

bash "$viewers_dir/rerun-screenshot.sh" "$rrd" "$work/rerun-start.png" 0
small "$work/rerun-start.png" rerun-start.png
bash "$viewers_dir/rerun-screenshot.sh" "$rrd" "$work/rerun-middle.png" "$half"
small "$work/rerun-middle.png" rerun-middle.png
bash "$viewers_dir/rerun-screenshot.sh" "$rrd" "$work/rerun-middle-gjt.png" "$half" GJT
small "$work/rerun-middle-gjt.png" rerun-middle-gjt.png

layout="$repo/tools/foxglove-layout.json"
bash "$viewers_dir/foxglove-screenshot.sh" "$mcap" "$layout" "$work/foxglove-start.png" 0
small "$work/foxglove-start.png" foxglove-start.png
bash "$viewers_dir/foxglove-screenshot.sh" "$mcap" "$layout" "$work/foxglove-middle.png" "$half" "GJT scene"
small "$work/foxglove-middle.png" foxglove-middle-fuj.png
small "$work/foxglove-middle-GJT_scene.png" foxglove-middle-gjt.png
ls -l "$docs"
