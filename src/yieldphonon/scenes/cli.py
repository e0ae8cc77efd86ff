"""``yieldphonon reproduce [SCENE ...] [--out DIR] [--quick] [--engine aqs|lammps]``.

Registered by :func:`add_parser` (hooked into ``yieldphonon._cli_numeric.register``).
``python -m yieldphonon.scenes.cli reproduce ...`` runs the same command on its own.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

DEFAULT_OUT = "reproduce"


def _check_out(out):
    from yieldphonon.errors import ParameterError

    path = Path(out)
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".probe.", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ParameterError("--out", f"cannot write to {str(out)!r} ({exc.strerror or exc})") from None
    return path


def _cmd_reproduce(args):
    from yieldphonon.errors import ParameterError
    from yieldphonon.scenes import SCENES, run

    bad = [n for n in args.scenes if n not in SCENES]
    if bad:
        raise ParameterError("SCENE", f"unknown scene {bad[0]!r}; valid: {', '.join(SCENES)}")
    out = _check_out(args.out)
    if args.engine == "lammps" and (not args.scenes or "fig2b" in args.scenes):
        from yieldphonon.numeric.dem.lammps import load_lammps

        load_lammps()  # one-line install hint (ParameterError) before any work

    def say(line):
        print(f"reproduce: {line}", file=sys.stderr, flush=True)

    results, report = run(args.scenes or None, out, quick=args.quick, engine=args.engine, progress=say)
    print(report)
    return 0


def add_parser(sub, finite_float, integer):
    """Register ``reproduce`` on the subparsers ``sub`` (signature shared by the CLI hooks)."""
    p = sub.add_parser("reproduce", help="reproduce the paper's figures and write DIR/report.md")
    p.add_argument("scenes", nargs="*", metavar="SCENE",
                   help="fig2a fig2b fig3a fig3b fig3c fig3d fig4 fig5 (default: all)")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help=f"output directory (default ./{DEFAULT_OUT})")
    p.add_argument("--quick", action="store_true", help="reduced grids (said on every figure); under 2 minutes")
    p.add_argument("--engine", choices=("aqs", "lammps"), default="aqs", help="DEM engine of fig2b")
    p.set_defaults(func=_cmd_reproduce)
    return p
