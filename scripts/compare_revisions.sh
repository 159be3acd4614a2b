#!/usr/bin/env bash
# Speed of this checkout against an older revision, measured in one session
# on one machine, interleaved (old run, new runs, next scene, …) so that the
# machine's drift hits both alike. The old revision's `sphgas run` (its
# default scheme) is timed against this revision's `sphgas bench` rows (the
# default and the schemes given), on the three reference runs.
#
# Usage: scripts/compare_revisions.sh OLD_REV [REPEATS] [OUT_DIR] [-- SCHEME_SPEC…]
# (OLD_BIN=path: that binary of OLD_REV, built already, instead of a build;
# SWEEP=1: this revision at several N per scene instead of the scene's, and
# the table adds its wall time at the old revision's L1(rho), read off the
# log-log line of error against wall time: speed at equal error)
# e.g.   scripts/compare_revisions.sh 346518e 3 out/compare -- 'kdk06: integrator = "kdk"; courant = 0.6'
# Writes OUT_DIR/old.csv, OUT_DIR/<scene>_<rep>/bench.csv and prints a
# markdown table of medians (scripts/compare_revisions.py).
set -euo pipefail
cd "$(dirname "$0")/.."
old_rev=$1; repeats=${2:-3}; out=${3:-out/compare}
shift $(( $# < 3 ? $# : 3 ))
[ "${1:-}" = "--" ] && shift
schemes=("$@")
[ ${#schemes[@]} -eq 0 ] && schemes=('kdk06: integrator = "kdk"; courant = 0.6')
if [ -n "${OLD_BIN:-}" ]; then
  old=$OLD_BIN   # an old revision's binary built already (OLD_REV only names it)
else
  wt=$(mktemp -d)/old
  git worktree add --detach "$wt" "$old_rev" >/dev/null
  trap 'git worktree remove --force "$wt"' EXIT
  CARGO_TARGET_DIR="$out/old-target" cargo build --release -q -p sphgas-tui --manifest-path "$wt/Cargo.toml"
  old="$out/old-target/release/sphgas"
fi
cargo build --release -q -p sphgas-tui
new=target/release/sphgas
mkdir -p "$out"; rm -f "$out/old.csv"
args=(--scheme default)
for s in "${schemes[@]}"; do args+=(--scheme "$s"); done
for rep in $(seq "$repeats"); do
  for scene in sod_seed_1d galactic_disk sod_seed_2d; do
    # wall seconds and L1(rho) (none for the disk) of the old run
    "$old" run "examples/scenes/$scene.toml" --no-output --quiet \
      | awk -v s="$scene" -v r="$rep" '/^wall seconds/ {w = $3} /^L1 errors/ {e = $4}
                                      END {print s "," r "," w "," e}' >> "$out/old.csv"
    sweep=()
    if [ -n "${SWEEP:-}" ]; then
      case $scene in
        sod_seed_1d) sweep=(--particles 500,600,700,800,1000) ;;
        sod_seed_2d) sweep=(--particles 10000,15000,20000) ;;
      esac
    fi
    "$new" bench "examples/scenes/$scene.toml" --repeat 1 "${sweep[@]}" "${args[@]}" --output "$out/${scene}_$rep" --quiet >/dev/null
  done
done
python3 scripts/compare_revisions.py "$out" "$old_rev"
