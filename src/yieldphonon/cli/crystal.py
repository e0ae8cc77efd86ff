"""``yieldphonon crystal``: the whole stability report of a model."""

from __future__ import annotations

HELP = """The stability of the model along its loading path: stable at rest (long waves and the
zone), the strain at which each criterion fails and which fails first --
long-wave (strong ellipticity of Lambda_2; by a softening, or by a stiffness jump where a
bond crosses its cutoff, reported with the bond), finite-k (an isolated phonon of the zone
away from k = 0) and Born's (the stressed stiffness) -- the soft direction and polarisation, and the
near-yield laws exact at this h: omega_-^2 ~ A Delta_gamma k^2 + B k^4 along u_c, the
principal curvatures of Omega_2 on the sphere, and D(omega) ~ C omega^(d - 3/2).

examples:
  yieldphonon crystal --lattice fcc --h 0.05 --orientation 'x=[1-10],y=[111]'
  yieldphonon crystal --lattice bcc --h 0.05 --json
"""


def register(sub):
    from yieldphonon.cli.args import add_model_args

    p = sub.add_parser("crystal", help="stability report: three criteria side by side", description=HELP)
    add_model_args(p)
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.set_defaults(func=run)
    return p


def run(args):
    import numpy as np

    from yieldphonon.cli.args import emit, flags, model_from_args
    from yieldphonon.errors import NoYieldError

    model = model_from_args(args)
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
    rows = [("criterion", "fails at gamma", "detail")]

    def g(c):
        return "never (on the path)" if c.gamma is None else ("at rest" if c.gamma == 0 else f"{c.gamma:.12g}")

    lw = r.long_wave
    detail = f"u_c = {np.round(lw.soft_direction, 6).tolist()}" if lw.soft_direction is not None else (lw.note or "")
    if lw.kind == "stiffness-jump":
        detail = (f"stiffness jump: the bond n = {list(lw.bond or ())} crosses its cutoff, lambda_min(Lambda_2) falls "
                  f"by {lw.jump:.4g}; " + detail)
    rows.append(("long-wave (Lambda_2)", g(r.long_wave), detail))
    k = r.finite_k.k
    rows.append(("finite-k (zone)", g(r.finite_k), f"k = {np.round(k, 6).tolist()}" if k is not None else ""))
    rows.append(("Born (stressed stiffness)", g(r.born), ""))
    w = [max(len(x[i]) for x in rows) for i in range(3)]
    lines = [f"{model.label}: {'stable' if r.stable_at_rest else 'UNSTABLE'} at rest"]
    if not r.stable_at_rest:
        lines.append(f"  most unstable long wave at rest: lambda_min = {r.at_rest['lambda_min']:.4g} along "
                     f"{np.round(r.at_rest['k_direction'], 6).tolist()}, polarisation "
                     f"{np.round(r.at_rest['polarisation'], 6).tolist()}")
    lines += ["  " + "  ".join(x[i].ljust(w[i]) for i in range(3)) for x in rows]
    if r.first:
        yields = (f"the crystal yields by a {r.instability} instability at gamma_c = {r.gamma_c:.12g}"
                  if r.instability is not None else "no dynamical instability on the path (only Born's criterion fails)")
        lines.append(f"  first to fail: {r.first}" + (f" (together with {', '.join(x for x in r.simultaneous if x != r.first)},"
                                                     " to 1e-11)" if r.simultaneous else "") + f"; {yields}")
    if ny is not None:
        lines.append(f"  near yield: A = {ny.A:.6g}, B = {ny.B:.6g}, curvatures {np.round(ny.curvatures, 6).tolist()}; "
                     f"D(omega) ~ {ny.vdos_C:.6g} omega^{ny.vdos_exponent:g} (Debye: omega^{model.dim - 1})")
    emit(args, out, "\n".join(lines), model=model)
    return 0
