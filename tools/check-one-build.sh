#!/usr/bin/env bash
# Check that `cargo build` and `cargo test` resolve every crate they share with the same
# features, so that the README's second command (`cargo test --release --all-features`)
# reuses the first one's build (`cargo run --release -- plan-and-fly`) instead of rebuilding
# regex, arrow and the re_* crates (7-8 minutes; issue 29). Cargo builds a crate once per
# feature set, and dev-dependencies may turn on features of shared crates: Cargo.toml turns
# them on for the build too (see its regex-syntax entry). `.ci/run` runs this; it builds
# nothing (`cargo tree`, offline once Cargo.lock's crates are fetched).
#
#   tools/check-one-build.sh      exit 0 when the two agree, else 1, naming each crate
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# "NAME VERSION[ (proc-macro)] FEATURES" per line, one line per crate and feature set.
resolve() { # EDGES
  cargo tree --all-features -e "$1" -f '{p} {f}' --prefix none |
    sed 's/ (\*)$//; s| (/[^)]*)||' | sort -u
}
build="$(resolve normal,build)"
test="$(resolve normal,build,dev)"
differ="$(awk -F'\t' '
  { sub(/ /, "\t"); sub(/ /, "\t") }                       # name, version, rest
  { key = $1 " " $2; rest = $3; pm = ""
    if (rest ~ /^\(proc-macro\)/) { pm = " (proc-macro)"; sub(/^\(proc-macro\) ?/, "", rest) }
    key = key pm; f[FILENAME, key] = f[FILENAME, key] "[" rest "]"; seen[key]++ }
  END { for (k in seen)
          if ((ARGV[1], k) in f && (ARGV[2], k) in f && f[ARGV[1], k] != f[ARGV[2], k])
            print "  " k ": cargo build: " f[ARGV[1], k] ", cargo test: " f[ARGV[2], k] }
  ' <(echo "$build") <(echo "$test") | sort)"
if [[ -n "$differ" ]]; then
  echo "$0: these crates get other features in cargo test than in cargo build, so the README's" >&2
  echo "second command rebuilds them and every crate above them; turn the test's features on in" >&2
  echo "Cargo.toml's [dependencies] (as for regex-syntax):" >&2
  echo "$differ" >&2
  exit 1
fi
echo "one build: cargo build and cargo test resolve the $(echo "$build" | wc -l) crates of the build alike"
