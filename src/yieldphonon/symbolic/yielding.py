r"""The h-series of the continuum yield point and of the prefactors near it.

End Matter, "Yield strain gamma_c and critical angle theta_c" and "Expansion
near yielding": gamma_c(h), theta_c(h) solve det Lambda_2 = 0 and
d_theta det Lambda_2 = 0 (eqmain:lambda_0, eqmain:lambda_theta_0); at that
point the paper expands d_gamma Omega_2, d_theta^2 Omega_2 and Omega_4
(eqmain:O2g ... eqmain:O4). Here these are *solved* order by order in h for a
power-law contact (force kappa xi^alpha, alpha > 1; Hertz is alpha = 3/2).

How it works
------------
Near gamma_c the 60-degree bond (q' = 2) almost opens: its overlap xi_2 is
O(h^{1 + beta}), beta = 1/(alpha - 1) (h^3 for Hertz), so a naive ansatz
gamma = g_1 h + g_2 h^2 + ... makes xi_2^{alpha-1} non-analytic. Instead the
unknowns are

* u(h) = xi_2^{alpha-1} / h^alpha (the scaled stiffness of bond 2), written
  u = w^q with beta = p/q so that u^beta = w^p is polynomial too, and
* tau(h) = theta - pi/2,

both power series in e = h^{1/D} (D the denominator of beta; D = 1 for Hertz,
where w = u). Given u, xi_2 = h^{1+beta} u^beta, and gamma follows exactly from
|R_2(gamma)| = d - xi_2. Dividing every bond block by the common h^{alpha-1}
makes all entries power series in e; det Lambda_2 / h^{alpha} and
d_theta det Lambda_2 / h^{alpha} are then series whose coefficient of e^j is,
for j >= 1, linear in the new unknowns (u_j, t_{j+D}) with the same 2x2
matrix, and for j = 0 linear in u_0, t_D. Solving j = 0, 1, ..., K gives
gamma_c to h^{1 + beta + K/D} and theta_c to h^{1 + K/D} (K = 1 is the
paper's print: gamma_c to h^4, theta_c to h^2).

Derived quantities are evaluated on the same series: d_gamma at fixed theta
and h is d/du_0 divided by d gamma/du_0 (u_0 shifts u uniformly). A term is
reported only if it does not depend on an unknown that is not yet solved, so
a truncation can never leak into a printed coefficient.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from yieldphonon._timing import logged
from yieldphonon.errors import ParameterError, check_int
from yieldphonon.symbolic.opening import check_power_law
from yieldphonon.symbolic.potential import sym
from yieldphonon.symbolic.series import HSeries, RingDomain, Term, TSeries
from yieldphonon.symbolic.symbols import d, kappa, m, r
from yieldphonon.outputs import Described
from yieldphonon.symbolic.report import SERIES_NAMES, series_json, series_table, series_variables  # noqa: F401 (SERIES_NAMES re-exported)



@dataclass
class YieldSeries(Described):
    """Exact h-series at the continuum yield point.

    Attributes
    ----------
    potential : str
    alpha : sympy.Rational
        Exponent of the contact force.
    order : int
        Perturbation orders solved beyond the leading one (1 = the paper's print).
    series : dict of str to list of Term
        ``gamma_c``, ``theta_c`` (radians), ``dgamma_Omega2``,
        ``dtheta2_Omega2``, ``Omega4`` (units kappa, d, m kept as symbols) and
        ``vdos_prefactor`` (coefficient of omega^{1/2} in D(omega)).
    unknowns : dict of sympy.Symbol to sympy.Expr
        The solved coefficients u_j, t_j of the ansatz.
    """

    potential: str
    alpha: sp.Expr
    order: int
    series: dict = field(default_factory=dict)
    unknowns: dict = field(default_factory=dict)

    def expr(self, name, variable=None, units=True):
        """The truncated series ``name`` as a SymPy expression in h."""
        from yieldphonon.symbolic.symbols import h

        var = h if variable is None else variable
        out = sum((t.coefficient * var**t.power for t in self.series[name]), sp.Integer(0))
        if not units:
            out = out.subs({kappa: 1, d: 1, m: 1})
        return out

    def leading(self, name) -> Term:
        """The lowest-power term of ``name``."""
        return self.series[name][0]

    def summary(self) -> dict:
        """The JSON of ``yieldphonon series --json``: each term's power, exact coefficient and value."""
        return series_json(self)

    def text(self) -> str:
        """The readable table, one block per series (equation labels as in the LaTeX source)."""
        return series_table(self)

    def variables(self) -> dict:
        """The powers and float coefficients of each series along its terms."""
        return series_variables(self)


def series_bonds(model):
    """The nearest-neighbour bonds of a paper-family model as exact data, the opening bond first.

    Returns
    -------
    list of (e, Ge, lin, quad)
        e (2, 1) the unit bond vector, Ge its loading image (times the loading
        sense, so that the path runs towards gamma > 0), and |R|^2/a^2 =
        1 + lin gamma + quad gamma^2. The first entry is the bond that stretches
        most (it nearly opens at gamma_c).

    Raises
    ------
    ParameterError
        The model is not one the perturbation applies to (:attr:`Model.is_paper_family`).
    """
    if not model.is_paper_family:
        raise ParameterError("model", "h-series apply to the paper's family: a triangular crystal with a bond along "
                                      f"the lab x axis, a power-law contact and simple shear (got {model.label})")
    from yieldphonon.symbolic.opening import loaded_unit_bonds

    return sorted(loaded_unit_bonds(model), key=lambda b: -float(b[2]))


def _geometry(alpha, D, N, u: TSeries, xi2: TSeries, tau: TSeries, bonds):
    """Bond blocks / h^{alpha-1}, positions and gamma as e-series (d = m = kappa = 1).

    ``u`` is the series of the scaled stiffness of the opening bond and ``xi2`` that
    of its overlap h^{1+beta} u^beta (both polynomial in the unknowns, see
    :func:`_solve`); ``bonds`` is :func:`series_bonds` of the model. gamma follows
    exactly from the opening bond's length, |R|/a = sqrt(1 + lin gamma + quad gamma^2)
    = (1 - xi_2)/a.
    """
    from yieldphonon.symbolic.opening import bond_stiffness, opening_strain

    dom = u.dom
    hh = TSeries.monomial(D, N, dom=dom)
    a = 1 - hh
    _, _, lin_o, quad_o = bonds[0]
    gam = opening_strain(a, xi2, lin_o, quad_o)
    blocks, R = [], []
    for q, (e, Ge, lin, quad) in enumerate(bonds):
        Rx, Ry = a * (e[0] + gam * Ge[0]), a * (e[1] + gam * Ge[1])
        # the opening bond (q = 0): xi_2 = h^{1+beta} u^beta, stiffness alpha xi_2^{alpha-1} = alpha h^alpha u
        Lq, kp, kq = bond_stiffness(alpha, D, a, gam, lin, quad, q == 0, u, xi2)
        nx, ny = Rx / Lq, Ry / Lq
        pxx, pxy, pyy = nx * nx, nx * ny, ny * ny
        blocks.append((kp * pxx + kq * (1 - pxx), (kp - kq) * pxy, kp * pyy + kq * (1 - pyy)))
        R.append((Rx, Ry))
    return gam, R, blocks


def _lam(R, blocks, weights):
    """sum_q w_q K_q as (xx, xy, yy)."""
    xx = xy = yy = None
    for (Kxx, Kxy, Kyy), w in zip(blocks, weights):
        txx, txy, tyy = w * Kxx, w * Kxy, w * Kyy
        xx = txx if xx is None else xx + txx
        xy = txy if xy is None else xy + txy
        yy = tyy if yy is None else yy + tyy
    return xx, xy, yy


def _series_pass(alpha, D, N, u, xi2, tau, bonds):
    """All e-series needed, for given u(e), xi_2(e) and tau(e) series."""
    gam, R, blocks = _geometry(alpha, D, N, u, xi2, tau, bonds)
    st, ct = tau.sin(), tau.cos()
    nx, ny = -st, ct  # (cos theta, sin theta) with theta = pi/2 + tau
    mu = [Rx * nx + Ry * ny for Rx, Ry in R]
    dmu = [Rx * (-ct) + Ry * (-st) for Rx, Ry in R]  # d mu / d theta
    L2 = _lam(R, blocks, [x * x for x in mu])
    dL2 = _lam(R, blocks, [2 * x * y for x, y in zip(mu, dmu)])
    ddL2 = _lam(R, blocks, [2 * (y * y - x * x) for x, y in zip(mu, dmu)])
    L4 = _lam(R, blocks, [x * x * x * x / 12 for x in mu])
    xx, xy, yy = L2
    dxx, dxy, dyy = dL2
    ddxx, ddxy, ddyy = ddL2
    det = xx * yy - xy * xy
    ddet = dxx * yy + xx * dyy - 2 * xy * dxy
    dddet = ddxx * yy + 2 * dxx * dyy + xx * ddyy - 2 * (dxy * dxy + xy * ddxy)
    tr2 = xx + yy
    tr4 = L4[0] + L4[2]
    tr24 = xx * L4[0] + 2 * xy * L4[1] + yy * L4[2]
    return {
        "gamma": gam,
        "det": det,
        "ddet": ddet,
        "dddet": dddet,
        "tr2": tr2,
        "tr4": tr4,
        "tr24": tr24,
    }


def _solve(alpha, D, K, N, bonds):
    """Solve the perturbation to order K with series length N."""
    # u = w^q and u^beta = w^p with beta = p/q: every series is then polynomial in
    # the unknowns w_j, t_j, and every number lies in Q(sqrt 3, 2^{alpha-1})
    us = sp.symbols(f"w0:{K + 2}")
    ts = sp.symbols(f"t0:{K + D + 2}")
    beta = 1 / (alpha - 1)
    p_beta, q_beta = sp.fraction(beta)
    dom = RingDomain(list(us) + list(ts[D:]), [sp.sqrt(3), 2 ** (alpha - 1)])
    w = TSeries(list(us), N, dom)
    u = w.pow(int(q_beta))
    ubeta = w.pow(int(p_beta))
    tau = TSeries([0] * D + list(ts[D:]), N, dom)
    S = _series_pass(alpha, D, N, u, ubeta.shift(int(D * (1 + beta))), tau, bonds)
    F = S["det"].shift(-D)
    G = S["ddet"].shift(-D)
    if F.N < K + 1 or G.N < K + 1:
        return None, S, us, ts
    known = {}
    for j in range(K + 1):
        eqs = [sp.expand(dom.to_expr(F.c[j]).subs(known)), sp.expand(dom.to_expr(G.c[j]).subs(known))]
        unknown = sorted(
            (set().union(*(e.free_symbols for e in eqs)) & (set(us) | set(ts))) - set(known),
            key=str,
        )
        eqs = [e for e in eqs if e != 0]
        if not eqs:
            continue
        sols = sp.solve(eqs, unknown, dict=True)
        if j == 0:  # w_0 > 0 (w^q is the scaled stiffness of bond 2); real t
            sols = [s for s in sols if us[0] in s and s[us[0]].is_positive and all(v.is_real for v in s.values())]
        if len(sols) != 1:
            raise AssertionError(f"order {j}: expected one admissible solution, got {sols}")
        known.update({kk: sp.radsimp(sp.expand(v)) for kk, v in sols[0].items()})
    return known, S, us, ts


MAX_ORDER = 4
"""Highest ``order`` accepted (order 4 takes minutes for Hertz; beyond, the derivation would run for hours)."""


@logged
def yield_series(potential="hertz", order: int = 2, model=None) -> YieldSeries:
    """Derive the h-series at the continuum yield point.

    Parameters
    ----------
    potential : str or Potential
        A power-law contact (``"hertz"``, ``"powerlaw:ALPHA"``, alpha > 1 rational).
    order : int
        Perturbation orders beyond the leading one, 1 to MAX_ORDER; 1 reproduces
        the paper's printed orders (gamma_c to h^4, theta_c to h^2, the leading
        term of each prefactor), 2 (default) gives one more term of each.
    model : Model, optional
        The crystal (its bond set, orientation and loading sense); default the
        paper's. Must be of the paper's family (:func:`series_bonds`). For the
        negative loading sense gamma_c is negative (the mirror image).

    Returns
    -------
    YieldSeries
        (a :class:`~yieldphonon.symbolic.series3d_result.YieldSeries3D` for a 3D model:
        :func:`~yieldphonon.symbolic.series3d_result.yield_series_3d`)
    """
    if model is not None and model.dim == 3:
        from yieldphonon.symbolic.series3d_result import yield_series_3d

        return yield_series_3d(potential, order, model=model)
    order = check_int("order", order, minimum=1, maximum=MAX_ORDER)
    pot = sym(potential)
    alpha = check_power_law(pot)
    from yieldphonon.symbolic.dynmat import paper_model

    model = paper_model().with_(potential=pot.model) if model is None else model
    bonds = series_bonds(model)
    beta = 1 / (alpha - 1)
    D = int(sp.fraction(beta)[1])
    # gamma_c powers: 1, 2, ..., (1 + beta) + K/D; theta_c: 1 .. 1 + K/D.
    extra = 0
    while True:
        K = order + extra
        N = K + 2 * D + 3 + int(D * (1 + beta))
        known, S, us, ts = _solve(alpha, D, K, N, bonds)
        result = _assemble(pot, alpha, D, order, known, S, us, ts, model.sense)
        if result is not None:
            return result
        extra += 1
        if extra > 6:
            raise AssertionError("perturbation did not determine the requested terms")


def _assemble(pot, alpha, D, order, known, S, us, ts, sense=1):
    if known is None:
        return None
    from yieldphonon.symbolic.asymptotics import vdos_prefactor_series

    beta = 1 / (alpha - 1)
    unsolved = (set(us) | set(ts)) - set(known)
    sub = {kk: v for kk, v in known.items()}
    # d/dw_0 before substituting: at fixed h and tau it changes only the stiffness
    # u of bond 2, so d det/d gamma = (d det/d w_0) / (d gamma/d w_0)
    d_u = {name: S[name].diff(us[0]) for name in ("det", "gamma")}

    def _sub(series):
        try:
            return series.subs(sub).to_expr()
        except Exception:  # a solved value outside the number field (w_0 a q-th root)
            return series.to_expr().subs(sub)

    Sk = {name: _sub(s) for name, s in S.items()}
    d_u = {name: _sub(s) for name, s in d_u.items()}
    lam2_unit = kappa * d ** (alpha + 1) / m
    lam4_unit = kappa * d ** (alpha + 3) / m

    def H(ts_, lam=0):
        return HSeries(sp.Integer(lam), ts_, D).normalized()

    tr2 = H(Sk["tr2"])
    scale = sp.Integer(1)  # Lambda = h^{alpha-1} * (e-series)
    hfac = HSeries(alpha - 1, TSeries.const(1, tr2.S.N), D)
    dgam_det = H(d_u["det"]) / H(d_u["gamma"])  # d det~ / d gamma
    dgamma_Omega2 = hfac * dgam_det / tr2 * lam2_unit
    dtheta2_Omega2 = hfac * H(Sk["dddet"]) / tr2 * lam2_unit
    Omega4 = hfac * (H(Sk["tr24"]) / tr2 - H(Sk["tr4"])) * lam4_unit
    del scale

    def det_terms(hs, count_from_lead):
        terms = hs.terms(exclude=unsolved)
        if not terms:
            return None
        lead = terms[0].power
        keep = [t for t in terms if t.power < lead + sp.Rational(count_from_lead, D)]
        # the truncation of hs must reach past the last kept power
        last_known = hs.lam + sp.Rational(len(_determined_prefix(hs, unsolved)), D)
        if last_known < lead + sp.Rational(count_from_lead, D):
            return None
        return keep

    out = {}
    gam = HSeries(sp.Integer(0), Sk["gamma"], D)
    gmax = 1 + beta + sp.Rational(order, D)
    gterms = [t for t in gam.terms(exclude=unsolved) if t.power <= gmax]
    if not gterms or gterms[-1].power < gmax and _max_determined(gam, unsolved) < gmax:
        return None
    out["gamma_c"] = gterms
    tau = TSeries([0] * D + [known.get(t, t) for t in ts[D:]], Sk["gamma"].N)
    th = HSeries(sp.Integer(0), tau, D)
    tmax = 1 + sp.Rational(order, D)
    tterms = [t for t in th.terms(exclude=unsolved) if t.power <= tmax]
    if _max_determined(th, unsolved) < tmax:
        return None
    out["theta_c"] = [Term(sp.Integer(0), sp.pi / 2)] + tterms
    for name, hs in (("dgamma_Omega2", dgamma_Omega2), ("dtheta2_Omega2", dtheta2_Omega2), ("Omega4", Omega4)):
        t = det_terms(hs, order)
        if t is None:
            return None
        out[name] = t
    vd = vdos_prefactor_series(dtheta2_Omega2, Omega4, pot, D)
    t = det_terms(vd, order)
    if t is None:
        return None
    out["vdos_prefactor"] = t
    from yieldphonon.symbolic.tidy import tidy

    out = {k: [Term(x.power, tidy(x.coefficient, units=True)) for x in v] for k, v in out.items()}
    if sense < 0:  # solved along G' = -G (gamma' = -gamma > 0); theta_c is already in the lab frame
        out["gamma_c"] = [Term(t.power, -t.coefficient) for t in out["gamma_c"]]
    return YieldSeries(potential=pot.name, alpha=alpha, order=order, series=out, unknowns=dict(known))


def _determined_prefix(hs: HSeries, unsolved):
    out = []
    for c in hs.S.c:
        if c.free_symbols & set(unsolved):
            break
        out.append(c)
    return out


def _max_determined(hs: HSeries, unsolved):
    """Highest power of h below which every coefficient of hs is determined."""
    return hs.lam + sp.Rational(len(_determined_prefix(hs, unsolved)), hs.D) - sp.Rational(1, hs.D)
