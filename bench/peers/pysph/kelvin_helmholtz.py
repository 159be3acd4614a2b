"""PySPH's own Kelvin-Helmholtz example beside sphgas' `kelvin_helmholtz` case.

Runs pysph.examples.gas_dynamics.kelvin_helmholtz_instability (McNally et
al. 2012's layers: rho 2|1 smoothed over delta = 0.025 with unequal masses
on a square lattice, shear +-0.5, v_y = 0.01 sin(4 pi x), p 2.5, gamma 5/3,
periodic unit box) at --nx particles along x with one of its schemes, then
measures the seeded mode's amplitude in every output with sphgas' measure
(src/problem/kelvin_helmholtz.rs, `mode_amplitude`: McNally's eqs. 11-14
with the particle volume m/rho as the weight). Prints t and the amplitude,
the largest amplitude over the seed (the suite's criterion is >= 10), and
writes DIR/<scheme>_<nx>.csv.

Normally called through run.sh (its virtual environment, HOME and
OMP_NUM_THREADS):

    bench/peers/pysph/run.sh kelvin_helmholtz --nx 100 --scheme mpm --output out/peer/kh
"""
import argparse
import glob
import os
import sys

import numpy as np


def mode_amplitude(x, y, vy, volume, k=4.0 * np.pi):
    """sphgas' measure of the mode k in v_y, interfaces at y = 1/4, 3/4."""
    nearest = np.where(y < 0.5, 0.25, 0.75)
    w = volume * np.exp(-k * np.abs(y - nearest))
    s = np.sum(w * vy * np.sin(k * x))
    c = np.sum(w * vy * np.cos(k * x))
    return 2.0 * np.hypot(s, c) / np.sum(w)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nx", type=int, default=100)
    ap.add_argument("--scheme", default="mpm", help="crksph, mpm, gsph or adke")
    ap.add_argument("--t-end", type=float, default=1.5)
    ap.add_argument("--pfreq", type=int, default=100, help="output every this many steps")
    ap.add_argument("--output", required=True)
    a = ap.parse_args()

    from pysph.examples.gas_dynamics import kelvin_helmholtz_instability as kh
    from pysph.solver.utils import load

    class Sized(kh.KHInstability):
        def initialize(self):
            super().initialize()
            self.nx = a.nx
            self.dx = (kh.xmax - kh.xmin) / a.nx
            self.dy = self.dx

    run_dir = os.path.join(a.output, f"{a.scheme}_{a.nx}")
    app = Sized(fname="kh")
    app.run([
        "--scheme", a.scheme, "--openmp", "--tf", str(a.t_end),
        "--pfreq", str(a.pfreq), "-d", run_dir, "-q",
    ])
    files = sorted(
        glob.glob(os.path.join(run_dir, "kh_*.npz")),
        key=lambda f: int(f.rsplit("_", 1)[1].split(".")[0]),
    )
    rows = []
    for f in files:
        d = load(f)
        pa = d["arrays"]["fluid"]
        rows.append((d["solver_data"]["t"], mode_amplitude(pa.x, pa.y, pa.v, pa.m / pa.rho)))
    out = os.path.join(a.output, f"{a.scheme}_{a.nx}.csv")
    with open(out, "w") as fh:
        fh.write("t,amplitude\n")
        for t, amp in rows:
            fh.write(f"{t:.6g},{amp:.6g}\n")
    for t, amp in rows:
        print(f"t = {t:.3f}  amplitude {amp:.5f}")
    seed = rows[0][1]
    print(f"{a.scheme}, nx = {a.nx}, {len(pa.x)} particles: "
          f"max amplitude / seed = {max(r[1] for r in rows) / seed:.3f}; wrote {out}")


if __name__ == "__main__":
    sys.exit(main())
