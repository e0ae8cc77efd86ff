"""Small-k expansion of Lambda(k) (End Matter, "Yield strain ... critical angle").

With k = k (cos theta, sin theta) and mu_q = R_{0q} . (cos theta, sin theta),

    Lambda ~ Lambda_2(theta) k^2 - Lambda_4(theta) k^4,           (eqmain:lambda_expansion)
    omega_-^2 ~ det/tr = Omega_2 k^2 + Omega_4 k^4,                (eqmain:expansion_k)

Lambda_2 = A + B cos 2 theta + C sin 2 theta, and det Lambda_2 is a trigonometric
polynomial with coefficients alpha_0, alpha_2c, alpha_2s, alpha_4c, alpha_4s,
or a quartic in chi = tan theta over (1 + chi^2)^2 with numerators alpha'_i
(eqmain:lambda_expansion) and alpha''_i for d(det)/d theta
(eqmain:lambda_theta_expansion).

Every coefficient here is derived (series of 1 - cos, projection onto
Fourier modes, substitution of chi), never typed in; the tests compare the
derived forms with the paper's printed ones.

Note on normalisation: the paper prints A_ab = sum (R_x^2 + R_y^2)/4 K_ab (and
likewise B, C), which is *half* of the Fourier components of Lambda_2 =
(1/m) sum mu^2 K (m = 1). This module returns the components that satisfy
Lambda_2 = A + B cos 2 theta + C sin 2 theta exactly; see the README's errata.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from yieldphonon.symbolic.dynmat import trace_det
from yieldphonon.symbolic.symbols import chi as chi_sym
from yieldphonon.symbolic.symbols import k as k_sym
from yieldphonon.symbolic.symbols import theta as theta_sym

_mu = sp.Symbol("mu", real=True)
_eps = sp.Symbol("epsilon")


def cosine_series_coefficients():
    """(c2(mu), c4(mu)) with 2 [1 - cos(k mu)] = c2 k^2 - c4 k^4 + O(k^6)."""
    ser = sp.series(2 * (1 - sp.cos(k_sym * _mu)), k_sym, 0, 6).removeO()
    return sp.expand(ser).coeff(k_sym, 2), -sp.expand(ser).coeff(k_sym, 4)


def mu(R, theta=theta_sym):
    """mu = R_x cos theta + R_y sin theta."""
    return R[0] * sp.cos(theta) + R[1] * sp.sin(theta)


_P = sp.symbols("_p0:3", real=True)
_Q = sp.symbols("_q0:3", real=True)


@lru_cache(maxsize=None)
def _generic_omega2_omega4():
    L2 = sp.Matrix([[_P[0], _P[1]], [_P[1], _P[2]]])
    L4 = sp.Matrix([[_Q[0], _Q[1]], [_Q[1], _Q[2]]])
    tr, det = trace_det(L2 - _eps * L4)
    ser = sp.series(det / tr, _eps, 0, 2).removeO()
    return sp.simplify(ser.coeff(_eps, 0)), sp.simplify(ser.coeff(_eps, 1))


def omega2_omega4(L2, L4):
    """Omega_2 and Omega_4 (eqmain:Omega2, eqmain:Omega4) from Lambda_2, Lambda_4.

    Derived (once, for generic symmetric matrices) as the first two coefficients
    in e = k^2 of det/tr of Lambda_2 - e Lambda_4, the approximation
    omega_-^2 ~ det Lambda / tr Lambda of the paper, then evaluated on the given
    matrices.
    """
    rep = {_P[0]: L2[0, 0], _P[1]: L2[0, 1], _P[2]: L2[1, 1], _Q[0]: L4[0, 0], _Q[1]: L4[0, 1], _Q[2]: L4[1, 1]}
    O2, O4 = _generic_omega2_omega4()
    return O2.xreplace(rep), O4.xreplace(rep)


def _quadratic_form_to_fourier(expr, c, s):
    """Write X c^2 + Y s^2 + Z c s (+ const) as a0 + a_c cos 2x + a_s sin 2x.

    ``c, s`` stand for cos x, sin x; the constant term must vanish.
    Returns (a0, a_c, a_s).
    """
    P = sp.Poly(sp.expand(expr), c, s)
    X = P.coeff_monomial(c**2)
    Y = P.coeff_monomial(s**2)
    Z = P.coeff_monomial(c * s)
    rest = sp.expand(expr - X * c**2 - Y * s**2 - Z * c * s)
    if rest != 0:
        raise ValueError("not a homogeneous quadratic form in (cos, sin)")
    return (X + Y) / 2, (X - Y) / 2, Z / 2


@dataclass(frozen=True)
class Alphas:
    """det Lambda_2 = a0 + a2c cos 2t + a2s sin 2t + a4c cos 4t + a4s sin 4t."""

    a0: sp.Expr
    a2c: sp.Expr
    a2s: sp.Expr
    a4c: sp.Expr
    a4s: sp.Expr

    def det(self, theta=theta_sym):
        """det Lambda_2 as a trigonometric polynomial in theta."""
        return (
            self.a0
            + self.a2c * sp.cos(2 * theta)
            + self.a2s * sp.sin(2 * theta)
            + self.a4c * sp.cos(4 * theta)
            + self.a4s * sp.sin(4 * theta)
        )


_GEN = sp.symbols("_g0:9", real=True)


@lru_cache(maxsize=None)
def _generic_alphas() -> Alphas:
    """The projection done once on generic symmetric A, B, C (entries _g0.._g8)."""
    A, B, C = (sp.Matrix([[_GEN[3 * n], _GEN[3 * n + 1]], [_GEN[3 * n + 1], _GEN[3 * n + 2]]]) for n in range(3))
    c, s = sp.symbols("c s", real=True)
    M = A + B * c + C * s
    P = sp.Poly(sp.expand(M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]), c, s)
    get = P.coeff_monomial
    cc, ss, cs = get(c**2), get(s**2), get(c * s)
    return Alphas(
        a0=get(1) + (cc + ss) / 2,
        a2c=get(c),
        a2s=get(s),
        a4c=(cc - ss) / 2,
        a4s=cs / 2,
    )


def alphas_from_abc(A, B, C) -> Alphas:
    """alpha_0 ... alpha_4s from A, B, C by projecting det(A + B c + C s).

    With c = cos 2t, s = sin 2t: c^2 = (1 + cos 4t)/2, s^2 = (1 - cos 4t)/2,
    c s = sin 4t / 2. The projection is derived once for generic symmetric
    matrices and then evaluated on the given ones (no expansion of their entries).
    """
    rep = {}
    for n, M in enumerate((A, B, C)):
        rep.update({_GEN[3 * n]: M[0, 0], _GEN[3 * n + 1]: M[0, 1], _GEN[3 * n + 2]: M[1, 1]})
    g = _generic_alphas()
    return Alphas(*(getattr(g, f).xreplace(rep) for f in ("a0", "a2c", "a2s", "a4c", "a4s")))


def chi_numerators(alphas: Alphas, chi=chi_sym):
    """alpha'_i and alpha''_i (eqmain:lambda_expansion, eqmain:lambda_theta_expansion).

    Derived by substituting theta = atan(chi) in det Lambda_2 and in its theta
    derivative and taking the numerator over (1 + chi^2)^2.

    Returns
    -------
    (list of 5 sympy.Expr, list of 5 sympy.Expr)
        [alpha'_0, ..., alpha'_4] and [alpha''_0, ..., alpha''_4] (index = power of chi).
    """
    n1, n2 = _generic_chi_numerators(chi)
    rep = dict(zip(_ALPHA_GEN, (alphas.a0, alphas.a2c, alphas.a2s, alphas.a4c, alphas.a4s)))
    return [e.xreplace(rep) for e in n1], [e.xreplace(rep) for e in n2]


_ALPHA_GEN = sp.symbols("_a0 _a2c _a2s _a4c _a4s", real=True)


@lru_cache(maxsize=None)
def _generic_chi_numerators(chi):
    t = sp.Symbol("t", real=True)
    det = Alphas(*_ALPHA_GEN).det(t)
    out = []
    for expr in (det, sp.diff(det, t)):
        e = sp.expand_trig(expr.subs(t, sp.atan(chi)))
        num = sp.expand(sp.cancel(e * (1 + chi**2) ** 2))
        P = sp.Poly(num, chi)
        if P.degree() > 4:
            raise AssertionError("numerator of degree > 4")
        out.append(tuple(P.coeff_monomial(chi**i) for i in range(5)))
    return out[0], out[1]
