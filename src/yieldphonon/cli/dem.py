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
--resume continues from them after checking the restart as a whole (a damaged, edited or other
run's restart is refused, exit 2); a run without --resume never replaces a restart, and a
directory in use by another job is refused. Ctrl-C stops at the next chunk, writes the curve so
far (--out) and keeps the restart (exit 130). An --out that cannot be written after the run is
saved in the cache instead (the message says where; exit 2). Limits: --rate in [1e-12, 1e-2]; at
most 1e9 MD steps and 1e12 particle-steps (raise with the Python API); aqs at most 5e4
particles, lammps 2e6 (refused before anything is built); --np at most 4 x the cores.

--cells takes counts (6,6 or 2,1,1) or a supercell matrix in the primitive basis, rows
separated by ';' (e.g. '4,0;2,4').

JSON keys: engine, complete, particles, ranks, gamma_drop, sigma_before_drop, gamma_c_hessian,
drop_minus_gamma_c, samples, steps, seconds, cell, hessian, meta, warnings, provenance.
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
    g.add_argument("--cells", default=None, help="repeats per direction, e.g. 6,6 or 2,1,1, or a supercell "
                                                 "matrix with rows separated by ';', e.g. '4,0;2,4'")
    p.add_argument("--gamma-start", dest="gamma_start", type=finite_float("--gamma-start", -2, 2), default=None,
                   help="initial strain (default 0; the affinely sheared perfect crystal)")
    p.add_argument("--gamma-end", dest="gamma_end", type=finite_float("--gamma-end", -2, 2), default=None,
                   help="final strain (default 1.25 gamma_c of the same crystal)")
    p.add_argument("--rate", type=finite_float("--rate", 1e-12, 1e-2), default=None,
                   help="shear rate, lammps only (default 1e-8, the paper's)")
    from yieldphonon.dem.mpi import max_ranks

    p.add_argument("--np", type=integer("--np", 1, max_ranks(), why=f" (4 x the {max_ranks() // 4} cores)"),
                   default=1, help="MPI ranks (lammps)")
    p.add_argument("--resume", action="store_true", help="continue from the restart directory (lammps)")
    p.add_argument("--restart-dir", dest="restart_dir", default=None, help="where restarts go (lammps)")
    p.add_argument("--seed", type=integer("--seed", 0, 2**62), default=0, help="seed of the 1e-8 d displacements")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--out", default=None, metavar="FILE.csv", help="write the curve (with a provenance sidecar)")
    p.set_defaults(func=run)
    return p


def run(args):
    import sys

    from yieldphonon.cli.args import cells_arg, check_out, emit, flags, model_from_args

    check_out(args, (".csv",))
    if args.h is None and args.spacing is None:
        from yieldphonon.model.potentials import get_potential

        with flags():
            if "h" in get_potential(args.potential).spacing.names:
                args.h = 0.05  # the paper's
    model = model_from_args(args)
    cells = cells_arg(args, model.dim)
    from yieldphonon.dem import run_dem
    from yieldphonon.dem.result import DemInterrupted

    kw = dict(engine=args.engine, cells=cells, gamma_start=args.gamma_start, gamma_end=args.gamma_end,
              rate=args.rate, np=args.np, resume=args.resume, restart_dir=args.restart_dir,
              progress=None if (args.quiet or args.json) else "tty", seed=args.seed)
    params = {k: v for k, v in kw.items() if k != "progress"}
    with flags({"cells": "--N" if args.cells is None else "--cells", "gamma_start": "--gamma-start",
                "gamma_end": "--gamma-end", "restart_dir": "--restart-dir", "np": "--np", "model": "--potential",
                "resume": "--resume", "loading": "--loading", "orientation": "--orientation"}):
        from yieldphonon.dem.mpi import MpiError

        try:
            res = run_dem(model, **kw)  # no out=: the curve and its sidecar are written below, as one output
        except MpiError as exc:  # the launcher or a rank failed (not the input): its stderr goes to the log
            import logging

            first, _, rest = str(exc).partition("\n")
            logging.getLogger("yieldphonon").debug("%s", rest)
            print(f"yieldphonon dem: error: {first}" + (" (the ranks' output with -v)" if rest else ""),
                  file=sys.stderr)
            return 1
        except DemInterrupted as exc:
            part = exc.result
            s = part.summary()
            where = _write(args.out, part, model, params, s)
            g = part.gamma[-1] if part.gamma.size else float("nan")
            work = "minimisations" if part.engine == "aqs" else "MD steps"
            msg = f"interrupted at gamma = {g:.10g} after {part.steps} {work}"
            msg += f"; wrote the curve so far to {where}" if where else "; no curve written (no --out)"
            if exc.restart_dir:
                msg += f"; resume with --resume --restart-dir {exc.restart_dir}"
            print(f"yieldphonon dem: {msg}", file=sys.stderr)
            return 130
    s = res.summary()
    where = _write(args.out, res, model, params, s)
    s.setdefault("warnings", [])
    text = res.text(model.label)
    if where:
        text += f"\nwrote {where} and {where}.json"
    emit(args, s, text, model=model, parameters=params)
    return 0


def _write(path, res, model, params, summary):
    """The curve and its provenance sidecar, as one output (:func:`yieldphonon.outputs.write_csv`); its path.

    A failing write saves both in the cache and raises OutputError (exit 2) saying where.
    """
    if path is None:
        return None
    from yieldphonon.dem.result import CSV_COLUMNS, CSV_KINDS
    from yieldphonon.outputs import provenance, write_csv

    write_csv(path, {c: getattr(res, c) for c in CSV_COLUMNS}, provenance(model, params), CSV_KINDS, name="--out",
              summary=summary)
    return path
