#!/usr/bin/env bash
# Median of several runs of `sphgas run` (wall seconds, particle-steps/s) for
# docs/performance.md's speed table. Usage: scripts/timings.sh [RUNS] [THREADS]
# Release build; run it on an otherwise idle machine.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-3}
threads=${2:-0}
cargo build --release -p sphgas-tui -q
bin=target/release/sphgas

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

case_run() {
  local label=$1; shift
  local walls=() rates=() steps=""
  for _ in $(seq "$runs"); do
    out=$("$bin" run "$@" --quiet --no-output --threads "$threads")
    walls+=("$(awk '/^wall seconds/ {print $3}' <<<"$out")")
    rates+=("$(awk '/^particle-steps\/s/ {print $2}' <<<"$out")")
    steps=$(awk '/^steps / {print $2}' <<<"$out")
  done
  printf '%-28s steps %6s  wall %8.3f s  %.3e particle-steps/s\n' "$label" "$steps" \
    "$(printf '%s\n' "${walls[@]}" | median)" "$(printf '%s\n' "${rates[@]}" | median)"
}

case_run "1D N=1000 (default)" examples/scenes/sod_seed_1d.toml
case_run "1D N=1000 (seed scheme)" examples/scenes/sod_seed_1d_paper.toml
case_run "1D N=10000 (default)" examples/scenes/sod_seed_1d.toml --particles 10000
case_run "2D 30140 (default)" examples/scenes/sod_seed_2d.toml
case_run "2D galactic disk 19958" examples/scenes/galactic_disk.toml
