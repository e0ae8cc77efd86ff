"""Readable and JSON renderings of a :class:`~yieldphonon.symbolic.yielding.YieldSeries`."""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.symbols import UNITS
from yieldphonon.symbolic.tidy import tidy  # noqa: F401  (re-exported)
from yieldphonon.symbolic.yielding import SERIES_NAMES

_LABELS = {
    "gamma_c": "gamma_c (eqmain:gammac_expansion)",
    "theta_c": "theta_c (eqmain:thetac_expansion)",
    "dgamma_Omega2": "d_gamma Omega_2 at (theta_c, gamma_c) (eqmain:O2g)",
    "dtheta2_Omega2": "d_theta^2 Omega_2 at (theta_c, gamma_c)",
    "Omega4": "Omega_4 at (theta_c, gamma_c) (eqmain:O4)",
    "vdos_prefactor": "D(omega) / omega^(1/2) (eqmain:analytical_vdos)",
}


def _render(expr):
    return sp.powsimp(sp.sympify(expr, strict=True).subs(UNITS))


def series_json(ys) -> dict:
    """The documented JSON object of ``yieldphonon series --json`` (m = d = kappa = 1)."""
    out = {}
    for name in SERIES_NAMES:
        terms = []
        for t in ys.series[name]:
            c = _render(t.coefficient)
            terms.append({"power": str(sp.Rational(t.power)), "coefficient": sp.sstr(c), "value": float(sp.N(c, 20))})
        out[name] = {"variable": "h", "terms": terms}
    return {"potential": ys.potential, "order": ys.order, "series": out}


def series_table(ys) -> str:
    """A readable table, one block per series."""
    lines = [f"h-series at the continuum yield point: potential {ys.potential} (alpha = {ys.alpha}), "
             f"order {ys.order}; units m = d = kappa = 1"]
    for name in SERIES_NAMES:
        lines.append("")
        lines.append(_LABELS[name])
        for t in ys.series[name]:
            c = _render(t.coefficient)
            lines.append(f"  h^{str(sp.Rational(t.power)):<6} {float(sp.N(c, 20)):+.12e}   {sp.sstr(c)}")
    return "\n".join(lines)
