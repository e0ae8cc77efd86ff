r"""The bond set of a crystal with a basis: every (site p in cell 0, site q in cell n) pair that can interact.

For sites p, q at fractional positions f_p, f_q of the cell a_i, the bond from
(p, 0) to (q, n) has the reference vector (lab frame, units of the spacing a)

    e = Q ((n_i + f_q,i - f_p,i) a_i),

and under the affine loading F(gamma) = I + gamma G with internal shifts s_p
(lab frame, units d) of the sublattices

    R = a F(gamma) e + (s_q - s_p).

Each interacting pair is kept once: p < q for every n, and for p = q (the
Bravais bonds of one sublattice) the first nonzero n_i positive, exactly as
:func:`~yieldphonon.model.bonds.enumerate_bonds` (a 1-site basis gives the
same bonds). A bond belongs to the set if |a F e| < r_c,pq for some |gamma| <=
gamma_max, with the pair's cutoff r_c,pq = r_c + d_pq - d: the internal shifts
are not known when the set is built, so a basis of several sites keeps every
bond with |a F e| < r_c,pq + skin (:data:`SKIN` d; out-of-range bonds contribute
nothing), and the relaxation refuses shifts with |s_q - s_p| >= skin, so no
bond outside the set can come inside its cutoff (|R| >= |a F e| - |ds|). A
1-site basis has no internal shifts and no skin.

The gap of a bond at s = 0 is written as in the Bravais case without
cancellation,

    xi = (r_c,pq - a d_pq) - a (|e| - d_pq) - a |e| w / (1 + sqrt(1 + w)),

with r_c,pq - a d_pq = (r_c - a) + (d_pq - 1)(1 - a) (h d_pq for a contact
at spacing (1 - h) d), |e|^2 exact on the cell's rational Gram matrix (the
positions are exact fractions) and d_pq^2 exact where it is rational, so a
touching pair has |e| - d_pq = 0 exactly.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.model.bonds import (
    MAX_BONDS,
    MAX_CUTOFF_RATIO,
    _box_rows,
    _smin_path,
    _w_min,
)
from yieldphonon.model.values import read_only

__all__ = ["SKIN", "BasisBondSet", "enumerate_basis_bonds"]

SKIN = 0.5
"""Margin (units d) of the bond set of a basis with several sites: the largest relative shift |s_q - s_p| allowed."""


@dataclass(frozen=True, eq=False)
class BasisBondSet:
    """The bonds of a basis model (one of each pair), numeric arrays; nb bonds.

    Attributes
    ----------
    p, q : ndarray of int, shape (nb,)
        The sites the bond joins: p in cell 0, q in cell n.
    n : ndarray of int, shape (nb, dim)
        The cell of q.
    e : ndarray, shape (nb, dim)
        Lab-frame reference vectors at gamma = 0, s = 0, units of the spacing.
    norm : ndarray, shape (nb,)
        |e|.
    ell : ndarray, shape (nb,)
        d_pq, the pair's contact diameter (units d).
    norm_minus_ell : ndarray, shape (nb,)
        |e| - d_pq without cancellation.
    cutoff : ndarray, shape (nb,)
        r_c,pq = r_c + d_pq - 1 (units d).
    Ge : ndarray, shape (nb, dim)
    lin, quad : ndarray, shape (nb,)
        w(gamma) = lin gamma + quad gamma^2 = |F e|^2 / |e|^2 - 1.
    skin : float
        Relative shifts |s_q - s_p| below it keep every interacting bond in the set (units d).
    """

    p: np.ndarray
    q: np.ndarray
    n: np.ndarray
    e: np.ndarray
    norm: np.ndarray
    ell: np.ndarray
    norm_minus_ell: np.ndarray
    cutoff: np.ndarray
    Ge: np.ndarray
    lin: np.ndarray
    quad: np.ndarray
    skin: float = 0.0

    def __len__(self):
        return self.p.shape[0]

    @property
    def dim(self):
        return self.e.shape[1]


def enumerate_basis_bonds(blat, Q, G, spacing, cutoff, gamma_max) -> BasisBondSet:
    """All site pairs with |a F(gamma) e| < r_c,pq for some |gamma| <= gamma_max.

    Parameters
    ----------
    blat : BasisLattice
    Q : ndarray, shape (dim, dim)
        Orientation (lab = Q crystal).
    G : ndarray, shape (dim, dim)
        Loading direction, F = I + gamma G.
    spacing : float
        a (units d).
    cutoff : float
        r_c of the potential (units d); a pair's is r_c + d_pq - 1.
    gamma_max : float

    Returns
    -------
    BasisBondSet
        Sorted by (p, q, |e|, n).
    """
    return _enumerate(blat, Q.tobytes(), G.tobytes(), float(spacing), float(cutoff), float(gamma_max))


@lru_cache(maxsize=128)
def _enumerate(blat, Q_bytes, G_bytes, spacing, cutoff, gamma_max) -> BasisBondSet:
    dim = blat.dim
    Q = np.frombuffer(Q_bytes).reshape(dim, dim)
    G = np.frombuffer(G_bytes).reshape(dim, dim)
    lat = blat.lattice
    sp = blat.species
    pairs = [(p, q) for p in range(blat.n_sites) for q in range(p, blat.n_sites) if blat.interacts(sp[p], sp[q])]
    if not pairs:
        raise ParameterError("lattice", "no pair of sites interacts (contacts)")
    diam = {(p, q): blat.diameter(sp[p], sp[q]) for p, q in pairs}
    rc = {k: cutoff + d - 1.0 for k, d in diam.items()}
    if any(v <= 0 for v in rc.values()):
        raise ParameterError("radii", "a pair's cutoff r_c + d_pq - d must be > 0 (radii too small for the potential)")
    skin = SKIN if blat.n_sites > 1 else 0.0
    rc_max = max(rc.values()) + skin
    ratio = rc_max / spacing
    if not (math.isfinite(ratio) and ratio <= MAX_CUTOFF_RATIO):
        raise ParameterError("spacing", f"spacing {spacing:g} d is too small for the cutoff {rc_max:g} d")
    smin_F = _smin_path(G.tobytes(), dim, gamma_max)
    if smin_F <= 1e-6:
        raise ParameterError("gamma_max", f"the loading F(gamma) becomes singular for |gamma| <= {gamma_max:g}")
    rows, cell = _box_rows(lat, Q_bytes)
    vol_est = blat.n_sites ** 2 * ratio**dim * (math.pi if dim == 2 else 4 * math.pi / 3) / cell / smin_F**dim
    if vol_est / 2 > MAX_BONDS:
        raise ParameterError("potential", f"cutoff {rc_max:g} d at spacing {spacing:g} d gives about "
                                          f"{vol_est / 2:.0f} bonds (at most {MAX_BONDS})")
    A = lat.primitive
    fr = blat.fractional
    out: dict[str, list] = {k: [] for k in ("p", "q", "n")}
    for p, q in pairs:
        L = (rc[(p, q)] + skin) / (spacing * smin_F) * (1 + 1e-9)
        df = fr[q] - fr[p]
        ranges = [range(int(math.floor(-df[i] - L * rows[i])) - 1, int(math.ceil(-df[i] + L * rows[i])) + 2)
                  for i in range(dim)]
        ns = np.array(list(itertools.product(*ranges)), dtype=np.int64)
        if p == q:
            nz = np.any(ns != 0, axis=1)
            ns = ns[nz]
            first = ns[np.arange(ns.shape[0]), np.argmax(ns != 0, axis=1)]
            ns = ns[first > 0]
        f = ns + df
        e = (f @ A) @ Q.T
        norm2 = np.einsum("bi,bi->b", e, e)
        Ge = e @ G.T
        lin = 2 * np.einsum("bi,bi->b", e, Ge) / norm2
        quad = np.einsum("bi,bi->b", Ge, Ge) / norm2
        t = np.sqrt(norm2) * np.sqrt(np.maximum(1 + _w_min(lin, quad, gamma_max), 0.0))
        keep = spacing * t < (rc[(p, q)] + skin) * (1 + 1e-12)
        for i in np.nonzero(keep)[0]:
            out["p"].append(p)
            out["q"].append(q)
            out["n"].append(ns[i])
    nb = len(out["p"])
    if nb == 0:
        raise ParameterError("spacing", f"no contact: no pair of sites comes within its cutoff at spacing "
                                        f"{spacing:g} d for |gamma| <= {gamma_max:g}")
    if nb > MAX_BONDS:
        raise ParameterError("potential", f"{nb} bonds inside the cutoff (at most {MAX_BONDS})")
    pa = np.array(out["p"], dtype=np.int64)
    qa = np.array(out["q"], dtype=np.int64)
    n = np.array(out["n"], dtype=np.int64).reshape(nb, dim)
    norm2, nme, ell = _exact_lengths(blat, pa, qa, n)
    e = ((n + fr[qa] - fr[pa]) @ A) @ Q.T
    Ge = e @ G.T
    keys = [n[:, i] for i in reversed(range(dim))] + [np.round(norm2, 12), qa, pa]
    order = np.lexsort(tuple(keys))
    arrays = dict(p=pa, q=qa, n=n, e=e, norm=np.sqrt(norm2), ell=ell, norm_minus_ell=nme,
                  cutoff=np.array([rc[(int(a), int(b))] for a, b in zip(pa, qa)]), Ge=Ge,
                  lin=2 * np.einsum("bi,bi->b", e, Ge) / norm2, quad=np.einsum("bi,bi->b", Ge, Ge) / norm2)
    return BasisBondSet(**{k: read_only(np.ascontiguousarray(v[order])) for k, v in arrays.items()}, skin=skin)


def _exact_lengths(blat, p, q, n):
    """(|e|^2, |e| - d_pq, d_pq) of each bond: exact on the rational Gram matrix where the cell has one."""
    lat = blat.lattice
    sp = blat.species
    nb = len(p)
    ell = np.array([blat.diameter(sp[a], sp[b]) for a, b in zip(p, q)])
    if lat.gram is None:
        e = (n + blat.fractional[q] - blat.fractional[p]) @ lat.primitive
        norm2 = np.einsum("bi,bi->b", e, e)
        return norm2, (norm2 - ell**2) / (np.sqrt(norm2) + ell), ell
    gram = lat.gram
    dim = blat.dim
    norm2 = np.empty(nb)
    nme = np.empty(nb)
    d2cache: dict = {}
    for b in range(nb):
        f = [int(n[b, i]) + blat.positions[q[b]][i] - blat.positions[p[b]][i] for i in range(dim)]
        e2 = sum(f[i] * gram[i][j] * f[j] for i in range(dim) for j in range(dim))
        norm2[b] = float(e2)
        key = (sp[p[b]], sp[q[b]])
        if key not in d2cache:
            d2cache[key] = blat.diameter2_exact(*key)
        d2 = d2cache[key]
        if d2 is not None:
            nme[b] = float(Fraction(e2 - d2)) / (math.sqrt(float(e2)) + ell[b])
        else:
            nme[b] = (float(e2) - ell[b] ** 2) / (math.sqrt(float(e2)) + ell[b])
    return norm2, nme, ell
