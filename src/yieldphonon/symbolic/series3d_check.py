r"""Every coefficient of a cached 3D h-series against an independent mpmath measurement (the 2D rule of series_check).

How it works
------------
At n overlaps h_i = i t0 (t0 = 1e-6, D = 1) the yield point is solved in
mpmath from the model's exact lattice, orientation and loading, with nothing
shared with the derivation (no series, no generated kernels): with
v = u_0 + s_1 E_1 + s_2 E_2 and Lambda_2(v) = sum_q (R_q . v)^2 K_q over the
nearest-neighbour pairs of the pure power-law contact, Newton's method
(mpmath.findroot, numerical Jacobian) solves det Lambda_2 = 0 and
d det / d s_a = 0 for (gamma, s_1, s_2), started from the series itself. At
each root: gamma_c, u_c, d_gamma' lambda_min (mpmath.diff), the principal
curvatures (the Hessian of lambda_min on the sphere in an orthonormal tangent
basis, mpmath.diff), Omega_4 = -p . Lambda_4 . p and C = V / (3 pi^2 B^{1/4}
(kappa_1 kappa_2)^{1/2}). For a quantity Q = h^p0 sum_j c_j h^j the polynomial
through the n values of Q / h^p0 gives every c_j (the same with one point fewer
estimates its error); each claimed coefficient must agree to :data:`TOL`
relative to max(1, |c|), and a claimed leading term of a curvature to the same
tolerance on its leading coefficient.
"""

from __future__ import annotations

import mpmath as mp
import sympy as sp

from yieldphonon.symbolic.series_check import _T0 as _SC_T0
from yieldphonon.symbolic.series_check import _fit, _fitter
from yieldphonon.symbolic.symbols import UNITS

__all__ = ["verify_series_3d"]

TOL = mp.mpf(10) ** -25
"""Relative tolerance of every coefficient (to max(1, |c|))."""
_T0 = _SC_T0  # the fit's points are i t0
_EXTRA = 9


def _num(x, dps):
    return mp.mpf(str(sp.N(sp.S(x).subs(UNITS), dps + 5)))


class _Crystal:
    def __init__(self, model, alpha, u0, E, dps):
        from yieldphonon.symbolic.lattice import exact_matrices, unit_bond_vectors

        _, _, G = exact_matrices(model)
        G = G * model.sense
        self.bonds = []
        for e in unit_bond_vectors(model):
            if sp.radsimp(e.dot(e)) != 1:
                continue
            Ge = G * e
            self.bonds.append(([_num(x, dps) for x in e], [_num(x, dps) for x in Ge],
                               _num(2 * e.dot(Ge), dps), _num(Ge.dot(Ge), dps)))
        self.alpha = mp.mpf(alpha.p) / alpha.q
        self.u0 = [_num(x, dps) for x in u0]
        self.E = [[_num(x, dps) for x in Ea] for Ea in E]

    def tensors(self, h, g, v):
        a = 1 - h
        L2 = mp.zeros(3, 3)
        L4 = mp.zeros(3, 3)
        dL2 = [mp.zeros(3, 3), mp.zeros(3, 3)]
        for e, ge, lin, quad in self.bonds:
            w = g * (lin + g * quad)
            sq = mp.sqrt(1 + w)
            xi = h - a * w / (1 + sq)  # 1 - |R| without cancellation
            if xi <= 0:
                continue
            r = a * sq
            R = [a * (e[i] + g * ge[i]) for i in range(3)]
            n = [x / r for x in R]
            kp, kq = self.alpha * xi ** (self.alpha - 1), -xi**self.alpha / r
            mu = sum(R[i] * v[i] for i in range(3))
            dmu = [sum(R[i] * Ea[i] for i in range(3)) for Ea in self.E]
            for i in range(3):
                for j in range(3):
                    K = (kp - kq) * n[i] * n[j] + (kq if i == j else 0)
                    L2[i, j] += mu**2 * K
                    L4[i, j] += mu**4 * K / 12
                    for b in range(2):
                        dL2[b][i, j] += 2 * mu * dmu[b] * K
        self._dL2 = dL2
        return L2, L4

    def v(self, s):
        return [self.u0[i] + s[0] * self.E[0][i] + s[1] * self.E[1][i] for i in range(3)]

    def conditions(self, h):
        def f(g, s1, s2):  # det and its gradient in s (Jacobi: d det = tr(adj L d L))
            L2 = self.tensors(h, g, self.v((s1, s2)))[0]
            adj = _adj(L2)
            return [mp.det(L2)] + [sum(adj[i, j] * dL[j, i] for i in range(3) for j in range(3)) for dL in self._dL2]
        return f

    def lam_min(self, h, g, n):
        L2 = self.tensors(h, g, n)[0]
        ev, evec = mp.eigsy(L2)
        k = min(range(3), key=lambda i: ev[i])
        return ev[k], [evec[i, k] for i in range(3)]

    def quantities(self, h, g, s, volume):
        v = self.v(s)
        nv = mp.sqrt(sum(x * x for x in v))
        n = [x / nv for x in v]
        lam, p = self.lam_min(h, g, n)
        L4 = self.tensors(h, g, n)[1]
        O4 = -sum(p[i] * L4[i, j] * p[j] for i in range(3) for j in range(3))
        dg = mp.diff(lambda x: self.lam_min(h, x, n)[0], g)
        # orthonormal tangent basis at n
        B = []
        for Ea in self.E:
            w = [Ea[i] - n[i] * sum(Ea[j] * n[j] for j in range(3)) for i in range(3)]
            for b in B:
                c = sum(w[i] * b[i] for i in range(3))
                w = [w[i] - c * b[i] for i in range(3)]
            nw = mp.sqrt(sum(x * x for x in w))
            B.append([x / nw for x in w])

        def f(x, y):
            q = [n[i] + x * B[0][i] + y * B[1][i] for i in range(3)]
            nq = mp.sqrt(sum(t * t for t in q))
            return self.lam_min(h, g, [t / nq for t in q])[0]

        H = mp.matrix([[mp.diff(f, (0, 0), (2, 0)), mp.diff(f, (0, 0), (1, 1))],
                       [mp.diff(f, (0, 0), (1, 1)), mp.diff(f, (0, 0), (0, 2))]])
        k1, k2 = sorted(mp.eigsy(H)[0])
        C = volume * (1 - h) ** 3 / (3 * mp.pi**2 * O4 ** (mp.mpf(1) / 4) * mp.sqrt(k1 * k2))
        return {"gamma_c": g, "u_c_x": n[0], "u_c_y": n[1], "u_c_z": n[2], "dgamma_Omega2": dg, "kappa_1": k1,
                "kappa_2": k2, "Omega4": O4, "vdos_prefactor": C, "lambda_min": lam}


def _adj(L):
    """The adjugate of a 3x3 mpmath matrix (cofactors transposed)."""
    out = mp.zeros(3, 3)
    for i in range(3):
        for j in range(3):
            r = [k for k in range(3) if k != j]
            c = [k for k in range(3) if k != i]
            out[i, j] = (-1) ** (i + j) * (L[r[0], c[0]] * L[r[1], c[1]] - L[r[0], c[1]] * L[r[1], c[0]])
    return out


def verify_series_3d(ys, model, order=None) -> bool:
    """True if every coefficient of the 3D series ``ys`` matches the mpmath reference (False: do not trust it)."""
    from yieldphonon.symbolic.lattice import exact_matrices
    from yieldphonon.symbolic.series3d import tangent_basis
    from yieldphonon.symbolic.series3d_derived import SERIES3D_NAMES

    if model.dim != 3 or set(ys.series) != set(SERIES3D_NAMES) or (order is not None and ys.order != order):
        return False
    alpha = sp.Rational(ys.alpha)
    if not (1 / (alpha - 1)).is_integer:
        return False  # the check samples in h itself (D = 1)
    u0 = sp.Matrix([t[0].coefficient if t and t[0].power == 0 else 0 for t in
                    (ys.series[k] for k in ("u_c_x", "u_c_y", "u_c_z"))])
    if sp.radsimp(u0.dot(u0)) != 1:
        return False
    E = tangent_basis(u0)
    grids = {}
    for name in SERIES3D_NAMES:
        terms = ys.series[name]
        if not terms:
            return False
        p0 = sp.Rational(terms[0].power)
        js = [sp.Rational(t.power) - p0 for t in terms]
        if any(not j.is_integer or j < 0 for j in js):
            return False
        grids[name] = (p0, {int(j): t.coefficient for j, t in zip(js, terms)})
    ncoef = max(max(c) + 1 for _, c in grids.values())
    pts = ncoef + _EXTRA
    dps = 60 + 6 * pts + 30
    A, _, _ = exact_matrices(model)
    with mp.workdps(dps):
        cr = _Crystal(model, alpha, u0, E, dps)
        vol = _num(sp.Abs(A.det()), dps)
        claimed = {k: (p0, {j: _num(c, dps) for j, c in cs.items()}) for k, (p0, cs) in grids.items()}
        s_sign = model.sense
        rows: dict = {k: [] for k in grids}
        hs = []
        for i in range(1, pts + 1):
            h = i * _T0

            def ser(name, h=h):
                p0, cs = claimed[name]
                return sum(c * h ** (j + mp.mpf(p0.p) / p0.q) for j, c in cs.items())

            g0 = s_sign * ser("gamma_c")
            u = [ser(k) for k in ("u_c_x", "u_c_y", "u_c_z")]
            # s from u: v = u_0 + s E with v parallel to u (u_0 . E = 0): s_a = (u . E_a) / (u . u_0) / |E_a|^2
            s0 = [sum(u[k] * cr.E[a][k] for k in range(3)) / sum(u[k] * cr.u0[k] for k in range(3))
                  / sum(x * x for x in cr.E[a]) for a in range(2)]
            try:
                g, s1, s2 = mp.findroot(cr.conditions(h), (g0, s0[0], s0[1]), tol=mp.mpf(10) ** (-dps + 20))
            except (ValueError, ZeroDivisionError):
                return False
            q = cr.quantities(h, g, (s1, s2), vol)
            q["gamma_c"] = s_sign * q["gamma_c"]
            for name, (p0, _) in claimed.items():
                rows[name].append(q[name] / h ** (mp.mpf(p0.p) / p0.q))
            hs.append(h)
        full, less = _fitter_rows(hs, rows, ncoef)
        for name, (p0, cs) in claimed.items():
            # the curvatures are reported by their leading term only; every other series to its last term
            upto = 1 if name.startswith("kappa") else max(cs) + 1
            for j in range(upto):
                got, est = full[name][j], abs(full[name][j] - less[name][j])
                c = cs.get(j, mp.mpf(0))
                scale = max(mp.mpf(1), abs(got))
                if est > TOL * scale / 100 or abs(c - got) > TOL * scale:
                    return False
    return True


def _fitter_rows(hs, rows, ncoef):
    """The fitted coefficients with all points and with one fewer (series_check's fit: points i t0, t0 = 1e-6)."""
    inv_full, inv_less = _fitter(hs), _fitter(hs[:-1])
    full = {k: _fit(inv_full, v, ncoef) for k, v in rows.items()}
    less = {k: _fit(inv_less, v[:-1], ncoef) for k, v in rows.items()}
    return full, less
