#!/usr/bin/env python3
"""The shear layers' thickness in a Kelvin-Helmholtz run, from its snapshots.

usage: scripts/kh_layer_width.py OUTPUT_DIR [OUTPUT_DIR ...]

For every snapshot of `sphgas run examples/scenes/hard/kelvin_helmholtz.toml
--output DIR` (McNally et al.'s layers: v_x = +0.5 outside, -0.5 in the
stripe 0.25 < y < 0.75), v_x averaged over x in 100 bins of y (empty bins
skipped), and the 10-90 % width of each interface: the distance between
the heights where the mean v_x crosses +0.4 and -0.4. A layer that
thickens while the seeded mode does not grow is being spread by the
viscosity, not mixed by the billows.
"""
import csv
import glob
import sys


def profile(path):
    with open(path, encoding="utf-8") as f:
        head = f.readline()
        lines = [l for l in [head] + f.readlines() if not l.startswith("#")]
    t = float(head.split("t = ")[1].split(",")[0]) if "t = " in head else float("nan")
    nb = 100
    s, c = [0.0] * nb, [0] * nb
    for r in csv.DictReader(lines):
        b = min(nb - 1, int(float(r["y"]) * nb))
        s[b] += float(r["vx"])
        c[b] += 1
    return t, [((k + 0.5) / nb, s[k] / c[k]) for k in range(nb) if c[k]]


def crossing(points, level, lo, hi):
    for (y0, v0), (y1, v1) in zip(points, points[1:]):
        if lo <= y0 <= hi and (v0 - level) * (v1 - level) <= 0 and v0 != v1:
            return y0 + (level - v0) / (v1 - v0) * (y1 - y0)
    return float("nan")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for d in sys.argv[1:]:
        print(f"{d}\n| t | lower interface | upper interface |\n|---:|---:|---:|")
        for path in sorted(glob.glob(f"{d}/snapshot_*.csv")) + [f"{d}/final.csv"]:
            t, p = profile(path)
            lower = crossing(p, -0.4, 0.1, 0.45) - crossing(p, 0.4, 0.1, 0.45)
            upper = crossing(p, 0.4, 0.55, 0.9) - crossing(p, -0.4, 0.55, 0.9)
            print(f"| {t:g} | {lower:.4f} | {upper:.4f} |")


if __name__ == "__main__":
    main()
