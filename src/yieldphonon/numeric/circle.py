r"""The global minimum over the circle of a trigonometric polynomial of degree 2, without a grid or a root
finder: the 2D long-wave search (det Lambda_2 over directions, eqmain:lambda_0) reduced to a trust-region
subproblem, whose optimality conditions single out the global minimiser.

With x = (cos phi, sin phi),

    f(phi) = d0 + d1 cos phi + d2 sin phi + d3 cos 2phi + d4 sin 2phi = d0 + g.x + x^T H x,

g = (d1, d2), H = [[d3, d4], [d4, -d3]] (eigenvalues -rho, +rho, rho = |d3 + i d4|). On |x| = 1, x is the
global minimiser if and only if (H - mu I) x = -g/2 with H - mu I positive semidefinite (mu <= -rho).
In H's eigenbasis (u = e^{i beta}, d3 + i d4 = rho e^{2 i beta}: v+ = u, v- = i u) write
G' = (d1 + i d2)/u = g2' + i g1' and, in units of m = |g| + rho, A = |g1'|/m, B = |g2'|/m, R = 4 rho/m,
y = 2(-rho - mu)/m >= 0; the multiplier solves the secular equation

    (A/y)^2 + (B/(y + R))^2 = 1,   x1' = -g1'/(m y),  x2' = -g2'/(m (y + R)),  x = (x2' + i x1') u,

which has one root y > 0. Newton's method on 1/N(y) = 1 (N^2 the left side; 1/N is concave and increasing,
More and Sorensen 1983) from a lower bound of the root increases monotonically to it: the bound is
max(A, B - R, two bounds of the cubic y^2 (y - c) = A^2 R / 2, c = B - R), within a factor 0.66 of the root,
so that 5 steps reach rounding anywhere in the (A/R, B/R) plane (3 or fewer in 95 % of 1e6 test rows). The
hard case (g1' = 0: two minima symmetric about v-, y -> 0) is the limit A -> 0: A is floored at 1e-100 (a
change of g1' by 1e-100 m, below rounding), so y > 0 and x1' = A/y comes out of the same formula (the
minimum on the side of g1's sign bit).

Checked (tests/numeric/test_circle.py) against the roots of the stationary quartic and a brute-force
search: the value is within a few eps of the scale |d1| + ... + |d4| of the true minimum, the direction
within eps f''-conditioning where the minimum is unique.

A few rows are computed one at a time with Python floats (:class:`_Scalar`), many with NumPy
(:class:`_Array`): the same formulas (:func:`argmin`); a few evaluations do not pay NumPy's per-call cost
about 100 times.
"""

from __future__ import annotations

import cmath
import math

import numpy as np

__all__ = ["SCALAR_ROWS", "argmin", "argmin_rows"]

EPS = 2.220446049250313e-16


class _Scalar:
    """The elementary functions of :func:`argmin` on Python floats (one row)."""

    hypot, sqrt, cbrt, maximum, copysign = math.hypot, math.sqrt, math.cbrt, max, math.copysign

    @staticmethod
    def unit_root(d3, d4, rho):
        """e^{i beta} with e^{2 i beta} = (d3 + i d4) / rho (1 where rho = 0)."""
        return cmath.sqrt(complex(d3 / rho, d4 / rho)) if rho != 0 else 1.0 + 0j

    @staticmethod
    def converged(step, y) -> bool:
        return step <= 4 * EPS * y


class _Array:
    """The same on NumPy arrays, elementwise (many rows)."""

    hypot, sqrt, cbrt, maximum, copysign = np.hypot, np.sqrt, np.cbrt, np.maximum, np.copysign

    @staticmethod
    def unit_root(d3, d4, rho):
        # real divisions: complex / real takes 1 / rho, which overflows for a subnormal rho; not np.sign either
        # (NumPy < 2 gives the sign of the real part for complex input)
        zero = rho == 0
        r = np.where(zero, 1.0, rho)
        return np.sqrt((d3 / r + zero) + 1j * (d4 / r))

    @staticmethod
    def converged(step, y) -> bool:
        return bool((step <= 4 * EPS * y).all())


def argmin(d1, d2, d3, d4, xp=_Scalar):
    """(cos phi*, sin phi*) of the global minimiser phi* of d1 cos phi + d2 sin phi + d3 cos 2phi + d4 sin 2phi.

    Parameters
    ----------
    d1, d2, d3, d4 : float, or ndarray of shape (n,)
        The coefficients (d0 does not move the minimiser); floats with ``xp=_Scalar``, arrays with ``_Array``.

    Returns
    -------
    (c, s) : floats or ndarrays (n,)
        A unit vector (to a few eps). Where every direction is a minimiser (f constant) it is arbitrary.
    """
    G = d1 + 1j * d2
    rho = xp.hypot(d3, d4)
    m = xp.hypot(d1, d2) + rho + 1e-300
    u = xp.unit_root(d3, d4, rho)
    Gp = G / (u * m)  # (g2' + i g1') / m
    Bs, As = Gp.real, Gp.imag
    B, A = abs(Bs), xp.maximum(abs(As), 1e-100)
    R = 4 * rho / m
    c = B - R  # the start: a lower bound of the root, max(A, c, the cubic's bounds)
    K = A * A * R * 0.5
    den = xp.hypot(c, 1e-300) + xp.cbrt(K)
    t = K / den
    y = xp.maximum(xp.maximum(A, c), xp.maximum(xp.sqrt(t), c + t / den))
    for it in range(5):  # Newton on 1/N(y) = 1, increasing to the root
        s = y + R
        p = A / y
        q = B / s
        P = p * p
        Qq = q * q
        N2 = P + Qq
        step = (xp.sqrt(N2) - 1) * N2 / (P / y + Qq / s)
        y = y + step
        if it >= 2 and xp.converged(step, y):
            break
    X = (xp.copysign(B / (y + R), -Bs) + 1j * xp.copysign(A / y, -As)) * u
    return X.real, X.imag


SCALAR_ROWS = 16
"""Up to this many rows, one at a time in Python floats (~4 us a row against ~70 us for a NumPy pass)."""


def argmin_rows(dc) -> tuple[np.ndarray, np.ndarray]:
    """:func:`argmin` of the rows (d0, d1, d2, d3, d4) of ``dc`` (n, 5): (c, s), each (n,)."""
    if len(dc) <= SCALAR_ROWS:
        cs = [argmin(d1, d2, d3, d4) for _, d1, d2, d3, d4 in dc.tolist()]
        return np.array([x[0] for x in cs], dtype=float), np.array([x[1] for x in cs], dtype=float)
    return argmin(dc[:, 1], dc[:, 2], dc[:, 3], dc[:, 4], _Array)
