"""Slow, plain references for any Bravais crystal with a pair potential (independent of the package).

Nothing here imports the package's numeric code: lattice vectors come from
the primitive vectors written out below, every lattice vector inside the
cutoff is found by brute force at the strain asked for, the bond blocks,
Lambda(k) (complex-phase sum over *both* members of every pair), Lambda_2,
the stress and the elastic constants are direct sums, eigenvalues come from
:func:`numpy.linalg.eigvalsh`, minima over directions and over the zone from
brute-force grids, and the real-space Hessian of a small periodic crystal is
assembled pair by pair.

Conventions: units d = m = kappa = 1; F = I + gamma G with G = e_x e_y^T (the
paper's simple shear, sign ``sense``); lab = Q crystal.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

S2, S3 = math.sqrt(2), math.sqrt(3)

PRIMITIVE = {  # rows, unit nearest-neighbour distance, crystal frame (written out independently)
    "triangular": np.array([[1.0, 0.0], [0.5, S3 / 2]]),
    "square": np.eye(2),
    "sc": np.eye(3),
    "bcc": np.array([[-1, 1, 1], [1, -1, 1], [1, 1, -1]]) / S3,
    "fcc": np.array([[0, 1, 1], [1, 0, 1], [1, 1, 0]]) / S2,
}


@dataclass(frozen=True)
class Pot:
    """phi, phi', phi'' as functions of r (arrays), zero for r >= rc."""

    name: str
    phi: Callable
    dphi: Callable
    ddphi: Callable
    rc: float


def powerlaw(alpha):
    def xi(r):
        return np.maximum(1.0 - np.asarray(r, dtype=float), 0.0)

    return Pot(f"powerlaw{alpha}", lambda r: xi(r) ** (alpha + 1) / (alpha + 1), lambda r: -xi(r) ** alpha,
               lambda r: np.where(xi(r) > 0, alpha * np.where(xi(r) > 0, xi(r), 1.0) ** (alpha - 1), 0.0), 1.0)


def lj(rc):
    """Lennard-Jones truncated (and shifted) at rc."""
    def on(r):
        return np.asarray(r, dtype=float) < rc

    def phi(r):
        r = np.asarray(r, dtype=float)
        return np.where(on(r), 4 * (r**-12 - r**-6) - 4 * (rc**-12 - rc**-6), 0.0)

    def dphi(r):
        r = np.asarray(r, dtype=float)
        return np.where(on(r), 4 * (-12 * r**-13 + 6 * r**-7), 0.0)

    def ddphi(r):
        r = np.asarray(r, dtype=float)
        return np.where(on(r), 4 * (156 * r**-14 - 42 * r**-8), 0.0)

    return Pot(f"lj{rc}", phi, dphi, ddphi, rc)


def wca():
    p = lj(2 ** (1 / 6))
    return Pot("wca", lambda r: np.where(np.asarray(r) < 2 ** (1 / 6), p.phi(r) + 0.0, 0.0), p.dphi, p.ddphi, p.rc)


POTS = {"hertz": powerlaw(1.5), "hooke": powerlaw(1.0), "wca": wca(), "lj:2.5": lj(2.5)}


def rotation(name):
    """Q for the orientations used in the tests (rows: lab axes in crystal coordinates)."""
    if name is None:
        return None
    x, y = name
    x = np.array(x, float) / np.linalg.norm(x)
    y = np.array(y, float) / np.linalg.norm(y)
    return np.stack([x, y, np.cross(x, y)])


def primitive_lab(lattice, spacing, gamma, Q=None, sense=1):
    """Rows s_i of the deformed lattice in the lab frame."""
    A = PRIMITIVE[lattice] * spacing
    d = A.shape[0]
    Q = np.eye(d) if Q is None else Q
    F = np.eye(d)
    F[0, 1] = gamma  # x -> x + gamma y (gamma carries the sign of the loading)
    return (A @ Q.T) @ F.T


def neighbours(S, rc, nmax=8):
    """Every lattice vector R = n.S with 0 < |R| < rc (both signs), by brute force, shape (n, d)."""
    d = S.shape[0]
    out = []
    for n in itertools.product(range(-nmax, nmax + 1), repeat=d):
        if any(n):
            R = np.array(n) @ S
            if np.linalg.norm(R) < rc:
                out.append(R)
    return np.array(out)


def blocks(R, pot):
    r = np.linalg.norm(R, axis=1)
    nu = R / r[:, None]
    d = R.shape[1]
    P = nu[:, :, None] * nu[:, None, :]
    return pot.ddphi(r)[:, None, None] * P + (pot.dphi(r) / r)[:, None, None] * (np.eye(d) - P)


def dynmat(S, pot, k):
    """Lambda(k) = sum_R (1 - exp(i k.R)) K_R over all neighbours (complex sum), real part, shape (..., d, d)."""
    R = neighbours(S, pot.rc)
    K = blocks(R, pot)
    ph = np.asarray(k) @ R.T
    L = np.einsum("...b,bij->...ij", 1 - np.exp(1j * ph), K)
    return L.real


def lam2(S, pot, u):
    """Lambda_2(u) = (1/2) sum_R (R.u)^2 K_R over all neighbours."""
    R = neighbours(S, pot.rc)
    K = blocks(R, pot)
    mu = np.asarray(u) @ R.T
    return 0.5 * np.einsum("...b,bij->...ij", mu**2, K)


def stress(S, pot):
    """Cauchy stress (1/V) (1/2) sum_R phi'(r) R R^T / r (V per particle; depth 1 in 2D)."""
    R = neighbours(S, pot.rc)
    r = np.linalg.norm(R, axis=1)
    V = abs(np.linalg.det(S))
    return 0.5 * np.einsum("b,bi,bj->ij", pot.dphi(r) / r, R, R) / V


def elastic_C(S, pot):
    """C_ijkl = (1/V)(1/2) sum_R (phi'' - phi'/r) R_i R_j R_k R_l / r^2."""
    R = neighbours(S, pot.rc)
    r = np.linalg.norm(R, axis=1)
    c = (pot.ddphi(r) - pot.dphi(r) / r) / r**2
    return 0.5 * np.einsum("b,bi,bj,bk,bl->ijkl", c, R, R, R, R) / abs(np.linalg.det(S))


def sphere(d, n):
    if d == 2:
        t = np.pi * np.arange(n) / n
        return np.stack([np.cos(t), np.sin(t)], -1)
    i = np.arange(n) + 0.5
    z = i / n
    phi = np.pi * (1 + 5**0.5) * i
    rho = np.sqrt(1 - z * z)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], -1)


def min_lam2(S, pot, n=20000, zoom=5):
    """(min over the unit sphere of lambda_min(Lambda_2(u)), the minimising u): a grid, then zoomed local grids."""
    d = S.shape[0]
    U = sphere(d, n)
    w = np.linalg.eigvalsh(lam2(S, pot, U))[:, 0]
    i = int(np.argmin(w))
    best, u = w[i], U[i]
    width = np.pi / n if d == 2 else 3.0 * np.sqrt(4 * np.pi / n)
    for _ in range(zoom):  # brute-force zoom: a local grid around the best point, 10x finer each time
        if d == 2:
            t0 = np.arctan2(u[1], u[0])
            t = t0 + np.linspace(-width, width, 41)
            V = np.stack([np.cos(t), np.sin(t)], -1)
        else:
            a = np.zeros(3)
            a[np.argmin(np.abs(u))] = 1
            e1 = np.cross(u, a)
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(u, e1)
            s = np.linspace(-width, width, 41)
            A, B = np.meshgrid(s, s)
            V = u + A.reshape(-1, 1) * e1 + B.reshape(-1, 1) * e2
            V /= np.linalg.norm(V, axis=1)[:, None]
        w = np.linalg.eigvalsh(lam2(S, pot, V))[:, 0]
        j = int(np.argmin(w))
        if w[j] < best:
            best, u = w[j], V[j]
        width /= 10
    return best, u


def continuum_gamma_c(lattice, pot, spacing, Q=None, sense=1, gmax=0.6, n_dir=20000, tol=1e-11):
    """The first strain (signed) where min_u lambda_min(Lambda_2) <= 0, by a scan and bisection."""
    def E(g):
        return min_lam2(primitive_lab(lattice, spacing, g, Q), pot, n_dir)[0]

    grid = sense * np.linspace(0, gmax, 61)
    i = next(j for j, g in enumerate(grid) if E(g) <= 0)
    lo, hi = grid[i - 1], grid[i]
    while abs(hi - lo) > tol:
        mid = 0.5 * (lo + hi)
        if E(mid) > 0:
            lo = mid
        else:
            hi = mid
    g = 0.5 * (lo + hi)
    return g, min_lam2(primitive_lab(lattice, spacing, g, Q), pot, n_dir)[1]


def zone_min(S, pot, M=24, keep_out=0.0):
    """min over an M^d grid of reduced k (|k| >= keep_out |b|min) of lambda_min(Lambda(k)), and that k."""
    d = S.shape[0]
    b = 2 * np.pi * np.linalg.inv(S).T
    ax = (np.arange(M) - M // 2) / M
    X = np.stack(np.meshgrid(*([ax] * d), indexing="ij"), -1).reshape(-1, d)
    k = X @ b
    keep = np.linalg.norm(k, axis=1) >= max(keep_out * np.min(np.linalg.norm(b, axis=1)), 1e-12)
    k = k[keep]
    w = np.linalg.eigvalsh(dynmat(S, pot, k))[:, 0]
    i = int(np.argmin(w))
    return w[i], k[i]


def realspace_hessian(S, cells, pot):
    """The full Hessian of the periodic crystal of cells N_i along s_i (diagonal supercell), shape (d n, d n)."""
    d = S.shape[0]
    ns = np.array(list(itertools.product(*[range(c) for c in cells])))
    pos = ns @ S
    box = np.diag(cells) @ S
    n = len(pos)
    H = np.zeros((n, d, n, d))
    images = np.array(list(itertools.product((-1, 0, 1), repeat=d))) @ box
    for p in range(n):
        for q in range(n):
            for im in images:
                R = pos[q] + im - pos[p]
                r = np.linalg.norm(R)
                if r < 1e-12 or r >= pot.rc:
                    continue
                K = blocks(R[None], pot)[0]
                H[p, :, q, :] -= K
                H[p, :, p, :] += K
    return H.reshape(n * d, n * d)
