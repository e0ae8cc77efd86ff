r"""Logarithmic bins in omega, their default range, and the low-omega power-law fit.

Units: omega in sqrt(kappa / m) (d = m = kappa = 1).

How it works (default range)
----------------------------
Top: a rigorous upper bound of omega_max. Lambda(k) = sum_b f_b K_b with
0 <= f_b = 4 sin^2(k.R_b / 2) <= 4, so lambda_max(Lambda) <= 4 sum_b
max(lambda_max(K_b), 0) (Weyl's inequality); its square root, rounded up by
1e-12, is the last edge. Bottom: half the smallest positive omega on the
k-points nearest k = 0 (integer coordinates |m_i| <= w_i, w_i ~ N_i / 16, at
most ~6.6e4 points), where the acoustic branches are softest; modes below
it (e.g. far from k = 0 near yield) are counted in ``below``, never lost.

How it works (slot table)
-------------------------
The slot of omega^2 = v is floor(clip(s log v + t, 0, bins + 1)). Without the
log: :func:`slot_table` gives the slot of every float64 *cell* (the values
that share sign, exponent and the top :data:`CELL_BITS` mantissa bits, a
relative width of 2^-10) that lies in one slot as a whole, and -1 for the
cells an edge crosses, which the counters evaluate by the formula itself. A
cell is whole when the formula at its two ends, moved outwards by twice a
bound of its rounding error (:data:`SLOT_ROUNDING` (s |log v|max + |t| +
bins)), gives one slot: the exact position s log v + t is monotone, so every
value inside then rounds to that slot too. Looked-up slots are those of the
formula, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.numeric.eigen import eigvalsh
from yieldphonon.numeric.vdos.grid import ENTRIES, lambda_entries_at

__all__ = ["LogBins", "density", "omega_upper_bound", "omega_lower_estimate", "default_range", "check_range",
           "fit_low_omega", "default_fit_range", "slot_table", "MAX_BINS", "CELL_BITS"]

MAX_BINS = 10**6
CELL_BITS = 10
"""Mantissa bits that name a cell of :func:`slot_table` (cells of relative width 2^-10 in omega^2)."""
SLOT_ROUNDING = 64 * float(np.finfo(float).eps)
"""Relative bound (with margin) of the rounding of s log v + t, the log within an ulp (any libm)."""
_LOG_MAX = 745.2  # |log v| of every positive float64 (subnormals included) is below this
_TABLE_PIECE = 8192


@dataclass(frozen=True)
class LogBins:
    """``bins`` logarithmic bins in omega: edges exp(log_lo + j (log_hi - log_lo) / bins), j = 0..bins.

    Slot convention of every counter here: slot 0 is below the first edge,
    slots 1..bins the bins, slot bins + 1 at or above the last edge.
    """

    log_lo: float
    log_hi: float
    bins: int

    @property
    def edges(self) -> np.ndarray:
        """Edges in omega, shape (bins + 1,)."""
        return np.exp(self.log_lo + (self.log_hi - self.log_lo) * np.arange(self.bins + 1) / self.bins)

    @property
    def centres(self) -> np.ndarray:
        """Geometric bin centres, shape (bins,)."""
        e = self.edges
        return np.sqrt(e[1:] * e[:-1])

    @property
    def per_log(self) -> float:
        """Bins per unit of log omega."""
        return self.bins / (self.log_hi - self.log_lo)

    def w2_affine(self, offset=0.0) -> tuple[float, float]:
        """(s, t) with slot position x = s log(omega^2 e^offset) + t (x in [1, bins + 1) inside the range)."""
        c = self.per_log
        return 0.5 * c, 1.0 - self.log_lo * c + 0.5 * c * offset

    def slot_omega(self, w) -> np.ndarray:
        """Slot (0..bins+1) of frequencies ``w`` (omega <= 0 and NaN -> 0), int array of the shape of ``w``."""
        w = np.asarray(w, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            x = np.log(w)
        x -= self.log_lo
        x *= self.per_log
        x += 1.0
        np.nan_to_num(x, copy=False, nan=0.0, neginf=0.0, posinf=self.bins + 1.0)
        np.clip(x, 0.0, self.bins + 1.0, out=x)
        return x.astype(np.intp)


def slot_table(s, t, bins, *, dtype=np.int64, max_cells=None) -> tuple[int, np.ndarray] | None:
    """Slots floor(clip(s log v + t, 0, bins + 1)) of the float64 cells (module notes), -1 where an edge crosses.

    Parameters
    ----------
    s, t : float
        The affine map from log v to the slot position, s > 0 (:meth:`LogBins.w2_affine`).
    bins : int
    dtype : numpy integer dtype
        Of the table (it must hold -1 and bins + 2).
    max_cells : int, optional
        Return None when the table would have more cells (a range of many decades or a very fine binning:
        the caller evaluates the formula instead).

    Returns
    -------
    (key_lo, table) : (int, ndarray of ``dtype``, shape (n,)), or None
        The cell of v > 0 is ``v.view(int64) >> (52 - CELL_BITS)``; cells below ``key_lo`` have slot 0 and
        cells above ``key_lo + n - 1`` slot ``bins + 1`` (positions below -1 and above bins + 2).
    """
    shift = 52 - CELL_BITS
    top = int(np.float64(np.finfo(float).max).view(np.int64)) >> shift  # the last finite cell

    def cell(x) -> int:  # the cell of the v > 0 whose position is x
        y = (x - t) / s
        return 0 if y < -_LOG_MAX else top if y > 709.0 else int(np.float64(math.exp(y)).view(np.int64)) >> shift

    # one cell more at each end (exp's rounding): below lo every v is at position < -1, above hi at > bins + 2
    lo, hi = max(cell(-1.0) - 1, 0), min(cell(bins + 2.0) + 1, top)
    if max_cells is not None and hi - lo + 1 > max_cells:
        return None
    pad = SLOT_ROUNDING * (s * _LOG_MAX + abs(t) + bins + 2)
    table = np.empty(hi - lo + 1, dtype=dtype)
    for i in range(lo, hi + 1, _TABLE_PIECE):  # in pieces: bounded memory
        keys = np.arange(i, min(i + _TABLE_PIECE, hi + 1) + 1, dtype=np.int64) << shift
        ends = [keys[:-1].view(np.float64), (keys[1:] - 1).view(np.float64)]  # each cell's smallest and largest v
        for j, (v, p) in enumerate(zip(ends, (-pad, pad))):
            with np.errstate(divide="ignore"):  # log(0) = -inf: slot 0
                x = np.log(v)
            x *= s
            x += t + p
            ends[j] = np.clip(x, 0.0, bins + 1.0, out=x).astype(np.int64)
        table[i - lo:i - lo + keys.size - 1] = np.where(ends[0] == ends[1], ends[0], -1)
    return lo, table


def check_range(omega_range, name="omega_range") -> tuple[float, float]:
    """(lo, hi) as floats with 0 < lo < hi finite, else ParameterError."""
    try:
        lo, hi = (float(x) for x in omega_range)
    except (TypeError, ValueError):
        raise ParameterError(name, f"must be a pair (lo, hi) of numbers, got {omega_range!r}") from None
    if isinstance(omega_range, (str, bytes)) or not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError(name, f"must be 0 < lo < hi (finite), got {omega_range!r}")
    return lo, hi


def omega_upper_bound(Kf, dim) -> float:
    """A rigorous upper bound of omega over all k: sqrt(4 sum_b max(lambda_max(K_b), 0)) (1 + 1e-12).

    Parameters
    ----------
    Kf : ndarray, shape (nb, n_e)
        Bond blocks as entries (:data:`~yieldphonon.numeric.vdos.grid.ENTRIES` order).
    """
    K = np.zeros((Kf.shape[0], dim, dim))
    for e, name in enumerate(ENTRIES[dim]):
        i, j = "xyz".index(name[0]), "xyz".index(name[1])
        K[:, i, j] = K[:, j, i] = Kf[:, e]
    top = np.linalg.eigvalsh(K)[:, -1] if K.shape[0] else np.zeros(0)
    s = float(np.sum(np.maximum(top, 0.0)))
    return math.sqrt(4.0 * s) * (1 + 1e-12)


def omega_lower_estimate(grid, Kf, max_points=1 << 16, block=4096) -> float | None:
    """Smallest omega > 0 over the k-points nearest 0 (|m_i| <= w_i), or None if none is positive."""
    d = grid.dim
    w = [max(1, min(n // 2, -(-n // 16))) for n in grid.box]
    cap = int(max_points ** (1.0 / d))
    w = [min(x, max(1, (cap - 1) // 2)) for x in w]
    axes = [np.arange(-x, x + 1) for x in w]
    m = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, d).astype(np.int64)
    m = m[~grid.is_zero(m)]
    best = np.inf
    for i in range(0, m.shape[0], block):  # bounded memory
        lam = eigvalsh(_square(lambda_entries_at(grid, Kf, m[i:i + block]), d))
        pos = lam[lam > 0]
        if pos.size:
            best = min(best, float(pos.min()))
    return float(np.sqrt(best)) if np.isfinite(best) else None


def _square(ent, d):
    M = np.empty(ent.shape[:-1] + (d, d))
    for e, name in enumerate(ENTRIES[d]):
        i, j = "xyz".index(name[0]), "xyz".index(name[1])
        M[..., i, j] = M[..., j, i] = ent[..., e]
    return M


def default_range(grid, Kf) -> tuple[float, float, list[str]]:
    """(lo, hi, warnings): the default bin range of :func:`yieldphonon.numeric.vdos.vdos`."""
    warn = []
    hi = omega_upper_bound(Kf, grid.dim)
    if not hi > 0:
        warn.append("no bond has positive stiffness: every mode has omega^2 <= 0; bins set to [1e-8, 1]")
        return 1e-8, 1.0, warn
    lo = omega_lower_estimate(grid, Kf)
    if lo is None:
        warn.append("no positive omega^2 near k = 0: the lower edge is set to 1e-8 omega_max")
        lo = 1e-8 * hi
    else:
        lo *= 0.5
    return min(lo, 0.5 * hi), hi, warn


def fit_low_omega(omega, D, fit_range, min_bins=3) -> tuple[float, None] | tuple[None, str]:
    """Least-squares slope of log D against log omega over ``fit_range`` (bins with D > 0).

    Returns
    -------
    (slope, reason) : (float, None) or (None, str)
        ``slope`` is None, with the reason, when fewer than ``min_bins``
        populated bins lie in the window.
    """
    lo, hi = fit_range
    m = (omega >= lo) & (omega <= hi) & (D > 0)
    k = int(np.count_nonzero(m))
    if k < min_bins:
        return None, (f"low_omega_exponent: only {k} populated bin(s) in the fit window [{lo:.4g}, {hi:.4g}] "
                      f"(need {min_bins}); use more cells or bins, or give fit_range")
    return float(np.polyfit(np.log(omega[m]), np.log(D[m]), 1)[0]), None


def default_fit_range(omega, counts_cum, min_modes=1000, span=5.0) -> tuple[float, float]:
    """(lo, span * lo), lo the first bin centre with at least ``min_modes`` modes at or below it.

    The lowest window with small counting noise (~3 %): for the paper's crystal
    at N = 4000 it sits in the Debye regime at gamma = 0 and in the
    omega^{1/2} regime near yield. If no bin reaches ``min_modes`` the last
    bin centre is used.
    """
    j = int(np.searchsorted(counts_cum, min_modes))
    lo = float(omega[min(j, len(omega) - 1)])
    return lo, span * lo


def density(slots, bins, modes, fit_range, law, warnings) -> tuple:
    """(counts per bin, D, fit_range, low-omega exponent, ratio, prefactor_ratio) of the slot counts of ``bins``.

    ``slots`` (bins + 2,) in the :class:`LogBins` slot convention, ``modes`` the normalisation (D = counts /
    (modes width)); ``fit_range`` None takes :func:`default_fit_range`; ``law`` (C, p) or None gives the ratio
    D / (C omega^p) and its geometric mean over the populated bins of the fit window. Reasons a fit or the
    prefactor is missing are appended to ``warnings``.
    """
    edges, centres = bins.edges, bins.centres
    inner = slots[1:-1]
    D = inner / (modes * np.diff(edges))
    if fit_range is None:
        fit_range = default_fit_range(centres, np.cumsum(inner) + slots[0])
    fit_range = check_range(fit_range, "fit_range")
    slope, why = fit_low_omega(centres, D, fit_range)
    if why:
        warnings.append(why)
    ratio = pre = None
    if law is not None:
        C, p = law
        ratio = D / (C * centres**p)
        m = (centres >= fit_range[0]) & (centres <= fit_range[1]) & (D > 0)
        if np.any(m):
            pre = float(np.exp(np.mean(np.log(ratio[m]))))
        else:
            warnings.append("prefactor_ratio: no populated bin in the fit window")
    return inner, D, fit_range, slope, ratio, pre
