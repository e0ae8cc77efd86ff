"""Command line: ``yieldphonon SUBCOMMAND ...`` (also ``python -m yieldphonon``).

Human-readable output by default, ``--json`` for machines. Bad input gives a
one-line message naming the parameter and exit code 2, never a traceback.
Each subcommand imports only what it needs (the numeric ones never import
SymPy).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from yieldphonon.errors import ParameterError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _finite_float(name):
    def conv(text):
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return x

    conv.__name__ = name
    return conv


def _int(name):
    def conv(text):
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}") from None

    conv.__name__ = name
    return conv


# -- series -------------------------------------------------------------------
def _cmd_series(args):
    from yieldphonon.symbolic.cache import cached_yield_series
    from yieldphonon.symbolic.report import series_json, series_table

    ys = cached_yield_series(args.potential, args.order)
    if args.json:
        print(json.dumps(series_json(ys)))
    else:
        print(series_table(ys))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for the docs and tests)."""
    p = _Parser(prog="yieldphonon", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", metavar="SUBCOMMAND", parser_class=_Parser)
    sub.required = True

    s = sub.add_parser("series", help="exact h-series at the continuum yield point")
    s.add_argument("--potential", default="hertz", help="hertz or powerlaw:ALPHA (ALPHA > 1)")
    s.add_argument("--order", type=_int("--order"), default=2, help="perturbation orders beyond the leading one (1 = the paper's)")
    s.add_argument("--json", action="store_true", help="one JSON object on stdout")
    s.set_defaults(func=_cmd_series)

    from yieldphonon import _cli_numeric

    _cli_numeric.register(sub, _finite_float, _int)
    return p


def main(argv=None) -> int:
    """Entry point; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        print(f"yieldphonon {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # e.g. piped into head
        return 0
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
