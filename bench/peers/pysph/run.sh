#!/usr/bin/env bash
# PySPH peer for `sphgas bench --peer-results` (see README.md here).
#
#   bench/peers/pysph/run.sh --problem tube1d|strip2d --particles 500,1000 \
#       [--schemes mpm,gsph,adke] [--repeat K] --output DIR
#
# Creates (or reuses) the virtual environment .venv beside this script with
# the pinned requirements.txt, then runs peer.py in it with OMP_NUM_THREADS
# (default 2), OMP_WAIT_POLICY (default passive) and HOME pointing at .cache
# beside this script, so that
# PySPH's compiled-extension cache (~/.pysph) stays out of the real home.
# PYSPH_PEER_PYTHON picks the interpreter for the venv (default python3).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
req="$here/requirements.txt"
python="${PYSPH_PEER_PYTHON:-python3}"

# The venv is (re)built when missing or when requirements.txt changed.
stamp="$venv/.requirements.sha256"
want="$(sha256sum "$req" | cut -d' ' -f1)"
if [[ ! -x "$venv/bin/python" || ! -f "$stamp" || "$(cat "$stamp")" != "$want" ]]; then
    echo "[pysph-peer] building the virtual environment $venv (PySPH compiles: several minutes)" >&2
    start=$(date +%s)
    rm -rf "$venv"
    "$python" -m venv "$venv"
    # 1. PySPH's build and run dependencies, pinned.
    grep -v -E '^\s*(#|$)|^pysph==' "$req" > "$venv/deps.txt"
    "$venv/bin/python" -m pip install --quiet --no-input -r "$venv/deps.txt"
    # 2. PySPH itself, built against those pins (not a fresh isolated set).
    pysph_pin="$(grep -E '^pysph==' "$req")"
    MAKEFLAGS="${MAKEFLAGS:--j2}" "$venv/bin/python" -m pip install --quiet --no-input \
        --no-build-isolation --no-deps "$pysph_pin"
    "$venv/bin/python" -m pip check >&2
    echo "$want" > "$stamp"
    echo "[pysph-peer] virtual environment built in $(( $(date +%s) - start )) s" >&2
fi

export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"
# Threads that wait sleep instead of spinning (libgomp's default spins): on
# a shared 2-core machine a spinning thread steals the core its partner
# needs, and PySPH's many short parallel loops then run 10-15 times slower
# (README.md). Set OMP_WAIT_POLICY=active to get libgomp's default back.
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}"
export HOME="$here/.cache"
mkdir -p "$HOME"
# `run.sh kelvin_helmholtz …` runs kelvin_helmholtz.py (PySPH's own KH
# example, measured as sphgas' case is) instead of the bench peer.
if [[ "${1:-}" == "kelvin_helmholtz" ]]; then
    shift
    exec "$venv/bin/python" "$here/kelvin_helmholtz.py" "$@"
fi
exec "$venv/bin/python" "$here/peer.py" "$@"
