"""Readable and JSON renderings of a :class:`~yieldphonon.symbolic.yielding.YieldSeries` (its ``text`` and
``summary``), and the float arrays of its coefficients (its ``variables``)."""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.symbols import UNITS
from yieldphonon.symbolic.tidy import tidy  # noqa: F401  (re-exported)

SERIES_NAMES = ("gamma_c", "theta_c", "dgamma_Omega2", "dtheta2_Omega2", "Omega4", "vdos_prefactor")
"""The series a :class:`~yieldphonon.symbolic.yielding.YieldSeries` holds, in the order they are printed."""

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


def series_json(ys, names=SERIES_NAMES) -> dict:
    """The documented JSON object of ``yieldphonon series --json`` (m = d = kappa = 1): the series ``names``."""
    out = {}
    for name in names:
        terms = []
        for t in ys.series[name]:
            c = _render(t.coefficient)
            terms.append({"power": str(sp.Rational(t.power)), "coefficient": sp.sstr(c), "value": float(sp.N(c, 20))})
        out[name] = {"variable": "h", "terms": terms}
    return {"potential": ys.potential, "order": ys.order, "series": out}


def series_table(ys, names=SERIES_NAMES, labels=None, title="h-series at the continuum yield point") -> str:
    """A readable table, one block per series (``labels``: name -> heading, default the 2D ones)."""
    labels = _LABELS if labels is None else labels
    lines = [f"{title}: potential {ys.potential} (alpha = {ys.alpha}), order {ys.order}; units m = d = kappa = 1"]
    for name in names:
        lines.append("")
        lines.append(labels[name])
        for t in ys.series[name]:
            c = _render(t.coefficient)
            lines.append(f"  h^{str(sp.Rational(t.power)):<6} {float(sp.N(c, 20)):+.12e}   {sp.sstr(c)}")
    return "\n".join(lines)


def series_variables(ys, names=SERIES_NAMES, labels=None) -> dict:
    """``{name}_power`` and ``{name}_coefficient`` (m = d = kappa = 1, float64) along ``{name}_term`` per series."""
    from yieldphonon.outputs import Variable

    labels = _LABELS if labels is None else labels
    out = {}
    for name in names:
        terms = ys.series[name]
        out[f"{name}_power"] = Variable([float(sp.Rational(t.power)) for t in terms], (f"{name}_term",), "1",
                                        f"powers of h in the series of {name}")
        out[f"{name}_coefficient"] = Variable([float(sp.N(_render(t.coefficient), 20)) for t in terms],
                                              (f"{name}_term",), "1", f"{labels[name]}: coefficients, reduced units")
    return out
