r"""The 2D continuum yield strain exactly and fast: E's sign for certain on the strain scan from bounds, and the
root from E sampled inside the final bracket (eqmain:lambda_0).

In 2D, det Lambda_2(phi) (phi = 2 theta) is a trigonometric polynomial of degree 2 in phi, d0 + Re(q1 z + q2 z^2)
with z = e^{i phi}: bounds of its minimum over phi decide E's sign at most scan strains without a root
finder (:func:`sign_bounds`, :func:`scan_2d`), and where the scan leaves a bracket, E sampled at Chebyshev
points inside it (one exact batch) gives the root by interpolation (:func:`sampled_root`), in the variable in
which E is smooth when a Hertz-like contact opens just past the bracket (:func:`_opening_variable`). Every
strain a decision rests on is evaluated by the exact global search
(:func:`~yieldphonon.numeric.lambda2_2d.circle_minima`).
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.errors import ConvergenceError, NoYieldError
from yieldphonon.numeric.ellipticity import Point, residual_tol, unstable_at_rest
from yieldphonon.numeric.geometry import sorted_set
from yieldphonon.numeric.lambda2_2d import circle_coefficients, det_trig
from yieldphonon.numeric.roots import bracketed_root

__all__ = ["sign_bounds", "scan_2d", "sampled_root", "INTERP_NODES", "INTERP_NODES_LOOSE"]

_N_PHI = 128
_PHI_GRID = np.linspace(0.0, 2 * np.pi, _N_PHI, endpoint=False)
_TRIG_GRID = np.stack([np.ones(_N_PHI), np.cos(_PHI_GRID), np.sin(_PHI_GRID), np.cos(2 * _PHI_GRID),
                       np.sin(2 * _PHI_GRID)])
"""(5, 128): det Lambda_2 at 128 directions (phi = 2 theta, spacing Delta) from its trigonometric coefficients."""
_TINY = np.finfo(float).tiny
_GRID_GAP = (2 * np.pi / _N_PHI) ** 2 / 8 * (1 + 1e-9)
"""Delta^2 / 8: min over phi of det >= its minimum on the grid - Delta^2 / 8 max |det''| (a minimiser lies within
Delta / 2 of a grid point, where det' = 0), with |det''| <= |q1| + 4 |q2| (det = d0 + Re(q1 z + q2 z^2))."""


def sign_bounds(X) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """E's sign for certain from bounds, for the (A, B, C) of Lambda_2 at n strains (no root finding).

    ``X`` (3, 2, 2, n): (A, B, C) strains last (:meth:`~yieldphonon.numeric.ellipticity.Ellipticity.circle`), or
    2D tensors T (n, 2, 2, 2, 2).
    Returns (positive, negative, lower, marker, u), each (n,) but ``u`` (n, 2): ``positive`` where E > 0 for
    certain, ``lower`` = (a lower bound of min det) / (the largest tr) there, a lower bound of E (lambda_min >=
    det / tr for a positive definite 2 x 2 matrix);
    ``negative`` where E < 0 for certain, ``marker`` = (det along the lowest of 128 directions) / |tr0| there,
    a number < 0 that carries E's sign (not a bound of its value); ``u`` that direction where the directions
    were needed. NaN elsewhere.
    The bounds: with q1 = (d1, d2), q2 = (d3, d4) and Delta^2 / 8 = :data:`_GRID_GAP`,

        min over phi of det >= max(d0 - |q1| - |q2|, min of det on the grid - Delta^2 / 8 (|q1| + 4 |q2|))

    and tr >= t0 - |(t1, t2)|: both > 0 certify E > 0; det < 0 along a direction gives Lambda_2 a negative
    eigenvalue there.
    """
    if X.ndim == 5:
        X = circle_coefficients(X).transpose(1, 2, 3, 0)
    dc = det_trig(X, strains_last=True)  # (5, n)
    tr = X[:, 0, 0] + X[:, 1, 1]  # (3, n): tr Lambda_2 = tr A + tr B cos phi + tr C sin phi
    tr0 = tr[0]
    tr_amp = np.hypot(tr[1], tr[2])
    tr_min = tr0 - tr_amp
    a1, a2 = np.hypot(dc[1], dc[2]), np.hypot(dc[3], dc[4])
    lb = dc[0] - a1 - a2
    n = len(lb)
    ub = np.empty(n)
    ub.fill(np.inf)
    u = np.empty((n, 2))
    u.fill(np.nan)
    rest = (~(lb > 0)).nonzero()[0]  # the directions only where the trigonometric bound leaves the sign open
    if rest.size:
        on_grid = dc[:, rest].T @ _TRIG_GRID
        k = on_grid.argmin(axis=1)
        ub[rest] = on_grid_min = on_grid.min(axis=1)
        lb[rest] = np.maximum(lb[rest], on_grid_min - _GRID_GAP * (a1[rest] + 4 * a2[rest]))
        th = 0.5 * _PHI_GRID[k]
        u[rest, 0], u[rest, 1] = np.cos(th), np.sin(th)
    positive = (lb > 0) & (tr_min > 0)
    negative = ub < 0
    # NaN where neither; no division where it is not needed (tr0 + tr_amp >= tr_min > 0 where positive)
    lower = np.empty(n)
    lower.fill(np.nan)
    np.divide(lb, tr0 + tr_amp, out=lower, where=positive)
    marker = np.empty(n)
    marker.fill(np.nan)
    np.divide(ub, np.abs(tr0) + _TINY, out=marker, where=negative)  # + tiny: a number that keeps ub's sign at tr0 = 0
    return positive, negative, lower, marker, u


def _first_part(E, grid) -> int:
    """How many scan strains lie up to the first contact opening (its near points and the one just past it).

    A 2D contact crystal softens as a rule before its first contact opens: the strains past it are tensored
    only if the scan finds no instability before it (the decisions are the same either way)."""
    opening = [c[0] for c in E.crossings if c[2]]
    if not opening:
        return len(grid)
    k = int(np.abs(grid).searchsorted(opening[0] * (1 + 1e-12), side="right"))
    return k if k < len(grid) - 8 else len(grid)


def scan_2d(E, model, grid):
    """The 2D strain scan of :func:`~yieldphonon.numeric.yielding._scan`: (grid, (vals, dirs, exact), i).

    E's sign for certain at the scan strains from :func:`sign_bounds`, in ascending order up to the first
    E <= 0 (in two parts: :func:`_first_part`; ``vals`` past that strain stay NaN). The strain before the first certain-negative one is the bracket's lower end unless
    an uncertain strain precedes it: those (and the rest state, unless certified with a margin) are screened
    exactly, in batches growing from 5. ``exact`` marks the strains whose ``vals`` are E itself; the others
    carry E's sign only, and the root solve evaluates them again (:func:`sampled_root`).
    """
    n = len(grid)
    vals = np.empty(n)
    vals.fill(np.nan)
    dirs = np.zeros((n, 2))
    exact = np.zeros(n, dtype=bool)
    split = _first_part(E, grid)
    for j, k in ((0, split), (split, n)):
        if j == k:
            continue
        T = E.tensors(grid[j:k], strains_last=True)
        if j == 0:
            E.set_rest(T[..., 0])  # grid[0] = 0
        i = _scan_part(E, model, circle_coefficients(T, strains_last=True), j, vals, dirs, exact)
        if i is not None:
            return grid, (vals, dirs, exact), i
    raise NoYieldError("gamma", f"no long-wave softening of {model.label} for |gamma| <= {model.gamma_max:g} "
                                f"(min over directions of lambda_min(Lambda_2) stays > 0)")


def _scan_part(E, model, X, j, vals, dirs, exact):
    """:func:`scan_2d` on the strains j, j + 1, ... of (A, B, C) strains last ``X`` (3, 2, 2, n): the index of
    the first E <= 0, or None."""
    n = X.shape[-1]
    V, D, Q = vals[j:j + n], dirs[j:j + n], exact[j:j + n]  # views: filled in place
    certified, negative, lower, marker, D[:] = sign_bounds(X)
    V[certified] = lower[certified]
    V[negative] = marker[negative]
    if j == 0 and negative[0]:
        raise unstable_at_rest(model)
    neg = negative.nonzero()[0]
    first_neg = int(neg[0]) if neg.size else n
    todo = (~certified[:first_neg] & ~negative[:first_neg]).nonzero()[0]
    if j == 0 and not (certified[0] and V[0] > 1e-12 * E.scale0):
        todo = sorted_set([0], todo).astype(int)
    i0, size = 0, 5
    while i0 < len(todo):  # exact, in batches growing from 5
        idx = todo[i0:i0 + size]
        V[idx], D[idx] = E.screen_circle(X[..., idx])
        Q[idx] = True
        if j == 0 and idx[0] == 0 and not V[0] > 1e-12 * E.scale0:
            raise unstable_at_rest(model)
        hit = (V[idx] <= 0).nonzero()[0]
        if hit.size:
            return j + int(idx[hit[0]])
        i0, size = i0 + size, 2 * size
    return j + first_neg if first_neg < n else None


INTERP_NODES = 8
"""2D: strains sampled inside the final bracket (Chebyshev points, one exact batch, with both ends) before the
root is interpolated; :data:`INTERP_NODES_LOOSE` for rtol > 1e-10 (their interpolant is within ~1e-12 there)."""
INTERP_NODES_LOOSE = 6
_CHEBYSHEV = {n: np.concatenate([[0.0], 0.5 * (1 - np.cos(np.pi * (2 * np.arange(n) + 1) / (2 * n))), [1.0]])
              for n in (INTERP_NODES, INTERP_NODES_LOOSE)}
"""The sample positions in [0, 1] of the bracket: its ends and the n Chebyshev points between them."""


def _barycentric(x):
    """The interpolating polynomials on the abscissae ``x``: a callable (f, y) -> (p(y), p'(y)) for the values f_i
    at x_i (barycentric form, x scaled to [0, 1]; with c_i = w_i / (y - x_i), p = sum c_i f_i / sum c_i and
    p' = (p S - sum c_i f_i / (y - x_i)) / sum c_i, S = sum c_i / (y - x_i), in one pass; ``derivative=False``:
    (p(y), NaN))."""
    x0, sc = x[0], x[-1] - x[0]
    t = [(xi - x0) / sc for xi in x]
    w = []
    for i, ti in enumerate(t):
        q = 1.0
        for j, tj in enumerate(t):
            if j != i:
                q *= ti - tj
        w.append(1.0 / q)
    tw = list(zip(t, w))

    def poly(f, y, derivative=True) -> tuple[float, float]:
        y = (y - x0) / sc
        num = den = s1 = s2 = 0.0
        for (ti, wi), fi in zip(tw, f):
            d = y - ti
            if d == 0:
                return fi, math.nan
            c = wi / d
            num += c * fi
            den += c
            if derivative:
                e = c / d
                s1 += e * fi
                s2 += e
        p = num / den
        return p, ((p * s2 - s1) / den / sc if derivative else math.nan)

    return poly


def _opening_variable(E, lo, hi, xi):
    """The abscissa in which E is smooth up to a contact about to open just past the bracket: xi_b^(1/q).

    Near the opening of bond b (gap xi_b -> 0 at gamma_b, beyond ``hi`` by less than the bracket's width) a
    power-law contact of exponent alpha = p/q adds xi_b^(alpha - 1) to the stiffness: E is analytic in
    x = xi_b^(1/q) (gamma is, as xi_b is analytic in gamma), not in gamma (a square root for Hertz). Returns
    x from the gaps ``xi`` (n, nb) of the samples, or None (no such opening, or not a rational power-law
    contact): interpolate in gamma.
    """
    pot = E.model.potential
    if not (pot.is_contact and pot.exponent is not None):
        return None
    a, b = abs(lo.gamma), abs(hi.gamma)
    near = [c for c in E.crossings if c[2] and b <= c[0] < b + (b - a)]
    if not near:
        return None
    xb = xi[:, min(near, key=lambda c: c[0])[1]]
    if not (xb > 0).all():
        return None
    return xb ** (1.0 / pot.exponent.denominator)


def _polynomial_root(pts, a, b, x=None) -> float:
    """The strain in (a, b) where the polynomial through the samples ``pts`` (points, a and b among them) vanishes
    (:func:`_samples_root` of their strains and values)."""
    return _samples_root([q.gamma for q in pts], [q.value for q in pts], pts.index(a), pts.index(b), x)


def _samples_root(gs, f, ia, ib, x=None) -> float:
    """The strain between samples ``ia`` and ``ib`` where the polynomial through the samples (strains ``gs``,
    values ``f``, lists) vanishes.

    Interpolated in ``x`` (one abscissa per sample; default the strain), the root found there by
    :func:`~yieldphonon.numeric.roots.bracketed_root` (Newton steps on it) and carried back to the strain by the
    polynomial gamma(x) through the same samples.
    """
    x = gs if x is None else np.asarray(x, dtype=float).tolist()
    poly = _barycentric(x)
    xr = bracketed_root(lambda y: poly(f, y), x[ia], x[ib], f[ia], f[ib], derivative=lambda _, d: d,
                        method="interpolated root")[0]
    return xr if x is gs else poly(gs, xr, False)[0]


def sampled_root(E, lo, hi, rtol):
    """2D: (the root point, or None; the narrowed bracket (lo, hi)) from E sampled inside the bracket.

    How it works: E at :data:`INTERP_NODES` Chebyshev points between the ends (and at an end the scan knows
    only by its sign) in one exact batch (the global search at every one:
    :func:`~yieldphonon.numeric.lambda2_2d.min_lambda_columns`); the first sign change
    among them narrows the bracket (a crossing and a recrossing inside the old one would show here). The
    root is interpolated (the polynomial through the run of samples in one valley around the sign change,
    in the variable of :func:`_opening_variable` where a contact opens just past the bracket; the secant
    if the ends' valleys differ) and E evaluated there by the full search: it is the root if its residual is
    within :func:`~yieldphonon.numeric.ellipticity.residual_tol`; else it narrows the bracket, and one Newton
    step from it is tried the same way (None: the caller's joint Newton takes the narrowed bracket).
    """
    t = _CHEBYSHEV[INTERP_NODES if rtol <= 1e-10 else INTERP_NODES_LOOSE]
    nodes = lo.gamma + t * (hi.gamma - lo.gamma)
    nodes[0], nodes[-1] = lo.gamma, hi.gamma
    X, xi = E.circle(nodes, gaps=True)
    vals, dirs = E.screen_circle(X)
    gs, fs = nodes.tolist(), vals.tolist()  # the samples as lists (Points only for the two around the root)
    ends = [None, None]
    for i, end in ((0, lo), (-1, hi)):  # an end known exactly stays (a crossing's one-sided state, from E.at)
        if end.exact:
            ends[i] = end
            fs[i] = end.value
            dirs[i] = np.nan if end.u is None else end.u
            if end.st is not None:
                xi[i] = end.st.xi
    if not fs[0] > 0 >= fs[-1]:  # the scan's bounds certify both signs: a failure here is a bug, not a result
        raise ConvergenceError("continuum yield", f"the bracket [{gs[0]:.17g}, {gs[-1]:.17g}] has no sign "
                                                  f"change when evaluated exactly ({fs[0]:.3g}, {fs[-1]:.3g})")
    n = len(gs)

    def point(i) -> Point:
        e = ends[0] if i == 0 else ends[1] if i == n - 1 else None
        return e if e is not None else Point(gs[i], fs[i], u=dirs[i])

    lo, hi = point(0), point(n - 1)
    j = next(i for i, v in enumerate(fs) if not v > 0)  # fs[-1] <= 0: there is one
    a, b = point(j - 1), point(j)
    if b.value == 0:
        return E.at(b.gamma), (a, b)
    # the run of samples around the sign change in one valley (the soft direction continuous: |u_i . u_i+1| > 0.99,
    # +-u one direction; False for a NaN direction)
    same = (np.abs((dirs[1:] * dirs[:-1]).sum(axis=1)) > 0.99).tolist()
    lo_i, hi_i = j - 1, j
    while lo_i > 0 and same[lo_i - 1]:
        lo_i -= 1
    while hi_i < n - 1 and same[hi_i]:
        hi_i += 1
    g = math.nan
    if same[j - 1]:
        g = _samples_root(gs[lo_i:hi_i + 1], fs[lo_i:hi_i + 1], j - 1 - lo_i, j - lo_i,
                          _opening_variable(E, lo, hi, xi[lo_i:hi_i + 1]))
    if not min(a.gamma, b.gamma) < g < max(a.gamma, b.gamma):
        g = a.gamma - a.value * (b.gamma - a.gamma) / (b.value - a.value)
    for _ in range(2):  # the interpolated strain, then one Newton step from it (dE/dgamma by Hellmann-Feynman)
        p = E.at(g)
        if abs(p.value) <= residual_tol(E, lo, hi, p.gamma, rtol):
            return p, (a, b)
        a, b = (p, b) if p.value > 0 else (a, p)
        g = p.gamma - p.value / E.slope(p)
        if not min(a.gamma, b.gamma) < g < max(a.gamma, b.gamma):
            break
    return None, (a, b)
