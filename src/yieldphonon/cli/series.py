"""``yieldphonon series``: the exact h-series at the continuum yield point (SymPy)."""

from __future__ import annotations

HELP = """The exact h-series of gamma_c, theta_c, d_gamma Omega_2, d_theta^2 Omega_2, Omega_4 and the
VDOS prefactor at the continuum yield point (End Matter), derived with SymPy from the model.
They exist for the paper's family: a triangular crystal with a bond along the lab x axis
(--orientation a multiple of 60 degrees), a power-law contact (hertz, powerlaw:ALPHA with
ALPHA > 1), simple shear in either --sense. Results are cached per user (JSON, checked on load).

Time: order 1 (the paper's print) ~10 s for Hertz, order 2 ~15 s, order 4 a few minutes;
fractional 1/(ALPHA - 1) take longer (ALPHA = 5/2: ~2 minutes at order 1).

3D (--lattice fcc): gamma_c, u_c, d_gamma Omega_2, the two principal curvatures of Omega_2 on the
sphere, Omega_4 and C of D = C omega^(3/2), for any --orientation and --sense where one bond (or
bonds of equal length along the path) opens at yield; order 1 gives gamma_c to h^4 (~20 s for
Hertz fcc, ~20 s more for the check of a cached entry), at most order 3.

examples:
  yieldphonon series --order 1
  yieldphonon series --potential powerlaw:2 --json
  yieldphonon series --lattice fcc --orientation 'x=[1-10],y=[111]' --order 1
"""


def register(sub):
    from yieldphonon.cli.args import integer

    p = sub.add_parser("series", help="exact h-series at the continuum yield point", description=HELP)
    p.add_argument("--potential", default="hertz", help="hertz or powerlaw:ALPHA (1 < ALPHA <= 6)")
    p.add_argument("--order", type=integer("--order", 1, 4), default=2,
                   help="perturbation orders beyond the leading one (1 = the paper's print, at most 4)")
    p.add_argument("--lattice", default="triangular", help="triangular (2D, default) or a 3D lattice such as fcc")
    p.add_argument("--orientation", default=None,
                   help="2D angle in degrees (a multiple of 60); 3D Miller directions, e.g. 'x=[1-10],y=[111]'")
    p.add_argument("--sense", default="positive", choices=("positive", "negative"), help="loading sense")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)
    return p


def run(args):
    from yieldphonon.cli.args import emit, flags, say
    from yieldphonon.model import Model
    from yieldphonon.model.potentials import get_potential

    with flags():
        pot = get_potential(args.potential)
        if not pot.power_law or not pot.exponent > 1:
            from yieldphonon.errors import ParameterError

            raise ParameterError("--potential", "h-series need a pure power-law contact phi = kappa (d - r)^(alpha+1)"
                                                f"/(alpha+1) with alpha > 1 (hertz, powerlaw:ALPHA), got {pot.name}; "
                                                "other potentials: `yieldphonon yield` / `crystal` (root at each h)")
        model = Model(args.lattice, pot, h=0.05, orientation=args.orientation, sense=args.sense)
        if model.dim == 3:
            from yieldphonon.symbolic.series3d_result import MAX_ORDER_3D

            if args.order > MAX_ORDER_3D:
                from yieldphonon.errors import ParameterError

                raise ParameterError("--order", f"the 3D h-series go to --order {MAX_ORDER_3D} (got {args.order})")
        say(f"deriving the order-{args.order} h-series of {model.label} (cached after the first run)")
        from yieldphonon.symbolic.cache import cached_yield_series

        ys = cached_yield_series(pot, args.order, model=model)
    from yieldphonon.reports.paper import printed_refs

    text = ys.text() if model.dim == 3 else printed_refs(ys.text())
    emit(args, ys.summary(), text, model=model, parameters={"order": args.order})
    return 0
