#!/usr/bin/env python3
"""PySPH as a peer on sphgas' speed-against-error plot (issue 13).

Runs the seed shock tube (tube1d, examples/scenes/sod_seed_1d.toml) or the
seed strip (strip2d, examples/scenes/sod_seed_2d.toml) with PySPH's gas
dynamics schemes and writes a results directory for
`sphgas bench --peer-results DIR`:

    DIR/runs.csv             one row per (scheme, particles)
    DIR/<scheme>_<N>.csv     the final state at t_end, sphgas' snapshot format

Normally called by run.sh (which sets up the virtual environment, HOME and
OMP_NUM_THREADS). Every timed run is a fresh Python process that builds the
problem, compiles (or loads from the cache in $HOME/.pysph) the PySPH
extension, and times only `solver.solve()`.
"""

import argparse
import csv
import json
import math
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[2]

PROBLEMS = {
    "tube1d": REPO / "examples/scenes/sod_seed_1d.toml",
    "strip2d": REPO / "examples/scenes/sod_seed_2d.toml",
}
SCHEMES = ("mpm", "gsph", "adke")

RUNS_COLUMNS = [
    "tool", "revision", "scheme", "particles", "steps", "force_evaluations",
    "threads", "repeats", "wall_median_s", "wall_min_s", "wall_max_s", "snapshot",
]

# Accelerations evaluated per time step by each scheme's default integrator
# (pysph.sph.integrator): PECIntegrator (mpm, adke) and EulerIntegrator
# (gsph) each call compute_accelerations() once per one_timestep(). The
# solver adds one initial evaluation before the first step, not counted.
EVALUATIONS_PER_STEP = {"mpm": 1, "gsph": 1, "adke": 1}

# Courant numbers dt c / dx of PySPH's example tubes (see fixed_dt).
EXAMPLE_COURANT = {
    1: 1e-4 * math.sqrt(1.4) / (0.5 / 640),
    2: 7.5e-6 * math.sqrt(1.4 * 1000.0) / 0.002,
}


# --------------------------------------------------------------------------
# The problem, as sphgas sets it up (src/problem/scene.rs)
# --------------------------------------------------------------------------

def load_scene(problem):
    with open(PROBLEMS[problem], "rb") as f:
        return tomllib.load(f)


def rust_round(v):
    """f64::round: half away from zero (v > 0 here)."""
    return math.floor(v + 0.5)


def lattice(region, d):
    """(counts, spacings) of a [[region]] (Scene::lattice)."""
    lens = [region["hi"][a] - region["lo"][a] for a in range(d)]
    if region.get("spacing") is not None:
        s = region["spacing"]
    else:
        s = (math.prod(lens) / region["particles"]) ** (1.0 / d)
    counts = [max(1, rust_round(lens[a] / s)) for a in range(d)]
    return counts, [lens[a] / counts[a] for a in range(d)]


def set_particle_count(scene, n):
    """Rescale every region's lattice to about n particles in all
    (Scene::set_particle_count)."""
    d = scene["dimension"]
    lats = [lattice(r, d) for r in scene["region"]]
    current = sum(math.prod(c) for c, _ in lats)
    factor = (current / n) ** (1.0 / d)
    for r, (_, sp) in zip(scene["region"], lats):
        geo = math.prod(sp) ** (1.0 / len(sp))  # geometric_mean()
        r.pop("particles", None)
        r["spacing"] = geo * factor


def gas_particles(scene):
    """Lattice gas particles: region by region, x fastest (Scene::build);
    the row index is sphgas' id."""
    import numpy as np

    d = scene["dimension"]
    gamma = scene["gas"]["gamma"]
    cols = {k: [] for k in ("x", "y", "u", "v", "rho", "p", "e", "m", "dx")}
    for r in scene["region"]:
        counts, sp = lattice(r, d)
        idx = np.arange(math.prod(counts))
        rem = idx.copy()
        pos = []
        for a in range(d):
            i = rem % counts[a]
            rem //= counts[a]
            pos.append(r["lo"][a] + (i + 0.5) * sp[a])
        vel = r.get("velocity") or [0.0] * d
        n = len(idx)
        one = np.ones(n)
        cols["x"].append(pos[0])
        cols["y"].append(pos[1] if d > 1 else 0.0 * one)
        cols["u"].append(vel[0] * one)
        cols["v"].append((vel[1] if d > 1 else 0.0) * one)
        cols["rho"].append(r["density"] * one)
        cols["p"].append(r["pressure"] * one)
        cols["e"].append(r["pressure"] / ((gamma - 1.0) * r["density"]) * one)
        cols["m"].append(r["density"] * math.prod(sp) * one)
        # the volume per particle as a length, for h = hdx * dx
        cols["dx"].append(math.prod(sp) ** (1.0 / d) * one)
    return {k: np.concatenate(v) for k, v in cols.items()}


# --------------------------------------------------------------------------
# PySPH's schemes with the parameters of PySPH's own examples
# --------------------------------------------------------------------------

def scheme_parameters(name, d):
    """(constructor keywords, initial h / dx, adaptive time step?) of a
    scheme, with the parameters of PySPH 1.0b2's own examples in
    pysph/examples/gas_dynamics/:

    1D: sod_shocktube.py (the Sod tube: the same pressure ratio 10), with
        h = hdx dx, hdx = 1.2, and kernel_factor = hdx for mpm and gsph (its
        configure_scheme). ADKE's k scales an h0 that sod_shocktube.py takes
        from the coarse side's spacing (8 times the dense side's; k = 0.3
        then gives h = 0.36 dx on our uniform lattice, and garbage), so ADKE
        takes blastwave.py's values instead, PySPH's 1D tube with equal
        densities on both sides like ours: k = 1.0, eps = 0.5, h0 = 1.5 dx.
    2D: shocktube.py (PySPH's 2D tube: a strip [0, 1] x [0, 0.1] like ours)
        for gsph and adke, h = 1.7 dx initially, gsph's kernel_factor 1.5.
        Its MPM turns the viscosity switches off (update_alpha1/2 False),
        which leaves the particles' alpha1 = alpha2 = 0 (setup_properties
        adds them as zeros; alpha1/alpha2 are only the switches' floors): no
        artificial viscosity, and the strip fails (L1(rho) 0.14 at 7398
        particles). MPM takes riemann_2d.py's values instead, PySPH's other
        2D gas example: the 1D set with kernel_factor = h / dx = 1.5.

    MPM takes an adaptive time step from its dt_cfl with the solver's
    default CFL number 0.3 (ShockTubeSetup.configure_scheme, shocktube.py);
    GSPH and ADKE compute no dt_cfl and run with a fixed dt, as in the
    examples (see fixed_dt).
    """
    if d == 1:
        table = {
            "mpm": (dict(kernel_factor=1.2, alpha1=1.0, alpha2=0.1, beta=2.0,
                         update_alpha1=True, update_alpha2=True), 1.2),
            "gsph": (dict(kernel_factor=1.2, g1=0.2, g2=0.4, rsolver=2,
                          interpolation=1, monotonicity=1, interface_zero=True,
                          hybrid=True, blend_alpha=2.0, niter=20, tol=1e-6), 1.2),
            "adke": (dict(alpha=1, beta=1, k=1.0, eps=0.5, g1=0.2, g2=0.4), 1.5),
        }
    else:
        table = {
            # riemann_2d.py's MPM (shocktube.py's has update_alpha1/2 off, and
            # then the particles' alpha1 = alpha2 = 0: no viscosity at all)
            "mpm": (dict(kernel_factor=1.5, alpha1=1.0, alpha2=0.1, beta=2.0,
                         update_alpha1=True, update_alpha2=True), 1.5),
            "gsph": (dict(kernel_factor=1.5, g1=0.25, g2=0.5, rsolver=2,
                          interpolation=1, monotonicity=2, interface_zero=True,
                          hybrid=False, blend_alpha=2.0, niter=40, tol=1e-6), 1.7),
            "adke": (dict(alpha=1, beta=1, k=1.0, eps=0.8, g1=0.5, g2=0.5), 1.7),
        }
    kw, hdx = table[name]
    return kw, hdx, name == "mpm"


def fixed_dt(d, dx, c_max):
    """The time step of the fixed-dt schemes (and MPM's first step): the
    Courant number dt c / dx of the example the parameters come from, at our
    resolution and sound speed. sod_shocktube.py: dt = 1e-4 with dx = 0.5 /
    640 on its dense side and c = sqrt(1.4), Courant 0.151; shocktube.py:
    dt = 7.5e-6 with dx = 0.002 and c = sqrt(1.4 * 1000), Courant 0.140."""
    return EXAMPLE_COURANT[d] * dx / c_max


def make_scheme(name, d, gamma):
    from pysph.sph.scheme import ADKEScheme, GasDScheme, GSPHScheme

    kw, _, _ = scheme_parameters(name, d)
    cls = {"mpm": GasDScheme, "gsph": GSPHScheme, "adke": ADKEScheme}[name]
    # has_ghosts: the mirror (x) and periodic (y) ghosts of the domain
    # manager get their derived properties updated, as the schemes ask
    # "if ghost particles (either mirror or periodic) are used".
    return cls(fluids=["fluid"], solids=[], dim=d, gamma=gamma,
               has_ghosts=True, **kw)


# --------------------------------------------------------------------------
# One run, in its own process
# --------------------------------------------------------------------------

def run_one(job):
    """Build, compile, solve (timed) and write the snapshot; return a dict."""
    import numpy as np
    from pysph.base.nnps import DomainManager
    from pysph.base.utils import get_particle_array as gpa
    from pysph.solver.application import Application
    import pysph

    scene = load_scene(job["problem"])
    if job["particles"] is not None:
        set_particle_count(scene, job["particles"])
    d = scene["dimension"]
    gamma = scene["gas"]["gamma"]
    t_end = job.get("t_end") or scene["t_end"]
    lo, hi = scene["domain"]["lo"], scene["domain"]["hi"]
    bx = scene["boundary"]["x"]
    assert bx["low"] != "periodic" and bx["high"] != "periodic", "tubes have walls at the x ends"
    if d == 2:
        by = scene["boundary"]["y"]
        assert by["low"] == by["high"] == "periodic", "the strip is periodic in y"
    gas = gas_particles(scene)
    name = job["scheme"]
    _, hdx, adaptive = scheme_parameters(name, d)
    c_max = max(math.sqrt(gamma * r["pressure"] / r["density"]) for r in scene["region"])
    dx_min = float(gas["dx"].min())
    dt = fixed_dt(d, dx_min, c_max)

    class Peer(Application):
        def create_scheme(self):
            return make_scheme(name, d, gamma)

        def configure_scheme(self):
            # pfreq: no intermediate output; the solver lands on tf exactly
            # (Solver._get_timestep shortens the last step).
            self.scheme.configure_solver(
                dt=dt, tf=t_end, adaptive_timestep=adaptive, pfreq=1 << 30)

        def create_domain(self):
            # Walls at the x ends: PySPH's mirror ghosts (as its own
            # sod_shocktube.py does); periodic in y for the strip.
            if d == 1:
                return DomainManager(xmin=lo[0], xmax=hi[0], mirror_in_x=True,
                                     n_layers=2)
            return DomainManager(xmin=lo[0], xmax=hi[0], ymin=lo[1], ymax=hi[1],
                                 mirror_in_x=True, periodic_in_y=True, n_layers=2)

        def create_particles(self):
            h = hdx * gas["dx"]
            kw = dict(x=gas["x"], u=gas["u"], rho=gas["rho"], p=gas["p"],
                      e=gas["e"], m=gas["m"], h=h, h0=h.copy())
            if d == 2:
                kw.update(y=gas["y"], v=gas["v"])
            fluid = gpa(name="fluid", **kw)
            # setup_properties adds orig_idx = 0..n-1: sphgas' id
            self.scheme.setup_properties([fluid])
            return [fluid]

    work = pathlib.Path(job["workdir"])
    work.mkdir(parents=True, exist_ok=True)
    app = Peer(fname=f"{name}_{len(gas['x'])}", output_dir=str(work))
    argv = (["--openmp"] if job.get("openmp", True) else []) + [
        "--disable-output", "-q", "-d", str(work)]
    if job.get("max_steps"):
        argv += ["--max-steps", str(job["max_steps"])]
    app.setup(argv)  # builds and compiles (cached under $HOME/.pysph)
    solver = app.solver
    t0 = time.perf_counter()
    solver.solve(show_progress=False)
    wall = time.perf_counter() - t0

    fluid = [pa for pa in app.particles if pa.name == "fluid"][0]
    real = np.asarray(fluid.tag) == 0  # drop mirror/periodic ghosts
    order = np.argsort(np.asarray(fluid.orig_idx)[real], kind="stable")
    get = lambda prop: np.asarray(getattr(fluid, prop))[real][order]
    ids = get("orig_idx")
    n = len(gas["x"])
    if len(ids) != n or not np.array_equal(ids, np.arange(n)):
        raise RuntimeError(f"expected gas particles 0..{n - 1}, got {len(ids)} rows")
    result = dict(
        revision=pysph.__version__, particles=n, steps=int(solver.count),
        t=float(solver.t), wall_s=wall, dt_initial=dt, adaptive_dt=adaptive,
    )
    if job.get("snapshot"):
        if abs(solver.t - t_end) > 1e-9 * max(1.0, t_end):
            raise RuntimeError(f"solver stopped at t = {solver.t!r}, not {t_end!r}")
        names = ["id", "x"] + (["y"] if d == 2 else []) + ["vx"] + (["vy"] if d == 2 else []) + [
            "rho", "p", "e", "m", "h"]
        cols = [ids, get("x")] + ([get("y")] if d == 2 else []) + [get("u")] + (
            [get("v")] if d == 2 else []) + [get(k) for k in ("rho", "p", "e", "m", "h")]
        bad = [k for k, c in zip(names, cols) if not np.all(np.isfinite(c))]
        if bad or not np.all(np.asarray(cols[names.index("rho")]) > 0):
            raise RuntimeError(f"the run blew up: non-finite or non-positive {bad or ['rho']}")
        write_snapshot(job["snapshot"], names, cols)
    return result


def write_snapshot(path, names, cols):
    """sphgas' snapshot CSV (src/io/csv.rs): shortest round-trip floats.

    Unlike sphgas' own files, no `# sphgas snapshot: ...` comment line first
    (it names a sphgas run); sphgas' reader takes files with or without one."""
    tmp = str(path) + ".tmp"
    with open(tmp, "w", newline="") as f:
        f.write(",".join(names) + "\n")
        for row in zip(*cols):
            f.write(str(int(row[0])) + "," + ",".join(repr(float(v)) for v in row[1:]) + "\n")
    os.replace(tmp, path)


# --------------------------------------------------------------------------
# The driver
# --------------------------------------------------------------------------

def spawn(job):
    """Run one job in a fresh interpreter; return its result dict."""
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(job, f)
        spec = f.name
    out = spec + ".out"
    try:
        p = subprocess.run([sys.executable, __file__, "_one", spec, out],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            tail = "\n".join(p.stdout.strip().splitlines()[-25:])
            raise RuntimeError(f"{job['scheme']} N={job['particles']} failed "
                               f"(exit {p.returncode}):\n{tail}")
        with open(out) as f:
            return json.load(f)
    finally:
        for x in (spec, out):
            if os.path.exists(x):
                os.remove(x)


def parse_list(text, kind):
    return [kind(t) for t in text.split(",") if t.strip()]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--problem", required=True, choices=sorted(PROBLEMS))
    ap.add_argument("--particles", default=None,
                    help="comma-separated total gas particle counts (default: the scene's own)")
    ap.add_argument("--schemes", default="mpm", help="comma-separated, of " + ",".join(SCHEMES))
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per (scheme, N)")
    ap.add_argument("--output", required=True, help="results directory")
    ap.add_argument("--no-warmup", action="store_true",
                    help="skip the untimed warm-up run per scheme")
    ap.add_argument("--keep-going", action="store_true",
                    help="a failing (scheme, N) is reported and skipped, not fatal")
    a = ap.parse_args(argv)

    schemes = parse_list(a.schemes, str)
    for s in schemes:
        if s not in SCHEMES:
            ap.error(f"unknown scheme {s!r}; known: {', '.join(SCHEMES)}")
    counts = parse_list(a.particles, int) if a.particles else [None]
    if a.repeat < 1:
        ap.error("--repeat must be at least 1")
    out = pathlib.Path(a.output).resolve()
    out.mkdir(parents=True, exist_ok=True)
    work = out / "work"
    threads = int(os.environ.get("OMP_NUM_THREADS", "0")) or os.cpu_count()

    rows, failures = [], []
    runs_csv = out / "runs.csv"
    # keep rows of earlier invocations for other (scheme, N)
    if runs_csv.exists():
        with open(runs_csv, newline="") as f:
            rows = list(csv.DictReader(f))

    def save():
        with open(runs_csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=RUNS_COLUMNS, lineterminator="\n")
            w.writeheader()
            w.writerows(rows)

    for scheme in schemes:
        if not a.no_warmup:
            # untimed: compiles the extension into $HOME/.pysph, warms caches
            t0 = time.perf_counter()
            try:
                spawn(dict(problem=a.problem, scheme=scheme, particles=counts[0],
                           workdir=str(work / f"{scheme}_warmup"), max_steps=20))
            except RuntimeError as e:
                if not a.keep_going:
                    raise
                failures.append(str(e))
                print(f"[pysph-peer] {scheme}: warm-up FAILED\n{e}", flush=True)
                continue
            print(f"[pysph-peer] {scheme}: warm-up (build + 20 steps) "
                  f"{time.perf_counter() - t0:.1f} s", flush=True)
        for n in counts:
            walls, res = [], None
            try:
                for k in range(a.repeat):
                    # the first repeat writes the snapshot (under a temporary
                    # name: N is known once the lattice is built)
                    job = dict(problem=a.problem, scheme=scheme, particles=n,
                               workdir=str(work / f"{scheme}_{n}_{k}"),
                               snapshot=str(out / f".{scheme}_{n}.csv") if k == 0 else None)
                    r = spawn(job)
                    if res is not None and r["steps"] != res["steps"]:
                        print(f"[pysph-peer] note: {scheme} N={n} repeat {k} took "
                              f"{r['steps']} steps, first {res['steps']}", flush=True)
                    res = res or r
                    walls.append(r["wall_s"])
                    print(f"[pysph-peer] {scheme} N={r['particles']} run {k + 1}/{a.repeat}: "
                          f"{r['wall_s']:.3f} s, {r['steps']} steps, t = {r['t']!r}", flush=True)
            except RuntimeError as e:
                if not a.keep_going:
                    raise
                failures.append(str(e))
                print(f"[pysph-peer] FAILED\n{e}", flush=True)
                continue
            snap = f"{scheme}_{res['particles']}.csv"
            os.replace(out / f".{scheme}_{n}.csv", out / snap)
            rows = [r for r in rows if r["snapshot"] != snap]
            rows.append(dict(
                tool="pysph", revision=res["revision"], scheme=scheme,
                particles=res["particles"], steps=res["steps"],
                force_evaluations=res["steps"] * EVALUATIONS_PER_STEP[scheme],
                threads=threads, repeats=a.repeat,
                wall_median_s=f"{statistics.median(walls):.6g}",
                wall_min_s=f"{min(walls):.6g}", wall_max_s=f"{max(walls):.6g}",
                snapshot=snap,
            ))
            save()
            try:
                sys.path.insert(0, str(HERE))
                import l1check
                scene = load_scene(a.problem)
                ex = l1check.riemann_of_scene(scene)
                l1 = l1check.l1(out / snap, ex, scene["t_end"], l1check.window_of_scene(scene))
                print(f"[pysph-peer] {snap}: L1 rho {l1[0]:.5f} p {l1[1]:.5f} v {l1[2]:.5f} "
                      f"(development check; sphgas bench computes the real one)", flush=True)
            except Exception as e:  # the check is a convenience only
                print(f"[pysph-peer] L1 check skipped: {e}", flush=True)
    save()
    if failures:
        print(f"[pysph-peer] {len(failures)} failure(s)", flush=True)
        return 1
    return 0


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "_one":
        with open(sys.argv[2]) as f:
            job = json.load(f)
        result = run_one(job)
        with open(sys.argv[3], "w") as f:
            json.dump(result, f)
        sys.exit(0)
    sys.exit(main())
