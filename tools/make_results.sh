#!/bin/sh
# Regenerate docs/figures/<method>/ (every figure and measurements.json behind docs/results.md)
# for each planning method: the paper mission, its 1000 Monte Carlo runs and seed, the full
# sweeps of missions/sweeps/ (1000 runs per point). Extra arguments go to `uavsim figures`
# (e.g. --sweep-points 3 --sweep-runs 200 for a quick look).
set -eu
cd "$(dirname "$0")/.."
cargo build --release --no-default-features
BIN="${CARGO_TARGET_DIR:-target}/release/uavsim"
METHODS="paper baseline"
# The improved planner, once it is on this branch.
if "$BIN" figures --help | grep -q "eh-aware"; then
    METHODS="$METHODS eh-aware"
fi
for method in $METHODS; do
    echo "== $method"
    "$BIN" figures --method "$method" --out "docs/figures/$method" "$@"
done
