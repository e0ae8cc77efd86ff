r"""Long-wave stability: the minimum over the unit sphere of the smallest eigenvalue of Lambda_2(u).

Lambda_2(u) = u_j u_l T_jl (:mod:`~yieldphonon.numeric.dynmat`) is the acoustic
tensor times the cell volume; the crystal is stable against long waves
(strongly elliptic) while

    E(gamma) = min_{|u| = 1} lambda_min(Lambda_2(u; gamma)) > 0,

and the continuum yield strain is the first gamma on the path where E
vanishes (eqmain:lambda_0 and eqmain:lambda_theta_0 in 2D: det Lambda_2 = 0 and
d_theta det Lambda_2 = 0 there). The minimiser u_c is the soft direction
(theta_c in 2D), the soft eigenvector its polarisation.

How it works
------------
A grid on the half sphere (u and -u are equivalent): 720 angles in 2D, 2000
Fibonacci points in 3D; the best few grid points are polished by Newton's
method on the sphere with the exact gradient and Hessian of lambda_min
(Hellmann-Feynman plus second-order perturbation; u(s) = (u + E s)/|u + E s|
with E a tangent basis), so u_c is accurate to rounding, not to the grid.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.numeric.dynmat import lam2
from yieldphonon.numeric.eigen import eigh, eigvalsh

__all__ = ["SoftDirection", "sphere_grid", "tangent_basis", "soft_direction", "min_over_sphere"]


@lru_cache(maxsize=4)
def sphere_grid(dim: int, n: int | None = None) -> np.ndarray:
    """Unit vectors covering the half sphere, shape (n, dim) (2D: angles in [0, pi); 3D: Fibonacci, z >= 0)."""
    if dim == 2:
        n = n or 720
        t = np.pi * np.arange(n) / n
        return np.stack([np.cos(t), np.sin(t)], -1)
    n = n or 2000
    i = np.arange(n) + 0.5
    z = i / n  # uniform in z on [0, 1]: equal areas on the hemisphere
    phi = np.pi * (1 + 5**0.5) * i
    rho = np.sqrt(1 - z * z)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], -1)


def tangent_basis(u) -> np.ndarray:
    """An orthonormal basis of the plane perpendicular to unit ``u`` (dim,), shape (dim, dim - 1)."""
    u = np.asarray(u, dtype=float)
    if u.shape[0] == 2:
        return np.array([[-u[1]], [u[0]]])
    a = np.zeros(3)
    a[int(np.argmin(np.abs(u)))] = 1.0
    e1 = np.cross(u, a)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    return np.stack([e1, e2], -1)


def _M(T, x, y):
    return np.einsum("j,l,jlik->ik", x, y, T)


def _grad_hess(T, u):
    """(lambda, gradient (d-1,), Hessian (d-1, d-1), eigenvalues, vectors) of lambda_min(Lambda_2(u(s))) at s = 0."""
    L = _M(T, u, u)
    w, V = eigh(L)
    lam, v = w[0], V[:, 0]
    E = tangent_basis(u)
    m = E.shape[1]
    D1 = [2 * _M(T, E[:, a], u) for a in range(m)]  # first-order parts
    g = np.array([v @ D @ v for D in D1])
    H = np.empty((m, m))
    for a in range(m):
        for b in range(m):
            val = 2 * v @ _M(T, E[:, a], E[:, b]) @ v - 2 * (a == b) * lam
            for j in range(1, len(w)):
                den = lam - w[j]
                if den != 0:
                    val += 2 * (V[:, j] @ D1[a] @ v) * (V[:, j] @ D1[b] @ v) / den
            H[a, b] = val
    return lam, g, H, E


@dataclass(frozen=True)
class SoftDirection:
    """The minimiser of lambda_min(Lambda_2(u)) on the unit sphere.

    Attributes
    ----------
    u : ndarray, shape (dim,)
        Unit direction (sign fixed: first nonzero component of the 2D angle in
        [0, pi); in 3D the larger |component| convention of the grid, z >= 0).
    value : float
        lambda_min(Lambda_2(u)), units kappa d^(alpha+1)/m.
    polarisation : ndarray, shape (dim,)
        The soft eigenvector of Lambda_2(u).
    eigenvalues : ndarray, shape (dim,)
        All eigenvalues of Lambda_2(u), ascending.
    iterations : int
    """

    u: np.ndarray
    value: float
    polarisation: np.ndarray
    eigenvalues: np.ndarray
    iterations: int


def _canonical(u):
    u = u / np.linalg.norm(u)
    if len(u) == 2:
        return u if (u[1] > 0 or (u[1] == 0 and u[0] > 0)) else -u
    return u if (u[2] > 0 or (u[2] == 0 and (u[1] > 0 or (u[1] == 0 and u[0] > 0)))) else -u


def soft_direction(T, u0, max_iter=40) -> SoftDirection:
    """Polish a direction ``u0`` to the nearby minimum of lambda_min(Lambda_2(u)) (Newton on the sphere)."""
    u = np.asarray(u0, dtype=float)
    u = u / np.linalg.norm(u)
    it = 0
    lam_prev = math.inf
    for it in range(1, max_iter + 1):
        lam, g, H, E = _grad_hess(T, u)
        scale = abs(lam) + float(np.abs(H).max()) + 1e-300
        if float(np.abs(g).max()) <= 1e-15 * scale:  # stationary (an isotropic crystal is flat everywhere)
            break
        # Levenberg-Marquardt: Newton where H is positive, damped where it is flat or negative
        evals = np.linalg.eigvalsh(0.5 * (H + H.T))
        mu = max(0.0, -float(evals.min())) * 1.5 + 1e-12 * scale
        try:
            s = -np.linalg.solve(H + mu * np.eye(len(g)), g)
        except np.linalg.LinAlgError:
            break
        nrm = float(np.linalg.norm(s))
        if nrm > 0.2:
            s *= 0.2 / nrm
        u_new = u + E @ s
        u_new /= np.linalg.norm(u_new)
        if nrm < 1e-15 or (nrm < 1e-9 and lam >= lam_prev):
            u = u_new if nrm < 1e-15 else u
            break
        u, lam_prev = u_new, lam
    u = _canonical(u)
    w, V = eigh(_M(T, u, u))
    return SoftDirection(u=u, value=float(w[0]), polarisation=V[:, 0], eigenvalues=w, iterations=it)


@lru_cache(maxsize=4)
def _grid_neighbours(dim: int, n: int | None = None) -> np.ndarray:
    """Indices of the nearest grid points of each point of :func:`sphere_grid`, u and -u identified, shape (n, k)."""
    U = sphere_grid(dim, n)
    m = len(U)
    if dim == 2:
        i = np.arange(m)
        return np.stack([(i - 1) % m, (i + 1) % m], -1)  # angles in [0, pi): the ends meet through -u
    from scipy.spatial import cKDTree

    _, idx = cKDTree(np.concatenate([U, -U])).query(U, k=9)
    return idx[:, 1:] % m


def min_over_sphere(T, n_grid=None, polish=3) -> SoftDirection:
    """The global minimum of lambda_min(Lambda_2(u)) over unit u.

    The grid values, then Newton (:func:`soft_direction`) from the best
    ``polish`` grid points and from every discrete local minimum of the grid
    (up to 32, lowest first): near yield a soft valley can be narrower than the
    grid spacing (fcc at small h, where two branches soften side by side), and
    its grid minimum is then not among the lowest grid values.
    """
    dim = T.shape[0]
    U = sphere_grid(dim, n_grid)
    vals = eigvalsh(lam2(T, U))[:, 0]
    order = np.argsort(vals)
    nb = _grid_neighbours(dim, n_grid)
    local = np.nonzero(np.all(vals[:, None] <= vals[nb], axis=1))[0]
    local = local[np.argsort(vals[local])][:32]
    tried = []

    def distinct(i):
        return not any(abs(float(U[i] @ U[j])) > 0.995 for j in tried)

    for i in order:
        if len(tried) >= polish:
            break
        if distinct(i):
            tried.append(i)
    tried += [i for i in local if distinct(i)]
    return min((soft_direction(T, U[i]) for i in tried), key=lambda sd: sd.value)
