"""A slow, plain lattice-sum reference for the criteria of crystals with a basis (independent of the package).

Nothing here imports yieldphonon. The crystal is one primitive cell with explicit sites (lab positions written
out by the caller from cell vectors and fractions), its bonds every ordered pair (p in cell 0, q in cell n) found
by brute force over the images n in [-3, 3]^d, the Hertz law written out here. From it:

* the energy per cell under any homogeneous deformation (I + H) of a state, minimised over the internal shifts
  by Newton's method with the analytic gradient and Hessian (site 0 fixed);
* A_ijkl = d2 E / dH_ij dH_kl per cell by central finite differences of that energy, relaxed (min over the
  shifts at every H) or affine (the shifts frozen);
* the stress, the zone-centre Hessian in the shifts, D(k) from the pair blocks.

Conventions: units d = m = kappa = 1; a pair (p, q) touches at r_p + r_q and interacts by
phi = (2/5) (r_p + r_q - r)^(5/2); lab positions x = a F Q (f_i a_i), F = I + gamma e_x e_y^T.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

S3 = math.sqrt(3)
HCP_CELL = np.array([[1.0, 0.0, 0.0], [-0.5, S3 / 2, 0.0], [0.0, 0.0, math.sqrt(8 / 3)]])
HCP_SITES = [(0.0, 0.0, 0.0), (1 / 3, 2 / 3, 1 / 2)]


def hex_frame(x4, y4):
    """Q (rows: lab axes in crystal coordinates) from two Miller-Bravais directions [uvtw]."""
    def vec(uvtw):
        u, v, t, w = uvtw
        return (u - t) * HCP_CELL[0] + (v - t) * HCP_CELL[1] + w * HCP_CELL[2]

    x, y = vec(x4), vec(y4)
    x, y = x / np.linalg.norm(x), y / np.linalg.norm(y)
    return np.array([x, y, np.cross(x, y)])


class Crystal:
    """One cell: ``cell`` (d, d) rows, ``x`` (ns, d) lab sites, ``radius``, ``mass`` (ns,); bonds at the state."""

    def __init__(self, cell_vectors, fractions, radii, masses, a, Q, gamma, skin=0.35):
        A = np.asarray(cell_vectors, float)
        d = A.shape[0]
        F = np.eye(d)
        F[0, 1] = gamma
        Mx = a * F @ np.asarray(Q, float)
        self.cell = np.array([Mx @ A[i] for i in range(d)])
        self.x = np.array([Mx @ (np.asarray(f, float) @ A) for f in fractions])
        self.radius = np.asarray(radii, float)
        self.mass = np.asarray(masses, float)
        ns = len(self.x)
        P, Qs, R0 = [], [], []
        for p in range(ns):
            for q in range(ns):
                for n in itertools.product(range(-3, 4), repeat=d):
                    if p == q and not any(n):
                        continue
                    R = self.x[q] + np.array(n, float) @ self.cell - self.x[p]
                    if np.linalg.norm(R) < self.radius[p] + self.radius[q] + skin:
                        P.append(p)
                        Qs.append(q)
                        R0.append(R)
        self.P, self.Q, self.R0 = np.array(P), np.array(Qs), np.array(R0)
        self.D = self.radius[self.P] + self.radius[self.Q]
        self.ns, self.dim = ns, d

    @property
    def volume(self):
        return abs(np.linalg.det(self.cell))

    def bonds(self, H=None, s=None):
        """(R (nb, d), r, xi) for the deformation I + H of the state and extra shifts s (ns, d)."""
        d = self.dim
        Fx = np.eye(d) if H is None else np.eye(d) + H
        R = self.R0 @ Fx.T
        if s is not None:
            R = R + s[self.Q] - s[self.P]
        r = np.sqrt(np.sum(R * R, axis=1))
        return R, r, self.D - r

    def energy(self, H=None, s=None):
        _, _, xi = self.bonds(H, s)
        xi = np.clip(xi, 0.0, None)
        return 0.5 * float(np.sum(0.4 * xi**2.5))

    def _forces_blocks(self, H, s):
        R, r, xi = self.bonds(H, s)
        xi = np.clip(xi, 0.0, None)
        d1, d2 = -xi**1.5, 1.5 * xi**0.5
        nu = R / r[:, None]
        K = (d2 - d1 / r)[:, None, None] * nu[:, :, None] * nu[:, None, :] + (d1 / r)[:, None, None] * np.eye(self.dim)
        return R, r, d1, K

    def gradient(self, H=None, s=None):
        """dE/ds_j, shape (ns, d)."""
        R, r, d1, _ = self._forces_blocks(H, s)
        f = 0.5 * (d1 / r)[:, None] * R
        g = np.zeros((self.ns, self.dim))
        np.add.at(g, self.Q, f)
        np.add.at(g, self.P, -f)
        return g

    def shift_hessian(self, H=None, s=None):
        """d2E/ds_j ds_l, shape (ns d, ns d)."""
        _, _, _, K = self._forces_blocks(H, s)
        d, ns = self.dim, self.ns
        out = np.zeros((ns, d, ns, d))
        for b in range(len(K)):
            p, q = self.P[b], self.Q[b]
            if p == q:
                continue
            k = 0.5 * K[b]
            out[p, :, p, :] += k
            out[q, :, q, :] += k
            out[p, :, q, :] -= k
            out[q, :, p, :] -= k
        return out.reshape(ns * d, ns * d)

    def relax(self, H=None, s0=None, iters=40):
        """The shifts s (ns, d), s_0 = 0, where the gradient vanishes (Newton from s0)."""
        d, ns = self.dim, self.ns
        s = np.zeros((ns, d)) if s0 is None else np.array(s0, float)
        for _ in range(iters):
            g = self.gradient(H, s)[1:].ravel()
            Hs = self.shift_hessian(H, s)[d:, d:]
            step = np.linalg.solve(Hs, g)
            s[1:] -= step.reshape(ns - 1, d)
            if np.max(np.abs(step)) < 1e-15:
                break
        return s

    def stress(self, s=None):
        R, r, d1, _ = self._forces_blocks(None, s)
        return 0.5 * np.einsum("b,bi,bj->ij", d1 / r, R, R) / self.volume

    def tensor(self, s=None, relaxed=True, h=4e-5):
        """A_ijkl = d2E/dH_ij dH_kl per cell (d, d, d, d) by central differences at the state with shifts s
        (relaxed: min over extra shifts at every H, warm-started from s), Richardson-extrapolated from the steps
        h and 2 h (the h^2 error cancels; about 1e-8 relative is left, rounding)."""
        return (4 * self._tensor(s, relaxed, h) - self._tensor(s, relaxed, 2 * h)) / 3

    def _tensor(self, s, relaxed, h):
        d = self.dim
        s = np.zeros((self.ns, d)) if s is None else s

        def E(H):
            t = self.relax(H, s) if relaxed else s
            return self.energy(H, t)

        idx = list(itertools.product(range(d), repeat=2))
        basis = {ij: np.zeros((d, d)) for ij in idx}
        for (i, j), m in basis.items():
            m[i, j] = 1.0
        A = np.zeros((d, d, d, d))
        e0 = E(np.zeros((d, d)))
        for a_, ij in enumerate(idx):
            for kl in idx[a_:]:
                if ij == kl:
                    v = (E(h * basis[ij]) - 2 * e0 + E(-h * basis[ij])) / h**2
                else:
                    v = (E(h * (basis[ij] + basis[kl])) - E(h * (basis[ij] - basis[kl]))
                         - E(h * (basis[kl] - basis[ij])) + E(-h * (basis[ij] + basis[kl]))) / (4 * h * h)
                A[ij + kl] = A[kl + ij] = v
        return A

    def dynamical_matrix(self, k, s=None):
        """D(k) (ns d, ns d) from the pair blocks at the state with shifts s: Phi_pq = sum over bonds at p."""
        R, _, _, K = self._forces_blocks(None, s)
        d, ns = self.dim, self.ns
        Phi = np.zeros((ns, d, ns, d), dtype=complex)
        ph = np.exp(1j * (R @ np.asarray(k, float)))
        for b in range(len(K)):
            p, q = self.P[b], self.Q[b]
            Phi[p, :, p, :] += K[b]
            Phi[p, :, q, :] -= K[b] * ph[b]
        w = 1 / np.sqrt(self.mass)
        Phi = Phi * w[:, None, None, None] * w[None, None, :, None]
        return Phi.reshape(ns * d, ns * d)


def relaxed_shifts(make, gamma, step=0.01):
    """The relaxed shifts at ``gamma`` by continuation from 0 (Newton at every step); ``make(g)`` builds the
    Crystal at strain g."""
    n = max(1, math.ceil(abs(gamma) / step))
    s = None
    for g in np.linspace(0.0, gamma, n + 1):
        s = make(float(g)).relax(None, s)
    return s


def ellipticity(A, mass_total, n=40000, rng=None):
    """min over unit u of lambda_min(u_j u_l A_ijkl) / M: a dense random direction set, then a local polish
    (Nelder-Mead on the angles from the best 4)."""
    from scipy.optimize import minimize

    rng = np.random.default_rng(0) if rng is None else rng
    U = rng.normal(size=(n, 3))
    U /= np.linalg.norm(U, axis=1)[:, None]
    L = np.einsum("nj,nl,ijkl->nik", U, U, A)
    vals = np.linalg.eigvalsh(L)[:, 0]

    def f(ang):
        t, p = ang
        u = np.array([math.sin(t) * math.cos(p), math.sin(t) * math.sin(p), math.cos(t)])
        return float(np.linalg.eigvalsh(np.einsum("j,l,ijkl->ik", u, u, A))[0])

    best = math.inf
    for i in np.argsort(vals)[:4]:
        u = U[i]
        a0 = [math.acos(max(-1.0, min(1.0, u[2]))), math.atan2(u[1], u[0])]
        res = minimize(f, a0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-16, "maxiter": 4000})
        best = min(best, float(res.fun), float(vals[i]))
    return best / mass_total


def born_min(C, sigma):
    """Smallest eigenvalue of Wallace's B (Mandel notation) from C_ijkl and the stress (3D)."""
    d = 3
    I = np.eye(d)
    B = np.zeros((d, d, d, d))
    for i, j, k, l in itertools.product(range(d), repeat=4):
        B[i, j, k, l] = C[i, j, k, l] + 0.5 * (I[i, k] * sigma[j, l] + I[j, k] * sigma[i, l] + I[i, l] * sigma[j, k]
                                             + I[j, l] * sigma[i, k] - 2 * I[k, l] * sigma[i, j])
    pairs = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    w = [1, 1, 1, math.sqrt(2), math.sqrt(2), math.sqrt(2)]
    M = np.array([[B[p + q] * w[a] * w[b] for b, q in enumerate(pairs)] for a, p in enumerate(pairs)])
    return float(np.linalg.eigvalsh(0.5 * (M + M.T))[0])
