"""``yieldphonon dispersion map|angle|line|collapse|path|mode``: omega_-(k) near yield (Figs. 3a-c, 4, 5), the
bands along the high-symmetry path, one eigenmode as a file."""

from __future__ import annotations

HELP = """The continuum dispersion of the lowest branch (signed: negative = unstable); every branch along
the zone's high-symmetry path; one eigenmode as a file.

  map       omega_- on a square grid of the kx-ky plane (3D: the plane of u_c and the widest soft valley)
  angle     omega_-/k against the angle (2D: theta; 3D: from u_c) at several k
  line      omega_- along the soft direction u_c
  collapse  omega_-/Delta_gamma against k/Delta_gamma^(1/2) along u_c, against x sqrt(A + B x^2) with
            A, B exact at each h (and, for the paper's crystal, h-scaled as eqmain:scaled_omega with
            the paper's coefficients and two series terms)
  path      every branch omega_j of eqmain:eigenvalue_equation along the standard path of the
            unsheared crystal (3D: seekpath; triangular Gamma-M-K-Gamma; square Gamma-X-M-Gamma),
            carried to each strain by k -> F^-T k (the same reduced coordinates label the same zone
            points); --path 'GAMMA-X-U|K-GAMMA' for another, S_c the zone boundary along the soft
            direction u_c; default --gamma 0; --out FILE.yaml writes phonopy's band.yaml (one file per
            strain, FILE.0.yaml ..., when there are several), .npz or .nc the Dataset
  mode      one eigenmode u_p = U cos(k . R_p) on the crystal of --cells at one strain: --k kx,ky[,kz]
            (lab frame, 2 pi included), --branch (0 = lowest); --out FILE.extxyz (ASE reads it; per-atom
            displacement), .npz or .nc. With a basis: every particle of the relaxed crystal,
            u = c Re(e_s / sqrt(m_s) exp(i k . x)), e the eigenvector of D(k) of --branch (0 .. n_sites dim - 1,
            the optical branches included), max |u| = 1; species j as element j + 1 (H, He) in the extxyz

Crystals with a basis (--lattice hcp, square-ab, triangular-ab): map, angle, line, collapse, path
and mode, on the relaxed crystal (omega_- its lowest branch; u_c, A, B of its long-wave yield point;
--dgamma only where the relaxed long-wave criterion fails first, else refused naming the one that
does: give --gamma). The collapse has no h-series (the exact curve; default --dgammas 1e-4,1e-5,1e-6:
the sublattice phases of D(k) leave a few eps |D| on omega^2, so smaller ones measure rounding).

Without --out the data are printed as a table (or, with --json, as arrays). Limits: --n <= 2001,
at most 100 strains and 1e5 k values, --points <= 10001, --cells up to 1e6 particles (mode).

examples:
  yieldphonon dispersion line --h 0.05 --dgamma 1e-8,1e-4 --json
  yieldphonon dispersion angle --h 0.05 --gamma 0 --k 0.01,0.1
  yieldphonon dispersion collapse --hs 0.02,0.05,0.1
  yieldphonon dispersion collapse --potential wca --dgammas 1e-8,1e-9,1e-10
  yieldphonon dispersion path --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]' --dgamma 1e-2,1e-4
  yieldphonon dispersion path --h 0.05 --gamma 0,0.114 --path 'GAMMA-M-K-GAMMA-S_c' --out bands.yaml
  yieldphonon dispersion line --lattice hcp --h 0.05 --orientation 'x=[2-1-10],y=[0001]' --dgamma 1e-4
  yieldphonon dispersion mode --h 0.05 --gamma 0.1 --cells 8 --k 0.5,0.2 --out mode.extxyz
  yieldphonon dispersion mode --lattice square-ab --h 0.05 --gamma 0.05 --cells 4 --k 0.5,0.2 --branch 3 --out ab.extxyz
"""

BASIS_COLLAPSE_DGAMMAS = (1e-4, 1e-5, 1e-6)
"""The default Delta_gamma of a crystal with a basis (omega^2 well above the rounding of its D(k), see HELP)."""
COLLAPSE_DGAMMAS = {0.02: (1e-11, 1e-12), 0.05: (1e-9, 1e-10, 1e-11), 0.1: (1e-8, 1e-9, 1e-10)}
"""Fig. 4's Delta_gamma per h (~1e-4 h^4 and below keeps k = x Delta_gamma^(1/2) / h^2 in the small-k regime)."""


def register(sub):
    from yieldphonon.cli.args import add_model_args, add_output_args, add_strain_args, float_list, integer

    p = sub.add_parser("dispersion", help="omega_-(k): map, angle, line, collapse; bands along a path; a mode",
                       description=HELP)
    p.add_argument("what", choices=("map", "angle", "line", "collapse", "path", "mode"))
    add_model_args(p)
    add_strain_args(p, required=False, many=True)
    p.add_argument("--k", type=float_list("--k", -1e6, 1e6, 100_000), default=None,
                   help="wave numbers, 1/d, > 0 (angle: default 0.01,0.1,1; line: 200 log-spaced in [1e-4, pi]); "
                        "mode: the wave vector kx,ky[,kz] (lab frame)")
    p.add_argument("--n", type=integer("--n", 2, 2001), default=201, help="points per axis (map)")
    p.add_argument("--hs", type=float_list("--hs", 1e-12, 0.999), default=None,
                   help="h values (collapse; default 0.02,0.05,0.1 for the paper's crystal, else the model's h)")
    p.add_argument("--dgammas", type=float_list("--dgammas", 1e-16, 1), default=None,
                   help="Delta_gamma values (collapse; default Fig. 4's per h: ~1e-4 h^4 and below)")
    p.add_argument("--path", default=None, help="path: labels joined by '-', '|' between branches "
                                                "(default the crystal's standard path)")
    p.add_argument("--points", type=integer("--points", 2, 10_001), default=51,
                   help="path: points per segment, both ends included (phonopy's BAND_POINTS)")
    p.add_argument("--cells", default=None, help="mode: N, dim counts '6,4' or a supercell matrix 'a,b;c,d'")
    p.add_argument("--branch", type=integer("--branch", 0, 10_000), default=0,
                   help="mode: the branch, 0 = lowest (at most dim - 1; with a basis n_sites dim - 1)")
    add_output_args(p, suffixes=(".npz", ".nc", ".yaml (path)", ".extxyz (mode)"))
    p.set_defaults(func=run)
    return p



def run(args):
    import numpy as np

    from yieldphonon.cli.args import check_out, emit, flags, model_from_args
    from yieldphonon.errors import ParameterError
    from yieldphonon.numeric import dispersion as D
    from yieldphonon.outputs import provenance, write_arrays

    what = args.what
    check_out(args, {"path": (".npz", ".nc", ".yaml"), "mode": (".extxyz", ".npz", ".nc")}.get(what, (".npz", ".nc")))
    if args.k is not None and what in ("angle", "line") and min(args.k) <= 0:
        raise ParameterError("--k", f"wave numbers must be > 0, got {min(args.k)!r}")
    if what == "collapse":
        if args.h is None and args.hs is None and "h" in _spacing_names(args.potential):
            args.hs = [0.02, 0.05, 0.1]
        model = model_from_args(args, basis=True, **({"h": args.hs[0]} if args.hs else {}))
    else:
        if what == "path" and args.gamma is None and args.dgamma is None:
            args.gamma = [0.0]
        if (args.gamma is None) == (args.dgamma is None):
            raise ParameterError("--gamma", "give exactly one of --gamma and --dgamma")
        model = model_from_args(args, basis=True)
    kw = {"gamma": args.gamma} if args.gamma is not None else {"dgamma": args.dgamma}
    params = {k: getattr(args, k) for k in ("gamma", "dgamma", "reference", "k", "n", "hs", "dgammas")}
    if what in ("path", "mode"):
        return _path_or_mode(args, model, kw, {**params, "what": what})
    with flags({"x": "--k"}):
        if what == "map":
            m = D.dispersion_map(model, n=args.n, reference=args.reference, **kw)
            var = m.variables(args.dgamma)
            summary = {"what": what, **m.summary()}
            text = m.text(model.label)
            warnings = sum((s.warnings for s in m.strains), [])
        elif what == "angle":
            a = D.angular(model, k=args.k or (0.01, 0.1, 1.0), reference=args.reference, **kw)
            var = a.variables(args.dgamma)
            summary = {"what": what, **a.summary()}
            text = a.text()
            warnings = sum((s.warnings for s in a.strains), [])
        elif what == "line":
            kk = None if not args.k else np.asarray(args.k)
            r = D.along_soft_direction(model, k=kk, reference=args.reference, **kw)
            var = r.variables(args.dgamma)
            summary = {"what": what, **r.summary()}
            text = r.text(model.label)
            warnings = sum((s.warnings for s in r.strains), [])
        else:
            hs = args.hs
            dgs = args.dgammas or (BASIS_COLLAPSE_DGAMMAS if hasattr(model, "n_sites") else COLLAPSE_DGAMMAS
                                   if hs and all(h in COLLAPSE_DGAMMAS for h in hs) else (1e-8, 1e-9, 1e-10))
            try:
                c = D.collapse(model, hs=hs, dgammas=dgs)
            except ParameterError as exc:
                if args.dgammas is not None or exc.name not in ("dgamma", "dgammas"):
                    raise
                # the Delta_gamma were not typed: the defaults do not fit the h that was (--hs or --h)
                raise ParameterError("--hs" if args.hs else "--h",
                                     f"the default Delta_gamma {list(dgs)} do not fit this h ({exc.message}): give "
                                     "--dgammas") from None
            var = c.variables()
            summary = {"what": what, **c.summary()}
            text = c.text()
            warnings = list(c.warnings)
    summary["warnings"] = warnings
    if args.out:
        for path in write_arrays(args.out, var, provenance(model, {**params, "what": what})):
            text += f"\nwrote {path}"
    emit(args, summary, text, model=model, parameters={**params, "what": what})
    return 0


_PATH_FLAGS = {"x": "--k", "path": "--path", "special": "--path", "points": "--points", "cells": "--cells",
               "N": "--cells", "branch": "--branch", "strain": "--gamma"}


def _path_or_mode(args, model, kw, params):
    """``dispersion path`` (bands, band.yaml) and ``dispersion mode`` (an eigenmode, extended XYZ)."""
    import os

    from yieldphonon.cli.args import emit, flags
    from yieldphonon.errors import ParameterError
    from yieldphonon.outputs import provenance, write_arrays

    out = args.out
    params = {**params, "path": args.path, "points": args.points, "cells": args.cells, "branch": args.branch}
    with flags(_PATH_FLAGS):
        cells = _cells(args, model)
        ref = {"reference": args.reference, "cells": cells if args.reference == "lattice" else None}
        if args.what == "path":
            from yieldphonon.numeric.bandpath import band_path
            from yieldphonon.numeric.modefile import write_band_yaml

            r = band_path(model, path=args.path, points=args.points, **ref, **kw)
            written = []
            if out and out.endswith(".yaml"):
                stem, ext = os.path.splitext(out)
                many = len(r.strains) > 1
                for i in range(len(r.strains)):
                    written += write_band_yaml(r, f"{stem}.{i}{ext}" if many else out, strain=i, parameters=params,
                                               name="--out")
            elif out and out.endswith(".nc"):
                from yieldphonon._io import deliver

                ds = r.to_dataset(params, args.dgamma)
                written = deliver(out, [("", lambda tmp: ds.to_netcdf(tmp, engine="scipy"))], "--out")
            elif out:
                written = write_arrays(out, r.variables(args.dgamma), provenance(model, params))
            summary, text = {"what": "path", **r.summary()}, r.text()
            warnings = list(r.warnings)
        else:
            from yieldphonon.numeric.dispersion import strains
            from yieldphonon.numeric.eigenmode import eigenmode
            from yieldphonon.numeric.modefile import check_cells, write_extxyz

            if cells is None:
                raise ParameterError("--cells", "mode needs the crystal: --cells N (or dim counts, or a matrix)")
            if args.k is None:
                raise ParameterError("--k", f"mode needs the wave vector: --k with {model.dim} components")
            check_cells(model, cells)  # before anything is allocated
            (st,) = _one(strains(model, **ref, **kw))
            r = eigenmode(model, cells, args.k, gamma=st.gamma, branch=args.branch)
            written = []
            if out and out.endswith(".extxyz"):
                written = write_extxyz(r, out, model=model, cells=cells, name="--out")
            elif out:
                written = write_arrays(out, r.variables(), provenance(model, params))
            summary, text = {"what": "mode", **r.summary()}, r.text()
            warnings = list(st.warnings)
    for path in written:
        text += f"\nwrote {path}"
    summary["warnings"] = warnings
    emit(args, summary, text, model=model, parameters=params)
    return 0


def _cells(args, model):
    """--cells as N (one integer), dim counts or a supercell matrix; None if not given."""
    from yieldphonon.cli.args import ascii_int, cells_flag

    if args.cells is None:
        return None
    n = ascii_int(args.cells)
    return n if n is not None else cells_flag(args.cells, model.dim)


def _one(sts):
    from yieldphonon.errors import ParameterError

    if len(sts) != 1:
        raise ParameterError("--gamma", f"mode takes one strain, got {len(sts)}")
    return sts


def _spacing_names(potential):
    from yieldphonon.model.potentials import get_potential

    try:
        return get_potential(potential).spacing.names
    except Exception:  # noqa: BLE001 - reported properly when the model is built
        return ()
