r"""The near-yield quantities of a 3D crystal as h-series, on the solved perturbation of :mod:`series3d`.

At the yield point v_c = u_0 + s E (unnormalised, :mod:`~yieldphonon.symbolic.series3d`),
with lambda_1 = 0 the soft eigenvalue, p its eigenvector, I_2 the second
invariant of Lambda_2 (= lambda_2 lambda_3) and adj the adjugate (= I_2 p p^T):

* u_c = v_c / |v_c|;
* d_gamma Omega_2 = p . d_gamma Lambda_2 . p = (d_gamma det Lambda_2) / (I_2 |v|^2),
  taken along the loading (d_gamma' with gamma' = sense gamma; = -A of
  :func:`~yieldphonon.numeric.asymptotics.near_yield`; eqmain:O2g in 2D).
  At fixed h and v the stiffness w_0 moves only the opening bond, so
  d/d gamma = (d/d w_0) / (d gamma / d w_0) exactly;
* the principal curvatures kappa_a of Omega_2 on the unit sphere at u_c: the
  eigenvalues of M^{-1} H, H = Hess_s det / (|v|^2 I_2) and M = J^T J,
  J = (I - n n^T) E / |v| (the metric of s on the sphere); kappa_1 kappa_2 = det H / det M;
* Omega_4 = -p . Lambda_4 . p = -tr(adj Lambda_4) / (I_2 |v|^4) (eqmain:O4 in 2D);
* C of D(omega) = C omega^{3/2}, C = V / (3 pi^2 B^{1/4} (kappa_1 kappa_2)^{1/2})
  with B = Omega_4 and V the volume per particle (derived in
  :func:`~yieldphonon.symbolic.vdos_law.vdos_law`; eqmain:analytical_vdos in 2D).

Units: m = d = kappa = 1 inside; the results carry kappa, d, m as symbols.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.errors import ParameterError
from yieldphonon.symbolic.series import EXPR, HSeries, Term, TSeries
from yieldphonon.symbolic.series3d_geometry import (
    det_gradient,
    det_hessian,
    mat_trace_prod,
    second_invariant,
)
from yieldphonon.symbolic.symbols import UNITS, d, kappa, m

__all__ = ["SERIES3D_NAMES", "derived_series"]

SERIES3D_NAMES = ("gamma_c", "u_c_x", "u_c_y", "u_c_z", "dgamma_Omega2", "kappa_1", "kappa_2", "Omega4",
                  "vdos_prefactor")
"""The series a 3D :class:`~yieldphonon.symbolic.yielding.YieldSeries` holds, in the order they are printed."""


def _determined(S: TSeries, unsolved_gens):
    """S cut before its first coefficient that depends on an unsolved unknown (an honest truncation)."""
    n = 0
    for c in S.c:
        if any(c.degree(g) > 0 for g in unsolved_gens):
            break
        n += 1
    return TSeries(S.c[:n], n, S.dom)


def _to_expr(hs: HSeries) -> HSeries:
    return HSeries(hs.lam, hs.S.to_expr(), hs.D)


def _pass2(setup, sol):
    """Every series at the solved point, the first unsolved unknowns kept as generators."""
    K, D = sol["K"], setup.D
    ws, a1, a2, known = sol["ws"], sol["a1"], sol["a2"], sol["known"]
    delta = sp.Symbol("delta")
    extra = [ws[K + 1], a1[K + D + 1], a2[K + D + 1]]
    dom = setup.domain([delta] + extra)
    N = K + 4 * D + 2
    wc = [known[ws[0]] + delta] + [known[ws[j]] for j in range(1, K + 1)] + [ws[K + 1]]
    sa = [[0] * D + [known[a[j]] for j in range(D, K + D + 1)] + [a[K + D + 1]] for a in (a1, a2)]
    w = TSeries(wc, N, dom)
    s = (TSeries(sa[0], N, dom), TSeries(sa[1], N, dom))
    geo = setup.geometry(N, w, s, sol["u0"], sol["E"])
    det, grad, L, adj = det_gradient(geo)
    gd = [dom.sym[g] for g in extra]

    def at0(S):
        return _determined(S.subs({delta: 0}), gd)

    out = {
        "gamma": at0(geo.gamma),
        "dgamma_dw": at0(geo.gamma.diff(delta)),
        "ddet_dw": at0(det.diff(delta)),
        "det": at0(det),
        "grad": [at0(g) for g in grad],
        "I2": at0(second_invariant(L)),
        "v2": at0(geo.v2),
        "trAL4": at0(mat_trace_prod(adj, geo.lam4())),
        "hess": [[at0(x) for x in row] for row in det_hessian(geo, L, adj)],
        "s": [at0(x) for x in s],
    }
    return out, geo


def _hs(S, D, lam=0):
    return HSeries(sp.Integer(lam), S, D).normalized()


def _terms(hs: HSeries, count=None, upto=None):
    """Nonzero determined terms of an EXPR HSeries: the first ``count`` powers from the lead, or powers <= upto."""
    out: list = []
    if hs.S.N == 0:
        return out
    for i, c in enumerate(hs.S.c):
        p = hs.lam + sp.Rational(i, hs.D)
        if upto is not None and p > upto:
            break
        if count is not None and i >= count:
            break
        c = sp.radsimp(sp.expand(c))
        if c != 0:
            out.append(Term(p, c))
    return out


def _last_power(hs: HSeries):
    return hs.lam + sp.Rational(hs.S.N - 1, hs.D)


def derived_series(setup, sol, order, sense, volume):
    """The reported series (name -> list of Term), or None if a requested term is not determined at this K.

    Parameters
    ----------
    setup : Setup3D
    sol : dict
        :func:`~yieldphonon.symbolic.series3d.yield_point_3d`.
    order : int
        Orders beyond the leading one: gamma_c to h^{1 + beta + order/D}, u_c to
        h^{order/D}, ``order`` terms of every other quantity (kappa_a: the leading term).
    sense : int
        The loading sense (gamma_c is negative for -1).
    volume : sympy.Expr
        Volume per particle in units of the spacing cubed (a = (1 - h) d).
    """
    from yieldphonon.symbolic.vdos_law import law_symbols, vdos_law

    D, alpha, beta = setup.D, setup.alpha, setup.beta
    S, _ = _pass2(setup, sol)
    for g in [S["det"]] + S["grad"]:  # the solved conditions hold to every determined order
        if any(not S["det"].dom.is_zero(c) for c in g.c):
            raise AssertionError("the solved series do not satisfy the yield conditions")
    out = {}
    gam = _hs(S["gamma"].to_expr(), D)
    gmax = 1 + beta + sp.Rational(order, D)
    if _last_power(gam) < gmax:
        return None
    out["gamma_c"] = [Term(t.power, sense * t.coefficient) for t in _terms(gam, upto=gmax)]
    # u_c = v / |v|
    inv_norm = S["v2"].pow(sp.Rational(-1, 2))
    u0, E = sol["u0"], sol["E"]
    umax = sp.Rational(order, D)
    for i, name in enumerate(("u_c_x", "u_c_y", "u_c_z")):
        comp = (u0[i] + S["s"][0] * E[0][i] + S["s"][1] * E[1][i]) * inv_norm
        hs = HSeries(sp.Integer(0), comp.to_expr(), D)
        if _last_power(hs) < umax:
            return None
        out[name] = _terms(hs, upto=umax) or [Term(sp.Integer(0), sp.Integer(0))]
    hfac = alpha - 1  # every Lambda carries h^{alpha-1}
    lam2_unit = kappa * d ** (alpha + 1) / m
    lam4_unit = kappa * d ** (alpha + 3) / m
    I2, v2 = _hs(S["I2"], D), _hs(S["v2"], D)
    dgam = _hs(S["ddet_dw"], D) / _hs(S["dgamma_dw"], D) / (I2 * v2)
    O4 = -(_hs(S["trAL4"], D) / (I2 * v2 * v2))
    # curvatures: N = M^{-1} H
    H = [[_hs(x, D) / (v2 * I2) for x in row] for row in S["hess"]]
    Esq = [sp.radsimp(Ea.dot(Ea)) for Ea in E]
    sv = [HSeries(sp.Integer(0), S["s"][a], D) for a in range(2)]
    one = TSeries.const(1, S["v2"].N, S["v2"].dom)
    # M_ab = (|E_a|^2 delta_ab - s_a s_b |E_a|^2 |E_b|^2 / |v|^2) / |v|^2  (E_a . v = s_a |E_a|^2)
    M = [[((HSeries(sp.Integer(0), one * Esq[a], D) if a == b else HSeries(sp.Integer(0), one * 0, D))
           - sv[a] * sv[b] * (Esq[a] * Esq[b]) / v2) / v2 for b in range(2)] for a in range(2)]
    detM = M[0][0] * M[1][1] - M[0][1] * M[1][0]
    detH = H[0][0] * H[1][1] - H[0][1] * H[1][0]
    trN = (M[1][1] * H[0][0] - M[0][1] * H[0][1] * 2 + M[0][0] * H[1][1]) / detM
    detN = detH / detM
    res = {}
    for name, hs, unit in (("dgamma_Omega2", dgam, lam2_unit), ("Omega4", O4, lam4_unit),
                           ("trN", trN, lam2_unit), ("detN", detN, lam2_unit**2)):
        e = _to_expr(hs)
        p = 1 if name != "detN" else 2
        res[name] = HSeries(e.lam + p * hfac, TSeries([c * unit for c in e.S.c], e.S.N, EXPR), D)
    for name in ("dgamma_Omega2", "Omega4"):
        hs = res[name]
        if hs.S.N < order or hs.S.valuation() >= hs.S.N:
            return None
        out[name] = _terms(hs, count=order)
    # principal curvatures, leading terms
    T, P = res["trN"], res["detN"]
    if T.S.N == 0 or P.S.N == 0 or T.S.valuation() >= T.S.N or P.S.valuation() >= P.S.N:
        return None
    cT, pT, cP, pP = T.S.c[0], T.lam, P.S.c[0], P.lam
    if pP == 2 * pT:
        disc = sp.radsimp(sp.expand(cT**2 - 4 * cP))
        k1, k2 = [Term(pT, sp.radsimp((cT + sg * sp.sqrt(disc)) / 2)) for sg in (-1, 1)]
    elif pP > 2 * pT:
        k1, k2 = Term(pP - pT, sp.radsimp(cP / cT)), Term(pT, cT)
    else:
        raise ParameterError("model", "curvatures of opposite sign at the solved point: not a minimum of Omega_2")
    if not all(sp.N(t.coefficient.subs(UNITS)) > 0 for t in (k1, k2)):
        raise ParameterError("model", "the solved point is not a minimum of Omega_2 on the sphere (a curvature is not "
                                      "positive): the opening-bond perturbation does not describe this yield point")
    out["kappa_1"], out["kappa_2"] = [k1], [k2]
    # C = V / (3 pi^2 B^(1/4) (kappa_1 kappa_2)^(1/2)), the law derived by SymPy
    kap, Bs, Vs, _ = law_symbols(3)
    C, _ = vdos_law(3)
    const = sp.simplify(C / (Vs * Bs ** sp.Rational(-1, 4) * (kap[0] * kap[1]) ** sp.Rational(-1, 2)))
    if const.free_symbols:
        raise AssertionError("the 3D VDOS law is not V B^(-1/4) (kappa_1 kappa_2)^(-1/2) times a number")
    n = min(res["Omega4"].S.N, P.S.N)
    a_ser = TSeries([1, -1], n) if D == 1 else TSeries([1] + [0] * (D - 1) + [-1], n)
    Vh = HSeries(sp.Integer(0), TSeries([c * volume * d**3 for c in (a_ser * a_ser * a_ser).c], n, EXPR), D)
    Cs = Vh * res["Omega4"].pow(sp.Rational(-1, 4)) * P.pow(sp.Rational(-1, 2)) * const
    if Cs.S.N < order:
        return None
    out["vdos_prefactor"] = [Term(t.power, sp.powsimp(sp.radsimp(t.coefficient), force=True))
                             for t in _terms(Cs, count=order)]
    return out
