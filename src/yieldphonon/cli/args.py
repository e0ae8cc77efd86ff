"""Shared argument types and groups of the command line, and the model resolver.

Every flag that takes a number checks it when parsed (one-line error, exit 2,
the flag named as typed). The model is resolved once, here, from the model
flags (:func:`model_from_args`); errors raised deeper down with a Python
argument name are renamed to the flag the user typed (:func:`flags`).
"""

from __future__ import annotations

import argparse
import contextlib
import math
import re
import sys

from yieldphonon.errors import ParameterError

__all__ = ["Parser", "Formatter", "finite_float", "integer", "float_list", "cells_flag", "add_model_args",
           "model_from_args", "add_strain_args", "add_output_args", "flags", "emit", "say", "ascii_int"]

# ASCII only: ``str.isdigit``, ``int`` and ``float`` also accept superscripts, other scripts' digits, "_" separators
# and "infinity"; a flag's number is exactly what these patterns allow.
_INT = re.compile(r"[+-]?[0-9]+")
_FLOAT = re.compile(r"[+-]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+-]?[0-9]+)?")
_NONFINITE = re.compile(r"[+-]?(inf|infinity|nan)", re.IGNORECASE)


def ascii_int(text, max_digits=12):
    """``int(text)`` if ``text`` (stripped of ASCII spaces) is an optionally signed run of ASCII digits, else None."""
    t = text.strip(" \t")
    if not _INT.fullmatch(t) or len(t.lstrip("+-")) > max_digits:
        return None
    return int(t)


class Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults shown in every help line; descriptions and examples kept as written."""


class Parser(argparse.ArgumentParser):
    """One-line errors with exit code 2; no abbreviated long options (``--h`` is not ``--help``)."""

    def __init__(self, *a, **kw):
        kw.setdefault("allow_abbrev", False)
        kw.setdefault("formatter_class", Formatter)
        super().__init__(*a, **kw)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")

    def format_help(self):
        """The help, with the paper's equation numbers where the source cites LaTeX labels."""
        from yieldphonon.reports.paper import printed_refs

        return printed_refs(super().format_help())


def finite_float(flag, lo=None, hi=None, open_lo=False):
    """An argparse type: a finite float, optionally in [lo, hi] (or (lo, hi])."""
    def conv(text):
        t = text.strip(" \t")
        if _NONFINITE.fullmatch(t):
            raise argparse.ArgumentTypeError(f"{flag} must be finite, got {text!r}")
        if not _FLOAT.fullmatch(t):
            raise argparse.ArgumentTypeError(f"{flag} must be a number (ASCII digits), got {text!r}")
        x = float(t)
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"{flag} must be finite, got {text!r}")
        if lo is not None and (x < lo or (open_lo and x == lo)):
            raise argparse.ArgumentTypeError(f"{flag} must be {'>' if open_lo else '>='} {lo:g}, got {text!r}")
        if hi is not None and x > hi:
            raise argparse.ArgumentTypeError(f"{flag} must be <= {hi:g}, got {text!r}")
        return x

    conv.__name__ = flag
    return conv


def integer(flag, lo=None, hi=None, why=""):
    """An argparse type: an integer (ASCII digits only; ``1e9``, ``10**21``, ``²`` and ``٣`` are refused) in [lo, hi].

    ``why`` is appended to the range in the message (e.g. where the upper limit comes from).
    """
    def conv(text):
        x = ascii_int(text)
        if x is None:
            raise argparse.ArgumentTypeError(f"{flag} must be an integer (ASCII digits, at most 12), got {text!r}")
        if (lo is not None and x < lo) or (hi is not None and x > hi):
            rng = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise argparse.ArgumentTypeError(f"{flag} must be an integer {rng}{why}, got {text!r}")
        return x

    conv.__name__ = flag
    return conv


def float_list(flag, lo=None, hi=None, max_len=100):
    """An argparse type: comma-separated finite floats (at most ``max_len``)."""
    one = finite_float(flag, lo, hi)

    def conv(text):
        parts = [t for t in text.split(",") if t.strip()]
        if not parts or len(parts) > max_len:
            raise argparse.ArgumentTypeError(f"{flag} takes 1 to {max_len} comma-separated numbers, got {text!r}")
        return [one(t) for t in parts]

    conv.__name__ = flag
    return conv


def cells_flag(text, dim, flag="--cells", max_digits=9):
    """The value of a ``--cells`` flag: ``dim`` counts ``"6,4"`` (a tuple) or a supercell matrix ``"a,b;c,d"``.

    Counts are positive ASCII integers; a matrix has ``dim`` rows of ``dim`` ASCII integers separated by ``;``
    (rows: supercell vectors in the primitive basis, :func:`yieldphonon.numeric.lattice.parse_cells`), returned
    as a list of lists. Anything else (an empty string, Unicode digits, signs on counts) is a ParameterError
    naming ``flag``.
    """
    from yieldphonon.errors import ParameterError

    eye = ";".join(",".join("4" if i == j else "0" for j in range(dim)) for i in range(dim))
    want = (f"needs {dim} comma-separated positive integers (e.g. {','.join(['4'] * dim)}) or a {dim} x {dim} "
            f"integer matrix with rows separated by ';' (e.g. {eye})")
    if not isinstance(text, str) or len(text) > 400:
        raise ParameterError(flag, f"{want}, got {text!r}")
    if ";" in text:
        rows = text.split(";")
        vals = [[ascii_int(t, max_digits) for t in r.split(",")] for r in rows]
        if len(vals) != dim or any(len(r) != dim or None in r for r in vals):
            raise ParameterError(flag, f"{want}, got {text!r}")
        return vals
    parts = text.split(",")
    vals = [ascii_int(t, max_digits) for t in parts]
    if len(vals) != dim or any(v is None or v < 1 for v in vals):
        raise ParameterError(flag, f"{want}, got {text!r}")
    return tuple(vals)


def cells_arg(args, dim):
    """``--N`` (an int), ``--cells`` (:func:`cells_flag`) or None; an empty ``--cells ''`` is refused, not ignored."""
    if getattr(args, "N", None) is not None:
        return args.N
    text = getattr(args, "cells", None)
    return None if text is None else cells_flag(text, dim)


def add_model_args(p, default_h=None):
    """--lattice --potential --h/--overlap --spacing --orientation --loading --sense --gamma-max."""
    g = p.add_argument_group("model")
    g.add_argument("--lattice", default="triangular",
                   help="triangular, square (2D), sc, bcc, fcc (3D); with a basis (crystal, yield, dispersion "
                        "map|angle|line|collapse|path, vdos, dem, sweep): hcp (orientation in Miller-Bravais indices "
                        "'x=[2-1-10],y=[0001]'), square-ab, triangular-ab (2D)")
    g.add_argument("--potential", default="hertz",
                   help="hertz, hooke, wca, powerlaw:ALPHA (1 <= ALPHA <= 6, a number or p/q), lj:RC (1 < RC <= 5), "
                        "or a TOML file with name, energy, cutoff[, spacing, exponent]")
    g.add_argument("--h", "--overlap", dest="h", type=finite_float("--h"), default=default_h,
                   help="overlap of a contact: nearest-neighbour spacing (1 - h) d; required for contacts "
                        "(1e-12 <= h < 1), refused for other potentials; -h is help, so the short form is not accepted")
    g.add_argument("--spacing", type=finite_float("--spacing", 0, open_lo=True), default=None,
                   help="nearest-neighbour spacing in d, instead of --h (default: the potential's, e.g. "
                        "2^(1/6) - 0.1 for wca and lj); for a contact it is h = 1 - spacing, with the bounds of --h")
    g.add_argument("--orientation", default=None,
                   help="crystal axes in the lab: 2D an angle in degrees, 3D Miller directions such as "
                        "'x=[1-10],y=[111]' (right-handed; indices beyond one digit separated: 'x=[1,10,1],y=[1,1,-11]'), "
                        "or a shear system 'n=[1,1,1],d=[1,-1,0]' (plane normal, shear direction, crystal frame) or a "
                        "rotation 'Q=[[...],...]' (default: crystal axes = lab axes)")
    g.add_argument("--loading", default="simple-shear", choices=("simple-shear", "pure-shear"),
                   help="F = I + gamma G: simple shear x -> x + gamma y (the paper's, det F = 1) or the linear pure "
                        "shear x -> (1 + gamma) x, y -> (1 - gamma) y (det F = 1 - gamma^2, not the area-preserving "
                        "1/(1 + gamma); volumes are taken at the deformed cell)")
    g.add_argument("--sense", default="positive", choices=("positive", "negative"),
                   help="loading sense; yield strains are signed")
    g.add_argument("--gamma-max", dest="gamma_max", type=finite_float("--gamma-max", 0, 2, open_lo=True),
                   default=0.6, help="|gamma| range of the path (bonds are enumerated over it)")
    return g


_FLAG_OF = {"N": "--N", "cells": "--N", "h": "--h", "spacing": "--spacing", "lattice": "--lattice",
            "potential": "--potential", "orientation": "--orientation", "loading": "--loading", "sense": "--sense",
            "gamma_max": "--gamma-max", "gamma": "--gamma", "dgamma": "--dgamma", "bins": "--bins",
            "method": "--method", "backend": "--backend", "order": "--order", "k": "--k", "n": "--n",
            "kmax": "--kmax", "reference": "--reference", "rate": "--rate", "gamma_start": "--gamma-start",
            "gamma_end": "--gamma-end", "np": "--np", "engine": "--engine", "x": "--x", "hs": "--hs",
            "dgammas": "--dgammas", "name": "--potential", "energy": "--potential", "cutoff": "--potential",
            "exponent": "--potential", "digits": "--digits", "rtol": "--rtol", "spacing_": "--spacing",
            "model": "--lattice", "lattice_": "--lattice", "out": "--out", "omega_range": "--omega-range"}


@contextlib.contextmanager
def flags(extra=None):
    """Rename ParameterErrors raised with Python argument names to the flags the user typed."""
    table = {**_FLAG_OF, **(extra or {})}
    try:
        yield
    except ParameterError as exc:
        if exc.name.startswith("-") or exc.name == "SCENE":
            raise
        raise exc.renamed(table.get(exc.name, "--" + exc.name.replace("_", "-"))) from None


BASIS_COMMANDS = "crystal, yield, dispersion map|angle|line|collapse|path, vdos, dem, sweep"
"""What takes a crystal with a basis (--lattice hcp, square-ab, triangular-ab) so far."""


def model_from_args(args, basis=False, **overrides):
    """The :class:`~yieldphonon.model.Model` of the model flags (user potentials compiled here); a
    :class:`~yieldphonon.model.BasisModel` for a lattice with a basis where the command takes one (``basis``)."""
    from yieldphonon.model import LATTICES, Model

    kw = {"lattice": args.lattice, "potential": args.potential, "orientation": args.orientation,
          "loading": args.loading, "sense": args.sense, "gamma_max": args.gamma_max}
    if args.spacing is not None:
        kw["spacing"] = args.spacing
    if args.h is not None:
        kw["h"] = args.h
    kw.update(overrides)
    with flags():
        lattice = kw["lattice"]
        if isinstance(lattice, str) and lattice not in LATTICES:  # a crystal with a basis (loaded only then)?
            from yieldphonon.model import BASIS_LATTICES

            if lattice in BASIS_LATTICES:
                if not basis:
                    raise ParameterError("--lattice", f"{lattice} has a basis ({BASIS_LATTICES[lattice].n_sites}"
                                                      f" particles per cell); crystals with a basis work in "
                                                      f"`{BASIS_COMMANDS}` so far (and in Python: yp.model.BasisModel)")
                from yieldphonon.model.basis_model import BasisModel

                return BasisModel(**kw)
        return Model(**kw)


def add_strain_args(p, required=True, many=False, zero_dgamma=False):
    """--gamma | --dgamma (one or comma-separated many) and --reference (``zero_dgamma``: --dgamma 0 is gamma_c)."""
    g = p.add_mutually_exclusive_group(required=required)
    typ = float_list if many else finite_float
    g.add_argument("--gamma", type=typ("--gamma", -2, 2), default=None, help="the strain itself (signed)")
    g.add_argument("--dgamma", type=typ("--dgamma", 0, 2, **({} if many or zero_dgamma else {"open_lo": True})),
                   default=None, help="distance below yield, gamma = gamma_c - s dgamma (s the loading sense)"
                                      + ("; 0: gamma_c itself (--method adaptive)" if zero_dgamma else ""))
    p.add_argument("--reference", choices=("continuum", "lattice"), default="continuum",
                   help="the gamma_c that --dgamma is measured from")


def add_output_args(p, out_help="write the data to this file", suffixes=(".npz", ".nc")):
    p.add_argument("--json", action="store_true", help="one JSON object on stdout (documented keys; null for undefined)")
    p.add_argument("--out", default=None, metavar="FILE",
                   help=out_help + f" ({' or '.join(suffixes)}; with provenance)")


def check_out(args, suffixes):
    """Validate --out up front (before any work)."""
    if args.out is None:
        return
    from yieldphonon._io import check_writable

    if not args.out or not args.out.endswith(tuple(suffixes)):
        raise ParameterError("--out", f"must be a file name ending in {' or '.join(suffixes)}, got {args.out!r}")
    check_writable(args.out, "--out")


def emit(args, summary: dict, text: str, model=None, parameters=None):
    """Print the JSON summary (with provenance and warnings) or the text; warnings also go to the log."""
    import logging

    from yieldphonon.outputs import dumps, provenance

    log = logging.getLogger("yieldphonon")
    for w in summary.get("warnings", []) or []:
        log.warning(w)
    if getattr(args, "json", False):
        out = dict(summary)
        out.setdefault("warnings", [])
        out["provenance"] = provenance(model, parameters)
        print(dumps(out))
    else:
        print(text)


def say(msg):
    """A progress or status line on stderr (the CLI's logger)."""
    import logging

    logging.getLogger("yieldphonon").info(msg)
    sys.stderr.flush()
