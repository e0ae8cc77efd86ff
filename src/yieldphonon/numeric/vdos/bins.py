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
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.numeric.eigen import eigvalsh
from yieldphonon.numeric.vdos.grid import ENTRIES, lambda_entries_at

__all__ = ["LogBins", "density", "omega_upper_bound", "omega_lower_estimate", "default_range", "check_range",
           "fit_low_omega", "default_fit_range", "MAX_BINS"]

MAX_BINS = 10**6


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
