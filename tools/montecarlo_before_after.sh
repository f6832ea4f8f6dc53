#!/usr/bin/env bash
# The Monte Carlo comparison of docs/performance.md ("Simulator"): two uavsim binaries fly the
# paper mission's own plans alternately, so both see the same machine state.
#
#   tools/montecarlo_before_after.sh BEFORE_BIN AFTER_BIN [REPS] [RUNS]
#
# Per rate model (fixed, feedback) and thread count (1, 2): `fly --runs RUNS` (default 100000,
# 3 schemes x 100 slots x RUNS slot evaluations), REPS rounds (default 3), wall seconds, and
# the slot evaluations a second of the round's median. `fly` also calibrates the channel and,
# with feedback, computes the exact predictions: those are timed apart with `--runs 1`.
set -euo pipefail
before="$1"; after="$2"; reps="${3:-3}"; runs="${4:-100000}"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
"$after" plan --scheme all -o "$scratch/paper.plan.json" > /dev/null
timed() { local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null 2>&1; t1=$(date +%s.%N); python3 -c "print(f'{$t1 - $t0:.3f}')"; }
for rates in fixed feedback; do
    for threads in 1 2; do
        for side in before after; do
            bin="${!side}"
            fixed_cost=$(RAYON_NUM_THREADS=$threads timed "$bin" fly "$scratch/paper.plan.json" --runs 1 --rates "$rates")
            times=()
            for r in $(seq "$reps"); do
                times+=("$(RAYON_NUM_THREADS=$threads timed "$bin" fly "$scratch/paper.plan.json" --runs "$runs" --rates "$rates")")
            done
            python3 - "$rates" "$threads" "$side" "$runs" "$fixed_cost" "${times[@]}" <<'PY'
import statistics, sys
rates, threads, side, runs, fixed = sys.argv[1:6]
times = [float(t) for t in sys.argv[6:]]
t = statistics.median(times)
mc = t - float(fixed)
print(f"{rates} threads={threads} {side}: median {t:.2f} s (runs 1: {float(fixed):.2f} s), "
      f"{3 * 100 * int(runs) / mc:.3e} slot evaluations/s")
PY
        done
    done
done
