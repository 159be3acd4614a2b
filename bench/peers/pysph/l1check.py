#!/usr/bin/env python3
"""Development check of a peer snapshot: L1 errors against the exact solution.

Only for sanity-checking the files peer.py writes; the numbers that go into
bench.csv are computed by `sphgas bench --peer-results`, with sphgas' own
definition. This file repeats that definition (src/problem/riemann.rs):

    L1(f) = mean over the gas particles with x in the window [-0.4, 0.4]
            of |f_i - f_exact(x_i, t_end)|,   f = rho, p, vx,

with the exact solution of Toro's Riemann solver (chapter 4), sampled
right-continuously at a discontinuity. Pure Python, no numpy needed:

    python3 l1check.py out/peer/tube1d/mpm_1000.csv [more.csv ...]
        [--scene examples/scenes/sod_seed_1d.toml]
"""

import argparse
import csv
import math
import pathlib
import sys

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[2]


class ExactRiemann:
    """Exact solution of the 1D Riemann problem of an ideal gas (Toro ch. 4)."""

    def __init__(self, left, right, gamma, x0=0.0):
        # left, right: (rho, u, p)
        self.rl, self.ul, self.pl = left
        self.rr, self.ur, self.pr = right
        self.g = gamma
        self.x0 = x0
        self.cl = math.sqrt(gamma * self.pl / self.rl)
        self.cr = math.sqrt(gamma * self.pr / self.rr)
        self.pstar, self.ustar = self._star()

    def _f(self, p, rk, pk, ck):
        g = self.g
        if p > pk:  # shock
            a = 2.0 / ((g + 1.0) * rk)
            b = (g - 1.0) / (g + 1.0) * pk
            q = math.sqrt(a / (p + b))
            return (p - pk) * q, q * (1.0 - 0.5 * (p - pk) / (b + p))
        # rarefaction
        e = (g - 1.0) / (2.0 * g)
        f = 2.0 * ck / (g - 1.0) * ((p / pk) ** e - 1.0)
        df = (p / pk) ** (-(g + 1.0) / (2.0 * g)) / (rk * ck)
        return f, df

    def _star(self):
        du = self.ur - self.ul
        # PVRS guess, kept positive
        p = 0.5 * (self.pl + self.pr) - 0.125 * du * (self.rl + self.rr) * (self.cl + self.cr)
        p = max(p, 1e-8)
        for _ in range(200):
            fl, dfl = self._f(p, self.rl, self.pl, self.cl)
            fr, dfr = self._f(p, self.rr, self.pr, self.cr)
            new = p - (fl + fr + du) / (dfl + dfr)
            new = max(new, 1e-12)
            if abs(new - p) / (0.5 * (new + p)) < 1e-14:
                p = new
                break
            p = new
        fl, _ = self._f(p, self.rl, self.pl, self.cl)
        fr, _ = self._f(p, self.rr, self.pr, self.cr)
        u = 0.5 * (self.ul + self.ur) + 0.5 * (fr - fl)
        return p, u

    def sample(self, x, t):
        """(rho, u, p) at x, t; the right state at a discontinuity."""
        g = self.g
        if t <= 0.0:
            return (self.rl, self.ul, self.pl) if x < self.x0 else (self.rr, self.ur, self.pr)
        s = (x - self.x0) / t
        ps, us = self.pstar, self.ustar
        if s < us:  # left of the contact
            rl, ul, pl, cl = self.rl, self.ul, self.pl, self.cl
            if ps > pl:  # left shock
                sl = ul - cl * math.sqrt((g + 1) / (2 * g) * ps / pl + (g - 1) / (2 * g))
                if s < sl:
                    return rl, ul, pl
                r = rl * (ps / pl + (g - 1) / (g + 1)) / ((g - 1) / (g + 1) * ps / pl + 1)
                return r, us, ps
            shl = ul - cl
            if s < shl:
                return rl, ul, pl
            cs = cl * (ps / pl) ** ((g - 1) / (2 * g))
            stl = us - cs
            if s >= stl:
                return rl * (ps / pl) ** (1 / g), us, ps
            c = 2 / (g + 1) * (cl + (g - 1) / 2 * (ul - s))
            r = rl * (c / cl) ** (2 / (g - 1))
            u = 2 / (g + 1) * (cl + (g - 1) / 2 * ul + s)
            p = pl * (c / cl) ** (2 * g / (g - 1))
            return r, u, p
        rr, ur, pr, cr = self.rr, self.ur, self.pr, self.cr
        if ps > pr:  # right shock
            sr = ur + cr * math.sqrt((g + 1) / (2 * g) * ps / pr + (g - 1) / (2 * g))
            if s >= sr:
                return rr, ur, pr
            r = rr * (ps / pr + (g - 1) / (g + 1)) / ((g - 1) / (g + 1) * ps / pr + 1)
            return r, us, ps
        shr = ur + cr
        if s >= shr:
            return rr, ur, pr
        cs = cr * (ps / pr) ** ((g - 1) / (2 * g))
        stl = us + cs
        if s < stl:
            return rr * (ps / pr) ** (1 / g), us, ps
        c = 2 / (g + 1) * (cr - (g - 1) / 2 * (ur - s))
        r = rr * (c / cr) ** (2 / (g - 1))
        u = 2 / (g + 1) * (-cr + (g - 1) / 2 * ur + s)
        p = pr * (c / cr) ** (2 * g / (g - 1))
        return r, u, p


def riemann_of_scene(scene):
    """The Riemann problem of a two-region scene, regions ordered along x."""
    regions = sorted(scene["region"], key=lambda r: r["lo"][0])
    left, right = regions
    vel = lambda r: (r.get("velocity") or [0.0])[0]
    gamma = scene["gas"]["gamma"]
    return ExactRiemann(
        (left["density"], vel(left), left["pressure"]),
        (right["density"], vel(right), right["pressure"]),
        gamma,
        x0=left["hi"][0],
    )


def window_of_scene(scene):
    lo, hi = scene["domain"]["lo"][0], scene["domain"]["hi"][0]
    c, half = 0.5 * (lo + hi), 0.4 * (hi - lo)
    return c - half, c + half


def l1(path, exact, t, window):
    n = 0
    e_rho = e_p = e_v = 0.0
    with open(path, newline="") as f:
        # Comment lines (a sphgas snapshot's first line) skipped.
        for row in csv.DictReader(line for line in f if not line.startswith("#")):
            x = float(row["x"])
            if x < window[0] or x > window[1]:
                continue
            r, u, p = exact.sample(x, t)
            e_rho += abs(float(row["rho"]) - r)
            e_p += abs(float(row["p"]) - p)
            e_v += abs(float(row["vx"]) - u)
            n += 1
    if n == 0:
        return 0.0, 0.0, 0.0, 0
    return e_rho / n, e_p / n, e_v / n, n


def load_scene(path):
    if tomllib is None:
        sys.exit("l1check.py needs Python 3.11 (tomllib)")
    with open(path, "rb") as f:
        return tomllib.load(f)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("snapshots", nargs="+")
    ap.add_argument("--scene", default=str(REPO / "examples/scenes/sod_seed_1d.toml"))
    ap.add_argument("--time", type=float, default=None, help="default: the scene's t_end")
    a = ap.parse_args()
    scene = load_scene(a.scene)
    exact = riemann_of_scene(scene)
    t = a.time if a.time is not None else scene["t_end"]
    window = window_of_scene(scene)
    for s in a.snapshots:
        rho, p, v, n = l1(s, exact, t, window)
        print(f"{s}: L1 rho {rho:.5f}  p {p:.5f}  v {v:.5f}  ({n} particles in [{window[0]:g}, {window[1]:g}])")


if __name__ == "__main__":
    main()
