"""A compact exact form of a series coefficient (no dependency on the series machinery)."""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.symbols import UNITS


def tidy(expr, units=False):
    """A compact exact form of a coefficient (units set to 1 unless ``units``).

    :func:`~yieldphonon.symbolic.yielding.yield_series` already stores tidied
    coefficients, so rendering only substitutes the units.
    """
    e = sp.sympify(expr, strict=True)
    if not units:
        e = e.subs(UNITS)
    e = sp.powsimp(sp.radsimp(sp.together(e)))
    alt = sp.simplify(e)
    return alt if sp.count_ops(alt) <= sp.count_ops(e) else e
