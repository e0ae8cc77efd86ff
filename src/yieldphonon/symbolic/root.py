"""The continuum yield point without series: gamma_c(h), theta_c(h) to 30 digits (or more).

Solves eqmain:lambda_0 and eqmain:lambda_theta_0,

    det Lambda_2(theta, gamma; h) = 0,   d_theta det Lambda_2(theta, gamma; h) = 0,

at the first strain where the minimum of det Lambda_2 over theta reaches 0.
This is the numeric layer's solver (:func:`yieldphonon.numeric.yielding.continuum_yield`
with ``precise=True``: a float64 bracket, then mpmath at the requested digits
on the model's exact geometry and the generated mpmath pair kernels), so the
series of :mod:`~yieldphonon.symbolic.yielding` are checked against a root that
shares none of their derivation.
"""

from __future__ import annotations

from dataclasses import dataclass

import mpmath as mp

from yieldphonon.errors import ParameterError, check_h, check_int
from yieldphonon.symbolic.potential import sym


@dataclass(frozen=True)
class YieldPoint:
    """gamma_c and theta_c (radians) at one h, as mpmath numbers."""

    h: mp.mpf
    gamma_c: mp.mpf
    theta_c: mp.mpf
    det_min_ok: bool


def yield_point(h, potential="hertz", digits: int = 30, model=None) -> YieldPoint:
    """gamma_c and theta_c of the continuum at overlap ``h`` to ``digits`` digits.

    Parameters
    ----------
    h : float or str
        Overlap parameter, 1e-12 <= h < 1 (a decimal string keeps all its digits).
    potential : str or Potential
    digits : int
    model : Model, optional
        Default: the paper's crystal with ``potential``.

    Returns
    -------
    YieldPoint
        ``det_min_ok`` is True: the root is the first strain at which the minimum
        over directions of det Lambda_2 reaches 0, by construction.
    """
    from yieldphonon.model import Model
    from yieldphonon.numeric.yielding import continuum_yield

    hv = float(mp.mpf(h)) if isinstance(h, str) else h
    check_h(hv)
    digits = check_int("digits", digits, minimum=5)
    pot = sym(potential).model
    if model is None:
        spacing_depends_on_h = "h" in pot.spacing.names
        if spacing_depends_on_h:
            model = Model("triangular", pot, h=h if isinstance(h, str) else hv)
        else:
            model = Model("triangular", pot, spacing=pot.spacing_value())
    cy = continuum_yield(model, precise=True, digits=max(digits, 16))
    g, th = cy.precise
    if not isinstance(th, mp.mpf):
        raise ParameterError("model", "yield_point is for 2D models (theta_c)")
    return YieldPoint(h=mp.mpf(h), gamma_c=g, theta_c=th, det_min_ok=True)
