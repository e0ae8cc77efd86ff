"""``yieldphonon dem``: a stress-strain run of a DEM engine (Fig. 2b; 3D crystals; LAMMPS on MPI ranks)."""

from __future__ import annotations

HELP = """Shear the model's periodic crystal and report the stress drop against the Hessian yield
strain of exactly that crystal (same box, same k-set: see gamma_c_hessian and cell in the JSON).

  aqs     athermal quasistatic: energy minimisation at every strain step with a push along the
          unstable mode, the departure from the affine branch bisected (any potential, 2D/3D)
  lammps  the paper's protocol in LAMMPS: Hertz granular contacts, Tsuji damping e = 0.5,
          fix deform at --rate, time step 0.1 (pip install 'yieldphonon[dem]'); --np P runs it on
          P MPI ranks through the mpich wheel's mpiexec

Long LAMMPS runs write restart files (--restart-dir, or the cache for runs over a few minutes);
--resume continues from them; Ctrl-C stops at the next chunk, writes the curve so far and keeps
the restart. Limits: --rate in [1e-12, 1e-2]; at most 1e9 MD steps and 1e12 particle-steps
(raise with the Python API); aqs at most 5e4 particles, lammps 2e6.

JSON keys: engine, complete, particles, ranks, gamma_drop, sigma_before_drop, gamma_c_hessian,
drop_minus_gamma_c, samples, steps, seconds, cell, hessian, warnings, provenance.
--out FILE.csv (+ FILE.csv.json): gamma, sigma_xy, energy, contacts, ...

examples:
  yieldphonon dem --h 0.05
  yieldphonon dem --engine lammps --h 0.05 --gamma-start 0.1113 --gamma-end 0.1125
  yieldphonon dem --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]' --cells 2,1,1
"""


def register(sub):
    from yieldphonon.cli.args import add_model_args, finite_float, integer

    p = sub.add_parser("dem", help="DEM stress-strain run: drop strain against the Hessian gamma_c", description=HELP)
    p.add_argument("--engine", choices=("aqs", "lammps"), default="aqs", help="the DEM engine")
    add_model_args(p, default_h=None)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--N", type=integer("--N", 1, 10**6), default=None,
                   help="repeats per direction (2D default 6: the paper's 6 x 6)")
    g.add_argument("--cells", default=None, help="repeats per direction, e.g. 6,6 or 2,1,1")
    p.add_argument("--gamma-start", dest="gamma_start", type=finite_float("--gamma-start", -2, 2), default=None,
                   help="initial strain (default 0; the affinely sheared perfect crystal)")
    p.add_argument("--gamma-end", dest="gamma_end", type=finite_float("--gamma-end", -2, 2), default=None,
                   help="final strain (default 1.25 gamma_c of the same crystal)")
    p.add_argument("--rate", type=finite_float("--rate", 1e-12, 1e-2), default=None,
                   help="shear rate, lammps only (default 1e-8, the paper's)")
    p.add_argument("--np", type=integer("--np", 1, 4096), default=1, help="MPI ranks (lammps)")
    p.add_argument("--resume", action="store_true", help="continue from the restart directory (lammps)")
    p.add_argument("--restart-dir", dest="restart_dir", default=None, help="where restarts go (lammps)")
    p.add_argument("--seed", type=integer("--seed", 0, 2**62), default=0, help="seed of the 1e-8 d displacements")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--out", default=None, metavar="FILE.csv", help="write the curve (with a provenance sidecar)")
    p.set_defaults(func=run)
    return p


def run(args):
    from yieldphonon.cli.args import check_out, emit, flags, model_from_args
    from yieldphonon.cli.yielding import parse_cells_flag

    check_out(args, (".csv",))
    if args.h is None and args.spacing is None:
        from yieldphonon.model.potentials import get_potential

        with flags():
            if "h" in get_potential(args.potential).spacing.names:
                args.h = 0.05  # the paper's
    model = model_from_args(args)
    cells = args.N if args.N is not None else (parse_cells_flag(args.cells, model.dim) if args.cells else None)
    from yieldphonon.dem import run_dem
    from yieldphonon.dem.result import DemInterrupted

    kw = dict(engine=args.engine, cells=cells, gamma_start=args.gamma_start, gamma_end=args.gamma_end,
              rate=args.rate, np=args.np, resume=args.resume, restart_dir=args.restart_dir, out=args.out,
              progress=not (args.quiet or args.json), seed=args.seed)
    params = {k: v for k, v in kw.items() if k not in ("progress", "out")}
    with flags({"cells": "--N" if args.cells is None else "--cells", "gamma_start": "--gamma-start",
                "gamma_end": "--gamma-end", "restart_dir": "--restart-dir", "np": "--np", "model": "--potential"}):
        try:
            res = run_dem(model, **kw)
        except DemInterrupted as exc:
            _sidecar(args.out, model, params, exc.result.summary())
            raise
    s = res.summary()
    _sidecar(args.out, model, params, s)
    s.setdefault("warnings", [])
    gd, gc = s["gamma_drop"], s["gamma_c_hessian"]
    work = "minimisations" if res.engine == "aqs" else "MD steps"
    text = (f"{res.engine} ({model.label}), {s['particles']} particles on {s['ranks']} rank(s): stress drop after "
            f"gamma = {'none' if gd is None else f'{gd:.10g}'}; Hessian gamma_c of the same crystal "
            f"{'none' if gc is None else f'{gc:.10g}'}"
            + (f" (drop - gamma_c = {s['drop_minus_gamma_c']:.3g})" if s["drop_minus_gamma_c"] is not None else "")
            + f"; {s['steps']} {work} in {s['seconds']:.2f} s")
    if args.out:
        text += f"\nwrote {args.out} and {args.out}.json"
    emit(args, s, text, model=model, parameters=params)
    return 0


def _sidecar(path, model, params, summary):
    """The provenance sidecar of a DEM curve (also for an interrupted run)."""
    if path is None:
        return
    from yieldphonon._io import atomic_write
    from yieldphonon.outputs import dumps, provenance

    from yieldphonon.dem.result import CSV_COLUMNS

    atomic_write(path + ".json", dumps({"format": "yieldphonon-table-1", "provenance": provenance(model, params),
                                        "columns": {c: {"units": ""} for c in CSV_COLUMNS}, "summary": summary},
                                       indent=1) + "\n")
