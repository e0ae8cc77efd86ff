"""LAMMPS throughput of a 3D fcc crystal on 1 and 2 MPI ranks, and what the full protocol would cost.

The crystal: fcc Hertz, h = 0.05, x || [1-10], y || [111], the orthogonal
6-particle cell repeated ``--cells`` times (default 19 x 8 x 11: 10 032
particles, a box of about 18 d on each side). Each measurement is a
``run_dem(engine="lammps")`` call at the paper's rate 1e-8 and time step 0.1
from the sheared crystal at ``gamma_start`` = 0.05, including the per-sample
work of the engine (gathering the positions, energy and contacts every
1000 steps); the fixed cost of a call (LAMMPS start-up, the contact probe,
building the box, the Hessian gamma_c) is removed by timing two run lengths,
``steps/s = (n_long - n_short) / (t_long - t_short)``, and the median of
``--repeats`` such pairs is quoted. The projection is the paper's protocol
for this crystal: gamma from 0 to 1.25 gamma_c at 1e-8, dt = 0.1, i.e.
``1.25 gamma_c / 1e-9`` MD steps.

Usage::

    python benchmarks/bench_dem_mpi.py [--cells 19,8,11] [--steps 2000,6000] [--repeats 3] [--ranks 1,2]

Timings share the machine with whatever else runs on it (the 1-minute load
average after each measurement is printed); the speed-up on 2 ranks of a
2-core machine is bounded by 2 and by the other load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

from yieldphonon.dem import build_cell, run_dem
from yieldphonon.model import Model
from yieldphonon.numeric.lattice import lattice_yield

RATE, DT, G0 = 1e-8, 0.1, 0.05


def timed(model, cells, steps, np_):
    t0 = time.perf_counter()
    r = run_dem(model, "lammps", cells=cells, gamma_start=G0, gamma_end=G0 + steps * RATE * DT, rate=RATE, np=np_)
    assert r.steps == steps, r.steps
    return time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", default="19,8,11")
    ap.add_argument("--steps", default="2000,6000", help="short,long run lengths (MD steps)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    model = Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]")
    cells = tuple(int(x) for x in args.cells.split(","))
    cell = build_cell(model, cells)
    gc = lattice_yield(model, cell.supercell).gamma_c
    n_short, n_long = (int(x) for x in args.steps.split(","))
    full_steps = 1.25 * abs(gc) / (RATE * DT)
    print(f"# {model.label}: {cell.particles} particles, box {[round(float(x), 3) for x in cell.box(0).diagonal()]} d, "
          f"S = diag{cells} x unit {cell.unit.tolist()}; Hessian gamma_c = {gc:.10f}; "
          f"full protocol = {full_steps:.4g} MD steps; {os.cpu_count()} cores")
    out = {"particles": cell.particles, "cells": cells, "gamma_c": gc, "full_protocol_steps": full_steps, "ranks": {}}
    for np_ in (int(x) for x in args.ranks.split(",")):
        timed(model, cells, 200, np_)  # warm-up (imports, page cache)
        rates, overhead, loads = [], [], []
        for _ in range(args.repeats):
            ts, tl = timed(model, cells, n_short, np_), timed(model, cells, n_long, np_)
            rates.append((n_long - n_short) / (tl - ts))
            overhead.append(ts - n_short / rates[-1])
            loads.append(os.getloadavg()[0])
        sps = statistics.median(rates)
        wall = full_steps / sps
        out["ranks"][np_] = {"steps_per_second": sps, "all": rates, "call_overhead_s": statistics.median(overhead),
                             "full_protocol_hours": wall / 3600, "load_average": loads}
        print(f"np={np_}: {sps:8.1f} MD steps/s (median of {[round(x, 1) for x in rates]}; 1-min load average "
              f"{[round(x, 2) for x in loads]}), "
              f"{sps * cell.particles / 1e6:.2f} M particle-steps/s, call overhead {statistics.median(overhead):.1f} s; "
              f"full protocol {wall / 3600:.1f} h ({wall / 86400:.2f} days)", flush=True)
    if 1 in out["ranks"] and 2 in out["ranks"]:
        out["speedup_2"] = out["ranks"][2]["steps_per_second"] / out["ranks"][1]["steps_per_second"]
        print(f"speed-up on 2 ranks: {out['speedup_2']:.2f}")
    if args.json:
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
