#!/usr/bin/env python3
"""The markdown table of scripts/compare_revisions.sh: per scene, the old
revision's median wall seconds, and per scheme (and N) of this revision its
median, the ratio old/new, steps, force evaluations and the error measure;
where a scheme ran at several N, its wall time at the old L1(rho) on the
log-log line between the two N that bracket it."""
import csv, glob, math, os, statistics, sys

out, old_rev = sys.argv[1], sys.argv[2]
old, old_error = {}, {}
for scene, rep, wall, *error in csv.reader(open(os.path.join(out, "old.csv"))):
    old.setdefault(scene, []).append(float(wall))
    if error and error[0]:
        old_error[scene] = float(error[0])


def at_error(points, error):
    """(wall, N) at `error` between the two (error, wall, N) that bracket it."""
    points = sorted(points)
    for (e1, t1, n1), (e2, t2, n2) in zip(points, points[1:]):
        if e1 <= error <= e2 and e1 < e2:
            f = math.log(error / e1) / math.log(e2 / e1)
            return t1 * (t2 / t1) ** f, n1 * (n2 / n1) ** f
    return None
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
        by_n = {}
        for r in rs:
            by_n.setdefault(int(r["particles"]), []).append(r)
        points = []
        for n in sorted(by_n):
            t = statistics.median(float(r["wall_median_s"]) for r in by_n[n])
            r = by_n[n][0]
            points.append((float(r["error"]), t, n))
            print(f"| {scene}, N = {n} | {scheme} | {r['steps']} | {r['force_evaluations']} | {t:.3f} | "
                  f"{t_old / t:.2f} | {r['measure']} | {float(r['error']):.5g} |")
        found = at_error(points, old_error[scene]) if scene in old_error and len(points) > 1 else None
        if found:
            t, n = found
            print(f"| {scene}, N ≈ {n:.0f} | {scheme} at the old L1(ρ) | | | {t:.3f} | "
                  f"**{t_old / t:.2f}** | L1(ρ) | {old_error[scene]:.5g} |")
