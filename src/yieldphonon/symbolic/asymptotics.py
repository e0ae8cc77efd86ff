"""Asymptotics near yielding: scaled dispersion, l_c, S(omega) and the VDOS.

End Matter, "Expansion near yielding": along theta_c,

    omega_-^2 ~ -d_gamma Omega_2 Delta_gamma k^2 + Omega_4 k^4,

so with -d_gamma Omega_2 ~ A_g h^{l_g} and Omega_4 ~ A_4 h^{l_4} (leading terms
of :func:`~yieldphonon.symbolic.yielding.yield_series`) the dispersion
collapses as omega_- Delta_gamma^{-1} h^{l_4/2 - l_g} against
x = k h^{(l_4 - l_g)/2} / sqrt(Delta_gamma) (eqmain:scaled_omega; for Hertz
h^{11/4} and x = k d h^2 / sqrt(Delta_gamma)). At gamma_c,
omega_-^2 ~ C_1^2 k_perp^2 + C_2^4 k_par^4 (eqmain:omega2_yielding) with
C_1^2 = d_theta^2 Omega_2 / 2 and C_2^4 = Omega_4; the area of
omega_-^2 < omega^2 is S = 4 I omega^{3/2} / (C_1 C_2) with
I = int_0^1 sqrt(1 - t^4) dt, and D(omega) = dS/domega / (2 |b_1 x b_2|)
(eqmain:analytical_vdos).
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.series import HSeries, TSeries
from yieldphonon.symbolic.symbols import d, dgamma, h, k, omega


def quartic_area_integral():
    """I = int_0^1 sqrt(1 - t^4) dt, evaluated by SymPy (a Gamma-function ratio)."""
    t = sp.Symbol("t", positive=True)
    val = sp.integrate(sp.sqrt(1 - t**4), (t, 0, 1))
    return sp.gammasimp(sp.simplify(val.rewrite(sp.gamma)))


def area_expr(C1, C2, C3):
    """Area enclosed by C1^2 x^2 + C2^4 y^4 < C3^2 (C's positive): 4 I C3^{3/2}/(C1 C2).

    Derived from the quarter-area integral 4 int_0^{sqrt(C3)/C2} sqrt(C3^2 - C2^4 y^4)/C1 dy
    by the substitution y = sqrt(C3) t / C2.
    """
    return 4 * quartic_area_integral() * C3 ** sp.Rational(3, 2) / (C1 * C2)


def vdos_prefactor_series(dtheta2_Omega2: HSeries, Omega4: HSeries, potential, D):
    """P(h) with D(omega) ~ P(h) omega^{1/2} at gamma_c, as an HSeries (units kept).

    D(omega) = dS/domega / (2 |b_1 x b_2|), S = 4 I omega^{3/2} / (C_1 C_2).
    """
    C1 = (dtheta2_Omega2 / 2).pow(sp.Rational(1, 2))
    C2 = Omega4.pow(sp.Rational(1, 4))
    N = min(C1.S.N, C2.S.N)
    a = potential.spacing  # (1 - h) d
    # 1 / |b1 x b2| = sqrt(3) a^2 / (8 pi^2), as an e-series in h = e^D
    a_ser = TSeries([sp.expand(a.subs(h, 0))], N) + TSeries.monomial(D, N, sp.diff(a, h))
    inv_cell = HSeries(sp.Integer(0), a_ser * a_ser * (sp.sqrt(3) / (8 * sp.pi**2)), D)
    I4 = quartic_area_integral()
    pref = sp.Rational(3, 2) * 4 * I4 / 2  # d/domega omega^{3/2} = (3/2) omega^{1/2}; 1/2 of 1/(2|b x b|)
    return (inv_cell / (C1 * C2)) * pref


def scaled_dispersion(ys):
    """The collapse of eqmain:scaled_omega from the leading terms of ``ys``.

    Parameters
    ----------
    ys : YieldSeries

    Returns
    -------
    dict
        ``omega``: omega_-(Delta_gamma, k) ~ sqrt(A_g Delta_gamma k^2 h^{l_g} + A_4 k^4 h^{l_4});
        ``x``: the scaling variable k h^{(l_4 - l_g)/2} / sqrt(Delta_gamma) (units of d kept);
        ``y_scale``: the factor with omega_- * y_scale = F(x);
        ``F``: F(x) (in the symbol ``x``), the collapsed curve;
        ``l_c``: the crossover length h^{(l_4 - l_g)/2} Delta_gamma^{-1/2} d (the paper's
        definition) and ``l_c_exact``: the k^{-1} where the two terms are equal.
    """
    g = ys.leading("dgamma_Omega2")
    o4 = ys.leading("Omega4")
    Ag, lg = -g.coefficient, g.power
    A4, l4 = o4.coefficient, o4.power
    omega_expr = sp.sqrt(Ag * h**lg * dgamma * k**2 + A4 * h**l4 * k**4)
    p = (l4 - lg) / 2
    x = sp.Symbol("x", positive=True)
    xk = k * d * h**p / sp.sqrt(dgamma)
    # omega = sqrt(Ag h^lg Dg x^2 Dg h^{-2p} / d^2 + A4 h^l4 x^4 Dg^2 h^{-4p} / d^4)
    omega_x = omega_expr.subs(k, x * sp.sqrt(dgamma) / (d * h**p))
    y_scale = h ** (p - lg / 2) / dgamma  # h^{(l4 - 2 lg)/2 ...}
    F = sp.simplify(sp.powsimp(sp.expand_power_base(omega_x * y_scale, force=True), force=True))
    l_c = h**p * d / sp.sqrt(dgamma)
    l_c_exact = sp.sqrt(A4 * h**l4 / (Ag * h**lg * dgamma))
    return {
        "omega": omega_expr,
        "x": xk,
        "y_scale": y_scale,
        "F": F,
        "x_symbol": x,
        "l_c": l_c,
        "l_c_exact": sp.simplify(l_c_exact),
    }


def vdos_expr(ys):
    """Leading D(omega) ~ P h^p omega^{1/2} (eqmain:analytical_vdos) as an expression."""
    t = ys.leading("vdos_prefactor")
    return t.coefficient * h**t.power * omega ** sp.Rational(1, 2)
