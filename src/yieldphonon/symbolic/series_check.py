r"""Every coefficient of a cached h-series against an independent high-precision numeric reference.

The series cache (:mod:`yieldphonon.symbolic.cache`) stores exact coefficients;
a checksum catches corruption, not a changed coefficient with a recomputed
checksum. :func:`verify_series` therefore re-measures *each* coefficient of
every quantity numerically and refuses the entry unless all agree to
:data:`TOL` (relative to max(1, |c|)): any change of a printed coefficient
larger than that is caught, whatever the order or the quantity.

How it works
------------
For the paper's family (a triangular crystal with a bond along lab x, the pure
power-law contact phi = kappa xi^(alpha+1)/(alpha+1), simple shear in the
model's sense) the yield point at overlap h solves

    det Lambda_2(theta, gamma) = 0,   d_theta det Lambda_2(theta, gamma) = 0      (eqmain:lambda_0)

with Lambda_2 = sum over the nearest-neighbour pairs of (R.n)^2 K_R. It is
solved by Newton's method in mpmath (analytic derivatives in theta and gamma,
phi''' included) at ``n`` overlaps h_i = (i t0)^D, i = 1..n, t = h^(1/D) the
series variable, from a start read off the cached series itself (a wrong
start only makes the check fail). At each root: gamma_c, theta_c,
d_gamma Omega_2 = s d_gamma det / tr, d_theta^2 Omega_2 = d_theta^2 det / tr,
Omega_4 = tr(L4 L2) / tr - tr L4 (L4 = sum (R.n)^4 K / 12) and the VDOS
prefactor sqrt3 a^2 3 I / (8 pi^2) (2 / kappa_theta)^(1/2) Omega_4^(-1/4), I =
int_0^1 sqrt(1 - t^4) dt = Gamma(1/4) Gamma(3/2) / (4 Gamma(7/4)). For a
quantity Q = h^p0 sum_j c_j t^j the polynomial through the n values of
Q / h^p0 gives every c_j; the same with one point fewer estimates its error,
which must be far below TOL, else the entry cannot be verified (and is
rebuilt). The powers must lie on the grid p0 + j / D and reach the last power
the order asks for (a dropped term is a change too); grid points the series
omits must measure 0.

Nothing here shares code with the derivation: no SymPy series, no generated
kernels, only mpmath and the model's exact lattice, orientation and loading.
"""

from __future__ import annotations

import mpmath as mp
import sympy as sp

from yieldphonon.expressions import evaluate_mp
from yieldphonon.symbolic.symbols import UNITS

__all__ = ["verify_series", "TOL", "reference_coefficients"]

TOL = mp.mpf(10) ** -30
"""Relative tolerance of every coefficient (to max(1, |c|)); a change larger than this is refused."""
_T0 = mp.mpf(10) ** -6  # series variable t = h^(1/D) at the first point
_EXTRA = 9  # points beyond the number of coefficients (the fit's truncation error ~ (t0 / radius)^_EXTRA)
_EST = mp.mpf(10) ** -33  # the fit's own error estimate must be below this (times max(1, |c|))


def _bonds(model):
    """Exact (e, Ge) of the nearest-neighbour bond pairs (lab frame; the strain gamma is signed), as mpf."""
    lat = model.lattice
    A = [[evaluate_mp(x) for x in row] for row in lat.vectors]
    Q = [[evaluate_mp(x) for x in row] for row in model.orientation.matrix]
    G = [[evaluate_mp(x) for x in row] for row in model.loading.G_exact]
    out = []
    for n, nm1 in zip(model.bonds.n, model.bonds.norm_minus_one):
        if nm1 != 0:
            continue
        ec = [sum(int(n[i]) * A[i][j] for i in range(2)) for j in range(2)]
        e = [sum(Q[i][j] * ec[j] for j in range(2)) for i in range(2)]
        ge = [sum(G[i][j] * e[j] for j in range(2)) for i in range(2)]
        out.append((e, ge))
    return out


class _Point:
    """Lambda_2 and its derivatives at one (h, gamma, theta) for the pure power-law contact."""

    def __init__(self, bonds, alpha, h, g, th):
        a = 1 - h
        c, s = mp.cos(th), mp.sin(th)
        n, dn = (c, s), (-s, c)
        M = {k: [[mp.mpf(0)] * 2 for _ in range(2)] for k in ("L", "Lt", "Ltt", "Lg", "Lgt", "L4")}
        for e, ge in bonds:
            R = [a * (e[i] + g * ge[i]) for i in range(2)]
            dR = [a * ge[i] for i in range(2)]
            w = g * (2 * (e[0] * ge[0] + e[1] * ge[1]) + g * (ge[0] ** 2 + ge[1] ** 2))
            sq = mp.sqrt(1 + w)
            r = a * sq
            xi = h - a * w / (1 + sq)  # 1 - r without cancellation
            if xi <= 0:
                continue  # an open contact
            d1, d2, d3 = -xi**alpha, alpha * xi ** (alpha - 1), -alpha * (alpha - 1) * xi ** (alpha - 2)
            dr = (R[0] * dR[0] + R[1] * dR[1]) / r
            nu = [R[i] / r for i in range(2)]
            dnu = [(dR[i] - nu[i] * dr) / r for i in range(2)]
            t = d1 / r
            dt = d2 * dr / r - d1 * dr / r**2
            al = d2 - t
            dal = d3 * dr - dt
            mu = R[0] * n[0] + R[1] * n[1]
            mut = R[0] * dn[0] + R[1] * dn[1]
            mug = dR[0] * n[0] + dR[1] * n[1]
            mugt = dR[0] * dn[0] + dR[1] * dn[1]
            for i in range(2):
                for j in range(2):
                    K = al * nu[i] * nu[j] + (t if i == j else 0)
                    dK = dal * nu[i] * nu[j] + al * (dnu[i] * nu[j] + nu[i] * dnu[j]) + (dt if i == j else 0)
                    M["L"][i][j] += mu**2 * K
                    M["Lt"][i][j] += 2 * mu * mut * K
                    M["Ltt"][i][j] += 2 * (mut**2 - mu**2) * K
                    M["Lg"][i][j] += 2 * mu * mug * K + mu**2 * dK
                    M["Lgt"][i][j] += 2 * (mug * mut + mu * mugt) * K + 2 * mu * mut * dK
                    M["L4"][i][j] += mu**4 * K / 12
        self.M, self.a = M, a

    @staticmethod
    def _ddet(X, Y):
        """d det for the derivatives X, Y of a symmetric 2x2 (d1 d2 det from the pieces, see det_derivs)."""
        return X[0][0] * Y[1][1] + Y[0][0] * X[1][1] - 2 * X[0][1] * Y[0][1]

    def det_derivs(self):
        M = self.M
        L = M["L"]
        det = L[0][0] * L[1][1] - L[0][1] ** 2
        dt = self._ddet(M["Lt"], L)
        dg = self._ddet(M["Lg"], L)
        dtt = self._ddet(M["Ltt"], L) + self._ddet(M["Lt"], M["Lt"])
        dgt = self._ddet(M["Lgt"], L) + self._ddet(M["Lg"], M["Lt"])
        return det, dt, dg, dtt, dgt


def _root(bonds, alpha, h, g, th, dps):
    """(gamma, theta, point) with det = d_theta det = 0 near (g, th), by Newton's method."""
    tol = mp.mpf(10) ** (-dps + 12)
    for _ in range(60):
        P = _Point(bonds, alpha, h, g, th)
        det, dt, dg, dtt, dgt = P.det_derivs()
        jac = dg * dtt - dt * dgt  # [[dg, dt], [dgt, dtt]]
        if jac == 0:
            return None
        step_g = (det * dtt - dt * dt) / jac
        step_t = (dg * dt - dgt * det) / jac
        g, th = g - step_g, th - step_t
        if abs(step_g) <= tol * abs(g) and abs(step_t) <= tol:
            return g, th, _Point(bonds, alpha, h, g, th)
    return None


def _quantities(P, h, sense):
    L, L4 = P.M["L"], P.M["L4"]
    det, dt, dg, dtt, dgt = P.det_derivs()
    tr = L[0][0] + L[1][1]
    O4 = (L[0][0] * L4[0][0] + 2 * L[0][1] * L4[0][1] + L[1][1] * L4[1][1]) / tr - (L4[0][0] + L4[1][1])
    kap = dtt / tr
    I2 = mp.gamma(mp.mpf(1) / 4) * mp.gamma(mp.mpf(3) / 2) / (4 * mp.gamma(mp.mpf(7) / 4))
    vd = mp.sqrt(3) * P.a**2 * 3 * I2 / (8 * mp.pi**2) * mp.sqrt(2 / kap) * O4 ** (-mp.mpf(1) / 4)
    # the series are derived along the loading direction gamma' = s gamma: d_gamma' = s d_gamma
    return {"dgamma_Omega2": sense * dg / tr, "dtheta2_Omega2": kap, "Omega4": O4, "vdos_prefactor": vd}


def _value(c, dps):
    """An exact coefficient (units d = m = kappa = 1) at ``dps`` digits."""
    v = sp.N(sp.S(c).subs(UNITS) if isinstance(c, int) else c.subs(UNITS), dps + 5)
    if not v.is_real or not v.is_number:
        raise ValueError(f"coefficient {c} is not a real number")
    return mp.mpf(str(v))


def _fitter(ts):
    """The inverse Vandermonde matrix of the points (in s = t / t0): coefficients of the interpolating polynomial."""
    n = len(ts)
    return mp.inverse(mp.matrix([[(t / _T0) ** j for j in range(n)] for t in ts]))


def _fit(inv, ys, ncoef):
    """The first ``ncoef`` coefficients (in t) of the polynomial through the values ``ys``."""
    n = len(ys)
    return [sum(inv[j, i] * ys[i] for i in range(n)) / _T0**j for j in range(ncoef)]


_REF: dict = {}  # (model key, alpha, D, grids, dps) -> (roots, reference): a reference is measured once per process


def reference_coefficients(model, alpha, D, grids, start, dps):
    """{name: [(c_j, error estimate), ...]} measured on the grids {name: (p0, ncoef)}.

    ``start(h)`` gives the Newton start (gamma, theta) at h; a reference measured
    before (this process) is reused if this start lies within 1e-3 of its roots,
    well inside the basin of Newton's method around this isolated root (the
    roots themselves do not depend on the start).
    """
    key = (model.key, alpha, D, tuple(sorted((n, str(p), nc) for n, (p, nc) in grids.items())), dps)
    bonds = _bonds(model)
    need = max(nc for _, nc in grids.values()) + _EXTRA
    with mp.workdps(dps):
        if key in _REF:
            roots, out = _REF[key]
            close = mp.mpf(10) ** -3
            if all(abs(start(h)[0] - g) <= close * abs(g) and abs(start(h)[1] - th) <= close for h, g, th in roots):
                return out
        a = mp.mpf(alpha.p) / alpha.q
        rows, tvals, roots = {name: [] for name in grids}, [], []
        for i in range(1, need + 1):
            t = i * _T0
            h = t**D
            g0, th0 = start(h)
            found = _root(bonds, a, h, g0, th0, dps)
            if found is None:
                return None
            g, th, P = found
            roots.append((h, g, th))
            vals = {"gamma_c": g, "theta_c": th, **_quantities(P, h, model.sense)}
            for name, (p0, _) in grids.items():
                rows[name].append(vals[name] / h**p0)
            tvals.append(t)
        out = {}
        inv_full, inv_less = _fitter(tvals), _fitter(tvals[:-1])
        for name, (p0, nc) in grids.items():
            full = _fit(inv_full, rows[name], nc)
            less = _fit(inv_less, rows[name][:-1], nc)
            out[name] = [(full[j], abs(full[j] - less[j])) for j in range(nc)]
        _REF[key] = (roots, out)
        return out


def verify_series(ys, model, order=None) -> bool:
    """True if every coefficient of ``ys`` matches the numeric reference to TOL (False: do not trust it).

    Parameters
    ----------
    ys : YieldSeries
    model : Model
        The paper-family model the series was derived for (lattice, orientation, sense).
    order : int, optional
        The order asked for: the series must reach the last power it implies.
    """
    from yieldphonon.symbolic.yielding import SERIES_NAMES

    if not model.is_paper_family or set(ys.series) != set(SERIES_NAMES):
        return False
    alpha = sp.Rational(ys.alpha)
    if model.potential.exponent is None or sp.Rational(model.potential.exponent.numerator,
                                                       model.potential.exponent.denominator) != alpha:
        return False
    beta = 1 / (alpha - 1)
    D = int(sp.fraction(beta)[1])
    order = ys.order if order is None else order
    if ys.order != order:
        return False
    grids, claimed = {}, {}
    for name in SERIES_NAMES:
        terms = ys.series[name]
        if not terms:
            return False
        p0 = sp.Rational(terms[0].power)
        js: list[int] = []
        for t in terms:
            j = (sp.Rational(t.power) - p0) * D
            if not j.is_integer or j < 0 or (js and j <= js[-1]):
                return False
            js.append(int(j))
        # the last power the order asks for (terms with coefficient 0 are omitted: they must measure 0)
        want_last = {"gamma_c": 1 + beta + sp.Rational(order, D), "theta_c": 1 + sp.Rational(order, D)}.get(
            name, p0 + sp.Rational(order - 1, D))
        n_last = (want_last - p0) * D
        if not n_last.is_integer or js[-1] > n_last:
            return False
        claimed[name] = dict(zip(js, (t.coefficient for t in terms)))
        grids[name] = (p0, int(n_last) + 1)
    ncoef = max(nc for _, nc in grids.values())
    # digits: the fit loses ~ (points) * log10(1/t0) plus the gap's cancellation h^(1+beta)
    pts = ncoef + _EXTRA
    t_digits = -int(mp.log10(_T0))
    dps = 40 + pts * t_digits + int(float(1 + beta) * D * t_digits) + 10 * pts // 4
    with mp.workdps(dps):
        coeff = {name: {j: _value(c, dps) for j, c in cl.items()} for name, cl in claimed.items()}

        def series_at(name, h):
            p0, _ = grids[name]
            t = h ** (mp.mpf(1) / D)
            return sum(c * t**j for j, c in coeff[name].items()) * h ** (mp.mpf(p0.p) / p0.q)

        def start(h):
            return series_at("gamma_c", h), series_at("theta_c", h)

        p0s = {name: mp.mpf(p.p) / p.q for name, (p, _) in grids.items()}
        ref = reference_coefficients(model, alpha, D, {n: (p0s[n], nc) for n, (_, nc) in grids.items()}, start, dps)
        if ref is None:
            return False
        for name, (_, nc) in grids.items():
            for j in range(nc):
                got, est = ref[name][j]
                c = coeff[name].get(j, mp.mpf(0))
                scale = max(mp.mpf(1), abs(got))
                if est > _EST * scale or abs(c - got) > TOL * scale:
                    return False
    return True
