"""How the LAMMPS drop strain depends on the shear rate (End Matter "DEM simulation"), against AQS.

Each LAMMPS run starts from the affinely sheared perfect crystal at
``--gamma-start`` (just below yield), shears at rate gamma_dot and stops
shortly after the first stress drop. At finite rate the 1e-8 d perturbation
(relaxed to rounding level below yield) needs time to grow once the lattice
is unstable, so the drop lags the Hessian gamma_c of the same crystal; the
lag shrinks with the rate. The AQS engine has no rate and drops at gamma_c
to its bisection tolerance. ``--lattice fcc`` runs the 3D crystal with
x || [1-10], y || [111].

Usage::

    python benchmarks/bench_dem_rate.py [--lattice triangular|fcc] [--cells 6,6] [--rates 1e-6,1e-7,1e-8]
                                        [--h 0.05] [--gamma-start G0] [--np 1]

Prints one row per run: engine, rate, gamma_drop, gamma_drop - gamma_c, sigma
before the drop relative to eqmain:stress at gamma_c, MD steps (or
minimisations), seconds.
"""

from __future__ import annotations

import argparse
import sys

from yieldphonon.dem import build_cell, run_dem
from yieldphonon.model import Model
from yieldphonon.numeric.elastic import stress
from yieldphonon.numeric.lattice import lattice_yield


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lattice", default="triangular", choices=("triangular", "fcc"))
    ap.add_argument("--h", type=float, default=0.05)
    ap.add_argument("--cells", default=None, help="repeats, e.g. 6,6 or 4,2,2 (default 6 x 6 / 4,2,2)")
    ap.add_argument("--gamma-start", type=float, default=None, help="default: gamma_c - 3e-4")
    ap.add_argument("--rates", default="1e-6,3e-7,1e-7,3e-8,1e-8")
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    if args.lattice == "fcc":
        model = Model("fcc", "hertz", h=args.h, orientation="x=[1-10],y=[111]")
        cells = (4, 2, 2)
    else:
        model = Model("triangular", "hertz", h=args.h)
        cells = (6, 6)
    if args.cells:
        cells = tuple(int(x) for x in args.cells.split(","))
    cell = build_cell(model, cells)
    gc = lattice_yield(model, cell.supercell).gamma_c
    g0 = gc - 3e-4 if args.gamma_start is None else args.gamma_start
    s_ref = stress(model, gc)[0, 1]
    print(f"# {model.label}, {cell.particles} particles (S = {cell.supercell.tolist()}); Hessian gamma_c of that "
          f"crystal = {gc:.10f}; gamma_start = {g0:.6f}")
    print(f"{'engine':<7} {'rate':>8} {'gamma_drop':>14} {'drop-gc':>11} {'sig/sig(gc)-1':>14} {'steps':>10} "
          f"{'seconds':>8}")

    def row(r, rate):
        print(f"{r.engine:<7} {rate:>8} {r.gamma_drop:>14.9f} {r.gamma_drop - gc:>11.2e} "
              f"{r.sigma_before_drop / s_ref - 1:>14.2e} {r.steps:>10d} {r.seconds:>8.2f}", flush=True)

    row(run_dem(model, "aqs", cells=cells, gamma_start=g0, gamma_end=gc + 1e-3, seed=args.seed), "-")
    try:
        from yieldphonon.dem.lammps import load_lammps

        load_lammps()
    except Exception as exc:  # noqa: BLE001
        print(f"# LAMMPS rows skipped: {exc}", file=sys.stderr)
        return 0
    for rate in [float(x) for x in args.rates.split(",")]:
        r = run_dem(model, "lammps", cells=cells, gamma_start=g0, gamma_end=gc + 5e-3, rate=rate, np=args.np,
                    sample_dgamma=max(1e-6, rate * 0.1), stop_after_drop=2e-5, seed=args.seed)
        row(r, f"{rate:g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
