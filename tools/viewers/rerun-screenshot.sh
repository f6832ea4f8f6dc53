#!/usr/bin/env bash
# Open a uavsim .rrd in the real Rerun viewer (rerun-sdk 0.36.3's native viewer, software
# Vulkan under a virtual X display) at a mission time and tab, save a screenshot, and judge it
# (tools/viewers/check_png.py: fails on a black, blank or error frame, or on viewer errors).
# At a time before the last slot the viewer is given the recording up to that slot, following
# its newest data (rerun_seek.py says why).
#
#   tools/viewers/rerun-screenshot.sh FILE.rrd OUT.png [TIME_S [TAB]]
#
# TIME_S defaults to 0 (the mission's start); TAB to the recording's first tab ("all schemes").
# Writes OUT.png (the viewer's 2x shot) and OUT.png.log (the viewer's log); exit status 0 when
# the frame passes. Set UAVSIM_SHOT_SIZE (default 1600x1000) for another window size.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
rrd=$(realpath "${1:?usage: rerun-screenshot.sh FILE.rrd OUT.png [TIME_S [TAB]]}")
out=$(realpath -m "${2:?usage: rerun-screenshot.sh FILE.rrd OUT.png [TIME_S [TAB]]}")
time_s=${3:-0}
tab=${4:-}
size=${UAVSIM_SHOT_SIZE:-1600x1000}
ensure_rerun_viewer
py="$venv/bin/python"
work=$(mktemp -d)
xpid=
cleanup() { [[ -n $xpid ]] && kill "$xpid" 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT
mkdir -p "$(dirname "$out")"

# The blueprint that follows the newest data (and shows TAB), given the recording's blueprint
# id, and the slot after which the recording is cut so that the newest data is at TIME_S.
read -r rid colours cut < <("$py" "$viewers_dir/rerun_seek.py" "$rrd" "$work/seek-random.rbl" "$time_s" ${tab:+"$tab"})
# The Rerun CLI, its log kept aside; a failure says which command failed and how.
rerun_cli() {
    "$venv/bin/rerun" "$@" 2>>"$work/cli.log" && return 0
    echo "rerun-screenshot: 'rerun $1 $2' failed; its log ends:" >&2
    tail -5 "$work/cli.log" >&2
    return 1
}
# The entity paths of FILE's chunks; those of the blueprint store (the viewer's own).
entities() { rerun_cli rrd print "$1" | sed -n 's/^Chunk(.*) - \(\/[^ ]*\) - .*/\1/p' | sort -u; }
blueprint_entity='^/(container|view|viewport|time_panel|selection_panel)(/|$)'
drop_args() { local e; for e in "$@"; do printf -- '--drop-entity\n%s\n' "$e"; done; }
# What the viewer opens: the recording, or at an earlier time its cut and its blueprint.
shown=("$rrd")
if [[ $cut != end ]]; then
    # Slots 0..cut-1 and the static data, without the blueprint (a split file sends its
    # blueprint's activation before the blueprint itself, and the viewer then shows a default
    # layout), under the recording's own id (the split appends a suffix).
    mkdir -p "$work/split"
    rerun_cli rrd split --output-dir "$work/split" --timeline slot --time "$cut" "$rrd"
    first=$(ls "$work/split"/*_0__"$cut".rrd)
    mapfile -t drop < <(drop_args $(entities "$first" | grep -E "$blueprint_entity"))
    rerun_cli rrd filter "$first" "${drop[@]}" -o "$work/cut-data.rrd"
    rerun_cli rrd route --recording-id "$rid" "$work/cut-data.rrd" -o "$work/cut.rrd"
    # The recording's blueprint on its own (every data entity dropped).
    mapfile -t drop < <(drop_args $(entities "$rrd" | grep -Ev "$blueprint_entity"))
    rerun_cli rrd filter "$rrd" "${drop[@]}" -o "$work/blueprint.rrd"
    shown=("$work/cut.rrd" "$work/blueprint.rrd")
fi
# The seek blueprint under the recording's blueprint id.
rerun_cli rrd route --recording-id "$rid" "$work/seek-random.rbl" -o "$work/seek.rbl"

display=$(free_display)
Xvfb ":$display" -screen 0 "${size}x24" -nolisten tcp >/dev/null 2>&1 &
xpid=$!
for _ in $(seq 50); do [[ -e /tmp/.X11-unix/X$display ]] && break; sleep 0.1; done
rm -f "$out"
mkdir -p "$work/xdg"
# The viewer exits 102 after saving the shot (0.36.3: "Failed to take store hub"), so its
# status says nothing; the shot and the log do.
DISPLAY=":$display" XDG_RUNTIME_DIR="$work/xdg" WGPU_BACKEND=vulkan RERUN_ANALYTICS=0 \
    timeout 300 "$venv/bin/rerun" --new "${shown[@]}" "$work/seek.rbl" --window-size "$size" \
    --screenshot-to "$out" >"$out.log" 2>&1 || true
if [[ ! -s $out ]]; then
    echo "rerun-screenshot: no screenshot; the viewer's log ends:" >&2
    tail -5 "$out.log" >&2
    exit 1
fi
# Errors the viewer logged while loading the files (the window-size validation error of the
# virtual display and the exit panic after the shot are not the recording's).
if grep -E 'ERROR' "$out.log" | grep -v -E 'Surface::configure|maximum supported texture size' \
    | grep -E 're_importer|re_log_encoding|re_data_source|re_entity_db|re_chunk|re_viewer|blueprint' >&2; then
    echo "rerun-screenshot: the viewer logged errors (above)" >&2
    exit 1
fi
# The schemes' colours (the recording's properties) must be drawn.
"$py" "$viewers_dir/check_png.py" "$out" --colours "$colours"
