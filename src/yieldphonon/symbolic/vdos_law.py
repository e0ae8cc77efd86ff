r"""The low-frequency VDOS at the yield point in d dimensions, derived (generalising eqmain:analytical_vdos).

At gamma_c the soft branch near k = 0 along u_c is

    omega_-^2 ~ sum_{a=1}^{d-1} (kappa_a / 2) k_a^2 + B k_par^4,

with kappa_a the principal curvatures of Omega_2(u) on the unit sphere at u_c
(d_theta^2 Omega_2 in 2D), B = Omega_4(u_c), k_par the component along u_c and
k_a the transverse ones (eqmain:omega2_yielding in 2D). The volume of k-space
with omega_- < omega is, slice by slice in k_par, an ellipsoid of
radius^2 (omega^2 - B k_par^4):

    Vol(omega) = V_{d-1} prod_a (2 / kappa_a)^{1/2} int (omega^2 - B t^4)^{(d-1)/2} dt
               = 2 V_{d-1} I_d prod_a (2 / kappa_a)^{1/2} B^{-1/4} omega^{d - 1/2},

V_{d-1} the volume of the unit ball in d - 1 dimensions and
I_d = int_0^1 (1 - s^4)^{(d-1)/2} ds. With the zone volume (2 pi)^d / V
(V the volume per particle) and d branches,

    D(omega) = dVol/domega / (d (2 pi)^d / V) = C omega^{d - 3/2}:

omega^{1/2} in 2D (the paper's, with I_2 = int_0^1 sqrt(1 - t^4) dt) and
omega^{3/2} in 3D, where Debye's law is omega^{d-1}. Everything below is
computed by SymPy from these definitions.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

__all__ = ["vdos_law", "quartic_integral", "law_symbols"]


def law_symbols(d):
    """(kappas, B, V, omega) symbols of the law in ``d`` dimensions."""
    kap = sp.symbols(f"kappa1:{d}", positive=True)
    B, V, w = sp.symbols("B V omega", positive=True)
    return kap, B, V, w


@lru_cache(maxsize=None)
def quartic_integral(d):
    """I_d = int_0^1 (1 - s^4)^{(d-1)/2} ds (a Gamma-function ratio or a rational)."""
    s = sp.Symbol("s", positive=True)
    val = sp.integrate((1 - s**4) ** sp.Rational(d - 1, 2), (s, 0, 1))
    return sp.gammasimp(sp.simplify(val.rewrite(sp.gamma)))


@lru_cache(maxsize=None)
def vdos_law(d):
    """(C, p) with D(omega) ~ C omega^p at gamma_c in ``d`` dimensions (2 or 3).

    C is a SymPy expression in :func:`law_symbols` (curvatures kappa_a, B, V).

    Examples
    --------
    >>> vdos_law(3)[1]
    3/2
    """
    kap, B, V, w = law_symbols(d)
    ball = sp.pi ** sp.Rational(d - 1, 2) / sp.gamma(sp.Rational(d + 1, 2))
    T = (w**2 / B) ** sp.Rational(1, 4)
    trans = sp.Mul(*[sp.sqrt(2 / x) for x in kap])
    vol = ball * trans * 2 * T * w ** (d - 1) * quartic_integral(d)
    D = sp.diff(vol, w) * V / (d * (2 * sp.pi) ** d)
    p = sp.Rational(2 * d - 3, 2)
    C = sp.simplify(sp.powsimp(D / w**p, force=True))
    return C, p
