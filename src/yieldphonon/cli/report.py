"""``yieldphonon report precision``: error against run time for the paper's headline quantities."""

from __future__ import annotations

import sys

HELP = """Reports.

  precision   work against precision: the error of gamma_c (finite N, continuum float64 and mpmath,
              the h-series by order), theta_c, omega_-^2 near yield (float64, checked, mpmath), the
              VDOS exponent and prefactor, and the scaled dispersion, each against a stated reference,
              with the seconds per call (timeit autorange), for the triangular Hertz crystal at --h.

Output: a table on stdout; --json: {"rows": [{"quantity", "method", "parameters", "error",
"reference", "seconds"}, ...], "provenance": {...}}; --out DIR: DIR/work_precision.md,
DIR/work_precision.json and DIR/wp_<quantity>.png (one plot per quantity). --quick: reduced
ladders (seconds instead of about a minute).

examples:
  yieldphonon report precision --quick
  yieldphonon report precision --json > wp.json
  yieldphonon report precision --out precision
"""


def register(sub):
    from yieldphonon.cli.args import finite_float

    p = sub.add_parser("report", help="reports: `report precision` (error against run time)", description=HELP)
    p.add_argument("what", choices=("precision",), help="which report")
    p.add_argument("--h", "--overlap", dest="h", type=finite_float("--h"), default=0.05,
                   help="overlap of the Hertz crystal (the series rows also use h = 0.01)")
    p.add_argument("--quick", action="store_true", help="reduced ladders")
    p.add_argument("--series-order3", dest="order3", action="store_true",
                   help="also the order-3 series (from the symbolic cache; derives it with SymPy if absent: minutes)")
    p.add_argument("--json", action="store_true", help="the rows as JSON on stdout (with provenance)")
    p.add_argument("--out", default=None, metavar="DIR", help="write the Markdown table, JSON and plots into DIR")
    p.set_defaults(func=run)
    return p


def run(args):
    from yieldphonon.cli.args import flags, say
    from yieldphonon.errors import check_h
    from yieldphonon.reports import work_precision as W

    with flags({"h": "--h"}):
        check_h(args.h)
    if args.out is not None:
        W.check_out_dir(args.out)
    bar = None
    if not args.json:
        try:
            import logging

            from tqdm import tqdm

            if logging.getLogger("yieldphonon").getEffectiveLevel() <= logging.INFO:
                bar = tqdm(total=len(W.SECTIONS), unit="section", desc="report precision", leave=False,
                           file=sys.stderr, disable=None)  # None: only on a terminal
        except ImportError:  # pragma: no cover - tqdm is in the plot extra
            bar = None

    started = []

    def progress(label):  # called before each section: the bar counts the finished ones
        if bar is not None:
            if started:
                bar.update(1)
            started.append(label)
            bar.set_postfix_str(label)
        else:
            say(f"report precision: {label}")

    try:
        rows = W.work_precision(quick=args.quick, h=args.h, progress=progress,
                                series_orders=(1, 2, 3) if args.order3 else None)
        if bar is not None:
            bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    if args.out is not None:
        for path in W.write_outputs(rows, args.out, quick=args.quick, h=args.h):
            say(f"wrote {path}")
    if args.json:
        from yieldphonon.outputs import dumps, provenance
        from yieldphonon.reports.work_precision import paper_model

        print(dumps({"rows": rows, "provenance": provenance(paper_model(args.h), {"quick": args.quick, "h": args.h})}))
    else:
        print(W.text_table(rows))
    return 0
