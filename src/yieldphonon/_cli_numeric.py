"""Subcommands built on the numeric layer (registered by :mod:`yieldphonon.cli`)."""

from __future__ import annotations


def _cmd_codegen(args):
    import sys

    from yieldphonon.codegen import targets

    if args.check:
        problems = targets.check()
        for p in problems:
            print(p, file=sys.stderr)
        if problems:
            print("generated kernels are stale: run `yieldphonon codegen`", file=sys.stderr)
            return 1
        print("generated kernels are current")
        return 0
    for path in targets.write_all():
        print(f"wrote {path}")
    return 0


def _cmd_yield(args):
    import json

    import numpy as np

    from yieldphonon.errors import ParameterError
    from yieldphonon.numeric.yielding import gamma_c_continuum, gamma_c_lattice

    if args.N is not None and (args.Nx is not None or args.Ny is not None):
        raise ParameterError("--N", "give either --N or --Nx/--Ny, not both")
    Nx = args.N if args.N is not None else args.Nx
    Ny = args.N if args.N is not None else args.Ny
    if Nx is None and Ny is not None:
        raise ParameterError("--Nx", "is required with --Ny")
    if Nx is None:
        c = gamma_c_continuum(args.h, args.potential)
        out = {"gamma_c": c.gamma_c, "theta_c": c.theta_c, "k_soft": []}
        text = f"continuum ({args.potential}, h = {c.h:g}): gamma_c = {c.gamma_c:.15g}, theta_c = {c.theta_c:.15g} rad = {c.theta_c / np.pi:.12g} pi"
    else:
        y = gamma_c_lattice(args.h, Nx, Ny if Ny is not None else Nx, args.potential)
        th = y.theta_soft
        theta = float(th[0]) if th.size and np.ptp(th) < 1e-9 else None
        out = {"gamma_c": y.gamma_c, "theta_c": theta, "k_soft": y.k_soft.tolist()}
        text = (f"{y.Nx} x {y.Ny} lattice ({args.potential}, h = {y.h:g}): gamma_c = {y.gamma_c:.15g}; "
                f"{len(y.k_soft)} soft wave vectors" + (f" along theta = {theta / np.pi:.12g} pi" if theta is not None else ""))
        for kv in y.k_soft:
            text += f"\n  k = ({kv[0]: .12g}, {kv[1]: .12g})"
    print(json.dumps(out) if args.json else text)
    return 0


def register(sub, finite_float, integer):
    """Add the numeric subcommands to the subparsers ``sub``."""
    c = sub.add_parser("codegen", help="regenerate the NumPy/mpmath kernels (--check: test they are current)")
    c.add_argument("--check", action="store_true", help="exit 1 if any committed module is stale")
    c.set_defaults(func=_cmd_codegen)

    y = sub.add_parser("yield", help="yield strain of a finite lattice or the continuum")
    y.add_argument("--h", type=finite_float("--h"), default=None, help="overlap parameter, 0 < h < 1 (default: the potential's, for WCA)")
    y.add_argument("--N", type=integer("--N"), default=None, help="Nx = Ny = N (omit for the continuum)")
    y.add_argument("--Nx", type=integer("--Nx"), default=None)
    y.add_argument("--Ny", type=integer("--Ny"), default=None)
    y.add_argument("--potential", default="hertz", help="hertz, wca, hooke or powerlaw:ALPHA")
    y.add_argument("--json", action="store_true")
    y.set_defaults(func=_cmd_yield)

    from yieldphonon.numeric.dem.cli import add_parser as add_dem_parser

    add_dem_parser(sub, finite_float, integer)

    from yieldphonon.numeric.cli_spectra import add_parsers as add_spectra_parsers

    add_spectra_parsers(sub, finite_float, integer)

    from yieldphonon.numeric.cli_report import add_parser as add_report_parser

    add_report_parser(sub, finite_float, integer)

    from yieldphonon.scenes.cli import add_parser as add_reproduce_parser

    add_reproduce_parser(sub, finite_float, integer)
    return sub
