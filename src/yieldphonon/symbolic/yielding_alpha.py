r"""Leading terms of the yield point for a *symbolic* contact exponent alpha.

How far SymPy can carry a symbolic alpha: the perturbation of
:mod:`~yieldphonon.symbolic.yielding` needs the powers of h to be ordered,
and with beta = 1/(alpha - 1) symbolic the overlap xi_2 = h^{1+beta} u^beta of
the 60-degree bond enters gamma_c at a power whose place among 2, 3, ...
depends on alpha. The order-0 equations do not involve xi_2 at all (it enters
Lambda_2 only at relative order h^{1+beta} > h), so they can be solved for any
alpha > 1. That gives, exactly and for all alpha > 1:

* u_0 = xi_2^{alpha-1}/h^alpha at gamma_c (scaled stiffness of bond 2),
* gamma_c = (4/sqrt 3) h + ...,
* theta_c = pi/2 + t_1 h + ...,
* d_gamma Omega_2 = c_g h^{alpha - 1 - beta} + ... and
  d_theta^2 Omega_2 = c_t h^{alpha - 1} + ... at (theta_c, gamma_c).

Omega_4, the VDOS prefactor and the higher terms of gamma_c need the next
orders, where the ordering of powers depends on alpha; they are derived for
any *numeric* rational alpha by :func:`~yieldphonon.symbolic.yielding.yield_series`.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.errors import ParameterError

from yieldphonon.symbolic.series import EXPR, Term, TSeries
from yieldphonon.symbolic.symbols import alpha as alpha_sym
from yieldphonon.symbolic.symbols import d, kappa, m
from yieldphonon.symbolic.yielding import _series_pass, series_bonds


def leading_terms(alpha=alpha_sym) -> dict:
    """Leading h-terms of the yield point for the power-law contact kappa xi^alpha.

    Parameters
    ----------
    alpha : sympy.Expr
        A symbol (assumed > 1) or a number > 1.

    Returns
    -------
    dict
        ``u0``: sympy.Expr; ``gamma_c``, ``theta_c``, ``dgamma_Omega2``,
        ``dtheta2_Omega2``: lists of :class:`~yieldphonon.symbolic.series.Term`
        (units kappa, d, m kept).
    """
    try:  # never parse text: a string is refused, not evaluated
        alpha = sp.sympify(alpha, strict=True)
    except sp.SympifyError:
        raise ParameterError("alpha", f"must be a SymPy number or symbol, got {alpha!r}") from None
    beta = 1 / (alpha - 1)
    N = 4
    u0, t1 = sp.symbols("u0 t1")
    u = TSeries([u0], N, EXPR)
    tau = TSeries([0, t1], N, EXPR)
    zero = TSeries.const(0, N, EXPR)  # xi_2 does not enter the order-0 equations
    from yieldphonon.symbolic.dynmat import paper_model

    S = _series_pass(alpha, 1, N, u, zero, tau, series_bonds(paper_model()))
    F0 = sp.expand(S["det"].c[1])
    G0 = sp.expand(S["ddet"].c[1])
    u0_val = sp.solve(F0, u0)
    if len(u0_val) != 1:
        raise AssertionError(f"order-0 equation for u0 has roots {u0_val}")
    u0_val = sp.simplify(u0_val[0])
    t1_val = sp.solve(G0.subs(u0, u0_val), t1)
    if len(t1_val) != 1:
        raise AssertionError(f"order-0 equation for t1 has roots {t1_val}")
    t1_val = sp.simplify(t1_val[0])
    sub = {u0: u0_val, t1: t1_val}
    tr0 = sp.simplify(S["tr2"].c[0].subs(sub))
    # d_gamma det at fixed (h, theta): d det/du over d gamma/du, with
    # d gamma/du = (d gamma/d xi_2)|_{xi_2 = 0, h -> 0} * beta u^{beta-1} h^{1+beta}
    x, hh = sp.symbols("x h_", positive=True)
    X = (1 - x) ** 2 / (1 - hh) ** 2 - 1
    gamma_of = (sp.sqrt(1 + 4 * X) - 1) / sp.sqrt(3)
    dg_dxi = sp.simplify(sp.diff(gamma_of, x).subs({x: 0, hh: 0}))
    ddet_du = sp.simplify(sp.diff(S["det"].c[1], u0).subs(sub))
    c_g = sp.simplify(ddet_du / (dg_dxi * beta * u0_val ** (beta - 1)) / tr0)
    c_t = sp.simplify(S["dddet"].c[0].subs(sub) / tr0)
    lam2_unit = kappa * d ** (alpha + 1) / m
    return {
        "u0": u0_val,
        "gamma_c": [Term(sp.Integer(1), sp.simplify(S["gamma"].c[1]))],
        "theta_c": [Term(sp.Integer(0), sp.pi / 2), Term(sp.Integer(1), t1_val)],
        "dgamma_Omega2": [Term(sp.simplify(alpha - 1 - beta), sp.simplify(c_g * lam2_unit))],
        "dtheta2_Omega2": [Term(sp.simplify(alpha - 1), sp.simplify(c_t * lam2_unit))],
    }
