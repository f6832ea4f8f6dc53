#!/usr/bin/env bash
# The planner comparison table of docs/planner.md: for paper.toml and four variants, per scheme,
# the baseline, `paper` and `eh-aware` true ASR (iterations, seconds) from `uavsim plan`, and the
# yardstick's best ASR and seconds (tools/yardstick, CasADi IPOPT multi-start).
#
# Usage: tools/planner_table.sh [OUT_DIR]          (default OUT_DIR: target/planner-table)
# Env:   UAVSIM=path/to/uavsim   (default: build with cargo --release --no-default-features)
#        YARDSTICK=path/to/run.sh (default tools/yardstick/run.sh)
#        YARDSTICK_ARGS="--mode-seconds 60" (extra yardstick options)
#        RENDER_ONLY=1            only print the table from the files already in OUT_DIR
#        YARDSTICK_DIR=dir        reuse <variant>.json yardstick results from an earlier run of
#                                 the same yardstick instead of running it (the table says so)
# Prints a markdown table on stdout; plan files and yardstick JSON go to OUT_DIR.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
out="${1:-target/planner-table}"
mkdir -p "$out"
if [ -z "${UAVSIM:-}" ]; then
    cargo build --release --no-default-features --quiet >&2
    UAVSIM="${CARGO_TARGET_DIR:-target}/release/uavsim"
fi
yardstick="${YARDSTICK:-tools/yardstick/run.sh}"
read -r -a ys_args <<< "${YARDSTICK_ARGS:---mode-seconds 60}"
# name|override|extra yardstick options (N = 300 with the two baseline starts only: with six
# starts the yardstick takes hours there).
variants=(
    "paper||"
    "eve_close|geometry.eve_estimate=[0.8,0.0]|"
    "n300|time.slots=300|--starts 2"
    "radius05|geometry.eve_radius=0.5|"
    "alpha3|link.path_loss_exponent=3|"
)
for v in "${variants[@]}"; do
    [ -n "${RENDER_ONLY:-}" ] && { name="${v%%|*}"; [ -n "${YARDSTICK_DIR:-}" ] && [ -f "$YARDSTICK_DIR/$name.json" ] && cp "$YARDSTICK_DIR/$name.json" "$out/$name.yardstick.json"; continue; }
    IFS='|' read -r name set_arg extra <<< "$v"
    sets=(); [ -n "$set_arg" ] && sets=(--set "$set_arg")
    read -r -a extra_args <<< "$extra"
    for method in baseline paper eh-aware; do
        echo "== $name $method" >&2
        "$UAVSIM" plan missions/paper.toml "${sets[@]}" --method "$method" \
            -o "$out/$name.$method.json" >&2
    done
    if [ -n "${YARDSTICK_DIR:-}" ]; then
        if [ -f "$YARDSTICK_DIR/$name.json" ]; then
            cp "$YARDSTICK_DIR/$name.json" "$out/$name.yardstick.json"
        fi
    elif [ -x "$yardstick" ] || [ -f "$yardstick" ]; then
        echo "== $name yardstick" >&2
        bash "$yardstick" missions/paper.toml "${sets[@]}" --scheme all "${ys_args[@]}" \
            "${extra_args[@]}" --json "$out/$name.yardstick.json" >&2
    fi
done
python3 - "$out" "${YARDSTICK_DIR:-}" <<'PY'
import json, os, sys
out, reused = sys.argv[1], sys.argv[2]
rows = [("paper", "paper.toml"), ("eve_close", "eve at [0.8, 0]"), ("n300", "N = 300"),
        ("radius05", "R_E = 0.5"), ("alpha3", "alpha = 3")]
print("| mission | scheme | baseline | `paper` (it., s) | `eh-aware` (it., s) | yardstick (wall s, CPU s) | eh-aware vs yardstick |")
print("|---|---|---|---|---|---|---|")
for key, label in rows:
    plans = {}
    for m in ("baseline", "paper", "eh-aware"):
        p = os.path.join(out, f"{key}.{m}.json")
        if os.path.exists(p):
            plans[m] = {s["scheme"]: s for s in json.load(open(p))["schemes"]}
    yp = os.path.join(out, f"{key}.yardstick.json")
    ys = {s["scheme"]: s for s in json.load(open(yp))["schemes"]} if os.path.exists(yp) else {}
    for scheme in ("FUJ", "GJT", "WoJ"):
        if scheme not in plans.get("baseline", {}):
            print(f"| {label} | {scheme} | refused | | | | |")
            continue
        b = plans["baseline"][scheme]["asr_bps_hz"]
        cell = lambda s: f"{s['asr_bps_hz']:.4f} ({s['iterations']}, {s['plan_seconds']:.1f})"
        pa, eh = plans["paper"][scheme], plans["eh-aware"][scheme]
        if scheme in ys:
            y = ys[scheme]
            rel = 100.0 * (eh["asr_bps_hz"] / y["best_asr_bps_hz"] - 1.0)
            ycell = f"{y['best_asr_bps_hz']:.4f} ({y['seconds']:.0f}, {y.get('cpu_seconds', float('nan')):.0f})"
            rcell = f"{rel:+.2f} %"
        else:
            ycell, rcell = "(not run)", ""
        print(f"| {label} | {scheme} | {b:.4f} | {cell(pa)} | {cell(eh)} | {ycell} | {rcell} |")
if reused:
    print(f"\nYardstick results reused from {reused} (YARDSTICK_DIR).")
PY
