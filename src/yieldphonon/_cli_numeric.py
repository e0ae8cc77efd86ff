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


def register(sub, finite_float, integer):
    """Add the numeric subcommands to the subparsers ``sub``."""
    c = sub.add_parser("codegen", help="regenerate the NumPy/mpmath kernels (--check: test they are current)")
    c.add_argument("--check", action="store_true", help="exit 1 if any committed module is stale")
    c.set_defaults(func=_cmd_codegen)
    return sub
