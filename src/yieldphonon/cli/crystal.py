"""``yieldphonon crystal``: the whole stability report of a model."""

from __future__ import annotations

HELP = """The stability of the model along its loading path: stable at rest (long waves and the
zone), the strain at which each criterion fails and which fails first --
long-wave (strong ellipticity of Lambda_2; by a softening, or by a stiffness jump where a
bond crosses its cutoff, reported with the bond), finite-k (an isolated phonon of the zone
away from k = 0) and Born's (the stressed stiffness) -- the soft direction and polarisation, and the
near-yield laws exact at this h: omega_-^2 ~ A Delta_gamma k^2 + B k^4 along u_c, the
principal curvatures of Omega_2 on the sphere, and D(omega) ~ C omega^(d - 3/2).

A crystal with a basis (--lattice hcp, square-ab, triangular-ab) gets four criteria on its relaxed path
(the internal shifts minimise the energy at every strain): long-wave (the relaxed acoustic tensor, the
Schur complement of the optical block), optical-gamma (the zone-centre Hessian of the shifts), finite-k
(every branch over the zone) and Born (relaxed elastic constants), plus long-wave-unrelaxed (the affine
crystal, for contrast only), the 6 x 6 (x 6) crystal's yield and which fails first.

examples:
  yieldphonon crystal --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]'
  yieldphonon crystal --lattice bcc --h 0.05 --json
  yieldphonon crystal --lattice hcp --h 0.05 --orientation 'x=[2-1-10],y=[01-10]' --json
"""


def register(sub):
    from yieldphonon.cli.args import add_model_args

    p = sub.add_parser("crystal", help="stability report: three criteria side by side", description=HELP)
    add_model_args(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)
    return p


def run(args):
    from yieldphonon.cli.args import emit, flags, model_from_args
    from yieldphonon.errors import NoYieldError

    model = model_from_args(args, basis=True)
    if hasattr(model, "n_sites"):
        return _run_basis(args, model)
    with flags():
        from yieldphonon.numeric.stability import stability

        r = stability(model)
        out = r.summary()
        ny = None
        if r.stable_at_rest and r.instability == "long-wave":
            from yieldphonon.numeric.asymptotics import near_yield

            try:
                ny = near_yield(model)
                out["near_yield"] = ny.summary()
            except NoYieldError:
                pass
    out["warnings"] = []
    lines = [r.text()]  # the report renders itself; the near-yield laws are added here
    if ny is not None:
        lines.append("  " + ny.text())
    emit(args, out, "\n".join(lines), model=model)
    return 0


def _run_basis(args, model):
    """A crystal with a basis: the four criteria on the relaxed path (and the affine long-wave strain for contrast),
    the 6 x 6 (x 6) crystal's yield, and the near-yield laws of the relaxed crystal where the long waves go first."""
    from yieldphonon.cli.args import emit, flags
    from yieldphonon.errors import NoYieldError

    with flags():
        from yieldphonon.numeric.basis.criteria import basis_stability

        r = basis_stability(model)
        out = r.summary()
        lines = [r.text()]
        if r.stable_at_rest and r.first == "long-wave":
            from yieldphonon.numeric.basis.nearyield import basis_near_yield

            try:
                ny = basis_near_yield(model, r)
            except NoYieldError:
                pass
            else:
                out["near_yield"] = ny.summary()
                lines.append("  " + ny.text())
    out["warnings"] = []
    emit(args, out, "\n".join(lines), model=model)
    return 0
