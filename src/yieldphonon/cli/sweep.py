"""``yieldphonon sweep``: a map of one quantity over model parameters, on dask.distributed, into zarr."""

from __future__ import annotations

HELP = """Computes one quantity (the stability report by default) at every point of a grid of models,
each point a task on dask.distributed: by default a local cluster of one single-threaded
worker process per core (--workers), or a running cluster (--scheduler ADDRESS or a scheduler
file; dask-jobqueue's SLURMCluster/PBSCluster give one, see the README). With --out the
results are written to a zarr store as they arrive, with a done mask: rerun the same command
to resume (a store of another sweep is refused), Ctrl-C keeps what is done (exit 130). A point
that fails (unstable at rest, no yield on the path, h out of range, a convergence error, any
exception) is recorded in the error variable; the sweep goes on.

Axes (dims in the order given): a flag with two or more values is an axis, one value sets the
base model. --h LIST, --senses LIST, --potentials LIST, --loadings LIST (comma-separated),
--orientation (repeatable: 3D Miller text contains commas; 2D angles in degrees) or
--orientations FILE (one per line, # comments), and for 3D the map of shear systems:
--normals N (about N plane normals filling the stereographic triangle [001]-[101]-[111]) with
--shear-angles STEP (shear directions psi = 0, STEP, ... < 360 degrees in each plane, from the
projection of [1-10]; the full circle holds both senses).

Quantities: stability (gamma_c as `yield` defines it, each criterion's signed strain, first,
instability, u_c, k_soft, relative_error; --path first: finite-k only up to the first
instability), continuum (--rtol), lattice (--N or --cells),
vdos_exponent (--N or --cells, --dgamma, --method). Dataset: dims = the axes (+ xyz);
variables with units and long names; seconds, error, done; attrs: the base model (JSON), version.

Crystals with a basis (--lattice hcp, square-ab, triangular-ab; hcp orientations in
Miller-Bravais form 'x=[2-1-10],y=[0001]'): each point is on the relaxed path (the internal
shifts minimise the energy at every strain). stability gives gamma_c (the first dynamical
instability of the relaxed crystal), gamma_long_wave (relaxed), gamma_long_wave_unrelaxed
(affine, for contrast), gamma_optical, gamma_finite_k, gamma_born, gamma_lattice (the N^d
crystal, --N, default 6), first, instability, stable_at_rest, u_c, k_soft; lattice gives the
periodic crystal's yield (--N). continuum, vdos_exponent, --path and the map of shear systems
are for Bravais lattices. About 1-5 s per hcp point.

Limits: at most 1e6 points, 1000 values per list flag or file, 10000 normals, --shear-angles
STEP in [0.1, 360] degrees, --workers at most 4 x the cores (0: in this process, no cluster).
Time (a worker, medians): about 1 ms per 2D continuum and 10 ms per 2D stability point, 0.04 s per fcc
stability point (--path first).

JSON keys: quantity, dims, points, done, failed, failures [{point, error}], weakest {point,
gamma_c, ... every value there} (null without gamma_c), seconds_total, seconds_median (worker
seconds per point), seconds (wall), store, netcdf, warnings, provenance.

examples:
  yieldphonon sweep --h 0.02,0.05,0.1 --senses positive,negative --json
  yieldphonon sweep --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]' --orientation 'x=[11-2],y=[111]' \\
      --senses positive,negative --out fcc.zarr
  yieldphonon sweep --lattice fcc --h 0.05 --normals 150 --shear-angles 5 --out fcc_map.zarr --netcdf fcc_map.nc
  yieldphonon sweep --quantity continuum --potentials hertz,hooke,wca,lj:2.5 --h 0.05
  yieldphonon sweep --h 0.05,0.1 --scheduler tcp://127.0.0.1:8786 --out map.zarr
  yieldphonon sweep --lattice hcp --h 0.05 --orientation 'x=[2-1-10],y=[0001]' \\
      --orientation 'x=[01-10],y=[0001]' --senses positive,negative --out hcp.zarr
"""

MAX_LIST = 1000
MAX_NORMALS = 10_000


def _text_list(flag, choices=None):
    import argparse

    def conv(text):
        parts = [t.strip() for t in text.split(",") if t.strip()]
        if not parts or len(parts) > MAX_LIST:
            raise argparse.ArgumentTypeError(f"{flag} takes 1 to {MAX_LIST} comma-separated values, got {text[:80]!r}")
        for t in parts:
            if choices is not None and t not in choices:
                raise argparse.ArgumentTypeError(f"{flag}: {t[:80]!r} is not one of {', '.join(choices)}")
        return parts

    conv.__name__ = flag
    return conv


def register(sub):
    from yieldphonon.cli.args import add_model_args, finite_float, float_list, integer
    from yieldphonon.sweep.points import OPTIONS

    p = sub.add_parser("sweep", help="a map over model parameters on dask.distributed (zarr, resumable)",
                       description=HELP, conflict_handler="resolve")
    add_model_args(p)
    g = p.add_argument_group("axes (two or more values: a dim of the map; one value: the base model)")
    g.add_argument("--h", "--overlap", dest="h", type=float_list("--h", max_len=MAX_LIST), default=None,
                   help="overlaps, comma-separated (contacts: 1e-12 <= h < 1, checked per point)")
    g.add_argument("--orientation", action="append", default=None,
                   help="an orientation (repeat the flag for an axis): 2D degrees, 3D 'x=[1-10],y=[111]'")
    g.add_argument("--orientations", metavar="FILE", default=None, help="orientations, one per line (# comments)")
    g.add_argument("--senses", type=_text_list("--senses", ("positive", "negative")), default=None,
                   help="loading senses, e.g. positive,negative")
    g.add_argument("--potentials", type=_text_list("--potentials"), default=None,
                   help="potentials, e.g. hertz,lj:2.5 (contacts keep --h, others their default spacing)")
    g.add_argument("--loadings", type=_text_list("--loadings", ("simple-shear", "pure-shear")), default=None,
                   help="loading paths")
    g.add_argument("--normals", type=integer("--normals", 1, MAX_NORMALS), default=None,
                   help="3D: about N shear-plane normals over the stereographic triangle [001]-[101]-[111]")
    g.add_argument("--shear-angles", dest="shear_angles", type=finite_float("--shear-angles", 0.1, 360), default=None,
                   metavar="STEP", help="3D with --normals: shear directions every STEP degrees in each plane")
    q = p.add_argument_group("quantity")
    q.add_argument("--quantity", choices=tuple(OPTIONS), default="stability", help="what is computed at each point")
    c = q.add_mutually_exclusive_group()
    c.add_argument("--N", type=integer("--N", 1, 10**5), default=None,
                   help="lattice, vdos_exponent: N cells per primitive direction")
    c.add_argument("--cells", default=None, help="lattice, vdos_exponent: cells per direction, e.g. 6,4")
    q.add_argument("--rtol", type=finite_float("--rtol", 1e-15, 0.1), default=None,
                   help="continuum: relative tolerance")
    q.add_argument("--dgamma", type=finite_float("--dgamma", 1e-15, 0.5), default=None,
                   help="vdos_exponent: distance below gamma_c (default 1e-8)")
    q.add_argument("--method", choices=("histogram", "triangle", "tetrahedron"), default=None,
                   help="vdos_exponent: D(omega) method")
    q.add_argument("--path", choices=("full", "first"), default=None,
                   help="stability: follow the finite-k criterion over the whole path (full, the default) or up "
                        "to the first instability only (first: enough for gamma_c, instability and first; a map)")
    r = p.add_argument_group("cluster and output")
    r.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a running dask scheduler: tcp://HOST:PORT, or a scheduler file (.json)")
    r.add_argument("--workers", type=integer("--workers", 0, 4096), default=None,
                   help="local cluster: worker processes (one thread each; default one per core); 0: no cluster, "
                        "every point in this process")
    r.add_argument("--out", default=None, metavar="MAP.zarr", help="zarr store written as results arrive (resumable)")
    r.add_argument("--netcdf", default=None, metavar="MAP.nc", help="also write the dataset as netCDF at the end")
    r.add_argument("--no-resume", dest="resume", action="store_false", help="overwrite --out instead of resuming")
    r.add_argument("--progress", action="store_true", help="a progress bar on stderr even when it is not a terminal")
    r.add_argument("--json", action="store_true", help="one JSON object on stdout (the summary)")
    p.set_defaults(func=run)
    return p


_FLAGS = {"h": "--h", "sense": "--senses", "potential": "--potentials", "loading": "--loadings",
          "orientation": "--orientation", "normal": "--normals", "shear_angle": "--shear-angles", "store": "--out",
          "netcdf": "--netcdf", "scheduler": "--scheduler", "workers": "--workers", "cells": "--N",
          "quantity": "--quantity", "rtol": "--rtol", "dgamma": "--dgamma", "method": "--method", "path": "--path",
          "axes": "--h"}


def _orientations(args):
    """The orientation values of --orientation/--orientations (None if neither)."""
    from yieldphonon.errors import ParameterError

    if args.orientation and args.orientations:
        raise ParameterError("--orientations", "give --orientation (repeated) or --orientations FILE, not both")
    vals = list(args.orientation or [])
    if args.orientations:
        import os

        path = args.orientations
        if not os.path.isfile(path):
            raise ParameterError("--orientations", f"no such file: {path!r}")
        if os.path.getsize(path) > 10**6:
            raise ParameterError("--orientations", f"the file is over 1 MB: {path!r}")
        with open(path, encoding="utf-8", errors="replace") as fh:
            vals = [ln.split("#", 1)[0].strip() for ln in fh]
        vals = [v for v in vals if v]
        if not vals:
            raise ParameterError("--orientations", f"no orientation in {path!r}")
    if len(vals) > MAX_LIST:
        raise ParameterError("--orientation" if args.orientation else "--orientations",
                             f"at most {MAX_LIST} orientations, got {len(vals)}")
    return vals or None


def _angle(text):
    import re

    return float(text) if re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", text.strip()) else text


def run(args):
    import time

    import numpy as np

    from yieldphonon.cli.args import emit, flags, model_from_args
    from yieldphonon.errors import ParameterError
    from yieldphonon.sweep import summarize, sweep, triangle_normals
    from yieldphonon.sweep.summary import text

    t0 = time.perf_counter()
    axes, base = {}, {}
    oris = _orientations(args)
    lists = [("h", args.h), ("orientation", oris), ("sense", args.senses), ("potential", args.potentials),
             ("loading", args.loadings)]
    for name, vals in lists:
        if vals is None:
            continue
        (axes if len(vals) > 1 else base)[name] = vals if len(vals) > 1 else vals[0]
    if args.lattice in ("triangular", "square", "square-ab", "triangular-ab") and "orientation" in axes:
        axes["orientation"] = [_angle(v) for v in axes["orientation"]]
    if (args.normals is None) != (args.shear_angles is None):
        raise ParameterError("--normals" if args.normals is None else "--shear-angles",
                             "the map of shear systems needs both --normals N and --shear-angles STEP")
    if args.normals is not None and oris:
        raise ParameterError("--normals", "give orientations or the map of shear systems (--normals), not both")
    opts = {}
    from yieldphonon.model import BASIS_LATTICES

    basis = args.lattice in BASIS_LATTICES
    if basis and args.cells is not None:
        raise ParameterError("--cells", f"{args.lattice} has a basis: give --N (an N x N (x N) crystal)")
    if basis and args.quantity not in ("stability", "lattice"):
        raise ParameterError("--quantity", f"{args.quantity} is for Bravais lattices; {args.lattice} has a basis: "
                                           "--quantity stability or lattice (gamma_long_wave, u_c: the relaxed "
                                           "long-wave yield)")
    if args.N is not None or args.cells is not None:
        if args.quantity not in (("stability", "lattice") if basis else ("lattice", "vdos_exponent")):
            raise ParameterError("--N" if args.N is not None else "--cells",
                                 "is for --quantity stability or lattice (a crystal with a basis)" if basis
                                 else "is for --quantity lattice or vdos_exponent")
    for flag, key, value, quantities in (("--rtol", "rtol", args.rtol, ("continuum",)),
                                         ("--dgamma", "dgamma", args.dgamma, ("vdos_exponent",)),
                                         ("--method", "method", args.method, ("vdos_exponent",)),
                                         ("--path", "path", args.path, ("stability",))):
        if value is not None:
            if args.quantity not in quantities:
                raise ParameterError(flag, f"is for --quantity {' or '.join(quantities)}")
            opts[key] = value
    if args.scheduler is not None and args.workers is not None:
        raise ParameterError("--workers", "sizes the local cluster; a --scheduler's cluster has its own workers")
    if args.out is not None:
        from yieldphonon.sweep.store import check_store_path

        check_store_path(args.out, "--out")
    if args.netcdf is not None and not args.netcdf.endswith(".nc"):
        raise ParameterError("--netcdf", f"must be a file name ending in .nc, got {args.netcdf!r}")
    args.orientation = base.get("orientation")
    args.sense = base.get("sense", args.sense)
    args.potential = base.get("potential", args.potential)
    args.loading = base.get("loading", args.loading)
    model = _base_model(args, model_from_args)
    if args.N is not None or args.cells is not None:
        from yieldphonon.cli.yielding import parse_cells_flag

        opts["cells"] = args.N if args.N is not None else parse_cells_flag(args.cells, model.dim)
    if basis and args.normals is not None:
        raise ParameterError("--normals", f"the map of shear systems is for cubic Bravais lattices; {args.lattice} "
                                          "has a basis (give --orientation)")
    if args.normals is not None:
        if model.dim != 3:
            raise ParameterError("--normals", f"the map of shear systems is for 3D lattices, not {args.lattice}")
        axes["normal"] = triangle_normals(args.normals)
        axes["shear_angle"] = np.arange(0.0, 360.0 - 1e-9, args.shear_angles)
    if not axes:
        raise ParameterError("--h", "give an axis: a list flag with two or more values (e.g. --h 0.02,0.05), "
                                    "two --orientation flags, or --normals with --shear-angles")
    quiet = getattr(args, "quiet", False)
    with flags(_FLAGS):
        try:
            bar = False if quiet else (True if args.progress else None)
            ds = sweep(model, args.quantity, store=args.out, resume=args.resume, progress=bar,
                       netcdf=args.netcdf, scheduler=args.scheduler, workers=args.workers, **opts, **axes)
        except KeyboardInterrupt:
            import sys

            kept = _kept(args.out)
            where = f"{kept} points kept in {args.out} (rerun the command to resume)" if args.out else \
                "nothing kept (no --out store)"
            print(f"yieldphonon sweep: interrupted; {where}", file=sys.stderr)
            return 130
    s = summarize(ds)
    s.update({"seconds": time.perf_counter() - t0, "store": args.out, "netcdf": args.netcdf, "warnings": []})
    emit(args, s, text(s, args.out), model=model, parameters={"quantity": args.quantity, "options": opts,
                                                               "dims": list(s["dims"])})
    return 0


def _base_model(args, model_from_args):
    """The base model; with an --h list, the first h that makes a model (the others are checked per point)."""
    hs = args.h
    if hs is None:
        return model_from_args(args, basis=True)
    first = None
    for h in hs:
        args.h = h
        try:
            return model_from_args(args, basis=True)
        except Exception as exc:  # noqa: BLE001 - the first error is the one reported
            first = first or exc
    raise first


def _kept(store):
    try:
        from yieldphonon.sweep.store import load

        return int(load(store)["done"].sum())
    except Exception:
        return 0
