#!/bin/sh
# Regenerate every figure and number behind docs/results.md, and the page itself:
#
#   tools/make_results.sh [extra `uavsim figures` arguments]
#
# For each planning method (eh-aware, the default; paper, Algorithm 1; baseline) it runs
#   uavsim figures --method METHOD --out docs/figures/METHOD --commit COMMIT
# on the embedded paper mission (its 1000 Monte Carlo runs and seed, the full sweeps of
# missions/sweeps/ with 1000 runs per point), then writes docs/results.md from the three
# measurements.json with the commit, the date and the wall time of the run. COMMIT is
# `git rev-parse HEAD`, with `+uncommitted` when the sources differ from it. Extra arguments
# go to `uavsim figures` (e.g. `--sweep-points 3 --sweep-runs 200` for a quick look; the page
# then says what was run).
#
# Measured on the 2-core project machine shared with other builds (load average 8-14), at
# 1a9d5ae: 18 min 53 s of wall time for the three `uavsim figures` runs (11 min of CPU), plus
# 4 min 24 s to build; most of it is the eh-aware sweeps (22 points, three schemes each,
# 10-80 s of planning per scheme). On the idle machine, at 60fe1c8 and with the reliability
# sweep: 5 min 25 s of wall time for the whole run, the build already warm.
set -eu
cd "$(dirname "$0")/.."
cargo build --release --no-default-features --bin uavsim --example results_page
TARGET="${CARGO_TARGET_DIR:-target}/release"
COMMIT="$(git rev-parse HEAD)"
if ! git diff --quiet HEAD -- src Cargo.toml Cargo.lock missions assets examples; then
    COMMIT="$COMMIT+uncommitted"
fi
START="$(date +%s)"
for method in eh-aware paper baseline; do
    echo "== $method"
    # Start from an empty directory: no figure of an earlier layout survives.
    rm -rf "docs/figures/$method"
    "$TARGET/uavsim" figures --method "$method" --out "docs/figures/$method" --commit "$COMMIT" "$@"
done
echo "== reliability"
# The price of reliability (plans with outage targets; docs/outage.md), with the sweep's runs.
rm -rf docs/figures/reliability
"$TARGET/uavsim" sweep missions/sweeps/reliability.toml --out docs/figures/reliability
echo "== feedback"
# The value of channel feedback (fixed rates, feedback, the genie; docs/feedback.md).
rm -rf docs/figures/feedback
"$TARGET/uavsim" sweep missions/sweeps/feedback.toml --out docs/figures/feedback
SECONDS_TAKEN=$(( $(date +%s) - START ))
"$TARGET/examples/results_page" docs/figures docs/results.md "$COMMIT" "$(date -u +%Y-%m-%d)" "$SECONDS_TAKEN"
echo "done in $SECONDS_TAKEN s"
