"""How the LAMMPS drop strain depends on the shear rate (issue 5), with the AQS engine.

Each LAMMPS run starts from the affinely sheared perfect crystal at
``--gamma-start`` (just below yield), shears at rate γ̇ and stops shortly after
the first stress drop. At finite rate the 1e-8 d perturbation (relaxed to
rounding level below yield) needs time to grow once the lattice is unstable, so
the drop lags the Hessian γc; the lag shrinks with γ̇. The AQS engine has no
rate and drops at γc to its bisection tolerance.

Usage::

    python benchmarks/bench_dem_rate.py [--gamma-start G0] [--rates 1e-6,1e-7,1e-8] [--h 0.05] [--N 6]

Prints one row per run: engine, rate, γ_drop, γ_drop − γc, σ before the drop
relative to eqmain:stress at γc, MD steps (or minimisations), seconds.
"""

from __future__ import annotations

import argparse
import sys

from yieldphonon.numeric.dem.aqs import run_aqs
from yieldphonon.numeric.stress import sigma_xy
from yieldphonon.numeric.yielding import gamma_c_lattice


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.05)
    ap.add_argument("--N", type=int, default=6)
    ap.add_argument("--gamma-start", type=float, default=None, help="default: gamma_c - 5e-4")
    ap.add_argument("--rates", default="1e-6,3e-7,1e-7,3e-8,1e-8")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    gc = gamma_c_lattice(args.h, args.N, args.N, potential="hertz").gamma_c
    g0 = gc - 5e-4 if args.gamma_start is None else args.gamma_start
    s_ref = sigma_xy(gc, args.h)
    print(f"# h={args.h} N={args.N} gamma_c={gc:.10f} (numeric core, lattice Hessian); gamma_start={g0:.6f}")
    hdr = f"{'engine':<7} {'rate':>8} {'gamma_drop':>14} {'drop-gc':>11} {'sig/sig(gc)-1':>14} {'steps':>10} {'seconds':>8}"
    print(hdr)

    def row(r, rate):
        print(
            f"{r.engine:<7} {rate:>8} {r.gamma_drop:>14.9f} {r.gamma_drop - gc:>11.2e} "
            f"{r.sigma_before_drop / s_ref - 1:>14.2e} {r.steps:>10d} {r.seconds:>8.2f}",
            flush=True,
        )

    row(run_aqs(args.h, args.N, g0, gc + 1e-3, seed=args.seed), "-")
    try:
        from yieldphonon.numeric.dem.lammps import load_lammps, run_lammps

        load_lammps()
    except Exception as exc:  # noqa: BLE001
        print(f"# LAMMPS rows skipped: {exc}", file=sys.stderr)
        return 0
    for rate in [float(x) for x in args.rates.split(",")]:
        r = run_lammps(
            args.h,
            args.N,
            g0,
            gc + 5e-3,
            rate=rate,
            sample_dgamma=max(1e-6, rate * 0.1),
            stop_after_drop=2e-5,
            seed=args.seed,
        )
        row(r, f"{rate:g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
