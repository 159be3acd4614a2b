#!/usr/bin/env bash
# Speed at equal error against an older revision, interleaved in one
# session: per round, the old binary's `sphgas run` at each reference
# scene's own N (its wall seconds and errors to OUT/old.txt), then this
# checkout's default scheme with `sphgas bench` at several N (OUT/<scene>_<round>/bench.csv).
# The wall time at the old error is then read off the log-log line of
# error against wall time (docs/performance.md has the table).
#
# Usage: scripts/equal_error_vs_old.sh OLD_BIN [ROUNDS] [OUT]
# (OLD_BIN: `sphgas` of the old revision, built beside this checkout with
# its own CARGO_TARGET_DIR, e.g. `git worktree add ../old 346518e` and
# `CARGO_TARGET_DIR=../old-target cargo build --release -p sphgas-tui`)
set -euo pipefail
cd "$(dirname "$0")/.."
old=${1:?usage: scripts/equal_error_vs_old.sh OLD_BIN [ROUNDS] [OUT]}
rounds=${2:-3}; out=${3:-out/equal_error}
cargo build --release -q -p sphgas-tui
new=target/release/sphgas
mkdir -p "$out"; rm -f "$out/old.txt"
for round in $(seq "$rounds"); do
  for scene in sod_seed_1d galactic_disk sod_seed_2d; do
    echo "== $scene rep $round" >> "$out/old.txt"
    "$old" run "examples/scenes/$scene.toml" --no-output --quiet 2>&1 \
      | grep -E "^(wall seconds|L1 errors|steps |disk)" >> "$out/old.txt" || true
    case $scene in
      sod_seed_1d) parts=500,600,700,800,1000 ;;
      sod_seed_2d) parts=10000,15000,20000 ;;
      galactic_disk) parts=19958 ;;
    esac
    "$new" bench "examples/scenes/$scene.toml" --particles "$parts" --repeat 1 \
      --output "$out/${scene}_$round" --quiet > /dev/null
  done
done
echo "wrote $out/old.txt and $out/*/bench.csv"
