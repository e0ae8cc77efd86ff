r"""The strain roots of the numeric layer (yield strains, Born, finite k): one bracketed scalar root finder, and
the Newton step of a root at the floor of a valley (the joint solves of the long-wave and finite-k criteria).

Each root is a sign change of a criterion along the strain path, bracketed by
the strain scan: f(a) > 0 >= f(b). :func:`bracketed_root` keeps that bracket
and converges to the float64 root (to 4 eps relative): Newton steps where the
caller gives the derivative and the step stays inside, else the
Illinois-weighted regula falsi (superlinear, never stuck at one end), and
bisection if that lands on an end. It is written here rather than taken from
SciPy because ``import scipy.optimize`` alone costs 0.3-0.6 s, more than a
whole ``yieldphonon yield`` run needs.

The function may return anything carrying a value: ``f(x)`` returns either a
float or ``(value, payload)``; the payload of the last evaluation (a soft
direction, a wave vector) comes back with the root.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from yieldphonon.errors import ConvergenceError

__all__ = ["bracketed_root", "bordered_newton_step"]

EPS = 2.220446049250313e-16


def _split(out):
    return (out[0], out[1]) if isinstance(out, tuple) else (out, None)


def bracketed_root(f, a, b, fa=None, fb=None, *, derivative=None, rtol=4 * EPS, max_iter=200,
                   method="root") -> tuple[float, float, Any]:
    """The root of ``f`` in the bracket [a, b] (either order) with f(a) > 0 >= f(b).

    Parameters
    ----------
    f : callable
        f(x) -> value or (value, payload).
    a, b : float
        The ends, f(a) > 0 >= f(b).
    fa, fb : optional
        Known values (or (value, payload)) at the ends.
    derivative : callable, optional
        derivative(x, payload) -> df/dx at the last evaluated point: Newton steps inside the bracket.
    rtol : float
        Relative width of the final bracket (or of the last step).
    method : str
        Named in the ConvergenceError.

    Returns
    -------
    (x, value, payload)
        The last point evaluated (within rtol of the root), its value and payload.
    """
    va, _ = _split(f(a) if fa is None else fa)
    vb, _ = _split(f(b) if fb is None else fb)
    if not (va > 0 >= vb):
        raise ConvergenceError(method, f"no sign change on [{a:.17g}, {b:.17g}] ({va:.3g}, {vb:.3g})")
    wa, wb = va, vb  # Illinois weights
    x = a - wa * (b - a) / (wb - wa)
    side = 0
    for _ in range(max_iter):
        lo, hi = min(a, b), max(a, b)
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        v, p = _split(f(x))
        if v == 0:
            return x, v, p
        if v > 0:
            a, va, wa = x, v, v
            wb = 0.5 * wb if side == 1 else wb
            side = 1
        else:
            b, vb, wb = x, v, v
            wa = 0.5 * wa if side == -1 else wa
            side = -1
        if abs(b - a) <= rtol * max(abs(a), abs(b)):
            return x, v, p
        xn = math.nan
        if derivative is not None:
            d = derivative(x, p)
            if d != 0 and math.isfinite(d):
                xn = x - v / d
        lo, hi = min(a, b), max(a, b)
        if not lo < xn < hi:
            xn = a - wa * (b - a) / (wb - wa)
        if abs(xn - x) <= 0.5 * rtol * abs(x):
            return x, v, p  # the next step is below the tolerance
        x = xn
    raise ConvergenceError(method, f"bracket [{a:.17g}, {b:.17g}] after {max_iter} steps")


def bordered_newton_step(f, grad, H, f_gamma, grad_gamma) -> np.ndarray | None:
    """One Newton step of the joint system f = 0, grad_s f = 0 in (gamma, s): a strain root at a valley's floor.

    Solves [[f_gamma, grad^T], [grad_gamma, H]] (dgamma, ds) = -(f, grad) for a scalar f, its gradient ``grad``
    (k,) and Hessian ``H`` (k, k) in the valley's coordinates s, and their strain derivatives; returns the step
    (k + 1,) = (dgamma, ds...), or None where the system is singular or the step not finite.
    """
    k = len(grad)
    J = np.empty((k + 1, k + 1))
    J[0, 0], J[0, 1:], J[1:, 0], J[1:, 1:] = f_gamma, grad, grad_gamma, H
    try:
        step = np.linalg.solve(J, -np.concatenate([[f], grad]))
    except np.linalg.LinAlgError:
        return None
    return step if np.all(np.isfinite(step)) else None
