r"""The finite-k stability criterion: an isolated wave vector of the zone goes soft (zone-interior or boundary).

min over the Brillouin zone, away from k = 0, of lambda_min(Lambda(k)) > 0: a
zone phonon may go soft before the long waves (as in the ideal-strength
literature on fcc metals). Only *isolated* soft wave vectors count: interior
local minima of lambda_min(Lambda(k)) at |k| > KEEP_OUT |b|_min whose soft
region is separated from the long-wave valley, i.e. lambda_min > 0 somewhere
on the segment from the keep-out radius to k along the same direction. Past
the long-wave yield point the valley that spreads out from k = 0 has a
minimum along u_c at |k| = sqrt(-Omega_2 / (2 Omega_4)), which can lie outside
the keep-out radius (fcc cube axes at h = 0.05: 1.21 / d); it is connected to
k = 0 through soft modes and is the long-wave criterion's, never reported here.

How it works
------------
Reduced coordinates x (k = x . b(gamma), b reciprocal to the deformed primitive
vectors) make the phase factors f_R(x) = 4 sin^2(pi x . n_R) independent of the
strain, so Lambda(x; gamma) = sum_R f_R(x) K_R(gamma) for the whole strain scan
is one matrix product per strain (:class:`Zone`: an M^d grid, half of it by
inversion symmetry, its neighbours and keep-out region, once per model).

1. *Scan.* Along the strain scan (:func:`~yieldphonon.numeric.geometry.scan_strains`)
   a strain is certified stable on the grid without eigenvalues where
   lambda_min(Lambda(x; 0)) > sum_R f_R(x) ||K_R(gamma) - K_R(0)|| at every grid
   point outside the keep-out region (Weyl's inequality); the other strains
   get the grid's smallest eigenvalues, and the first with a grid local
   minimum of lambda_min <= 0 away from (and not next to) the keep-out region,
   separated from the long-wave valley (the segment test, 24 points), ends it.
2. *Polish.* Newton's method in x (all candidates in one batch) on lambda_min
   with its exact gradient and Hessian (Hellmann-Feynman, second-order
   perturbation); a candidate that leaves through the keep-out radius is
   dropped.
3. *Root.* Newton's method jointly in (gamma, x) on lambda_min = 0 and
   grad_x lambda_min = 0 (a soft mode that touches zero), safeguarded by the
   strain bracket, checked by the grid search at the root; bisection on the
   polished minimum where that fails.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.model.model import check_model
from yieldphonon.numeric.eigen import screen_min
from yieldphonon.numeric.roots import bordered_newton_step, bracketed_root
from yieldphonon.numeric.geometry import EPS, _base_strains, blocks_from, bond_arrays, geometry, scan_strains

__all__ = ["KEEP_OUT", "Zone", "zone", "FiniteK", "finite_k_yield", "finite_k_curve"]

KEEP_OUT = 0.15
"""The finite-k search leaves out |k| < KEEP_OUT |b|_min (the long-wave criterion's domain)."""
CHUNK = 16
WALK_BACK = 6
"""Scan strains a soft minimum is followed back past the predicted onset before it is taken for part of a soft
region that did not start there (an isolated valley is seen by the grid within a strain or two of its onset)."""


@dataclass(frozen=True, eq=False)
class Zone:
    """The zone grid of a model: reduced coordinates, phase factors, neighbours, keep-out region.

    Attributes
    ----------
    M : int
        Points per reciprocal axis.
    X : ndarray, shape (M^d, d)
        Reduced coordinates in [-1/2, 1/2).
    f : ndarray, shape (M^d, nb)
        4 sin^2(pi x . n_R) (strain independent).
    half : ndarray of int
        One of each inversion pair x, -x (Lambda(x) = Lambda(-x)); ``mirror`` maps every point to its
        representative's position in ``half``.
    neighbours : ndarray of int, shape (M^d, 3^d - 1)
        The periodic grid's neighbours (diagonals included).
    allowed : ndarray of bool, shape (M^d,)
        Outside the keep-out region |k| < KEEP_OUT |b|_min (at rest) and not next to it.
    """

    M: int
    X: np.ndarray
    f: np.ndarray
    f_half: np.ndarray
    half: np.ndarray
    mirror: np.ndarray
    neighbours: np.ndarray
    allowed: np.ndarray
    kappa: float


@lru_cache(maxsize=8)
def _grid(M, d):
    """The model-independent part of a zone grid: X, the inversion pairs, the neighbour table (read-only)."""
    ax = (np.arange(M) - M // 2) / M
    idx = np.stack(np.meshgrid(*([np.arange(M)] * d), indexing="ij"), -1).reshape(-1, d)
    X = ax[idx]
    flat = np.ravel_multi_index(tuple(idx.T), (M,) * d)
    neg = np.ravel_multi_index(tuple(((2 * (M // 2) - idx) % M).T), (M,) * d)  # index of -x (mod 1)
    half, mirror = np.unique(np.minimum(flat, neg), return_inverse=True)
    shifts = [s for s in itertools.product((-1, 0, 1), repeat=d) if any(s)]
    nbr = np.stack([np.ravel_multi_index(tuple(((idx + np.array(s)) % M).T), (M,) * d) for s in shifts], -1)
    for a in (X, half, mirror, nbr):
        a.flags.writeable = False
    return X, half, mirror, nbr


@lru_cache(maxsize=32)
def zone(model, M=None) -> Zone:
    """The :class:`Zone` of ``model`` with M points per axis (default 32 in 2D, 16 in 3D), cached."""
    d = model.dim
    M = M or (32 if d == 2 else 16)
    X, half, mirror, nbr = _grid(M, d)
    b = model.reciprocal_vectors(0.0)
    kappa = KEEP_OUT * float(np.min(np.linalg.norm(b, axis=1)))
    out = np.linalg.norm(X @ b, axis=1) < kappa
    near = out | np.any(out[nbr], axis=1)
    f = 4 * np.sin(np.pi * (X @ model.bonds.n.T)) ** 2
    f_half = np.ascontiguousarray(f[half])
    for a in (f, f_half):
        a.flags.writeable = False
    return Zone(M=M, X=X, f=f, f_half=f_half, half=half, mirror=mirror, neighbours=nbr, allowed=~near,
                kappa=kappa * 0.999)


def _blocks(ba, gammas):
    """K_R at strains (n,), shape (n, nb, d, d)."""
    R, r, xi, _ = geometry(ba, gammas)
    _, dphi, ddphi, _ = ba.pair(xi)
    return blocks_from(R, r, np.asarray(dphi), np.asarray(ddphi))


def _grid_values(z, K):
    """lambda_min(Lambda(x)) on the zone grid for blocks K (n, nb, d, d), shape (n, nk) (half by inversion)."""
    n, nb, d, _ = K.shape
    Lh = z.f_half @ np.ascontiguousarray(np.swapaxes(K.reshape(n, nb, d * d), 0, 1)).reshape(nb, n * d * d)
    return screen_min(np.swapaxes(Lh.reshape(-1, n, d * d), 0, 1), d)[:, z.mirror]  # one GEMM, (n, nk)


def _soft_local_minima(z, s):
    """Indices of allowed grid points with s <= 0 that are local minima of s (a grid function), softest first."""
    cand = np.nonzero(z.allowed & (s <= 0))[0]
    if cand.size == 0:
        return cand
    ok = np.all(s[cand, None] <= s[z.neighbours[cand]], axis=1)
    c = cand[ok]
    return c[np.argsort(s[c])]


def _k2(model, gammas, X):
    """|x . b(gamma)|^2 of grid points X (nk, d) at strains (n,), shape (n, nk)."""
    s0 = model.primitive_vectors(0.0)
    F = model.loading.F(np.asarray(gammas, dtype=float))  # (n, d, d)
    B = 2 * np.pi * np.swapaxes(np.linalg.inv(np.einsum("ij,nkj->nik", s0, F)), 1, 2)  # reciprocal of s_i F^T
    K = X @ B
    return np.einsum("nkd,nkd->nk", K, K)


def _candidates(model, z, g, lam):
    """The soft grid minima of lambda_min at one strain, away from the keep-out region, softest first."""
    return _soft_local_minima(z, lam)[:16]


@dataclass(frozen=True)
class FiniteK:
    """The finite-k criterion on the loading path.

    Attributes
    ----------
    gamma : float or None
        Signed strain where an isolated wave vector goes soft (0.0: unstable at rest; None: not on the path).
    k, k_reduced : ndarray, shape (d,) or None
        The soft wave vector (lab, 1/d) and its reduced coordinates (in (-1/2, 1/2]).
    k_over_bmin : float or None
        |k| / min |b_i|.
    lambda_min_over_k2 : float or None
        lambda_min(Lambda(k)) / |k|^2 there (0 at the root; < 0 when unstable at rest).
    grid : int
        Points per reciprocal axis of the zone grid.
    """

    gamma: float | None
    k: np.ndarray | None = None
    k_reduced: np.ndarray | None = None
    k_over_bmin: float | None = None
    lambda_min_over_k2: float | None = None
    grid: int = 0



def _scan(model, z, grid):
    """Yield (index, candidates) for every strain of ``grid`` (signed, ascending |gamma|) with soft grid minima.

    A strain is certified without eigenvalues where Weyl's bound sum_R f_R ||K_R(gamma) - K_R(0)||_F
    stays below lambda_min at rest at every allowed grid point.
    """
    ba = bond_arrays(model)
    K0 = _blocks(ba, grid[:1])
    lam_ref = _grid_values(z, K0)[0]
    c = _candidates(model, z, grid[0], lam_ref)
    if c.size:
        yield 0, c
    free = z.allowed
    for j0 in range(1, len(grid), CHUNK):
        g = grid[j0:j0 + CHUNK]
        K = _blocks(ba, g)
        dK = np.linalg.norm((K - K0).reshape(len(g), K.shape[1], -1), axis=2)
        certified = np.all(lam_ref[free] - dK @ z.f[free].T > 0, axis=1)
        todo = np.nonzero(~certified)[0]
        if todo.size == 0:
            continue
        lam = _grid_values(z, K[todo])
        for t, row in zip(todo, lam):
            c = _candidates(model, z, g[t], row)
            if c.size:
                yield j0 + int(t), c


    return None
def _local(model, z, gamma, X, with_gamma=False):
    """lambda_min(Lambda(x)) at reduced points X (m, d), its gradient (m, d) and Hessian (m, d, d) in x.

    With ``with_gamma``, also d lambda/d gamma (m,) and d grad/d gamma (m, d) at fixed x (Hellmann-Feynman and
    the first-order change of the soft eigenvector). Phase factors f_R = 4 sin^2(pi x.n_R):
    f' = 4 pi sin(2 pi x.n) n, f'' = 8 pi^2 cos(2 pi x.n) n n^T.
    """
    from yieldphonon.numeric.dynmat import _dgamma_blocks, state

    st = state(bond_arrays(model), float(gamma))
    n = model.bonds.n.astype(float)
    K = st.K.reshape(len(n), -1)  # (nb, d*d)
    d = model.dim
    ph = 2 * np.pi * (X @ n.T)  # (m, nb)
    f = 4 * np.sin(0.5 * ph) ** 2
    f1 = 4 * np.pi * np.sin(ph)[:, :, None] * n  # (m, nb, d)
    f2 = 8 * np.pi**2 * np.cos(ph)[:, :, None, None] * (n[:, :, None] * n[:, None, :])  # (m, nb, d, d)
    m = len(X)
    nb = len(n)
    L = (f @ K).reshape(m, d, d)
    w, V = np.linalg.eigh(L)
    lam, v = w[:, 0], V[:, :, 0]
    D1 = (np.swapaxes(f1, 1, 2) @ K).reshape(m, d, d, d)  # (m, a, d, d): dLambda/dx_a
    D2 = (np.swapaxes(f2.reshape(m, nb, d * d), 1, 2) @ K).reshape(m, d, d, d, d)
    F1 = (D1 @ v[:, None, :, None])[..., 0] @ V  # (m, a, n): V_n . D1_a v
    g = F1[:, :, 0]
    den = lam[:, None] - w[:, 1:]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(den != 0, 1.0 / np.where(den != 0, den, 1.0), 0.0)
    vD2v = ((D2 @ v[:, None, None, :, None])[..., 0] * v[:, None, None, :]).sum(-1)  # (m, a, b)
    P = F1[:, :, 1:]
    H = vD2v + 2 * (P * inv[:, None, :]) @ np.swapaxes(P, 1, 2)
    if not with_gamma:
        return lam, g, H
    _, dK = _dgamma_blocks(st)
    dKf = dK.reshape(nb, -1)
    Lg = (f @ dKf).reshape(m, d, d)
    Q = ((Lg @ v[:, :, None])[..., 0][:, None, :] @ V)[:, 0]  # (m, n)
    lam_g = Q[:, 0]
    D1g = (np.swapaxes(f1, 1, 2) @ dKf).reshape(m, d, d, d)
    g_g = ((D1g @ v[:, None, :, None])[..., 0] * v[:, None, :]).sum(-1) + 2 * (P * (Q[:, 1:] * inv)[:, None, :]).sum(-1)
    return lam, g, H, lam_g, g_g


def _polish(model, z, gamma, X0, max_iter=40):
    """Newton in x on lambda_min(Lambda(x)) from every row of X0; (x (m, d), lambda (m,), valid (m,)).

    ``valid`` is False where the point reached is not an interior minimum: a start that runs into the
    keep-out radius, or one that ends on a saddle (a zone-boundary point is stationary by symmetry, a
    minimum or not; a flat direction, as along the soft line of a bond that has just opened, is allowed).
    """
    b = model.reciprocal_vectors(float(gamma))
    G = b @ b.T  # |k|^2 = x G x
    X = np.array(X0, dtype=float)
    m, d = X.shape
    valid = np.ones(m, dtype=bool)
    active = np.ones(m, dtype=bool)
    for _ in range(max_iter):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            break
        x = X[idx]
        lam, g, H = _local(model, z, gamma, x)
        H = 0.5 * (H + np.swapaxes(H, 1, 2))
        hmin = np.linalg.eigvalsh(H)[:, 0]
        scale = np.abs(H).reshape(len(idx), -1).max(axis=1) + 1e-300
        mu = np.maximum(0.0, -hmin) * 1.5 + 1e-12 * scale
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            step = -np.linalg.solve(H + mu[:, None, None] * np.eye(d), g[:, :, None])[..., 0]
            nrm = np.sqrt(np.einsum("md,md->m", step, step))
        lost = ~np.isfinite(nrm)  # a singular Newton system: this start is not an interior minimum
        valid[idx[lost]] = False
        step = np.where(lost[:, None], 0.0, step)
        step = np.where((nrm > 0.05)[:, None], step * (0.05 / np.where(nrm > 0.05, nrm, 1.0))[:, None], step)
        xn = x + step
        y = xn - np.round(xn)
        inside = np.sqrt(np.einsum("mi,ij,mj->m", y, G, y)) < z.kappa
        valid[idx[inside]] = False
        X[idx] = xn
        done = inside | ~np.isfinite(nrm) | (nrm < 1e-13)
        active[idx[done]] = False
    lam, _, H = _local(model, z, gamma, X)
    curv = np.linalg.eigvalsh(0.5 * (H + np.swapaxes(H, 1, 2)))
    valid &= curv[:, 0] >= -1e-5 * np.abs(curv).max(axis=1)
    return X, lam, valid


def _joint_root(model, z, lo, hi, x0, max_iter=30):
    """Newton in (gamma, x) on lambda_min = 0, grad_x lambda_min = 0 in the strain bracket; (gamma, x) or None."""
    a, b = sorted((lo, hi))
    g = 0.5 * (a + b)
    x = np.array(x0, dtype=float)
    for _ in range(max_iter):
        lam, grad, H, lg, gg = (v[0] for v in _local(model, z, g, x[None, :], with_gamma=True))
        step = bordered_newton_step(lam, grad, H, lg, gg)
        if step is None or np.linalg.norm(step[1:]) > 0.05:
            return None
        gn = g + step[0]
        if not a <= gn <= b:
            return None
        x = x + step[1:]
        if abs(step[0]) <= 2 * EPS * abs(gn) and np.linalg.norm(step[1:]) <= 1e-13:
            return gn, x
        g = gn
    return None


@logged
def finite_k_yield(model, M=None, at_rest_only=False, long_wave=None, until=None) -> FiniteK:
    """The finite-k criterion: the first strain where an isolated k away from 0 goes soft, and that k.

    A soft grid minimum is polished and followed back along the strain scan to where it is still
    positive, and its root is found there. One that turns into a saddle or runs into the keep-out
    radius on the way back is part of the long-wave valley (issue 17: fcc along the cube axes at
    h = 0.05 was reported at the keep-out radius, where the long waves are soft all the way to
    k = 0) and is passed over, as are the later strains' minima in the same place.

    Parameters
    ----------
    model : Model
    M : int, optional
        Zone grid points per axis.
    at_rest_only : bool
        Look at gamma = 0 only (a crystal unstable at rest by another criterion).
    long_wave : float, optional
        The long-wave yield strain, if known. More than 1e-6 past it, where the long-wave valley has spread
        out, a soft grid minimum whose segment to the keep-out radius is soft throughout (24 points) is that
        valley and is passed over at once, and the scan takes the regular strains only; nearer it, every one
        is followed back (a zone-boundary mode can soften together with the long waves where a bond opens,
        fcc at small h).
    until : float, optional
        Follow the path only up to |gamma| <= until (a failure later is not looked for).

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> r = finite_k_yield(Model("triangular", "hertz", h=0.65))
    >>> round(r.gamma, 6), round(r.k_over_bmin, 3)
    (0.152429, 0.319)
    """
    model = check_model(model)
    z = zone(model, M)
    grid = model.sense * scan_strains(model)
    rejected = np.zeros((0, model.dim))  # soft places of the long-wave valley (or saddles): not tried again

    def new(X) -> np.ndarray:  # (Lambda(x) = Lambda(-x) = Lambda(x + n): the same place up to inversion, periodicity)
        if len(rejected) == 0:
            return np.ones(len(X), dtype=bool)
        dm = np.abs((X[:, None, :] - rejected[None] + 0.5) % 1 - 0.5).max(axis=2)
        dp = np.abs((X[:, None, :] + rejected[None] + 0.5) % 1 - 0.5).max(axis=2)
        return np.minimum(dm, dp).min(axis=1) >= 0.1

    far = math.inf if long_wave is None else abs(long_wave) * (1 + 1e-6)
    if math.isfinite(far):  # past the long-wave yield point the regular strains only, not the dense ones near
        base = _base_strains(model.gamma_max, 41)  # openings (those resolve windows of the long-wave criterion)
        a = np.abs(grid)
        regular = base[np.minimum(np.searchsorted(base, a), len(base) - 1)] == a  # np.isin, without numpy.ma
        grid = grid[(a <= far) | regular]
    if until is not None:
        grid = grid[np.abs(grid) <= until]
    ba = bond_arrays(model)
    for i, cand in _scan(model, z, grid[:1] if at_rest_only else grid):
        cand = cand[new(z.X[cand])]
        if cand.size and abs(grid[i]) > far:
            keep = _separated(model, z, _blocks(ba, grid[i:i + 1])[0], z.X[cand])
            rejected = np.concatenate([rejected, z.X[cand][~keep]])
            cand = cand[keep]
        cand = cand[:4]
        if cand.size == 0:
            continue
        X, lam, valid = _polish(model, z, grid[i], z.X[cand])
        rejected = np.concatenate([rejected, z.X[cand][~valid]])
        order = np.argsort(np.where(valid, lam, np.inf))
        X, lam = X[order][valid[order]], lam[order][valid[order]]
        if i == 0 and len(X):
            return _result(model, z, 0.0, X[0], float(lam[0]))
        if at_rest_only:
            break
        for x in X[new(X)]:
            out = _onset(model, z, grid, i, x)
            if out is not None:
                return _result(model, z, float(out[0]), out[1], 0.0)
            rejected = np.concatenate([rejected, x[None]])
    return FiniteK(None, grid=z.M)


def _separated(model, z, K, X):
    """For rows of X (m, d): is lambda_min > 0 somewhere on the segment from the keep-out radius to x (24 points
    along the same direction of k; K the blocks (nb, d, d) at the strain)?"""
    b = model.reciprocal_vectors(0.0)
    kn = np.linalg.norm(X @ b, axis=1)
    t0 = np.minimum(z.kappa / np.maximum(kn, 1e-300), 1.0)[:, None, None]
    t = np.linspace(0.0, 1.0, 24)[None, :, None]
    f = 4 * np.sin(np.pi * ((X[:, None, :] * (t0 + (1 - t0) * t)) @ model.bonds.n.T)) ** 2  # (m, 24, nb)
    d = model.dim
    lam = screen_min(f @ K.reshape(len(K), d * d), d)
    return np.any(lam[:, :-1] > 0, axis=1)


def _tracked(model, z, g, x):
    """The polished minimum at strain g from x: (lambda, or None if it is not an interior minimum, x)."""
    Xp, lp, ok = _polish(model, z, g, x[None, :])
    return (float(lp[0]) if ok[0] else None), Xp[0]


def _onset(model, z, grid, i, x):
    """(gamma, x) where the soft minimum found at grid[i] reaches 0, following it back; None if it is lost.

    The value at the fixed point x along the earlier strains (one batch) predicts the last scan strain
    where it is still positive; the polished minimum is checked there and one strain on (it must be a
    valid minimum near x, positive, then soft), else the scan is walked back strain by strain.
    """
    lam_x = _fixed(model, x, grid[:i])
    pos = np.nonzero(lam_x > 0)[0]
    j = int(pos[-1]) if pos.size else 0
    v, x_lo = _tracked(model, z, grid[j], x)
    if j + 1 < i:
        v1, x1 = _tracked(model, z, grid[j + 1], x)
        if v1 is None or v1 > 0 or np.abs(x1 - x).max() > 0.1:
            j = i - 1  # the prediction did not hold: walk back
            v, x_lo = _tracked(model, z, grid[j], x)
    steps = 0
    while v is not None and v <= 0 and j > 0 and steps < WALK_BACK:
        j, steps = j - 1, steps + 1
        v, x_lo = _tracked(model, z, grid[j], x_lo)
    if v is None or v <= 0 or np.abs(x_lo - x).max() > 0.1:
        return None
    lo, hi = grid[j], grid[j + 1]
    out = _joint_root(model, z, lo, hi, x)
    if out is not None:
        return out
    state = {"x": x, "lost": False}

    def f(g) -> tuple[float, np.ndarray]:
        v, xn = _tracked(model, z, g, state["x"])
        if v is None or np.abs(xn - state["x"]).max() > 0.05:  # lost: it left its valley
            state["lost"] = True
            return -1.0, xn  # stop: a value <= 0 shrinks the bracket; the result is discarded
        state["x"] = xn
        return v, xn

    g, _, _ = bracketed_root(f, lo, hi, method="finite-k onset")
    return None if state["lost"] else (g, state["x"])


def _fixed(model, x, gammas):
    """lambda_min(Lambda(x)) at one reduced point x for strains (n,), shape (n,)."""
    K = _blocks(bond_arrays(model), np.asarray(gammas, dtype=float))
    f = 4 * np.sin(np.pi * (model.bonds.n @ x)) ** 2
    d = model.dim
    return screen_min(np.einsum("b,gbk->gk", f, K.reshape(len(K), len(f), d * d)), d)


def _result(model, z, g, x, lam) -> FiniteK:
    x = x - np.round(x)
    b = model.reciprocal_vectors(g)
    k = x @ b
    return FiniteK(gamma=float(g), k=k, k_reduced=x, k_over_bmin=float(np.linalg.norm(k) / np.min(np.linalg.norm(b, axis=1))),
                   lambda_min_over_k2=lam, grid=z.M)


def finite_k_curve(model, gammas, M=None) -> np.ndarray:
    """The lowest allowed grid local minimum of lambda_min(Lambda(k)) at each strain (inf where there is none), (n,)."""
    z = zone(model, M)
    g = np.asarray(gammas, dtype=float)
    lam = _grid_values(z, _blocks(bond_arrays(model), g))
    out = []
    for row in lam:
        mins = z.allowed & np.all(row[:, None] <= row[z.neighbours], axis=1)
        out.append(float(row[mins].min()) if np.any(mins) else np.inf)
    return np.array(out)
