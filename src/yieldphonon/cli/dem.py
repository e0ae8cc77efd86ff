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

--write-input DIR (lammps) writes DIR/data.lmp (the sheared start: atoms and the tilted box)
and DIR/in.shear (the commands the engine sends, its run chunks, a row of DIR/curve.csv per
sample with the --out columns; energy nan: granular styles report none) and does not run them;
exit 0. Run them inside DIR (relative paths): lmp -in in.shear, or mpiexec -n P lmp -in in.shear;
on one rank the curve equals the package's bit for bit. Not with --out, --resume, --restart-dir.
--dump-near-drop DIR (lammps) runs as usual, then replays the run in-process to the first stress
drop and writes DIR/before.dump (the last sample before the fall) and DIR/after.dump (the end of
the fall), LAMMPS text dumps; the JSON gets near_drop: paths, steps, strains, stresses, the
non-affine displacement (rms, max) and its overlap with the Hessian soft modes at gamma_c of the
same crystal (soft_mode.overlap for the whole drop, onset.overlap for its first sample interval;
1 = only along them; random_overlap for comparison); null and a warning if there is no drop.
The replay costs the run's time up to the drop again and runs on one rank (after --np P > 1 it
differs from the run by rounding, amplified by the event: near_drop.replay_sigma_error).

--cells takes counts (6,6 or 2,1,1) or a supercell matrix in the primitive basis, rows
separated by ';' (e.g. '4,0;2,4').

JSON keys: engine, complete, particles, ranks, gamma_drop, sigma_before_drop, gamma_c_hessian,
drop_minus_gamma_c, samples, steps, seconds, cell, hessian, meta, warnings, provenance
(+ near_drop with --dump-near-drop). With --write-input: directory, data, input, curve, run_in,
commands (serial, mpi), particles, md_steps, sample_every, samples, gamma_start, gamma_end, rate,
dt, restitution, restitution_passed, lammps_version, job_key, gamma_c_hessian, warnings, provenance.
--out FILE.csv (+ FILE.csv.json): gamma, sigma_xy, energy, contacts, ...

examples:
  yieldphonon dem --h 0.05
  yieldphonon dem --engine lammps --h 0.05 --gamma-start 0.1113 --gamma-end 0.1125
  yieldphonon dem --engine lammps --h 0.05 --gamma-start 0.1113 --gamma-end 0.1125 --write-input run1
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
    w = p.add_mutually_exclusive_group()
    w.add_argument("--write-input", dest="write_input", default=None, metavar="DIR",
                   help="lammps: write DIR/data.lmp and DIR/in.shear (run inside DIR: lmp -in in.shear) and stop")
    w.add_argument("--dump-near-drop", dest="dump_near_drop", default=None, metavar="DIR",
                   help="lammps: also write DIR/before.dump and DIR/after.dump around the first drop, and the "
                        "overlap of its non-affine displacement with the soft modes")
    p.set_defaults(func=run)
    return p


def run(args):
    import sys

    from yieldphonon.cli.args import cells_arg, check_out, emit, flags, model_from_args
    from yieldphonon.errors import ParameterError

    check_out(args, (".csv",))
    if args.h is None and args.spacing is None:
        from yieldphonon.model.potentials import get_potential

        with flags():
            if "h" in get_potential(args.potential).spacing.names:
                args.h = 0.05  # the paper's
    for flag, value in (("--write-input", args.write_input), ("--dump-near-drop", args.dump_near_drop)):
        if value is not None and args.engine != "lammps":
            raise ParameterError(flag, f"only with --engine lammps (got --engine {args.engine})")
    if args.write_input is not None:
        for flag, given in (("--out", args.out), ("--resume", args.resume), ("--restart-dir", args.restart_dir)):
            if given:
                raise ParameterError("--write-input", f"writes the deck and does not run it: drop {flag}")
    if args.dump_near_drop is not None:
        _check_dir(args.dump_near_drop, "--dump-near-drop")
    model = model_from_args(args, basis=True)
    if hasattr(model, "n_sites") and args.dump_near_drop is not None:
        raise ParameterError("--dump-near-drop", f"{model.lattice.name} has a basis: the soft-mode overlap of the "
                                                 "near-drop dump is for Bravais crystals only so far")
    cells = cells_arg(args, model.dim)
    if args.write_input is not None:
        return _write_input(args, model, cells)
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
    s.setdefault("warnings", [])
    if args.dump_near_drop is not None:
        try:
            s["near_drop"] = _near_drop(args, model, cells, res)
        except (OSError, RuntimeError) as exc:  # the run's curve still goes out
            s["near_drop"] = None
            s["warnings"].append(f"--dump-near-drop: failed ({exc}), nothing dumped")
        else:
            if s["near_drop"] is None:
                s["warnings"].append("--dump-near-drop: the run has no stress drop, nothing dumped")
    where = _write(args.out, res, model, params, s)
    text = res.text(model.label)
    nd = s.get("near_drop")
    if nd:
        text += (f"\nwrote {nd['before']} and {nd['after']} (steps {nd['step_before']}, {nd['step_after']}); "
                 f"non-affine rms {nd['nonaffine_rms']:.3g} d, overlap with the {nd['soft_mode']['modes']} soft "
                 f"modes {nd['soft_mode']['overlap']:.3g}, in its first sample interval {nd['onset']['overlap']:.3g} "
                 f"(a random field: {nd['soft_mode']['random_overlap']:.2g})")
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


def _check_dir(path, flag):
    """A directory to write into (created later): not a file, its first existing ancestor writable; absolute path."""
    import os

    from yieldphonon._io import check_writable, shown
    from yieldphonon.errors import ParameterError

    if not path:
        raise ParameterError(flag, "must be a directory path, got an empty string")
    try:
        a_file = os.path.lexists(path) and not os.path.isdir(path)
    except (TypeError, ValueError):
        a_file = False
    if a_file:
        raise ParameterError(flag, f"is a file, not a directory: {shown(path)}")
    return check_writable(path, flag, directory=True)


def _protocol_kw(args, cells):
    return {"cells": cells, "gamma_start": args.gamma_start, "gamma_end": args.gamma_end, "rate": args.rate,
            "seed": args.seed}


def _write_input(args, model, cells):
    """--write-input: the deck only (:func:`yieldphonon.dem.deck.write_deck`), exit 0."""
    from yieldphonon.cli.args import emit, flags
    from yieldphonon.dem.deck import write_deck

    _check_dir(args.write_input, "--write-input")
    kw = _protocol_kw(args, cells)
    with flags({"cells": "--N" if args.cells is None else "--cells", "gamma_start": "--gamma-start",
                "gamma_end": "--gamma-end", "model": "--potential", "loading": "--loading",
                "orientation": "--orientation", "directory": "--write-input"}):
        deck = write_deck(model, args.write_input, ranks=args.np, name="--write-input", **kw)
    s = deck.summary()
    s["warnings"] = []
    emit(args, s, deck.text(), model=model, parameters={**kw, "write_input": deck.directory, "np": args.np})
    return 0


def _near_drop(args, model, cells, res):
    """--dump-near-drop: replay the run to its first drop (:func:`yieldphonon.dem.neardrop.dump_near_drop`)."""
    import os

    from yieldphonon.dem.deck import plan, protocol
    from yieldphonon.dem.job import job_key
    from yieldphonon.dem.neardrop import dump_near_drop

    job, _, _ = plan(model, **_protocol_kw(args, cells))
    if job_key(job) != res.meta.get("job_key"):  # the run's physics, rebuilt from the same flags
        raise RuntimeError("--dump-near-drop: the replayed job is not the run's (job keys differ)")
    proto = protocol(job, restitution=res.meta["restitution_passed"], lammps_version=res.meta["lammps_version"])
    return dump_near_drop(res, proto, os.path.abspath(args.dump_near_drop))
