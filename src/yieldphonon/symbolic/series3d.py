r"""The h-series of the continuum yield point of a 3D crystal (fcc) and of the prefactors near it.

The 3D counterpart of :mod:`~yieldphonon.symbolic.yielding` (End Matter,
"Yield strain gamma_c and critical angle theta_c", "Expansion near yielding"):
the yield point solves lambda_min(Lambda_2(u)) = 0 with its gradient on the
unit sphere zero (eqmain:lambda_0, eqmain:lambda_theta_0 in 2D), here solved
order by order in h for a power-law contact (force kappa xi^alpha, alpha > 1).

How it works
------------
Near gamma_c one bond, or a set of bonds of the same length along the whole
path (a mirror pair), nearly opens: its overlap is xi_o = h^{1+beta} u^beta,
beta = 1/(alpha - 1), and u = w^q (beta = p/q) is the unknown scaled
stiffness, a power series in e = h^{1/D}. gamma follows exactly from that
bond's length (:class:`~yieldphonon.symbolic.series3d_geometry.Geometry3D`).

At h -> 0 every other bond keeps a stiffness c_q h^{alpha-1} with
c_q = alpha (1 - lin_q / lin_o)^{alpha-1}, and the acoustic tensor
T_0(v) = sum_q c_q (e_q . v)^2 e_q e_q^T has a zero eigenvalue only where each
remaining bond is perpendicular to v or to the polarisation p. Isolated
directions of that kind are normals of two bonds, so the candidates for the
limit direction u_0 are the cross products e_i x e_j with det T_0 = 0 (exact).
With v = u_0 + s_1 E_1 + s_2 E_2 (E_a perpendicular to u_0, s_a = O(h)) the
conditions

    det Lambda_2(v) = 0,   d det / d s_a = 0   (a = 1, 2)

(equivalent to lambda_min = 0 and a stationary lambda_min on the sphere while
the other eigenvalues stay positive: homogeneity and Jacobi's formula) are
series in e whose first non-vanishing coefficients fix w_0 and the first
terms of s_a; every further coefficient is linear in the next unknowns
(w_j, s_{a, j + D}) with the same matrix. Of the admissible solutions (w_0 > 0,
real) the largest w_0 is the yield point: along the loading xi_o decreases, so
the largest stiffness at which an eigenvalue reaches 0 is met first (over all
candidate directions; symmetric twins give the same w_0 and the first is
kept). A set of bonds that reach the largest lin with *different* lengths
(inequivalent bonds opening together) is refused.

Derived quantities (:mod:`~yieldphonon.symbolic.series3d_derived`) are
evaluated on the solved series, with the first unsolved unknowns kept as ring
generators: a coefficient that depends on them is not reported.
"""

from __future__ import annotations

import itertools

import sympy as sp

from yieldphonon.errors import ParameterError
from yieldphonon.symbolic.series import RingDomain, TSeries
from yieldphonon.symbolic.series3d_geometry import Geometry3D, det_gradient

__all__ = ["Setup3D", "limit_directions", "series_bonds_3d", "solve_3d", "tangent_basis"]


def series_bonds_3d(model):
    """The nearest-neighbour bond pairs of a 3D model as exact data, with the opening set flagged.

    Returns
    -------
    bonds : list of (e, Ge, lin, quad)
        e (3, 1) the unit bond vector (lab frame, units of the spacing), Ge its
        loading image times the loading sense (the path then runs towards
        gamma > 0), and |R|^2 / a^2 = 1 + lin gamma + quad gamma^2.
    opening : list of bool
        The bonds with the largest lin (they open first, together: same lin and quad).

    Raises
    ------
    ParameterError
        Not 3D, no bond stretches, or inequivalent bonds open together.
    """
    from yieldphonon.symbolic.opening import loaded_unit_bonds

    if model.dim != 3:
        raise ParameterError("model", f"the 3D h-series need a 3D crystal (got {model.label})")
    bonds = loaded_unit_bonds(model)
    if not bonds:
        raise ParameterError("model", f"no nearest-neighbour bonds in {model.label}")
    lmax = max(bonds, key=lambda b: float(b[2]))[2]
    if not float(lmax) > 0:
        raise ParameterError("model", f"no bond stretches under this loading ({model.label}): no opening bond")
    opening = [sp.radsimp(b[2] - lmax) == 0 for b in bonds]
    check_opening(bonds, opening, model.label)
    return bonds, opening


def check_opening(bonds, opening, label):
    """Refuse an opening set whose bonds differ in length along the path (inequivalent bonds opening together)."""
    quads = {sp.radsimp(b[3]) for b, op in zip(bonds, opening) if op}
    if len(quads) > 1:
        lin = next(b[2] for b, op in zip(bonds, opening) if op)
        raise ParameterError("model", "the h-series need one opening bond or bonds of equal length along the path; "
                                      f"in {label} inequivalent bonds open together (lin = {lin}, "
                                      f"quad = {sorted(quads, key=float)}): use `yieldphonon yield` (the root at each h)")


def _ratios(bonds, opening):
    lin_o = next(b[2] for b, op in zip(bonds, opening) if op)
    return [None if op else sp.radsimp(1 - b[2] / lin_o) for b, op in zip(bonds, opening)]


def limit_directions(bonds, opening, alpha):
    """Candidate limit directions u_0 (unit, exact): normals of two bonds where T_0 is singular.

    T_0(v) = sum over the bonds that stay closed of c_q (e_q . v)^2 e_q e_q^T,
    c_q = (1 - lin_q / lin_o)^{alpha - 1} (the factor alpha dropped).
    """
    ratios = _ratios(bonds, opening)
    closed = [(b[0], r ** (alpha - 1)) for b, r in zip(bonds, ratios) if r is not None]
    out = []
    for (e1, _), (e2, _) in itertools.combinations(closed, 2):
        v = e1.cross(e2).applyfunc(sp.radsimp)
        n2 = sp.radsimp(v.dot(v))
        if n2 == 0:
            continue
        v = (v / sp.sqrt(n2)).applyfunc(sp.radsimp)
        # a canonical sign: the first nonzero component positive
        first = next(x for x in v if x != 0)
        if float(first) < 0:
            v = -v
        if any((v - w).applyfunc(sp.radsimp).is_zero_matrix for w in out):
            continue
        T = sp.zeros(3, 3)
        for e, c in closed:
            T += c * e.dot(v) ** 2 * (e * e.T)
        if sp.radsimp(sp.expand(T.det())) == 0:
            out.append(v)
    return out


def tangent_basis(u0):
    """Two exact vectors orthogonal to u0 and to each other (Gram-Schmidt on the lab axes, not normalised)."""
    E = []
    for i in range(3):
        w = sp.Matrix([1 if j == i else 0 for j in range(3)])
        w = w - u0 * u0.dot(w) / u0.dot(u0)
        for Ee in E:
            w = w - Ee * Ee.dot(w) / Ee.dot(Ee)
        w = w.applyfunc(sp.radsimp)
        if sp.radsimp(w.dot(w)) != 0 and len(E) < 2:
            E.append(w)
    return E


class Setup3D:
    """The exact data of one derivation: exponent, series variable, bonds, number field."""

    def __init__(self, model, alpha):
        self.alpha = alpha
        self.beta = 1 / (alpha - 1)
        self.p_beta, self.q_beta = (int(x) for x in sp.fraction(self.beta))
        self.D = self.q_beta
        self.bonds, self.opening = series_bonds_3d(model)
        rad = [sp.sqrt(2), sp.sqrt(3), 2 ** (alpha - 1)]
        rad += [r ** (alpha - 1) for r in _ratios(self.bonds, self.opening) if r is not None]
        self.radicals = []
        for x in rad:
            x = sp.radsimp(x)
            if not x.is_Rational and not any(sp.radsimp(x - y) == 0 for y in self.radicals):
                self.radicals.append(x)

    def domain(self, gens):
        return RingDomain(list(gens), self.radicals)

    def geometry(self, N, w: TSeries, s, u0, E):
        """The :class:`Geometry3D` for the stiffness series w (u = w^q, xi_o = h^{1+beta} w^p)."""
        u = w.pow(self.q_beta)
        xi = w.pow(self.p_beta).shift(int(self.D * (1 + self.beta)))
        return Geometry3D(self.alpha, self.D, N, u, xi, s, self.bonds, self.opening, u0, E)


def _symbols(K, D):
    ws = sp.symbols(f"w0:{K + 2}")
    a1 = sp.symbols(f"a0:{K + D + 2}")
    a2 = sp.symbols(f"b0:{K + D + 2}")
    return ws, a1, a2


def solve_3d(setup: Setup3D, u0, K):
    """Solve the perturbation at the limit direction ``u0`` to order K.

    Returns
    -------
    dict or None
        ``known`` (symbol -> exact value of w_0..w_K, a_D..a_{K+D}, b_D..b_{K+D}),
        the symbols, ``E``, ``val`` (the valuation of det), or None if the
        conditions have no admissible solution there (a saddle, or no zero).
    """
    D = setup.D
    E = tangent_basis(u0)
    ws, a1, a2 = _symbols(K, D)
    gens = list(ws[:K + 1]) + list(a1[D:K + D + 1]) + list(a2[D:K + D + 1])
    dom = setup.domain(gens)
    N = K + 4 * D + 2
    w = TSeries(list(ws[:K + 1]), N, dom)
    s = (TSeries([0] * D + list(a1[D:K + D + 1]), N, dom), TSeries([0] * D + list(a2[D:K + D + 1]), N, dom))
    geo = setup.geometry(N, w, s, u0, E)
    det, grad, _, _ = det_gradient(geo)
    val = det.valuation()
    if val >= det.N or any(g.valuation() < val for g in grad):
        return None
    F = [det.shift(-val)] + [g.shift(-val) for g in grad]
    if min(x.N for x in F) < K + 1:
        raise AssertionError("series too short for the order asked for")
    known: dict = {}
    unknown_all = set(gens)
    for j in range(K + 1):
        eqs = [sp.expand(dom.to_expr(x.c[j]).subs(known)) for x in F]
        eqs = [e for e in eqs if e != 0]
        unknown = sorted(set().union(*(e.free_symbols for e in eqs)) & unknown_all - set(known), key=str) if eqs else []
        if not eqs:
            continue
        sols = sp.solve(eqs, unknown, dict=True)
        sols = [sl for sl in sols if set(sl) == set(unknown) and all(v.is_real for v in sl.values())
                and not any(v.free_symbols for v in sl.values())]
        if j == 0:
            sols = [sl for sl in sols if ws[0] in sl and sl[ws[0]].is_positive]
            if not sols:
                return None
            sols.sort(key=lambda sl: -float(sl[ws[0]]))
            sols = sols[:1]
        if len(sols) != 1:
            return None
        known.update({k: sp.radsimp(sp.expand(v)) for k, v in sols[0].items()})
    if ws[0] not in known:
        return None
    return {"known": known, "ws": ws, "a1": a1, "a2": a2, "E": E, "val": val, "K": K}


def yield_point_3d(setup: Setup3D, K):
    """The solved perturbation at the limit direction met first (the largest w_0).

    Raises
    ------
    ParameterError
        No candidate direction gives an admissible solution (the structure
        assumed here does not hold for this crystal and loading).
    """
    best = None
    cands = limit_directions(setup.bonds, setup.opening, setup.alpha)
    for u0 in cands:
        sol = solve_3d(setup, u0, 0)
        if sol is None:
            continue
        w0 = sol["known"][sol["ws"][0]]
        if best is None or float(w0) > float(best[1]) + 1e-12:
            best = (u0, w0)
    if best is None:
        raise ParameterError("model", "no isolated limit direction u_0 with an admissible solution (the opening bond's "
                                      "perturbation does not apply here): use `yieldphonon yield` (the root at each h)")
    sol = solve_3d(setup, best[0], K)
    if sol is None:
        raise ParameterError("model", f"the perturbation at u_0 = {list(best[0])} has no unique solution at order {K}")
    sol["u0"] = best[0]
    return sol
