"""The continuum yield point without series: gamma_c(h), theta_c(h) to 30 digits.

Solves eqmain:lambda_0 and eqmain:lambda_theta_0,

    det Lambda_2(theta, gamma; h) = 0,   d_theta det Lambda_2(theta, gamma; h) = 0,

with mpmath, keeping the root at which det Lambda_2 is minimal over theta (it
must be >= 0 for every theta at gamma_c, else the crystal yielded earlier).

Conditioning: theta_c = pi/2 + O(h), where chi = tan(theta) of the paper's
quartics (eqmain:lambda_expansion) grows like 1/h. The solve therefore uses
the trigonometric form det Lambda_2 = alpha_0 + alpha_2c cos 2 theta + ... in
theta itself, which stays well conditioned for all h.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import mpmath as mp
import sympy as sp

from yieldphonon.errors import check_h, check_int
from yieldphonon.symbolic.potential import get_potential
from yieldphonon.symbolic.small_k import abc_matrices, alphas_from_abc
from yieldphonon.symbolic.symbols import UNITS
from yieldphonon.symbolic.symbols import gamma as gamma_sym
from yieldphonon.symbolic.symbols import h as h_sym


@dataclass(frozen=True)
class YieldPoint:
    """gamma_c and theta_c (radians) at one h, as mpmath numbers."""

    h: mp.mpf
    gamma_c: mp.mpf
    theta_c: mp.mpf
    det_min_ok: bool


@lru_cache(maxsize=None)
def _alpha_functions(potential_name: str):
    """mpmath callables (gamma, h) -> (alpha_0, alpha_2c, alpha_2s, alpha_4c, alpha_4s)."""
    pot = get_potential(potential_name)
    A, B, C = abc_matrices(pot)
    mats = [M.subs(UNITS) for M in (A, B, C)]
    entries = [M[i, j] for M in mats for (i, j) in ((0, 0), (0, 1), (1, 1))]
    f_entries = sp.lambdify((gamma_sym, h_sym), entries, modules="mpmath")
    g = sp.symbols("g0:9")
    sym = [sp.Matrix([[g[3 * n], g[3 * n + 1]], [g[3 * n + 1], g[3 * n + 2]]]) for n in range(3)]
    al = alphas_from_abc(*sym)
    f_alpha = sp.lambdify(g, [al.a0, al.a2c, al.a2s, al.a4c, al.a4s], modules="mpmath")

    def alphas(gam, hh):
        return f_alpha(*f_entries(gam, hh))

    return alphas


def det_lam2(theta, gam, hh, potential="hertz"):
    """det Lambda_2 (d = m = kappa = 1) at mpmath precision."""
    a0, a2c, a2s, a4c, a4s = _alpha_functions(get_potential(potential).name)(gam, hh)
    return a0 + a2c * mp.cos(2 * theta) + a2s * mp.sin(2 * theta) + a4c * mp.cos(4 * theta) + a4s * mp.sin(4 * theta)


def _equations(potential):
    fa = _alpha_functions(get_potential(potential).name)

    def eqs(theta, gam, hh):
        a0, a2c, a2s, a4c, a4s = fa(gam, hh)
        c2, s2, c4, s4 = mp.cos(2 * theta), mp.sin(2 * theta), mp.cos(4 * theta), mp.sin(4 * theta)
        det = a0 + a2c * c2 + a2s * s2 + a4c * c4 + a4s * s4
        ddet = -2 * a2c * s2 + 2 * a2s * c2 - 4 * a4c * s4 + 4 * a4s * c4
        return det, ddet

    return eqs


def yield_point(h, potential="hertz", digits: int = 30, guess=None) -> YieldPoint:
    """gamma_c and theta_c of the continuum at overlap ``h`` to ``digits`` digits.

    Parameters
    ----------
    h : float or str or mpmath.mpf
        Overlap parameter, 0 < h < 1 (a string keeps all its digits).
    potential : str
    digits : int
        Target accuracy; the solve works with twice as many.
    guess : (gamma, theta), optional
        Starting point; by default the order-1 h-series (the paper's).

    Returns
    -------
    YieldPoint
    """
    check_h(float(mp.mpf(h)))
    get_potential(potential).check_contact(float(mp.mpf(h)))
    digits = check_int("digits", digits, minimum=5)
    with mp.workdps(digits + 25):
        hh = mp.mpf(h)
        eqs = _equations(potential)
        if guess is None:
            from yieldphonon.symbolic.cache import cached_yield_series

            ys = cached_yield_series(potential, 1)
            g0 = sum(mp.mpf(sp.N(t.coefficient.subs(UNITS), digits + 25)) * hh ** mp.mpf(sp.N(t.power, 40)) for t in ys.series["gamma_c"])
            t0 = sum(mp.mpf(sp.N(t.coefficient.subs(UNITS), digits + 25)) * hh ** mp.mpf(sp.N(t.power, 40)) for t in ys.series["theta_c"])
        else:
            g0, t0 = (mp.mpf(x) for x in guess)
        sol = mp.findroot(lambda th, g: eqs(th, g, hh), (t0, g0), tol=mp.mpf(10) ** (-(2 * digits + 10)))
        theta_c, gamma_c = sol[0], sol[1]
        # keep only a root at which det Lambda_2 is minimal (>= 0 for all theta)
        a0, a2c, a2s, a4c, a4s = _alpha_functions(get_potential(potential).name)(gamma_c, hh)
        scale = abs(a0) + abs(a2c) + abs(a2s) + abs(a4c) + abs(a4s)
        ok = True
        for i in range(720):
            t = mp.pi * i / 720
            det = a0 + a2c * mp.cos(2 * t) + a2s * mp.sin(2 * t) + a4c * mp.cos(4 * t) + a4s * mp.sin(4 * t)
            if det < -scale * mp.mpf(10) ** (-digits):
                ok = False
                break
        theta_c = theta_c % mp.pi
        return YieldPoint(h=hh, gamma_c=+gamma_c, theta_c=+theta_c, det_min_ok=ok)
