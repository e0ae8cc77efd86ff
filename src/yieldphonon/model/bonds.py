r"""The bond set: every lattice vector that can come inside the cutoff on the strain path.

For a Bravais lattice with primitive vectors a_i (unit nearest-neighbour
distance) at spacing a, oriented by Q and loaded by F(gamma) = I + gamma G,
the bond to the neighbour at integer coordinates n is

    R(gamma) = a F(gamma) e,   e = Q (n_i a_i),

and |R|^2 = a^2 |e|^2 (1 + w), w = lin gamma + quad gamma^2 with
lin = 2 e.Ge / |e|^2, quad = |Ge|^2 / |e|^2. Each pair +-R is kept once
(first nonzero n_i positive): the dynamical matrix sums
4 sin^2(k.R/2) K_R over these pairs.

A bond belongs to the set if |R(gamma)| < r_c for some gamma in
[-gamma_max, gamma_max]: contacts that open and close along the path keep
their switch. The gap r_c - |R| is computed as

    (r_c - a) - a (|e| - 1) - a |e| w / (1 + sqrt(1 + w)),

with r_c - a = h exactly for a contact at spacing (1 - h) d and |e| - 1 from
the exact Gram matrix, so no term cancels (the overlap of a contact keeps full
relative accuracy down to h = 1e-12).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.model.values import read_only

__all__ = ["BondSet", "enumerate_bonds", "MAX_BONDS", "MAX_CUTOFF_RATIO"]

MAX_BONDS = 4000
"""Most bond pairs a model may have (a cutoff of ~6 spacings in 3D)."""
MAX_CUTOFF_RATIO = 1000.0
"""Largest cutoff / spacing accepted (beyond, the bond set could not be enumerated)."""


@dataclass(frozen=True, eq=False)
class BondSet:
    """The bonds of a model (one of each +-pair), numeric arrays.

    Attributes
    ----------
    n : ndarray of int, shape (nb, dim)
        Coordinates in the primitive basis.
    e : ndarray, shape (nb, dim)
        Lab-frame vectors at gamma = 0 in units of the spacing (Q n_i a_i).
    norm : ndarray, shape (nb,)
        |e|.
    norm_minus_one : ndarray, shape (nb,)
        |e| - 1 without cancellation.
    Ge : ndarray, shape (nb, dim)
        G e.
    lin, quad : ndarray, shape (nb,)
        w(gamma) = lin gamma + quad gamma^2 = |R(gamma)|^2 / |R(0)|^2 - 1.
    """

    n: np.ndarray
    e: np.ndarray
    norm: np.ndarray
    norm_minus_one: np.ndarray
    Ge: np.ndarray
    lin: np.ndarray
    quad: np.ndarray

    def __len__(self):
        return self.n.shape[0]

    @property
    def dim(self):
        return self.n.shape[1]


def _w_min(lin, quad, gmax):
    """min over |gamma| <= gmax of w = lin gamma + quad gamma^2 (quad >= 0)."""
    cands = [lin * gmax + quad * gmax**2, -lin * gmax + quad * gmax**2, np.zeros_like(lin)]
    with np.errstate(divide="ignore", invalid="ignore"):
        g0 = np.where(quad > 0, -lin / (2 * np.where(quad > 0, quad, 1.0)), 0.0)
    inside = np.abs(g0) <= gmax
    cands.append(np.where(inside, lin * g0 + quad * g0**2, np.inf))
    return np.min(np.stack(cands), axis=0)


def enumerate_bonds(lattice, Q, G, spacing, cutoff, gamma_max) -> BondSet:
    """All bond pairs with |R(gamma)| < cutoff for some |gamma| <= gamma_max.

    Parameters
    ----------
    lattice : Lattice
    Q : ndarray, shape (dim, dim)
        Orientation (lab = Q crystal).
    G : ndarray, shape (dim, dim)
        Loading direction, F = I + gamma G.
    spacing : float
        a, the nearest-neighbour distance at gamma = 0 (units d).
    cutoff : float
        r_c (units d).
    gamma_max : float

    Returns
    -------
    BondSet
        Sorted by |e|, then by n.
    """
    dim = lattice.dim
    ratio = cutoff / spacing if spacing > 0 else math.inf
    if not (math.isfinite(ratio) and ratio <= MAX_CUTOFF_RATIO):
        raise ParameterError("spacing", f"spacing {spacing:g} d is too small for the cutoff {cutoff:g} d (at most "
                                        f"{MAX_CUTOFF_RATIO:g} spacings: a bond set of at most {MAX_BONDS} pairs)")
    # |R| = a |F e| >= a s_min(F) |e|: a bond inside the cutoff has |e| < L = r_c / (a min_gamma s_min(F)). s_min
    # over the whole path: on a grid, less the most it can drop between grid points (Weyl: |d s_min / d gamma| <= |G|)
    smin_F = _smin_path(G.tobytes(), dim, gamma_max)
    if smin_F <= 1e-6:
        raise ParameterError("gamma_max", f"the loading F(gamma) becomes singular for |gamma| <= {gamma_max:g}")
    L = cutoff / (spacing * smin_F) * (1 + 1e-9)
    # e = M n with M = Q A^T, so n_i = (M^-1 e)_i and |n_i| <= |row i of M^-1| |e| < |row i of M^-1| L: the exact
    # box for any basis, however skewed (a reduced basis, as Lattice.custom gives, keeps it small)
    rows, cell = _box_rows(lattice, Q.tobytes())
    nmax_i = tuple(int(math.floor(L * x * (1 + 1e-9))) + 1 for x in rows)
    est = math.prod(2 * n + 1 for n in nmax_i)
    vol_est = ratio**dim * (math.pi if dim == 2 else 4 * math.pi / 3) / cell / smin_F**dim
    if vol_est / 2 > MAX_BONDS or est > 50 * MAX_BONDS * 8:
        raise ParameterError("potential", f"cutoff {cutoff:g} d at spacing {spacing:g} d gives about {vol_est / 2:.0f} "
                                          f"bond pairs (at most {MAX_BONDS})")
    key = (lattice, Q.tobytes(), G.tobytes(), gamma_max, nmax_i)
    t = _candidates(*key)["t"]
    # |R| >= a t_i over the path, t_i = |e_i| sqrt(1 + min w_i), ascending: the bond set at any spacing is a
    # prefix of the box's candidates (monotone: a t_i < r_c (1 + 1e-12) holds for every i below some count)
    count = int(np.count_nonzero(spacing * t < cutoff * (1 + 1e-12)))
    if count > MAX_BONDS:
        raise ParameterError("potential", f"{count} bond pairs inside the cutoff (at most {MAX_BONDS})")
    if count == 0:
        raise ParameterError("spacing", f"no contact: no neighbour comes within the cutoff {cutoff:g} d at spacing "
                                        f"{spacing:g} d for |gamma| <= {gamma_max:g}")
    return _prefix(*key, count)


@lru_cache(maxsize=256)
def _prefix(lattice, Q_bytes, G_bytes, gamma_max, nmax_i, count) -> BondSet:
    """The bond set of the first ``count`` candidates by t, sorted by |e|, then by n (cached, read-only: a
    sweep over h or potentials shares it)."""
    c = _candidates(lattice, Q_bytes, G_bytes, gamma_max, nmax_i)
    idx = c["order"][:count]
    ns, norm2 = c["n"][idx], c["norm2"][idx]
    idx = idx[np.lexsort(tuple(ns[:, i] for i in reversed(range(lattice.dim))) + (np.round(norm2, 12),))]
    arrays = {"n": c["n"][idx], "e": c["e"][idx], "norm": np.sqrt(c["norm2"][idx]), "norm_minus_one": c["nm1"][idx],
              "Ge": c["Ge"][idx], "lin": c["lin"][idx], "quad": c["quad"][idx]}
    return BondSet(**{k: read_only(v) for k, v in arrays.items()})


@lru_cache(maxsize=256)
def _box_rows(lattice, Q_bytes):
    """(|row i of (Q A^T)^-1| for each i, |det A|): the search box's half-widths per unit |e|, the cell volume."""
    dim = lattice.dim
    A = lattice.primitive
    Minv = np.linalg.inv(np.frombuffer(Q_bytes).reshape(dim, dim) @ A.T)
    return tuple(float(np.linalg.norm(Minv[i])) for i in range(dim)), abs(float(np.linalg.det(A)))


@lru_cache(maxsize=16)
def _smin_path(G_bytes, dim, gamma_max):
    """min over |gamma| <= gamma_max of the smallest singular value of F = I + gamma G, from below.

    On a grid of 41 strains, less the most it can drop between grid points (Weyl: |d s_min / d gamma| <= |G|).
    """
    G = np.frombuffer(G_bytes).reshape(dim, dim)
    gs = np.linspace(-gamma_max, gamma_max, 41)
    smin = float(np.linalg.svd(np.eye(dim) + gs[:, None, None] * G, compute_uv=False)[:, -1].min())
    return smin - 0.5 * (gs[1] - gs[0]) * float(np.linalg.norm(G, 2))


@lru_cache(maxsize=256)
def _candidates(lattice, Q_bytes, G_bytes, gamma_max, nmax_i):
    """Every lattice vector n of the search box (one of each +-pair) with what does not depend on the spacing.

    e = Q (n_i a_i), |e|^2 exactly, |e| - 1, G e, lin, quad, the minimum of w over the path and the lower
    bound t = |e| sqrt(1 + min w) of |R| / a (``t`` ascending, ``order`` the candidates in that order), as
    arrays (cached: a sweep over h or over potentials rebuilds the same box). Read-only.
    """
    dim = lattice.dim
    Q = np.frombuffer(Q_bytes).reshape(dim, dim)
    G = np.frombuffer(G_bytes).reshape(dim, dim)
    ns = np.array([n for n in itertools.product(*(range(-m, m + 1) for m in nmax_i)) if any(n)], dtype=np.int64)
    first = ns[np.arange(ns.shape[0]), np.argmax(ns != 0, axis=1)]  # one of each pair: first nonzero positive
    ns = ns[first > 0]
    e = (ns @ lattice.primitive) @ Q.T
    out = {"n": ns, "e": e}
    norm2 = lattice.norm2(ns)
    Ge = e @ G.T
    out.update(Ge=Ge, norm2=norm2, nm1=lattice.norm_minus_one(ns), lin=2 * np.einsum("bi,bi->b", e, Ge) / norm2,
               quad=np.einsum("bi,bi->b", Ge, Ge) / norm2)
    out["wmin"] = _w_min(out["lin"], out["quad"], gamma_max)
    t = np.sqrt(norm2) * np.sqrt(np.maximum(1 + out["wmin"], 0.0))  # |R| >= a t on the path
    out["order"] = np.argsort(t, kind="stable")
    out["t"] = t[out["order"]]
    for v in out.values():
        read_only(v)
    return out
