"""``yieldphonon reproduce [SCENE ...]``: the paper's figures (and the 3D fcc scenes) with report.md."""

from __future__ import annotations

from yieldphonon.measured import quoted

HELP = f"""Run the scenes (one per figure panel of the paper, and the 3D fcc crystal's), save each figure
with its data and provenance into DIR, and update DIR/manifest.json and DIR/report.md (every
number with its run time and the paper's equation numbers).

Scenes: fig2a fig2b fig3a fig3b fig3c fig3d fig4 fig5 (the paper) and fcc_criteria fcc_angular
fcc_line fcc_vdos fcc_collapse (fcc Hertz, h = 0.05, x || [1-10], y || [111]), fcc_surface (the fcc
yield surface), band_paths (bands of fcc and the paper's crystal), hcp (hcp Hertz, h = 0.05, prismatic
shear: the four criteria on the relaxed path, the internal shift, every branch); default all.
--quick runs every one at reduced size ({quoted("reproduce --quick")} in all; every figure and the report
say so; without it {quoted("reproduce")}). A run into a directory with results of the other size marks those stale in the manifest
and the report; a run of some scenes updates their sections of an existing report.

Files per scene: NAME.png (and .pdf, .svg with --format; metadata: version, model,
parameters), NAME.npz with NAME.npz.json (arrays with dimensions, units, provenance);
fig2b also writes fig2b.dem.csv. stdout: the path of report.md.

examples:
  yieldphonon reproduce --quick
  yieldphonon reproduce fig3c fig4 --out figures --format png,pdf
  yieldphonon reproduce fig2b --engine lammps
  yieldphonon reproduce fcc_criteria --size 5x4
"""

DEFAULT_OUT = "reproduce"


def _size(text):
    import argparse

    parts = text.lower().replace("×", "x").split("x")
    try:
        w, h = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size must be WIDTHxHEIGHT in inches (e.g. 3.4x2.8), got {text!r}") from None
    if not (0.5 <= w <= 40 and 0.5 <= h <= 40):
        raise argparse.ArgumentTypeError(f"--size must be within 0.5 ... 40 inches per side, got {text!r}")
    return (w, h)


def _formats(text):
    import argparse

    from yieldphonon.scenes._base import FORMATS

    fm = [t.strip().lower() for t in text.split(",") if t.strip()]
    bad = [f for f in fm if f not in FORMATS]
    if not fm or bad:
        raise argparse.ArgumentTypeError(f"--format takes some of {','.join(FORMATS)}, got {text!r}")
    return list(dict.fromkeys(fm))


def register(sub):
    import argparse

    from yieldphonon.cli.args import finite_float

    p = sub.add_parser("reproduce", help="the paper's figures (and the 3D fcc scenes) with report.md",
                       description=HELP)
    p.add_argument("scenes", nargs="*", metavar="SCENE", default=argparse.SUPPRESS,
                   help="scenes to run (none given: all, in figure order)")
    p.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help="output directory (created if needed)")
    p.add_argument("--quick", action="store_true", help="reduced sizes (said on every figure and in the report)")
    p.add_argument("--engine", choices=("aqs", "lammps"), default="aqs",
                   help="DEM engine of fig2b (lammps: the paper's protocol, needs the dem extra)")
    p.add_argument("--format", dest="formats", type=_formats, default="png", metavar="FMT[,FMT]",
                   help="figure formats: png, pdf, svg")
    p.add_argument("--size", type=_size, default=None, metavar="WxH",
                   help="figure size in inches for every scene (None: each scene's own; fonts keep their point size)")
    p.add_argument("--dpi", type=finite_float("--dpi", 10, 2400), default=None,
                   help="raster resolution (None: the style's 300)")
    p.set_defaults(func=run)
    return p


def run(args):
    import logging

    from yieldphonon.cli.args import flags, say
    from yieldphonon.scenes.runner import check_names
    from yieldphonon.scenes.runner import run as run_scenes

    names = check_names(getattr(args, "scenes", None))
    quiet = logging.getLogger("yieldphonon").getEffectiveLevel() > logging.INFO
    with flags({"out": "--out", "format": "--format", "size": "--size", "dpi": "--dpi"}):
        from yieldphonon._io import check_writable

        check_writable(args.out, "--out", directory=True)
        say(f"reproduce: {len(names)} scene(s) at {'quick' if args.quick else 'full'} size into {args.out}")
        res = run_scenes(names, args.out, quick=args.quick, formats=args.formats, size=args.size,
                         progress=(lambda line: None) if quiet else "tty", engine=args.engine, dpi=args.dpi)
    for r in res.results:
        say(f"{r.name}: {r.seconds:.2f} s")
    for n, why in res.stale.items():
        logging.getLogger("yieldphonon").warning("stale: %s: %s", n, why)
    say(f"report: {res.report} ({res.seconds:.1f} s in all)")
    print(res.report)
    return 0
