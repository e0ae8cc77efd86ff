"""``yieldphonon dispersion map|angle|line|collapse``: omega_-(k) near yield (Figs. 3a-c, 4, 5)."""

from __future__ import annotations

HELP = """The continuum dispersion of the lowest branch (signed: negative = unstable).

  map       omega_- on a square grid of the kx-ky plane (3D: the plane of u_c and the widest soft valley)
  angle     omega_-/k against the angle (2D: theta; 3D: from u_c) at several k
  line      omega_- along the soft direction u_c
  collapse  omega_-/Delta_gamma against k/Delta_gamma^(1/2) along u_c, against x sqrt(A + B x^2) with
            A, B exact at each h (and, for the paper's crystal, h-scaled as eqmain:scaled_omega with
            the paper's coefficients and two series terms)

Without --out the data are printed as a table (or, with --json, as arrays). Limits: --n <= 2001,
at most 100 strains and 1e5 k values.

examples:
  yieldphonon dispersion line --h 0.05 --dgamma 1e-8,1e-4 --json
  yieldphonon dispersion angle --h 0.05 --gamma 0 --k 0.01,0.1
  yieldphonon dispersion collapse --hs 0.02,0.05,0.1
  yieldphonon dispersion collapse --potential wca --dgammas 1e-8,1e-9,1e-10
"""

COLLAPSE_DGAMMAS = {0.02: (1e-11, 1e-12), 0.05: (1e-9, 1e-10, 1e-11), 0.1: (1e-8, 1e-9, 1e-10)}
"""Fig. 4's Delta_gamma per h (~1e-4 h^4 and below keeps k = x Delta_gamma^(1/2) / h^2 in the small-k regime)."""


def register(sub):
    from yieldphonon.cli.args import add_model_args, add_output_args, add_strain_args, float_list, integer

    p = sub.add_parser("dispersion", help="omega_-(k): map, angle, line, collapse", description=HELP)
    p.add_argument("what", choices=("map", "angle", "line", "collapse"))
    add_model_args(p)
    add_strain_args(p, required=False, many=True)
    p.add_argument("--k", type=float_list("--k", 1e-12, 1e6, 100_000), default=None,
                   help="wave numbers, 1/d (angle: default 0.01,0.1,1; line: 200 log-spaced in [1e-4, pi])")
    p.add_argument("--n", type=integer("--n", 2, 2001), default=201, help="points per axis (map)")
    p.add_argument("--hs", type=float_list("--hs", 1e-12, 0.999), default=None,
                   help="h values (collapse; default 0.02,0.05,0.1 for the paper's crystal, else the model's h)")
    p.add_argument("--dgammas", type=float_list("--dgammas", 1e-16, 1), default=None,
                   help="Delta_gamma values (collapse; default Fig. 4's per h: ~1e-4 h^4 and below)")
    add_output_args(p)
    p.set_defaults(func=run)
    return p



def run(args):
    import numpy as np

    from yieldphonon.cli.args import check_out, emit, flags, model_from_args
    from yieldphonon.errors import ParameterError
    from yieldphonon.numeric import dispersion as D
    from yieldphonon.outputs import provenance, write_arrays

    check_out(args, (".npz", ".nc"))
    what = args.what
    if what == "collapse":
        if args.h is None and args.hs is None and "h" in _spacing_names(args.potential):
            args.hs = [0.02, 0.05, 0.1]
        model = model_from_args(args, **({"h": args.hs[0]} if args.hs else {}))
    else:
        if (args.gamma is None) == (args.dgamma is None):
            raise ParameterError("--gamma", "give exactly one of --gamma and --dgamma")
        model = model_from_args(args)
    kw = {"gamma": args.gamma} if args.gamma is not None else {"dgamma": args.dgamma}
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
            dgs = args.dgammas or (COLLAPSE_DGAMMAS if hs and all(h in COLLAPSE_DGAMMAS for h in hs)
                                   else (1e-8, 1e-9, 1e-10))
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
            warnings = []
    summary["warnings"] = warnings
    params = {k: getattr(args, k) for k in ("gamma", "dgamma", "reference", "k", "n", "hs", "dgammas")}
    if args.out:
        for path in write_arrays(args.out, var, provenance(model, {**params, "what": what})):
            text += f"\nwrote {path}"
    emit(args, summary, text, model=model, parameters={**params, "what": what})
    return 0


def _spacing_names(potential):
    from yieldphonon.model.potentials import get_potential

    try:
        return get_potential(potential).spacing.names
    except Exception:  # noqa: BLE001 - reported properly when the model is built
        return ()
