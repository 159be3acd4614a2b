#!/usr/bin/env python3
"""Wall time at equal error, from a `sphgas bench` report's bench.csv.

usage: scripts/equal_error.py DIR/bench.csv REFERENCE_TOOL:SCHEME [OTHER_TOOL:SCHEME ...]

For every run of the reference line (e.g. pysph:mpm) and every other line
(e.g. sphgas:kdk08m), the other line's wall seconds at the reference run's
error, interpolated on the log-log line between the two neighbouring
resolutions that bracket that error (extrapolated from the nearest two when
none does, and then marked so), and the ratio reference / other. Prints a
markdown table. The plotted measure (`error` column) is the one compared.
"""
import csv
import math
import sys


def line(rows, tool, scheme, least=2):
    pts = sorted(
        (float(r["error"]), float(r["wall_median_s"]), int(r["particles"]))
        for r in rows
        if r["tool"] == tool and r["scheme"] == scheme and r["error"]
    )
    if len(pts) < least:
        sys.exit(f"{tool}:{scheme}: need at least {least} runs with an error, found {len(pts)}")
    return pts


def wall_at(pts, error):
    """(wall seconds at `error`, bracketed?) on the log-log line of `pts` (sorted by error)."""
    inside = [k for k in range(len(pts) - 1) if pts[k][0] <= error <= pts[k + 1][0]]
    k = inside[0] if inside else (0 if error < pts[0][0] else len(pts) - 2)
    (e0, t0, _), (e1, t1, _) = pts[k], pts[k + 1]
    f = math.log(error / e0) / math.log(e1 / e0)
    return math.exp(math.log(t0) + f * math.log(t1 / t0)), bool(inside)


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    rows = list(csv.DictReader(open(sys.argv[1], encoding="utf-8")))
    ref_tool, ref_scheme = sys.argv[2].split(":", 1)
    # The reference's runs are points; the others' are lines to read them on.
    ref = line(rows, ref_tool, ref_scheme, least=1)
    others = [a.split(":", 1) for a in sys.argv[3:]]
    curves = {f"{t}:{s}": line(rows, t, s) for t, s in others}
    head = f"| {ref_tool} {ref_scheme}: N | its error | its wall s |"
    rule = "|---:|---:|---:|"
    for name in curves:
        head += f" {name} wall s at that error | ratio |"
        rule += "---:|---:|"
    print(head)
    print(rule)
    for error, wall, n in sorted(ref, key=lambda p: p[2]):
        cells = f"| {n} | {error:.4g} | {wall:.3g} |"
        for pts in curves.values():
            t, bracketed = wall_at(pts, error)
            mark = "" if bracketed else " (extrapolated)"
            cells += f" {t:.3g}{mark} | {wall / t:.0f} |"
        print(cells)


if __name__ == "__main__":
    main()
