"""``yieldphonon series``: the exact h-series at the continuum yield point (SymPy)."""

from __future__ import annotations

HELP = """The exact h-series of gamma_c, theta_c, d_gamma Omega_2, d_theta^2 Omega_2, Omega_4 and the
VDOS prefactor at the continuum yield point (End Matter), derived with SymPy from the model.
They exist for the paper's family: a triangular crystal with a bond along the lab x axis
(--orientation a multiple of 60 degrees), a power-law contact (hertz, powerlaw:ALPHA with
ALPHA > 1), simple shear in either --sense. Results are cached per user (JSON, checked on load).

Time: order 1 (the paper's print) ~10 s for Hertz, order 2 ~15 s, order 4 a few minutes;
fractional 1/(ALPHA - 1) take longer (ALPHA = 5/2: ~2 minutes at order 1).

examples:
  yieldphonon series --order 1
  yieldphonon series --potential powerlaw:2 --json
"""


def register(sub):
    from yieldphonon.cli.args import integer

    p = sub.add_parser("series", help="exact h-series at the continuum yield point", description=HELP)
    p.add_argument("--potential", default="hertz", help="hertz or powerlaw:ALPHA (1 < ALPHA <= 6)")
    p.add_argument("--order", type=integer("--order", 1, 4), default=2,
                   help="perturbation orders beyond the leading one (1 = the paper's print, at most 4)")
    p.add_argument("--orientation", default=None, help="2D angle in degrees (a multiple of 60)")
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
        model = Model("triangular", pot, h=0.05, orientation=args.orientation, sense=args.sense)
        say(f"deriving the order-{args.order} h-series of {model.label} (cached after the first run)")
        from yieldphonon.symbolic.cache import cached_yield_series

        ys = cached_yield_series(pot, args.order, model=model)
    from yieldphonon.reports.paper import printed_refs

    emit(args, ys.summary(), printed_refs(ys.text()), model=model, parameters={"order": args.order})
    return 0
