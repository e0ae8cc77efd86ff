"""``yieldphonon report precision [--json] [--out DIR] [--quick]``: the work-precision report.

Registered with :func:`add_parser` on the subparsers of :mod:`yieldphonon.cli`.

Output
------
A fixed-width table on stdout by default; with ``--json`` one object
``{"rows": [{"quantity", "method", "parameters", "error", "reference", "seconds"}, ...]}``
(see :mod:`yieldphonon.numeric.work_precision` for the quantities and their
references). ``--out DIR`` also writes, each atomically (temporary name, then
rename), one log-log PNG per quantity (error against seconds), ``report.md``
(a markdown table) and ``report.json``; DIR is created if its parent is
writable, and checked before any work. ``--quick`` runs reduced ladders.
About a minute on a 2-core machine (the first run also derives the order-3
series, ~30 s, then cached).
"""

from __future__ import annotations

import json
import sys

__all__ = ["add_parser", "run_cli"]


def add_parser(sub, finite_float, integer):
    """Register ``report`` (with the sub-subcommand ``precision``) on the argparse subparsers ``sub``."""
    p = sub.add_parser("report", help="reports: `report precision` (error against run time)")
    rsub = p.add_subparsers(dest="report", metavar="REPORT", parser_class=type(p))
    rsub.required = True
    q = rsub.add_parser("precision", help="work-precision report: error against run time for every headline quantity")
    q.add_argument("--json", action="store_true", help='one JSON object {"rows": [...]} on stdout')
    q.add_argument("--out", metavar="DIR", default=None, help="write one PNG per quantity, report.md and report.json here")
    q.add_argument("--quick", action="store_true", help="reduced ladders (seconds)")
    q.add_argument("--h", type=finite_float("--h"), default=0.05, help="overlap parameter, 0 < h < 1")
    q.set_defaults(func=run_cli)
    return p


def run_cli(args) -> int:
    """Run the report for parsed ``args`` and print it; returns 0."""
    from yieldphonon.errors import check_h
    from yieldphonon.numeric import work_precision as W

    check_h(args.h, "--h")
    if args.out is not None:
        W.check_out_dir(args.out)

    def say(label):
        if not args.json:
            print(f"[report] {label} ...", file=sys.stderr, flush=True)

    rows = W.work_precision(quick=args.quick, h=args.h, progress=say)
    written = W.write_outputs(rows, args.out) if args.out is not None else []
    if args.json:
        print(json.dumps({"rows": rows}))
    else:
        print(W.text_table(rows))
        for path in written:
            print(f"wrote {path}")
    return 0
