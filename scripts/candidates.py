#!/usr/bin/env python3
"""Tabulate several `sphgas suite --report DIR` runs side by side.

usage: scripts/candidates.py LABEL=DIR/suite.md [LABEL=DIR/suite.md ...]

Prints one markdown table: a row per (case, measure), a column per run,
each value marked ✓ (meets the suite's criterion), ✗ (does not) or left
unmarked (reported only), and the number of cases passing per run.
"""
import re
import sys


def read(path):
    """(case, measure) -> (value, mark), in order, and the passing count."""
    rows, case, passing = {}, None, None
    for line in open(path, encoding="utf-8"):
        if line.startswith("| ") and not line.startswith("| case"):
            # Cells split at unescaped pipes (a measure may hold "\\|ΔE\\|").
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])]
            if len(cells) < 9:
                continue
            case = cells[0] or case
            measure, value, criterion, verdict = cells[5], cells[6], cells[7], cells[8]
            mark = "" if criterion == "reported" else {"pass": " ✓", "FAIL": " ✗"}.get(verdict, " –")
            rows[(case, measure)] = value + mark
        elif " cases pass " in line:
            passing = line.split()[0]
    return rows, passing


def main(args):
    runs = [(a.split("=", 1)[0], read(a.split("=", 1)[1])) for a in args]
    keys = []
    for _, (rows, _) in runs:
        keys += [k for k in rows if k not in keys]
    labels = [label for label, _ in runs]
    print("| case | measure | " + " | ".join(labels) + " |")
    print("|---|---|" + "---:|" * len(labels))
    for case, measure in keys:
        cells = [rows.get((case, measure), "") for _, (rows, _) in runs]
        print(f"| {case} | {measure} | " + " | ".join(cells) + " |")
    print("| **cases passing** | | " + " | ".join(p or "" for _, (_, p) in runs) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
