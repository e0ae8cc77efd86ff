r"""Bond geometry along the loading path and the bond blocks K_R (eqmain:positions, eqmain:Kpq).

For each bond pair of the model (:class:`~yieldphonon.model.bonds.BondSet`),

    R(gamma) = a (e + gamma G e),  r = a |e| sqrt(1 + w),
    xi = r_c - r = (r_c - a) - a (|e| - 1) - a |e| w / (1 + sqrt(1 + w)),

with w = lin gamma + quad gamma^2 (no term cancels; see the bond module), and

    K_R = phi''(r) nu nu^T + (phi'(r) / r) (1 - nu nu^T),   nu = R / r,

from the potential's generated pair kernel at the gap xi (zero for an open
bond). The same code runs on float64 arrays and, for the 50-digit reference
path, on object arrays of mpmath numbers built from the model's exact
definition (:func:`bond_arrays_mp`): no formula is written twice.

Shapes: ``gamma`` (...) gives R (..., nb, d), r and xi (..., nb), K
(..., nb, d, d). Units d = kappa = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any
from functools import cached_property, lru_cache

import numpy as np

__all__ = ["BondArrays", "bond_arrays", "bond_arrays_mp", "geometry", "geometry_columns", "bond_blocks", "gap_error", "gap_error_and_slope",
           "cutoff_crossings", "simultaneous_crossings", "CROSSING_GAP", "scan_strains", "sorted_set"]

EPS = np.finfo(float).eps


@dataclass(frozen=True)
class _Columns:
    """:class:`BondArrays` fields with trailing unit axes (:meth:`BondArrays.columns`)."""

    lin: np.ndarray
    quad: np.ndarray
    an: np.ndarray
    gap0: np.ndarray
    e: np.ndarray
    Ge: np.ndarray


@dataclass(frozen=True, eq=False)
class BondArrays:
    """The model's bonds as arrays (float64, or object arrays of mpf).

    Attributes
    ----------
    e, Ge : ndarray, shape (nb, d)
    lin, quad, norm, nm1 : ndarray, shape (nb,)
    a : float or mpf
        Spacing.
    deficit : float or mpf
        r_c - a (h exactly for a contact).
    kernel : PairKernel
    precise : bool
    """

    e: np.ndarray
    Ge: np.ndarray
    lin: np.ndarray
    quad: np.ndarray
    norm: np.ndarray
    nm1: np.ndarray
    a: Any  # float or mpf
    deficit: Any
    kernel: Any
    precise: bool = False

    @cached_property
    def an(self) -> np.ndarray:
        """a |e|, shape (nb,): the rest lengths."""
        return self.a * self.norm

    @cached_property
    def gap0(self) -> np.ndarray:
        """r_c - a - a (|e| - 1), shape (nb,): the gaps at rest."""
        return self.deficit - self.a * self.nm1

    @cached_property
    def gap_terms0(self) -> np.ndarray:
        """|r_c - a| + a ||e| - 1|, shape (nb,): the strain-independent terms of :func:`gap_error`."""
        return abs(self.deficit) + self.a * np.abs(self.nm1)

    def columns(self, k) -> _Columns:
        """The per-bond arrays with ``k`` trailing unit axes, for :func:`geometry` on a batch of rank ``k``."""
        return self._columns1 if k == 1 else self._make_columns(k)

    @cached_property
    def _columns1(self) -> _Columns:
        return self._make_columns(1)

    def _make_columns(self, k) -> _Columns:
        u = (1,) * k
        nb, d = self.e.shape
        return _Columns(lin=self.lin.reshape((nb,) + u), quad=self.quad.reshape((nb,) + u),
                        an=self.an.reshape((nb,) + u), gap0=self.gap0.reshape((nb,) + u),
                        e=self.e.reshape((nb, d) + u), Ge=self.Ge.reshape((nb, d) + u))

    def pair(self, xi) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(phi, dphi, ddphi, dddphi) of the gaps ``xi`` with the right backend."""
        if not self.precise:
            return self.kernel.pair(xi)
        f = np.frompyfunc(self.kernel.pair_mp, 1, 4)
        return f(xi)

    def stiffness(self, xi) -> tuple[np.ndarray, np.ndarray]:
        """(dphi, ddphi) of the gaps ``xi``: what :func:`blocks_from` needs (float64 without phi and dddphi)."""
        if not self.precise:
            return self.kernel.stiffness(xi)
        return self.pair(xi)[1:3]


@lru_cache(maxsize=64)
def bond_arrays(model) -> BondArrays:
    """The float64 bond arrays of ``model`` (cached)."""
    b = model.bonds
    return BondArrays(e=b.e, Ge=b.Ge, lin=b.lin, quad=b.quad, norm=b.norm, nm1=b.norm_minus_one,
                      a=model.spacing, deficit=model.deficit, kernel=model.kernel)


@lru_cache(maxsize=16)
def bond_arrays_mp(model, dps: int) -> BondArrays:
    """The bond arrays at ``dps`` digits from the model's exact definition (mpmath objects).

    Lattice vectors, orientation and loading come from their exact expressions,
    |e| - 1 from the exact Gram matrix, the spacing from how it was given
    (h and spacings given as floats are taken at their exact binary value).
    """
    import mpmath as mp

    from yieldphonon.expressions import evaluate_mp

    with mp.workdps(dps):
        lat = model.lattice
        A = [[evaluate_mp(x) for x in row] for row in lat.vectors]
        Q = [[evaluate_mp(x) for x in row] for row in model.orientation.matrix]
        G = [[evaluate_mp(x) for x in row] for row in model.loading.G_exact]
        d = model.dim
        n = model.bonds.n
        e_c = [[sum(int(n[b, i]) * A[i][j] for i in range(d)) for j in range(d)] for b in range(n.shape[0])]
        e = [[sum(Q[i][j] * ec[j] for j in range(d)) for i in range(d)] for ec in e_c]
        Ge = [[sum(G[i][j] * v[j] for j in range(d)) for i in range(d)] for v in e]
        if lat.gram is not None:
            norm2 = [sum(int(row[i]) * int(row[j]) * (mp.mpf(lat.gram[i][j].numerator) / lat.gram[i][j].denominator)
                         for i in range(d) for j in range(d)) for row in n]
        else:
            norm2 = [sum(x * x for x in v) for v in e]
        norm = [mp.sqrt(x) for x in norm2]
        nm1 = [(x - 1) / (y + 1) for x, y in zip(norm2, norm)]
        lin = [2 * sum(x * y for x, y in zip(v, gv)) / n2 for v, gv, n2 in zip(e, Ge, norm2)]
        quad = [sum(y * y for y in gv) / n2 for gv, n2 in zip(Ge, norm2)]
        a, deficit = model.spacing_source.mp()  # the float path's spacing, from the same expression

        def arr(x) -> np.ndarray:
            return np.array(x, dtype=object)

        return BondArrays(e=arr(e), Ge=arr(Ge), lin=arr(lin), quad=arr(quad), norm=arr(norm), nm1=arr(nm1),
                          a=a, deficit=deficit, kernel=model.kernel, precise=True)


def _sqrt(x):
    if isinstance(x, np.ndarray) and x.dtype == object:
        import mpmath as mp

        return np.frompyfunc(mp.sqrt, 1, 1)(x)
    return np.sqrt(x)


def geometry(ba: BondArrays, gamma) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(R, r, xi, w) of every bond at strains ``gamma``.

    Parameters
    ----------
    ba : BondArrays
    gamma : float, mpf or ndarray, shape (...)

    Returns
    -------
    R : ndarray, shape (..., nb, d)
        Bond vectors, units d.
    r : ndarray, shape (..., nb)
        Lengths |R|.
    xi : ndarray, shape (..., nb)
        Gaps r_c - |R| (> 0: interacting).
    w : ndarray, shape (..., nb)
        |R|^2 / |R(0)|^2 - 1.
    """
    g = np.asarray(gamma, dtype=object if ba.precise else float)
    if g.ndim == 0:
        w = g * (ba.lin + g * ba.quad)
        s = _sqrt(1 + w)
        R = ba.a * (ba.e + g * ba.Ge)
        return R, ba.an * s, ba.gap0 - ba.an * w / (1 + s), w
    # a batch is computed strains last (geometry_columns) and returned as (..., nb) and (..., nb, d) views
    R, r, xi, w = geometry_columns(ba, g)
    k = g.ndim
    last, last2 = tuple(range(1, k + 1)) + (0,), tuple(range(2, k + 2)) + (0, 1)
    return R.transpose(last2), r.transpose(last), xi.transpose(last), w.transpose(last)


def geometry_columns(ba: BondArrays, gamma) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`geometry` of a batch ``gamma`` (...) in the strains-last layout: R (nb, d, ...), r, xi, w (nb, ...).

    Bond-major and contiguous, so that every operation runs along the strains (NumPy's cost on short trailing
    axes is per element): the layout of :func:`blocks_from` and
    :func:`~yieldphonon.numeric.dynmat.lam2_tensor` with ``strains_last``.
    """
    g = np.asarray(gamma, dtype=object if ba.precise else float)
    col = ba.columns(g.ndim)
    w = g * (col.lin + g * col.quad)
    s = _sqrt(1 + w)
    R = ba.a * (col.e + col.Ge * g)
    return R, col.an * s, col.gap0 - col.an * w / (1 + s), w


_EYE = {d: np.eye(d) for d in (1, 2, 3)}
"""The identity blocks of :func:`blocks_from` (float64, read-only)."""
for _e in _EYE.values():
    _e.flags.writeable = False


_LAYOUT = {False: (Ellipsis,), True: (slice(None),)}
"""The index prefix of :func:`blocks_from` that reaches the axis after R's d axis: ``...`` for R (..., nb, d),
``:`` (past the bond axis) for R (nb, d, ...)."""


def blocks_from(R, r, dphi, ddphi, strains_last=False) -> np.ndarray:
    """K = (phi'' - phi'/r) nu nu^T + (phi'/r) 1 (eqmain:Kpq for any central potential), shape (..., nb, d, d).

    ``strains_last``: R (nb, d, ...) and r, dphi, ddphi (nb, ...) (:func:`geometry_columns`), K (nb, d, d, ...).
    """
    p = _LAYOUT[strains_last]
    nu = R / r[p + (None,)]
    t = dphi / r
    d = R.shape[1] if strains_last else R.shape[-1]
    if R.dtype == np.float64:
        eye = _EYE[d]
    else:
        eye = np.eye(d, dtype=R.dtype) if R.dtype != object else np.array(np.eye(d), dtype=object)
    if strains_last:
        eye = eye.reshape((d, d) + (1,) * (r.ndim - 1))
    return ((ddphi - t)[p + (None, None)] * nu[p + (slice(None), None)] * nu[p + (None, slice(None))]
            + t[p + (None, None)] * eye)


def bond_blocks(ba: BondArrays, gamma) -> np.ndarray:
    """K_R of every bond pair at strains ``gamma``, shape (..., nb, d, d) (zero for open bonds)."""
    R, r, xi, _ = geometry(ba, gamma)
    dphi, ddphi = ba.stiffness(xi)
    return blocks_from(R, r, np.asarray(dphi), np.asarray(ddphi))


def gap_error(ba: BondArrays, gamma, dgamma_abs=0.0) -> np.ndarray:
    """A first-order bound on the absolute float64 error of each gap xi, shape (..., nb).

    Rounding in the three terms of xi (each a few ulps of its magnitude) plus,
    with ``dgamma_abs``, the effect of an absolute error in gamma itself
    (|d xi / d gamma| dgamma_abs, d xi/d gamma = -a |e| (lin + 2 quad gamma) / (2 s)).
    """
    return gap_error_and_slope(ba, gamma, dgamma_abs)[0]


def gap_error_and_slope(ba: BondArrays, gamma, dgamma_abs=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(:func:`gap_error`, d xi / d gamma), each shape (..., nb)."""
    scalar = isinstance(gamma, (int, float)) or (isinstance(gamma, np.ndarray) and gamma.ndim == 0)
    g = float(gamma) if scalar else np.asarray(gamma, dtype=float)[..., None]  # (one value: as a float)
    w = g * (ba.lin + g * ba.quad)
    s = np.sqrt(1 + w)
    err = 8 * EPS * (ba.gap_terms0 + ba.an * np.abs(w) / (1 + s))
    slope = -ba.an * (ba.lin + 2 * ba.quad * g) / (2 * s)
    if not (isinstance(dgamma_abs, (int, float)) and dgamma_abs == 0):
        err = err + np.abs(slope) * np.asarray(dgamma_abs, dtype=float)[..., None]
    return err, slope


def cutoff_crossings(ba: BondArrays, sense=1, gamma_max=None) -> list[tuple[Any, int, bool]]:  # |gamma|: float or mpf
    """Every |gamma| of the loading ``sense`` at which a bond crosses its cutoff (xi = 0), ascending.

    The gap vanishes where quad gamma^2 + lin gamma - W = 0 with W = c (2 + c),
    c = (r_c - a|e|)/(a|e|) (W > 0: in contact at rest, it opens once in each
    sense; W < 0: it may close and open again). Roots without cancellation:
    q = -(l + sign(l) sqrt(l^2 + 4 quad W))/2 with l = sense lin, |gamma| = q/quad
    and -W/q. Works on float64 and mpmath bond arrays alike (a crossing's strain
    to any precision).

    Returns
    -------
    list of (abs_gamma, bond, opens)
        |gamma| of the crossing (float or mpf), the bond's index, and whether the
        bond leaves (True) or enters its cutoff there.
    """
    if ba.precise:  # at the working precision of the caller: not cached
        return _crossings(ba, sense, gamma_max)
    return list(_crossings_float(ba, sense, gamma_max))


@lru_cache(maxsize=256)
def _crossings_float(ba, sense, gamma_max) -> tuple:
    """:func:`cutoff_crossings` of float64 bond arrays, cached (the scan grid and the solver both ask)."""
    return tuple(_crossings(ba, sense, gamma_max))


def _crossings(ba, sense, gamma_max) -> list[tuple[Any, int, bool]]:
    # bond by bond in Python numbers (floats or mpf: the same arithmetic as NumPy's, without its cost per call)
    if ba.precise:
        import mpmath as mp

        sqrt = mp.sqrt
    else:
        sqrt = math.sqrt
    out = []
    for b, (g0, an, lin_b, quad_b) in enumerate(zip(ba.gap0.tolist(), ba.an.tolist(), ba.lin.tolist(),
                                                    ba.quad.tolist())):
        c = g0 / an
        W_b = c * (2 + c)
        lin_b = sense * lin_b
        disc = lin_b * lin_b + 4 * quad_b * W_b
        if not disc >= 0 or (quad_b == 0 and lin_b == 0):
            continue
        root = sqrt(disc)
        q = -(lin_b + (root if lin_b >= 0 else -root)) / 2
        roots = ([q / quad_b] if quad_b != 0 else []) + ([-W_b / q] if q != 0 else [])
        for x in {float(x): x for x in roots}.values():
            if x > 0 and (gamma_max is None or x <= gamma_max):
                out.append((x, b, bool(lin_b + 2 * quad_b * x > 0)))  # d(1 + w)/d|gamma| > 0: stretched through r_c
    return sorted(out, key=lambda c: (float(c[0]), c[1]))


CROSSING_GAP = float(np.finfo(float).tiny)
"""The gap that puts a bond just inside its cutoff: a crossing taken from the contact side (``State.with_gap``), the
other side being gap 0 (the continuum and the lattice yield split a bracket at a crossing so)."""


def simultaneous_crossings(crossings) -> list[tuple[float, np.ndarray, bool]]:
    """Crossings (|gamma_b|, bond, opens) grouped where bonds cross together: (|gamma|, bonds (array), opens).

    Bonds related by a symmetry of the sheared crystal (a mirror pair) cross at the same strain in exact
    arithmetic and within a few ulps in float64; forcing one of them alone to its side of the cutoff would
    leave the other on either side by rounding, and a jump of the pair would read as a softening.
    """
    groups: list[tuple[float, list[int], bool]] = []
    for gb, bond, opens in sorted(crossings, key=lambda c: (float(c[0]), bool(c[2]))):
        last = groups[-1] if groups else None
        if last is not None and last[2] == bool(opens) and abs(float(gb) - last[0]) <= 64 * EPS * abs(last[0]):
            last[1].append(int(bond))
        else:
            groups.append((float(gb), [int(bond)], bool(opens)))
    return [(g, np.array(b), o) for g, b, o in groups]


def sorted_set(*parts) -> np.ndarray:
    """The sorted distinct values of 1-D arrays ``parts``, shape (n,): np.unique of their concatenation, without
    the import of numpy.ma that np.unique makes at its first call (~20 ms of every command's start)."""
    x = np.sort(np.concatenate(parts))
    return x[np.concatenate([[True], x[1:] != x[:-1]])] if len(x) else x


_NEAR_OPENING = np.concatenate([1 - np.geomspace(1e-1, 1e-13, 13), [1 + 1e-13]])


@lru_cache(maxsize=8)
def _base_strains(gmax, n_lin):
    out = sorted_set([0.0], np.geomspace(gmax * 1e-14, gmax, 57), np.linspace(0.0, gmax, n_lin)[1:])
    out.flags.writeable = False
    return out


@lru_cache(maxsize=64)
def scan_strains(model, n_lin=41, gamma_max=None) -> np.ndarray:
    """The |gamma| grid of every strain scan along the loading path, ascending, shape (n,).

    Geometric from 1e-14 gamma_max (small h), linear up to gamma_max, and dense
    just below every contact opening, |gamma_b| (1 - 10^-j) for j = 1..13 and
    just past it: where a crystal with many neighbours restabilises once the
    bond that nearly opens has opened (fcc at small h), the window of its
    instability is as narrow as h^2 |gamma_b| and no regular grid sees it.
    """
    gmax = model.gamma_max if gamma_max is None else gamma_max
    parts = [_base_strains(gmax, n_lin)]
    ba = bond_arrays(model)
    # the crossings up to the model's range are the solver's too (one cached list); past it only when asked
    upto = max(gmax, model.gamma_max)
    opening = {float(x) for x, b, opens in cutoff_crossings(ba, model.sense, upto)
               if opens and ba.gap0[b] > 0}
    for gb in sorted(opening):
        if gb <= gmax:
            parts.append(gb * _NEAR_OPENING)
    out = sorted_set(*parts)
    out.flags.writeable = False  # cached: shared by every scan of the model
    return out
