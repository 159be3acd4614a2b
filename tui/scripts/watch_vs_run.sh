#!/usr/bin/env bash
# What watching costs: steps/s of `sphgas run` and of `sphgas watch` (in a
# 120x40 pseudo-terminal made by script(1), quitting at t_end) on the same
# scene, runs interleaved, median of N each. It also prints watch's own
# account of its cost (hand-over time, screen-thread CPU), which unlike the
# wall clock does not depend on what else the machine is doing.
#
#   tui/scripts/watch_vs_run.sh [SCENE] [N]        (from the repository root)
#
# SPHGAS names the binary (default target/release/sphgas; build it with
# cargo build --release -p sphgas-tui).
set -euo pipefail
scene=${1:-examples/scenes/sod_seed_2d.toml}
n=${2:-3}
bin=${SPHGAS:-target/release/sphgas}
log=$(mktemp)
run_once() {
    "$bin" run "$scene" --no-output --quiet | awk '/^steps\/s/ {print "run", $2}' | tee -a "$log"
}
watch_once() {
    script -qfec "stty cols 120 rows 40; $bin watch $scene --no-output --exit-at-end" /dev/null \
        | tr -d '\r' | grep -a -E '^(steps/s|watching) ' | sed 's/^steps\/s */watch /' | tee -a "$log"
}
# Alternate which goes first, so a change in the machine's load during the
# measurement does not favour one of them.
for i in $(seq "$n"); do
    if ((i % 2)); then run_once; watch_once; else watch_once; run_once; fi
done
median() { grep "^$1 " "$log" | awk '{print $2}' | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
run=$(median run)
watch=$(median watch)
echo "median steps/s: run $run, watch $watch, loss $(awk -v r="$run" -v w="$watch" 'BEGIN {printf "%.1f %%", 100 * (1 - w / r)}')"
rm -f "$log"
