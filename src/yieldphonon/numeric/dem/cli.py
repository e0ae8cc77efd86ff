"""The ``yieldphonon dem`` subcommand: a stress–strain run of a DEM engine (Fig. 2b).

``yieldphonon dem [--engine aqs|lammps] [--h H] [--N N] [--gamma-start G0]
[--gamma-end G1] [--rate R] [--potential P] [--out FILE.csv] [--json]``
is :func:`yieldphonon.numeric.dem.run_dem` on the command line.

Output
------
Human-readable summary on stdout by default; with ``--json`` one object with
the keys

``engine``
    ``"aqs"`` or ``"lammps"``.
``gamma_drop``
    Last sampled strain before the first stress drop (null if none).
``sigma_before_drop``
    ``σ_xy = −P_xy`` there (units κ/d^{1/2} for Hertz; null if no drop).
``steps``
    Energy minimisations (AQS) or MD time steps (LAMMPS).
``seconds``
    Wall-clock time of the run.

``--out FILE.csv`` also writes the curve (columns gamma, sigma_xy, energy,
contacts), atomically. A tqdm progress bar goes to stderr for the LAMMPS
engine (minutes per run) unless ``--json``. Bad input: a one-line message
naming the option and exit code 2.
"""

from __future__ import annotations

import json

from yieldphonon._io import check_writable
from yieldphonon.errors import ParameterError

__all__ = ["add_parser", "run_cli", "DEFAULT_H"]

DEFAULT_H = 0.05
"""``--h`` of a potential without a default spacing (Hertz, Hooke): the paper's."""


def add_parser(sub, finite_float, integer):
    """Register the subcommand ``dem`` on the argparse subparsers ``sub``.

    Parameters
    ----------
    sub : argparse._SubParsersAction
        From ``ArgumentParser.add_subparsers``.
    finite_float, integer : callable
        Type factories of the CLI: ``finite_float("--h")`` returns an argparse
        ``type`` that accepts finite floats only, ``integer("--N")`` integers.

    Returns
    -------
    argparse.ArgumentParser
        The ``dem`` parser (its default ``func`` is :func:`run_cli`).
    """
    from yieldphonon.numeric.dem import ENGINES

    p = sub.add_parser("dem", help="DEM stress-strain run: drop strain and stress before it (Fig. 2b)")
    p.add_argument("--engine", choices=ENGINES, default="aqs", help="aqs (embedded, quasistatic) or lammps (the paper's MD)")
    p.add_argument(
        "--h",
        type=finite_float("--h"),
        default=None,
        help=f"overlap parameter, 0 < h < 1 (default {DEFAULT_H:g}, or the potential's own spacing for WCA)",
    )
    p.add_argument("--N", type=integer("--N"), default=6, help="particles along each lattice direction (>= 3)")
    p.add_argument("--gamma-start", type=finite_float("--gamma-start"), default=None, help="initial strain (default 0)")
    p.add_argument("--gamma-end", type=finite_float("--gamma-end"), default=None, help="final strain (default 1.25 gamma_c)")
    p.add_argument("--rate", type=finite_float("--rate"), default=None, help="shear rate, lammps only (default 1e-8)")
    p.add_argument("--potential", default="hertz", help="hertz, wca, hooke or powerlaw:ALPHA (lammps: hertz only)")
    p.add_argument("--out", metavar="FILE.csv", default=None, help="write gamma,sigma_xy,energy,contacts")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run_cli)
    return p


def _check_out(path):
    """Raise ParameterError('--out') unless ``path`` can be written (before any work)."""
    check_writable(path, "--out")


def _h_for(potential, h):
    """``--h``, or its default for ``potential`` (the kernel's spacing, else 0.05)."""
    if h is not None:
        return h
    from yieldphonon.numeric.kernels import load

    try:
        mod = load(potential)
    except ParameterError as exc:
        raise ParameterError("--potential", str(exc).partition(": ")[2] or str(exc)) from None
    return DEFAULT_H if mod.DEFAULT_H is None else mod.DEFAULT_H


def _fmt(x):
    return "none" if x is None else f"{x:.10g}"


def run_cli(args) -> int:
    """Run the engine for parsed ``args``; print the summary; return the exit code 0.

    Raises
    ------
    ParameterError
        Bad option (turned into exit code 2 by :func:`yieldphonon.cli.main`).
    """
    from yieldphonon.numeric.dem import run_dem

    if args.out is not None:
        _check_out(args.out)
    h = _h_for(args.potential, args.h) if args.engine == "aqs" else (DEFAULT_H if args.h is None else args.h)
    progress = args.engine == "lammps" and not args.json
    res = run_dem(
        args.engine,
        h,
        args.N,
        gamma_start=args.gamma_start,
        gamma_end=args.gamma_end,
        rate=args.rate,
        progress=progress,
        potential=args.potential,
    )
    if args.out is not None:
        res.to_csv(args.out)
    s = res.summary()
    if args.json:
        print(json.dumps(s))
        return 0
    work = "minimisations" if res.engine == "aqs" else "MD steps"
    print(
        f"{res.engine} ({args.potential}, h = {h:g}, {args.N} x {args.N}): "
        f"stress drop after gamma = {_fmt(s['gamma_drop'])}, sigma_xy there = {_fmt(s['sigma_before_drop'])}; "
        f"{s['steps']} {work} in {s['seconds']:.2f} s"
    )
    if args.out is not None:
        print(f"wrote {args.out} ({res.gamma.size} rows)")
    return 0
