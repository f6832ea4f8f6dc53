#!/usr/bin/env bash
# The planner-speed comparison of docs/performance.md ("Planner speed"): two uavsim binaries
# run the same workloads alternately, so both see the same machine state.
#
#   tools/speed_before_after.sh BEFORE_BIN AFTER_BIN [REPS]
#
# Workloads: `plan --scheme all` on paper.toml (REPS times each, default 3); GJT alone at
# N = 400 on one thread; the eve-radius sweep with `method = "eh-aware"` (9 points, 1000 runs
# each); planning with outage targets 5% / 5% / 25% per scheme (twice each). Prints wall
# seconds and the plans' ASR. Build a binary of another commit with, e.g.,
#   git worktree add /tmp/old <commit> && cargo build --release --manifest-path /tmp/old/Cargo.toml
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
before="$1"; after="$2"; reps="${3:-3}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
asr() { python3 -c "import json,sys; print(' '.join(f\"{s['scheme']} {s['asr_bps_hz']:.7f}\" for s in json.load(open(sys.argv[1]))['schemes']))" "$1"; }
timed() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N); python3 -c "print(f'{$t1 - $t0:.2f}')"; }
run_both() { # label, then the arguments after the binary
    local label="$1"; shift
    for side in before after; do
        local bin="${!side}"
        local s; s=$(timed "$bin" "$@" -o "$scratch/$side.json")
        echo "$label $side $s s $(asr "$scratch/$side.json")"
    done
}
for r in $(seq "$reps"); do run_both "plan-all rep$r" plan --scheme all; done
RAYON_NUM_THREADS=1 run_both "gjt N=400 one-thread" plan --scheme gjt --set time.slots=400
targets=(--set planner.connection_outage_max=0.05 --set planner.secrecy_outage_max=0.05
         --set planner.eh_outage_max=0.25)
for r in 1 2; do for scheme in fuj gjt woj; do
    run_both "targets $scheme rep$r" plan --scheme "$scheme" "${targets[@]}"
done; done
sed -e "s|^mission = .*|mission = \"$root/missions/paper.toml\"|" \
    "$root/missions/sweeps/eve-radius.toml" > "$scratch/eve-radius-eh-aware.toml"
for side in before after; do
    bin="${!side}"
    s=$(timed "$bin" sweep "$scratch/eve-radius-eh-aware.toml" --out "$scratch/sweep-$side")
    echo "sweep eve-radius eh-aware $side $s s ($(python3 -c "print(f'{9 * 60 / $s:.1f}')") points/min)"
done
