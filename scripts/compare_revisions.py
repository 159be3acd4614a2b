#!/usr/bin/env python3
"""The markdown table of scripts/compare_revisions.sh: per scene, the old
revision's median wall seconds, and per scheme of this revision its median,
the ratio old/new, steps, force evaluations and the error measure."""
import csv, glob, os, statistics, sys

out, old_rev = sys.argv[1], sys.argv[2]
old = {}
for scene, rep, wall in csv.reader(open(os.path.join(out, "old.csv"))):
    old.setdefault(scene, []).append(float(wall))
print(f"| run | scheme | steps | force evaluations | wall s (median) | old {old_rev} / new | measure | error |")
print("|---|---|---:|---:|---:|---:|---|---:|")
for scene in ["sod_seed_1d", "galactic_disk", "sod_seed_2d"]:
    if scene not in old:
        continue
    t_old = statistics.median(old[scene])
    print(f"| {scene} (N as the scene) | old revision, default | | | {t_old:.3f} | 1 | | |")
    rows = {}
    for path in sorted(glob.glob(os.path.join(out, f"{scene}_*", "bench.csv"))):
        for r in csv.DictReader(open(path)):
            rows.setdefault(r["scheme"], []).append(r)
    for scheme, rs in rows.items():
        t = statistics.median(float(r["wall_median_s"]) for r in rs)
        r = rs[0]
        print(f"| {scene} | {scheme} | {r['steps']} | {r['force_evaluations']} | {t:.3f} | "
              f"{t_old / t:.2f} | {r['measure']} | {float(r['error']):.5g} |")
