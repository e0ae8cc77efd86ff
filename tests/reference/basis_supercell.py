"""A slow, plain real-space reference for crystals with a basis (independent of the package).

Nothing here imports yieldphonon: the periodic supercell's particles are placed
explicitly from cell vectors and fractional positions written out by the
caller, the neighbours are found by brute force over every pair and every
periodic image, the energy, forces, stress and the full 3N x 3N (or 2N x 2N)
Hessian are direct pair sums with the Hertz law written out here, and the
minimum over all particle positions (one particle fixed: the translation) at
fixed box is found with scipy.

Conventions: units d = m = kappa = 1; pair (i, j) touches at d_ij = r_i + r_j
and interacts by phi = (2/5) (d_ij - r)^(5/2) for r < d_ij (Hertz at the gap);
lab positions x = a F Q (f_i a_i); F = I + gamma e_x e_y^T (simple shear).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np


def hertz(xi):
    """(phi, phi'(r), phi''(r)) at gaps xi = d_ij - r > 0."""
    return 0.4 * xi**2.5, -xi**1.5, 1.5 * xi**0.5


@dataclass
class Supercell:
    """N_1 x ... x N_d cells of a basis crystal under a fixed periodic box.

    x0 : (N, d) affine lab positions; box : (d, d) rows L_i; radius, mass : (N,); site, cell : (N,), (N, d).
    """

    x0: np.ndarray
    box: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    site: np.ndarray
    cell: np.ndarray

    @property
    def n(self):
        return self.x0.shape[0]

    @property
    def dim(self):
        return self.x0.shape[1]

    @property
    def volume(self):
        return abs(np.linalg.det(self.box))


def build(cell_vectors, fractions, radii, masses, a, Q, gamma, reps) -> Supercell:
    """The supercell of ``reps`` cells, lab frame, sheared affinely by gamma (x -> x + gamma y)."""
    A = np.asarray(cell_vectors, float)
    d = A.shape[0]
    F = np.eye(d)
    F[0, 1] = gamma
    M = a * F @ np.asarray(Q, float)  # lab = M crystal
    xs, rad, mas, site, cell = [], [], [], [], []
    for n in itertools.product(*(range(r) for r in reps)):
        for s, f in enumerate(fractions):
            xs.append(M @ ((np.array(n) + np.asarray(f, float)) @ A))
            rad.append(radii[s])
            mas.append(masses[s])
            site.append(s)
            cell.append(n)
    box = np.array([M @ (reps[i] * A[i]) for i in range(d)])
    return Supercell(np.array(xs), box, np.array(rad), np.array(mas), np.array(site), np.array(cell))


def bonds(sc: Supercell, x):
    """Every interacting pair (i, j, R = x_j + image - x_i, r, gap) once, by brute force over the images -1..1 of
    every particle (enough when every width of the box exceeds the largest contact diameter: checked)."""
    widths = sc.volume / np.array([np.linalg.norm(np.cross(*np.delete(sc.box, i, 0))) if sc.dim == 3
                                   else np.linalg.norm(np.delete(sc.box, i, 0)) for i in range(sc.dim)])
    assert np.all(widths > 2 * sc.radius.max()), "box too small for the image search"
    images = np.array(list(itertools.product(range(-1, 2), repeat=sc.dim)))
    shifts = images @ sc.box  # (n_img, d)
    out = []
    for i in range(sc.n):
        R = x[None, :, :] + shifts[:, None, :] - x[i]  # (n_img, N, d)
        r = np.sqrt(np.sum(R * R, axis=-1))
        dij = sc.radius[i] + sc.radius[None, :]
        for m, j in zip(*np.nonzero(r < dij)):
            if j < i:
                continue
            if j == i:
                nz = [v for v in images[m] if v != 0]
                if not nz or nz[0] < 0:
                    continue
            out.append((i, int(j), R[m, j], float(r[m, j]), float(dij[0, j] - r[m, j])))
    return out


def energy(sc, x):
    return sum(hertz(xi)[0] for *_, xi in bonds(sc, x))


def gradient(sc, x):
    g = np.zeros_like(x)
    for i, j, R, r, xi in bonds(sc, x):
        f = hertz(xi)[1] * R / r
        g[j] += f
        g[i] -= f
    return g


def pair_block(R, r, xi):
    _, d1, d2 = hertz(xi)
    nu = R / r
    return (d2 - d1 / r) * np.outer(nu, nu) + d1 / r * np.eye(len(R))


def hessian(sc, x):
    """The full real-space Hessian, shape (N d, N d)."""
    d = sc.dim
    H = np.zeros((sc.n * d, sc.n * d))
    for i, j, R, r, xi in bonds(sc, x):
        if i == j:
            continue  # a particle and its own image: the energy does not depend on x_i
        K = pair_block(R, r, xi)
        si, sj = slice(i * d, i * d + d), slice(j * d, j * d + d)
        H[si, si] += K
        H[sj, sj] += K
        H[si, sj] -= K
        H[sj, si] -= K
    return H


def stress(sc, x):
    s = np.zeros((sc.dim, sc.dim))
    for i, j, R, r, xi in bonds(sc, x):
        s += hertz(xi)[1] / r * np.outer(R, R)
    return s / sc.volume


def minimise(sc, x_start):
    """The minimum over every position but particle 0's (fixed), with scipy's trust-exact and a root polish."""
    from scipy.optimize import minimize, root

    d = sc.dim
    fixed = x_start[0].copy()

    def full(v):
        return np.vstack([fixed, v.reshape(sc.n - 1, d)])

    def fun(v):
        return energy(sc, full(v))

    def jac(v):
        return gradient(sc, full(v))[1:].ravel()

    def hess(v):
        return hessian(sc, full(v))[d:, d:]

    res = minimize(fun, x_start[1:].ravel(), jac=jac, hess=hess, method="trust-exact",
                   options={"gtol": 1e-14, "maxiter": 500})
    pol = root(jac, res.x, jac=hess, method="hybr", tol=1e-16)
    v = pol.x if np.max(np.abs(jac(pol.x))) <= np.max(np.abs(jac(res.x))) else res.x
    return full(v)


def bloch(sc, H, k, site_of_cell0):
    """D_pq(k) = sum_{j in q} H[(p, 0), j] exp(i k.(x_j - x_(p,0))) / sqrt(m_p m_q), shape (n_s d, n_s d).

    ``site_of_cell0[p]`` is the particle index of site p in cell 0; k must be commensurate with the box.
    """
    d = sc.dim
    ns = len(site_of_cell0)
    D = np.zeros((ns * d, ns * d), dtype=complex)
    x = sc.x_relaxed
    for p, ip in enumerate(site_of_cell0):
        for j in range(sc.n):
            q = sc.site[j]
            ph = np.exp(1j * k @ (x[j] - x[ip]))
            D[p * d:(p + 1) * d, q * d:(q + 1) * d] += H[ip * d:(ip + 1) * d, j * d:(j + 1) * d] * ph / math.sqrt(
                sc.mass[ip] * sc.mass[j])
    return D
