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
*Global search.* A grid on the half sphere (u and -u are equivalent: 720
angles in 2D, 2000 Fibonacci points in 3D), screened with the trigonometric
smallest eigenvalue, then Newton's method on the sphere from the best grid
points and from every discrete local minimum of the grid (a soft valley can
be narrower than the grid spacing: fcc at small h), all candidates in one
batch (:func:`polish`): exact gradient and Hessian of lambda_min
(Hellmann-Feynman plus second-order perturbation; u(s) = (u + E s)/|u + E s|
with E a tangent basis), Levenberg-Marquardt damping where the Hessian is not
positive, so u_c is accurate to rounding, not to the grid.

*Many strains at once.* :func:`screen` runs the same search for a stack of
strains in one batch (the strain scans of :mod:`~yieldphonon.numeric.yielding`).

*2D exactly.* In 2D, Lambda_2(theta) = A + B cos 2 theta + C sin 2 theta (A, B, C
symmetric 2 x 2; the End Matter's, times two, see the README's errata), so
det Lambda_2 is a trigonometric polynomial of degree 2 in phi = 2 theta, whose global minimum
over all directions is that of a trust-region subproblem on the circle
(:mod:`~yieldphonon.numeric.lambda2_2d`, :mod:`~yieldphonon.numeric.circle`): no grid, no root finder.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.numeric.eigen import screen_min

__all__ = ["SoftDirection", "sphere_grid", "tangent_basis", "tangent_bases", "soft_direction", "min_over_sphere",
           "polish", "screen", "local_expansion", "circle_coefficients", "circle_minima", "circle_min_lambda",
           "circle_local"]


@lru_cache(maxsize=8)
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


@lru_cache(maxsize=8)
@lru_cache(maxsize=8)
def _grid_outer(dim: int, n: int | None = None) -> np.ndarray:
    """u_j u_l of the grid directions, shape (n, dim * dim) (Lambda_2 of the grid is one matrix product; cached,
    read-only, as the grid)."""
    U = sphere_grid(dim, n)
    out = (U[:, :, None] * U[:, None, :]).reshape(len(U), dim * dim)
    out.flags.writeable = False
    return out


def tangent_basis(u) -> np.ndarray:
    """An orthonormal basis of the plane perpendicular to unit ``u`` (dim,), shape (dim, dim - 1)."""
    return tangent_bases(np.asarray(u, dtype=float)[None, :])[0]


def _cross(a, b):
    """Row-wise cross products of (m, 3) arrays (np.cross costs ~10x more on small arrays)."""
    return np.stack([a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1], a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
                     a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]], -1)


def tangent_bases(U) -> np.ndarray:
    """Orthonormal bases of the planes perpendicular to unit rows of ``U`` (m, dim), shape (m, dim, dim - 1)."""
    U = np.asarray(U, dtype=float)
    if U.shape[1] == 2:
        return np.stack([-U[:, 1], U[:, 0]], -1)[:, :, None]
    a = np.zeros_like(U)
    a[np.arange(len(U)), np.argmin(np.abs(U), axis=1)] = 1.0
    e1 = _cross(U, a)
    e1 /= np.sqrt(np.einsum("mi,mi->m", e1, e1))[:, None]
    return np.stack([e1, _cross(U, e1)], -1)


def _contract(Tf, X, Y):
    """sum_jl X_j Y_l T_jl (i, k) for rows X, Y (m, p, d), one flattened tensor per row Tf (m, d*d, d*d) -> (m, p, d, d)."""
    m, p, d = X.shape
    XY = (X[..., :, None] * Y[..., None, :]).reshape(m, p, d * d)
    return (XY @ Tf).reshape(m, p, d, d)


def _flat(T):
    d = T.shape[0]
    return np.ascontiguousarray(T.reshape(d * d, d * d))


_PAIRS = {k: (np.array([0] + list(range(1, k + 1)) + [a for a in range(1, k + 1) for b in range(a, k + 1)]),
              np.array([0] + [0] * k + [b for a in range(1, k + 1) for b in range(a, k + 1)])) for k in (1, 2)}
"""Vector pairs (u, u), (e_a, u), (e_a, e_b) for a <= b whose Lambda_2 a Newton step needs (indices into u, e)."""


def _grad_hess_batch(Tf, U, E):
    """lambda, gradient (m, d-1), Hessian (m, d-1, d-1), eigenvalues (m, d), vectors (m, d, d) at unit rows U.

    ``Tf`` (m, d*d, d*d): the flattened T of each row (a broadcast view for one tensor). One matrix
    product gives Lambda_2(u, u), Lambda_2(e_a, u) and Lambda_2(e_a, e_b) (e_a the tangent basis E);
    then g_a = 2 v.Lambda_2(e_a, u) v and H_ab = 2 v.Lambda_2(e_a, e_b) v - 2 lambda delta_ab
    + 2 sum_{n > 0} P_an P_bn / (lambda - w_n), P_an = 2 V_n.Lambda_2(e_a, u) v.
    """
    m, d, k = E.shape
    I, J = _PAIRS[k]
    P = np.concatenate([U[:, None, :], np.swapaxes(E, 1, 2)], 1)  # (m, 1 + k, d): u, e_1, ..., e_k
    X = (P[:, I, :, None] * P[:, J, None, :]).reshape(m, len(I), d * d)
    Ms = (X @ Tf).reshape(m, len(I), d, d)
    w, V = np.linalg.eigh(Ms[:, 0])
    lam, v = w[:, 0], V[:, :, 0]
    F = (Ms[:, 1:] @ v[:, None, :, None])[..., 0] @ V  # (m, p, d): V_n . M_p v
    P = 2 * F[:, :k]  # (m, k, d)
    g = P[:, :, 0]
    den = lam[:, None] - w[:, 1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(den != 0, 1.0 / np.where(den != 0, den, 1.0), 0.0)  # (m, d - 1)
    H = np.empty((m, k, k))
    q = k
    for a in range(k):
        for b in range(a, k):
            H[:, a, b] = H[:, b, a] = (2 * F[:, q, 0] - 2 * lam * (a == b)
                                       + 2 * np.einsum("mn,mn->m", P[:, a, 1:] * P[:, b, 1:], inv))
            q += 1
    return lam, g, H, w, V


def local_expansion(T, Tp, u) -> tuple[float, np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
    """lambda_min(Lambda_2) near unit ``u`` and its strain derivatives: what a joint Newton step in (gamma, u) needs.

    Parameters
    ----------
    T, Tp : ndarray, shape (d, d, d, d)
        T and dT/dgamma at the strain.
    u : ndarray, shape (d,)

    Returns
    -------
    f, g, H, f_gamma, g_gamma, basis
        lambda_min, its gradient (d-1,) and Hessian (d-1, d-1) in the tangent coordinates s of
        u(s) = (u + basis s)/|u + basis s|, its strain derivative (Hellmann-Feynman) and that of the
        gradient, g_gamma,a = 2 v.Lambda'(e_a, u) v + 2 sum_{n>0} P_an Q_n / (lambda - w_n) with
        Q_n = V_n.Lambda'(u, u) v (first-order change of v with the strain).
    """
    d = T.shape[0]
    U = np.asarray(u, dtype=float)[None, :]
    E = tangent_bases(U)
    lam, g, H, w, V = _grad_hess_batch(_flat(T)[None], U, E)
    k = d - 1
    v = V[0, :, 0]
    pairs = [(U[0], U[0])] + [(E[0, :, a], U[0]) for a in range(k)]
    X = np.stack([np.outer(x, y).reshape(d * d) for x, y in pairs])
    Mp = (X @ _flat(Tp)).reshape(len(pairs), d, d)
    Fp = (Mp @ v) @ V[0]  # (p, d): V_n . M'_p v
    f_g = Fp[0, 0]
    Ms = (X[1:] @ _flat(T)).reshape(k, d, d)
    P = 2 * ((Ms @ v) @ V[0])  # (k, d)
    den = lam[0] - w[0, 1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(den != 0, 1.0 / np.where(den != 0, den, 1.0), 0.0)
    g_g = 2 * Fp[1:, 0] + 2 * (P[:, 1:] * (Fp[0, 1:] * inv)).sum(axis=1)
    return float(lam[0]), g[0], H[0], float(f_g), g_g, E[0]


def _grad_hess(T, u):
    """(lambda, gradient (d-1,), Hessian (d-1, d-1), tangent basis (d, d-1)) of lambda_min(Lambda_2(u(s))) at s = 0."""
    u = np.asarray(u, dtype=float)[None, :]
    E = tangent_bases(u)
    lam, g, H, _, _ = _grad_hess_batch(_flat(T)[None], u, E)
    return float(lam[0]), g[0], H[0], E[0]


@dataclass(frozen=True)
class SoftDirection:
    """The minimiser of lambda_min(Lambda_2(u)) on the unit sphere.

    Attributes
    ----------
    u : ndarray, shape (dim,)
        Unit direction (sign fixed: in 2D the angle in [0, pi); in 3D z >= 0,
        then y >= 0, then x > 0).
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


def _canonical(U):
    """Rows of U with the sign convention of :class:`SoftDirection` (u ~ -u)."""
    U = U / np.linalg.norm(U, axis=-1, keepdims=True)
    d = U.shape[-1]
    key = U[..., d - 1]
    for i in range(d - 2, -1, -1):
        key = np.where(key == 0, U[..., i], key)
    return np.where((key < 0)[..., None], -U, U)


def polish(T, U0, max_iter=40) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Newton's method on the sphere from every row of ``U0`` at once (one batch).

    Parameters
    ----------
    T : ndarray, shape (d, d, d, d), or (m, d, d, d, d) (one tensor per start)
    U0 : ndarray, shape (m, d)
        Starting directions (need not be unit).

    Returns
    -------
    U : ndarray, shape (m, d)
        The local minimisers of lambda_min(Lambda_2(u)), canonical signs.
    w : ndarray, shape (m, d)
        Eigenvalues of Lambda_2 there, ascending (w[:, 0] is the value).
    V : ndarray, shape (m, d, d)
        Unit eigenvectors (columns).
    iterations : int
    """
    U = np.asarray(U0, dtype=float)
    m, d = U.shape
    Tf = np.asarray(T).reshape(-1, d * d, d * d)
    Tf = np.broadcast_to(Tf, (m, d * d, d * d)) if Tf.shape[0] == 1 else Tf
    U = U / np.linalg.norm(U, axis=1, keepdims=True)
    active = np.ones(m, dtype=bool)
    lam_prev = np.full(m, np.inf)
    it = 0
    for it in range(1, max_iter + 1):
        idx = np.nonzero(active)[0]
        Ua = U[idx]
        E = tangent_bases(Ua)
        lam, g, H, _, _ = _grad_hess_batch(Tf[idx], Ua, E)
        scale = np.abs(lam) + np.abs(H).reshape(len(idx), -1).max(axis=1) + 1e-300
        stationary = np.abs(g).max(axis=1) <= 1e-15 * scale  # an isotropic crystal is flat everywhere
        Hs = 0.5 * (H + np.swapaxes(H, 1, 2))
        k = Hs.shape[1]
        if k == 1:
            hmin = Hs[:, 0, 0]
        else:
            a, b, c = Hs[:, 0, 0], Hs[:, 0, 1], Hs[:, 1, 1]
            hmin = 0.5 * (a + c) - np.sqrt(0.25 * (a - c) ** 2 + b * b)
        # Levenberg-Marquardt: Newton where H is positive, damped where it is flat or negative
        mu = np.maximum(0.0, -hmin) * 1.5 + 1e-12 * scale
        A = Hs + mu[:, None, None] * np.eye(k)
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):  # a flat direction: a huge step, capped
            if k == 1:
                s = -g / A[:, 0]
            else:
                det = A[:, 0, 0] * A[:, 1, 1] - A[:, 0, 1] ** 2
                s = -np.stack([A[:, 1, 1] * g[:, 0] - A[:, 0, 1] * g[:, 1],
                               A[:, 0, 0] * g[:, 1] - A[:, 0, 1] * g[:, 0]], -1) / det[:, None]
            nrm = np.sqrt(np.einsum("mk,mk->m", s, s))
        bad = ~np.isfinite(nrm)
        s = np.where(bad[:, None], 0.0, s)
        s = np.where((nrm > 0.2)[:, None], s * (0.2 / np.where(nrm > 0.2, nrm, 1.0))[:, None], s)
        Un = Ua + np.einsum("mdk,mk->md", E, s)
        Un /= np.linalg.norm(Un, axis=1, keepdims=True)
        # converged: Newton's next error is the square of this step (and the value's error its square again)
        tiny = (nrm < 1e-11) & (hmin > 0)
        stall = (nrm < 1e-9) & (lam >= lam_prev[idx]) & ~tiny
        take = ~(stationary | bad | stall)
        U[idx[take]] = Un[take]
        lam_prev[idx] = lam
        # a start converging (quadratic regime, positive curvature) to a minimum well above the best one found
        # cannot be the global minimum: stop polishing it
        final = lam + 0.5 * np.einsum("mk,mk->m", g, s)
        best = float(np.min(lam_prev))
        hopeless = (nrm < 0.02) & (hmin > 0) & (final > best + 1e-3 * (np.abs(lam).max() + abs(best)))
        active[idx[stationary | bad | tiny | stall | hopeless]] = False
        if not active.any():
            break
    U = _canonical(U)
    w, V = np.linalg.eigh(_contract(Tf, U[:, None, :], U[:, None, :])[:, 0])
    return U, w, V, it


def soft_direction(T, u0, max_iter=40) -> SoftDirection:
    """Polish a direction ``u0`` to the nearby minimum of lambda_min(Lambda_2(u)) (Newton on the sphere)."""
    U, w, V, it = polish(T, np.asarray(u0, dtype=float)[None, :], max_iter)
    return SoftDirection(u=U[0], value=float(w[0, 0]), polarisation=V[0, :, 0], eigenvalues=w[0], iterations=it)


@lru_cache(maxsize=8)
def _grid_neighbours(dim: int, n: int | None = None) -> np.ndarray:
    """Indices of the nearest grid points of each point of :func:`sphere_grid`, u and -u identified, shape (n, k)."""
    U = sphere_grid(dim, n)
    m = len(U)
    if dim == 2:
        i = np.arange(m)
        return np.stack([(i - 1) % m, (i + 1) % m], -1)  # angles in [0, pi): the ends meet through -u
    # the 8 nearest of +-U by |u.v| (brute force in blocks: no scipy.spatial import on the 3D path, ~10 ms once)
    out = np.empty((m, 8), dtype=np.int64)
    for s in range(0, m, 256):
        c = np.abs(U[s:s + 256] @ U.T)
        c[np.arange(len(c)), np.arange(s, s + len(c))] = -1.0  # not itself
        part = np.argpartition(-c, 8, axis=1)[:, :8]
        order = np.argsort(-np.take_along_axis(c, part, 1), axis=1)
        out[s:s + 256] = np.take_along_axis(part, order, 1)
    return out


def _candidates(vals, dim, n_grid, best, local_max=32, avoid=None):
    """Grid indices to polish for one row of grid values: the ``best`` lowest distinct ones and every local minimum.

    Distinct: |u . u'| <= 0.995. ``avoid`` (k, dim): directions already being polished (warm starts); grid
    points within about two grid spacings of one of them are left out.
    """
    U = sphere_grid(dim, n_grid)
    nb = _grid_neighbours(dim, n_grid)
    local = np.nonzero(np.all(vals[:, None] <= vals[nb], axis=1))[0]
    local = local[np.argsort(vals[local])][:local_max]
    order = np.argsort(vals)[: 4 * best + 8]
    near = 1.0 - 8.0 * (2 * np.pi / len(U)) if dim == 3 else math.cos(2 * np.pi / len(U))
    tried = []
    taken = [] if avoid is None else list(np.asarray(avoid, dtype=float))

    def distinct(i) -> bool:
        if any(abs(float(U[i] @ U[j])) > 0.995 for j in tried):
            return False
        return not any(abs(float(U[i] @ a)) > near for a in taken)

    for i in order:
        if len([t for t in tried if t in order]) >= best:
            break
        if distinct(i):
            tried.append(i)
    tried += [i for i in local if distinct(i)]
    return tried


def min_over_sphere(T, n_grid=None, polish_best=3, extra=None) -> SoftDirection:
    """The global minimum of lambda_min(Lambda_2(u)) over unit u.

    The grid values, then Newton (:func:`polish`, one batch) from the best
    ``polish_best`` grid points, from every discrete local minimum of the grid
    (up to 32, lowest first; near yield a soft valley can be narrower than the
    grid spacing, and its grid minimum is then not among the lowest grid
    values) and from the directions ``extra`` (m, dim) if given (warm starts:
    grid points next to them are not polished again).
    """
    dim = T.shape[0]
    vals = screen_min(_grid_outer(dim, n_grid) @ _flat(T), dim)
    U = sphere_grid(dim, n_grid)
    idx = _candidates(vals, dim, n_grid, polish_best, avoid=extra)
    starts = U[idx] if extra is None else np.concatenate([np.asarray(extra, dtype=float).reshape(-1, dim), U[idx]])
    Up, w, V, it = polish(T, starts)
    j = int(np.argmin(w[:, 0]))
    return SoftDirection(u=Up[j], value=float(w[j, 0]), polarisation=V[j, :, 0], eigenvalues=w[j], iterations=it)


def screen(Ts, n_grid=None, polish_best=2, local_max=8) -> tuple[np.ndarray, np.ndarray]:
    """min over u of lambda_min(Lambda_2(u)) for a stack of tensors, searched globally in one batch.

    Parameters
    ----------
    Ts : ndarray, shape (n, d, d, d, d)
        T at n strains.
    n_grid : int, optional
        Directions of the grid (default that of :func:`sphere_grid`).

    Returns
    -------
    value : ndarray, shape (n,)
        The polished minima (an upper bound of E, equal to it unless a valley has no grid minimum).
    u : ndarray, shape (n, d)
    """
    n, d = Ts.shape[0], Ts.shape[1]
    vals = screen_min(_grid_outer(d, n_grid) @ Ts.reshape(n, d * d, d * d), d)  # (n, n_grid)
    U = sphere_grid(d, n_grid)
    rows: list[int] | np.ndarray  # the stack index of every start (a list, then an array)
    rows, starts = [], []
    for i in range(n):
        idx = _candidates(vals[i], d, n_grid, polish_best, local_max)
        rows += [i] * len(idx)
        starts.append(U[idx])
    rows = np.array(rows)
    Up, w, _, _ = polish(Ts[rows], np.concatenate(starts))
    out_v = np.full(n, np.inf)
    out_u = np.zeros((n, d))
    for i in range(n):
        sel = np.nonzero(rows == i)[0]
        j = sel[np.argmin(w[sel, 0])]
        out_v[i], out_u[i] = w[j, 0], Up[j]
    return out_v, out_u


# 2D exactly: re-exported from their module (the names this module had)
from yieldphonon.numeric.lambda2_2d import (_det_trig, circle_coefficients, circle_local,  # noqa: E402, F401
                                            circle_min_lambda, circle_minima)
