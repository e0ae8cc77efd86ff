"""``yieldphonon codegen [--check]``: regenerate the committed kernels, or check that they are current."""

from __future__ import annotations

import sys

HELP = """Regenerate the generated kernels under yieldphonon/numeric/_generated (needs SymPy).

--check regenerates every module in memory and compares it with the committed file:
any difference (a changed derivation, constant, generator or SymPy version) fails
with exit code 1.

example:
  yieldphonon codegen --check
"""


def register(sub):
    p = sub.add_parser("codegen", help="regenerate the generated kernels (--check: test they are current)",
                       description=HELP)
    p.add_argument("--check", action="store_true", help="exit 1 if any committed module differs from its regeneration")
    p.set_defaults(func=run)
    return p


def run(args):
    from yieldphonon.codegen import targets

    if args.check:
        problems = targets.check()
        for line in problems:
            print(line, file=sys.stderr)
        if problems:
            print("generated kernels are stale: run `yieldphonon codegen`", file=sys.stderr)
            return 1
        print("generated kernels are current")
        return 0
    for path in targets.write_all():
        print(f"wrote {path}")
    return 0
