r"""The criteria of a crystal with a basis away from k = 0: finite-k over the zone and the periodic crystal's yield.

Both are on the relaxed path (:class:`~yieldphonon.numeric.basis.track.PathTrack`) and look at every branch
of D(k) (:func:`~yieldphonon.numeric.basis.dynmat.dynamical_matrix`, n_sites d of them): the lowest eigenvalue
lambda_min(D(k)) = min omega^2.

``finite-k``
    As for Bravais (:mod:`~yieldphonon.numeric.finite_k`): an *isolated* wave vector of the zone goes soft,
    lambda_min(D(k)) <= 0 at a local minimum with |k| > KEEP_OUT |b|_min separated from the long-wave
    valley (lambda_min > 0 somewhere on the segment from the keep-out radius to k along k: past the long-wave
    yield point the valley spreading from k = 0 is the long-wave criterion's, never reported here).
``lattice`` (the N x N x N crystal, N x N in 2D)
    The first strain where an eigenvalue of D(k) at a commensurate k = sum_i (m_i / N_i) b_i goes negative,
    other than the d acoustic zeros at k = 0 (the optical ones at k = 0 count: a periodic crystal of any size
    has the zone-centre shuffle; where the relaxed path ends at the optical instability before anything else
    fails, the crystal yields there). The Bravais analogue is :func:`~yieldphonon.numeric.lattice.lattice_yield`.

How it works
------------
Reduced coordinates x (k = x . b(gamma), b reciprocal to the deformed primitive vectors; x in [-1/2, 1/2)^d,
half the grid by D(-k) = conj D(k)). At every scan strain, the M^d grid's lambda_min in one batch; its lowest
local minima outside the keep-out region (and not next to it) are polished by Newton's method in x with
central-difference gradient and Hessian (step 1e-4: the minimum's value is second order in the error of x),
all candidates in one batch, and kept if separated (24 points on the segment). The first strain with a kept
minimum <= 0 and the one before bracket the root, solved by :func:`~yieldphonon.numeric.roots.bracketed_root`
on the minimum followed by re-polishing from the last x. The periodic crystal: the commensurate set's
lambda_min at every scan strain in one batch per strain, then the same root solver. Units d = m = kappa = 1;
k includes 2 pi.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from yieldphonon.numeric.basis.dynmat import dynamical_matrix
from yieldphonon.numeric.finite_k import KEEP_OUT, _grid
from yieldphonon.numeric.roots import bracketed_root

__all__ = ["KEEP_OUT", "FiniteKRoot", "LatticeRoot", "finite_k_root", "lattice_root", "lowest", "reciprocal"]

FD_STEP = 1e-4
"""Central-difference step in reduced coordinates for the polish."""
N_CANDIDATES = 6
N_SEGMENT = 24
WALK_BACK = 6
"""Scan strains a soft minimum is followed back (as for Bravais), times STRIDE."""
STRIDE = 2
"""The grid is screened at every STRIDE-th scan strain (the walk back visits every one)."""


def reciprocal(model, gamma) -> np.ndarray:
    """b_i (rows) reciprocal to the deformed primitive vectors, b_i . a_j = 2 pi delta_ij, shape (d, d), units 1/d."""
    return 2 * np.pi * np.linalg.inv(model.primitive_vectors(gamma)).T


def lowest(st, K) -> np.ndarray:
    """lambda_min(D(k)) (the lowest omega^2 over all branches) at Cartesian k (..., d), shape (...)."""
    K = np.asarray(K, dtype=float)
    D = dynamical_matrix(st, K.reshape(-1, K.shape[-1]))
    w = np.linalg.eigvalsh(D)[:, 0]
    return w.reshape(K.shape[:-1])


@dataclass(frozen=True)
class FiniteKRoot:
    """Where an isolated zone phonon goes soft.

    Attributes
    ----------
    gamma : float or None
        Signed strain (0.0: unstable at rest; None: none on the relaxed path).
    k, k_reduced : ndarray, shape (d,), or None
        The soft wave vector (lab frame, 1/d) and its reduced coordinates in [-1/2, 1/2).
    k_over_bmin : float or None
    grid : int
    reach : float
        |gamma| up to which the relaxed path was searched.
    """

    gamma: float | None
    k: np.ndarray | None
    k_reduced: np.ndarray | None
    k_over_bmin: float | None
    grid: int
    reach: float


def _fold(X):
    return X - np.floor(X + 0.5)


def _polish(st, b, X0, max_iter=25):
    """Newton in x from every row of X0 (m, d) at once (central differences); (X (m, d), lambda_min (m,))."""
    X = np.array(X0, dtype=float)
    m, d = X.shape
    h = FD_STEP
    E = np.eye(d)
    pairs = [(i, j) for i in range(d) for j in range(i + 1, d)]
    offs = [np.zeros(d)] + [s * h * E[i] for i in range(d) for s in (1, -1)]
    offs += [h * (s1 * E[i] + s2 * E[j]) for i, j in pairs for s1 in (1, -1) for s2 in (1, -1)]
    O = np.array(offs)  # (n_off, d)
    active = np.ones(m, dtype=bool)
    for _ in range(max_iter):
        idx = np.nonzero(active)[0]
        if idx.size == 0:
            break
        P = X[idx][:, None, :] + O[None]  # (ma, n_off, d)
        f = lowest(st, P @ b)
        f0 = f[:, 0]
        g = np.stack([(f[:, 1 + 2 * i] - f[:, 2 + 2 * i]) / (2 * h) for i in range(d)], -1)
        H = np.empty((len(idx), d, d))
        for i in range(d):
            H[:, i, i] = (f[:, 1 + 2 * i] + f[:, 2 + 2 * i] - 2 * f0) / h**2
        base = 1 + 2 * d
        for n, (i, j) in enumerate(pairs):
            pp, pm, mp, mm = (f[:, base + 4 * n + t] for t in range(4))
            H[:, i, j] = H[:, j, i] = (pp - pm - mp + mm) / (4 * h * h)
        step = np.zeros((len(idx), d))
        for r in range(len(idx)):
            w, V = np.linalg.eigh(H[r])
            if w[0] > 0:
                step[r] = -V @ ((V.T @ g[r]) / w)
            else:  # not convex here: a gradient step, scaled by the largest curvature
                step[r] = -g[r] / max(abs(w).max(), 1e-300)
        nrm = np.linalg.norm(step, axis=1)
        step = np.where((nrm > 0.05)[:, None], step * (0.05 / np.maximum(nrm, 1e-300))[:, None], step)
        X[idx] = X[idx] + step
        active[idx[nrm < 1e-9]] = False
    X = _fold(X)
    return X, lowest(st, X @ b)


def _separated(st, b, X, kappa):
    """Whether lambda_min > 0 somewhere on the segment from the keep-out radius to k = x . b along k, per row."""
    K = X @ b
    kn = np.linalg.norm(K, axis=1)
    t = np.linspace(0.0, 1.0, N_SEGMENT)
    rad = kappa + (kn[:, None] - kappa) * t[None, :]  # (m, n)
    P = (K / kn[:, None])[:, None, :] * rad[..., None]
    return np.any(lowest(st, P) > 0, axis=1)


class _Zone:
    def __init__(self, model, M):
        d = model.dim
        self.M = M
        X, half, mirror, nbr = _grid(M, d)
        self.X, self.half, self.mirror, self.nbr = X, half, mirror, nbr
        b0 = reciprocal(model, 0.0)
        self.kappa = KEEP_OUT * float(np.min(np.linalg.norm(b0, axis=1)))
        out = np.linalg.norm(X @ b0, axis=1) < self.kappa
        self.allowed = ~(out | np.any(out[nbr], axis=1))

    def minima(self, st, b, n):
        """The n lowest allowed grid local minima of lambda_min (reduced coordinates (k, d))."""
        vh = lowest(st, self.X[self.half] @ b)
        v = vh[self.mirror]
        loc = np.all(v[:, None] <= v[self.nbr], axis=1) & self.allowed
        idx = np.nonzero(loc)[0]
        idx = idx[np.argsort(v[idx])]
        keep: list[int] = []
        for i in idx:  # one of each pair x, -x
            if any(self.mirror[i] == self.mirror[j] for j in keep):
                continue
            keep.append(int(i))
            if len(keep) == n:
                break
        return self.X[keep]


def _grid_soft(model, z, st, n=N_CANDIDATES):
    """The grid's lowest allowed local minima at a state: (values (m,), x (m, d)), ascending."""
    b = reciprocal(model, st.gamma)
    X0 = z.minima(st, b, n)
    if len(X0) == 0:
        return np.zeros(0), X0
    return lowest(st, X0 @ b), X0


def _soft(model, z, st, X0=None, n=N_CANDIDATES):
    """(value, x) of the lowest separated polished local minimum at a state (inf, None if there is none), from
    the grid's minima or from the starts X0 (m, d)."""
    b = reciprocal(model, st.gamma)
    if X0 is None:
        X0 = z.minima(st, b, n)
    if len(X0) == 0:
        return math.inf, None
    X, w = _polish(st, b, X0)
    ok = np.linalg.norm(X @ b, axis=1) > z.kappa * 0.999
    ok &= _separated(st, b, X, z.kappa)
    if not ok.any():
        return math.inf, None
    j = int(np.argmin(np.where(ok, w, np.inf)))
    return float(w[j]), X[j]


def finite_k_root(track, M=None) -> FiniteKRoot:
    """The first strain on the relaxed path where an isolated zone phonon (any branch) goes soft.

    Parameters
    ----------
    track : PathTrack
    M : int, optional
        Zone grid points per reciprocal axis (default 32 in 2D, 12 in 3D).

    Notes
    -----
    The grid is screened at every scan strain; where its lowest allowed local minimum is within a margin of 0
    (a tenth of lambda_max at rest, times the grid spacing squared), the minima are polished, and from the first
    strain with a separated polished minimum <= 0 the polished minimum is followed back (at most WALK_BACK scan
    strains) to the last strain where it is > 0: the bracket.
    """
    model = track.model
    d = model.dim
    M = int(M or (32 if d == 2 else 12))
    z = _Zone(model, M)
    st0 = track.states[0]
    top = float(np.abs(np.linalg.eigvalsh(dynamical_matrix(st0, (z.X[z.half] @ reciprocal(model, 0.0))[:64]))).max())
    margin = 0.1 * top / M**2
    n = len(track.states)
    for i in sorted(set(range(0, n, STRIDE)) | {n - 1}):
        st = track.states[i]
        gv, gx = _grid_soft(model, z, st)
        if gv.size == 0 or gv[0] > margin:
            continue
        w, x = _soft(model, z, st, gx)
        if x is None or w > 0:
            continue
        if i == 0:
            return _fk(model, 0.0, x, M, track.reach)
        j, xj, wj = i, x, w  # follow the soft minimum back while it stays soft
        while j > 0 and wj <= 0 and i - j < WALK_BACK * STRIDE:
            wp, xp = _soft(model, z, track.states[j - 1], xj[None, :])
            if xp is None:
                break
            j, xj, wj = j - 1, xp, wp
        if wj <= 0:
            if j == 0:
                return _fk(model, 0.0, xj, M, track.reach)
            continue  # a soft region that did not start at an isolated minimum: not this criterion's
        last = [xj]

        def f(g, last=last):
            s_ = track.state(g)
            v, xx = _soft(model, z, s_, last[0][None, :])
            if xx is None:
                return math.inf, last[0]
            last[0] = xx
            return v, xx

        hi_g = float(track.gammas[j + 1])
        vhi, xhi = f(hi_g)
        if not vhi <= 0:
            vhi, xhi = (w, x) if j + 1 == i else (vhi, xhi)
        if not vhi <= 0:
            continue
        last[0] = xj
        g, vr, xr = bracketed_root(f, float(track.gammas[j]), hi_g, (wj, xj), (vhi, xhi),
                                   method="finite-k criterion of a crystal with a basis")
        if not abs(vr) <= 1e-6 * top:  # the bracket closed on a jump: the minimum appeared soft (it split off a
            continue  # soft region connected to k = 0 as it grew), not an isolated mode that softens
        return _fk(model, float(g), np.asarray(xr if xr is not None else last[0]), M, track.reach)
    return FiniteKRoot(None, None, None, None, M, track.reach)


def _fk(model, g, x, M, reach):
    b = reciprocal(model, g)
    k = x @ b
    return FiniteKRoot(g, k, x, float(np.linalg.norm(k) / np.min(np.linalg.norm(b, axis=1))), M, reach)


# ------------------------------------------------------------------------------------------ the periodic crystal
@dataclass(frozen=True)
class LatticeRoot:
    """The yield strain of the periodic N_1 x ... x N_d crystal on the relaxed path.

    Attributes
    ----------
    gamma : float or None
        Signed strain (0.0: unstable at rest; None: no yield on the relaxed path).
    cells : tuple of int
    k_soft : ndarray, shape (n, d)
        The soft commensurate wave vectors (lab frame, 1/d; k = 0 for the zone-centre optical mode).
    m_soft : ndarray of int, shape (n, d)
        Their integer coordinates m_i (k = sum_i (m_i / N_i) b_i).
    optical : bool
        The relaxed path ends at the zone-centre optical instability and the crystal yields there.
    """

    gamma: float | None
    cells: tuple
    k_soft: np.ndarray
    m_soft: np.ndarray
    optical: bool = False


def _commensurate(cells):
    m = np.array(list(itertools.product(*(range(n) for n in cells))), dtype=np.int64)
    x = _fold(m / np.array(cells, dtype=float))
    return m, x


def _kset_values(st, b, x, d):
    """Per k of the set, the lowest eigenvalue that counts (at k = 0 the (d+1)-th: the acoustic zeros excluded)."""
    D = dynamical_matrix(st, x @ b)
    w = np.linalg.eigvalsh(D)
    at0 = np.all(x == 0, axis=1)
    out = w[:, 0].copy()
    out[at0] = w[at0, d] if w.shape[1] > d else np.inf
    return out, float(np.abs(w).max())


def lattice_root(track, N=6) -> LatticeRoot:
    """The yield strain of the periodic crystal of N cells along every primitive vector (or a tuple of N_i)."""
    model = track.model
    d = model.dim
    cells = tuple(int(n) for n in (np.broadcast_to(np.asarray(N, dtype=int), (d,))))
    m, x = _commensurate(cells)

    def f(g):
        st = track.state(g)
        v, _ = _kset_values(st, reciprocal(model, g), x, d)
        return float(v.min()), v

    vals, tops = [], []
    for st in track.states:
        v, top = _kset_values(st, reciprocal(model, st.gamma), x, d)
        vals.append(float(v.min()))
        tops.append(top)
        if vals[-1] <= 0:
            break
    if not vals[0] > 1e-12 * tops[0]:
        return _lat(model, track, 0.0, cells, m, x)
    if vals[-1] > 0:
        if track.optical is not None:
            g = track.optical.gamma
            return LatticeRoot(float(g), cells, np.zeros((1, d)), np.zeros((1, d), dtype=np.int64), optical=True)
        return LatticeRoot(None, cells, np.zeros((0, d)), np.zeros((0, d), dtype=np.int64))
    i = len(vals) - 1
    g, _, _ = bracketed_root(f, float(track.gammas[i - 1]), float(track.gammas[i]), (vals[i - 1], None),
                             (vals[i], None), method="periodic crystal with a basis (regula falsi on min_k lambda_min)")
    return _lat(model, track, float(g), cells, m, x)


def _lat(model, track, g, cells, m, x):
    st = track.state(g)
    b = reciprocal(model, g)
    v, top = _kset_values(st, b, x, model.dim)
    sel = v <= v.min() + 1e-9 * top
    return LatticeRoot(g, cells, x[sel] @ b, m[sel])
