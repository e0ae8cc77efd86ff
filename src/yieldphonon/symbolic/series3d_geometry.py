r"""The 3D crystal near its opening bond as exact truncated series in h (for :mod:`~yieldphonon.symbolic.series3d`).

Near the continuum yield point of a 3D crystal with a power-law contact
(force kappa xi^alpha, alpha > 1) one bond (or a set of bonds equivalent by
symmetry: the same length along the whole path) nearly opens: its overlap
xi_o = h^{1+beta} u^beta, beta = 1/(alpha - 1), with u of order one. Given
u(h) the strain follows exactly from that bond's length,

    |R_o(gamma)|^2 / a^2 = 1 + lin gamma + quad gamma^2 = ((1 - xi_o) / a)^2,   a = (1 - h) d,

and every bond block K_q = k_par n n^T + k_perp (I - n n^T) (eqmain:K_R; k_par
= phi'', k_perp = phi'/r) divided by the common h^{alpha-1} is a power series
in e = h^{1/D}. The acoustic tensor is evaluated at the *unnormalised*
direction v = u_0 + s_1 E_1 + s_2 E_2 (E_a orthogonal to u_0), so that

    Lambda_2(v) = sum_q (R_q . v)^2 K_q,     Lambda_4(v) = sum_q (R_q . v)^4 K_q / 12

(eqmain:lambda_expansion: Lambda ~ Lambda_2 k^2 - Lambda_4 k^4) are
polynomial in s; the derivatives in s_a are those of the lowest eigenvalue on
the sphere up to the factor |v|^2 (homogeneity) wherever that eigenvalue is 0.

Everything is exact: the coefficients live in a :class:`~yieldphonon.symbolic.series.RingDomain`
(a polynomial ring over Q(sqrt 2, sqrt 3, 2^{alpha-1})) or in plain SymPy numbers.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.opening import bond_stiffness, opening_strain
from yieldphonon.symbolic.series import TSeries

__all__ = ["Geometry3D", "mat_adj", "mat_det", "mat_trace_prod"]


def mat_det(M):
    """det of a symmetric 3x3 given as a dict {(i, j): series} with i <= j."""
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d_, e, f = M[1, 1], M[1, 2], M[2, 2]
    return a * (d_ * f - e * e) - b * (b * f - e * c) + c * (b * e - d_ * c)


def mat_adj(M):
    """The adjugate of a symmetric 3x3 (same dict layout)."""
    a, b, c = M[0, 0], M[0, 1], M[0, 2]
    d_, e, f = M[1, 1], M[1, 2], M[2, 2]
    return {(0, 0): d_ * f - e * e, (0, 1): c * e - b * f, (0, 2): b * e - c * d_,
            (1, 1): a * f - c * c, (1, 2): b * c - a * e, (2, 2): a * d_ - b * b}


def mat_trace_prod(A, B):
    """tr(A B) of two symmetric 3x3 (dict layout)."""
    out = A[0, 0] * B[0, 0] + A[1, 1] * B[1, 1] + A[2, 2] * B[2, 2]
    return out + 2 * (A[0, 1] * B[0, 1] + A[0, 2] * B[0, 2] + A[1, 2] * B[1, 2])


def mat_add(A, B):
    """A + B (dict layout)."""
    return {k: A[k] + B[k] for k in A}


_IDX = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


class Geometry3D:
    """Bond vectors, blocks and the acoustic tensors of a 3D crystal as e-series (d = m = kappa = 1).

    Parameters
    ----------
    alpha : sympy.Rational
        Contact exponent.
    D : int
        h = e^D (D the denominator of beta = 1/(alpha - 1)).
    N : int
        Truncation order of every series (in e).
    u : TSeries
        Scaled stiffness xi_o^{alpha-1} / h^alpha of the opening bond(s).
    xi_o : TSeries
        Their overlap h^{1+beta} u^beta.
    s : (TSeries, TSeries)
        The direction's offsets along E_1, E_2.
    bonds : list of (e, Ge, lin, quad)
        Exact unit bond vectors (3, 1), their loading images and |R|^2/a^2 =
        1 + lin gamma + quad gamma^2; ``opening`` flags the opening set.
    opening : sequence of bool
    u0, E : sympy.Matrix (3, 1) and pair of them
        The limit direction and the tangent vectors (orthogonal, not normalised).
    """

    def __init__(self, alpha, D, N, u, xi_o, s, bonds, opening, u0, E):
        dom = u.dom
        hh = TSeries.monomial(D, N, dom=dom)
        a = 1 - hh
        lin_o, quad_o = next((b[2], b[3]) for b, op in zip(bonds, opening) if op)
        gam = opening_strain(a, xi_o, lin_o, quad_o)
        self.gamma = gam
        v = [u0[i] + s[0] * E[0][i] + s[1] * E[1][i] for i in range(3)]
        self.v2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        self.R, self.K, self.mu, self.dmu = [], [], [], []
        for (e, Ge, lin, quad), op in zip(bonds, opening):
            R = [a * (e[i] + gam * Ge[i]) for i in range(3)]
            L, kp, kq = bond_stiffness(alpha, D, a, gam, lin, quad, op, u, xi_o)  # op: xi_o = h^{1+beta} u^beta
            Linv = L.inv()
            n = [R[i] * Linv for i in range(3)]
            kd = kp - kq
            K = {}
            for i, j in _IDX:
                K[i, j] = kd * n[i] * n[j] + (kq if i == j else 0)
            self.R.append(R)
            self.K.append(K)
            self.mu.append(R[0] * v[0] + R[1] * v[1] + R[2] * v[2])
            self.dmu.append([R[0] * Ea[0] + R[1] * Ea[1] + R[2] * Ea[2] for Ea in E])

    def _sum(self, weights):
        out = None
        for K, w in zip(self.K, weights):
            t = {k: w * K[k] for k in _IDX}
            out = t if out is None else mat_add(out, t)
        return out

    def lam2(self):
        """Lambda_2(v) (dict layout)."""
        return self._sum([m * m for m in self.mu])

    def dlam2(self, a):
        """d Lambda_2 / d s_a."""
        return self._sum([2 * m * dm[a] for m, dm in zip(self.mu, self.dmu)])

    def ddlam2(self, a, b):
        """d^2 Lambda_2 / d s_a d s_b."""
        return self._sum([2 * dm[a] * dm[b] for dm in self.dmu])

    def lam4(self):
        """Lambda_4(v) = sum (R.v)^4 K / 12."""
        return self._sum([(m * m) * (m * m) * sp.Rational(1, 12) for m in self.mu])


def det_gradient(geo):
    """(det Lambda_2(v), [d det / d s_a]) as e-series (d det = tr(adj Lambda_2 d Lambda_2), Jacobi)."""
    L = geo.lam2()
    adj = mat_adj(L)
    return mat_det(L), [mat_trace_prod(adj, geo.dlam2(a)) for a in range(2)], L, adj


def det_hessian(geo, L, adj):
    """d^2 det / d s_a d s_b (2x2 nested list) at the point of ``geo``.

    With det(L) = D(L, L, L) trilinear, d_a d_b det = tr(adj L_ab) + tr(C(L, L_b) L_a),
    C(L, Y) = adj(L + Y) - adj(L) - adj(Y) the bilinear part of the adjugate.
    """
    dl = [geo.dlam2(a) for a in range(2)]
    out = [[None, None], [None, None]]
    for a in range(2):
        for b in range(a, 2):
            Lb = dl[b]
            C = mat_adj(mat_add(L, Lb))
            Ay = mat_adj(Lb)
            C = {k: C[k] - adj[k] - Ay[k] for k in C}
            out[a][b] = mat_trace_prod(adj, geo.ddlam2(a, b)) + mat_trace_prod(C, dl[a])
            out[b][a] = out[a][b]
    return out


def second_invariant(L):
    """I_2 = sum of the principal 2x2 minors (= lambda_2 lambda_3 where lambda_1 = 0)."""
    return (L[0, 0] * L[1, 1] - L[0, 1] * L[0, 1]) + (L[0, 0] * L[2, 2] - L[0, 2] * L[0, 2]) + (
        L[1, 1] * L[2, 2] - L[1, 2] * L[1, 2])
