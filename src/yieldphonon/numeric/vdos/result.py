"""The :class:`VDOS` result: a binned density of states with its counts, fit and provenance."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from yieldphonon.outputs import Described, Variable

__all__ = ["VDOS"]


def _num(x):
    """A JSON-safe number: None for None / NaN / inf, int for integral ints, else float."""
    if x is None:
        return None
    if isinstance(x, (int, np.integer)) and not isinstance(x, bool):
        return int(x)
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class VDOS(Described):
    """A binned vibrational density of states D(omega) of a periodic supercell.

    Units d = m = kappa = 1 (omega in sqrt(kappa / m)); k includes 2 pi; k = 0 excluded.

    Attributes
    ----------
    omega_edges : ndarray, shape (B + 1,)
        Logarithmic bin edges.
    omega : ndarray, shape (B,)
        Bin centres (geometric means of the edges).
    D : ndarray, shape (B,)
        counts / (d n_k width): sum(D * diff(omega_edges)) = 1 - (negative_modes
        + zero_modes + below + above) / modes (histogram); for the simplex
        methods, 1 - (below + above) / modes (their negative-omega weight is in
        ``below``).
    counts : ndarray, shape (B,)
        Modes per bin (integers for the histogram, fractional for simplices).
    modes : int
        d n_k, n_k = number of k != 0 of the supercell.
    negative_modes, zero_modes : int
        Grid modes with omega^2 < 0 (past yield; kept in the normalisation)
        and omega^2 == 0 at k != 0.
    below, above : float
        Modes with 0 < omega < omega_edges[0] and omega >= omega_edges[-1].
    low_omega_exponent : float or None
        Least-squares slope of log D against log omega over ``fit_range``;
        None (see ``warnings``) when too few bins there are populated.
    fit_range : (float, float)
    prefactor_ratio : float or None
        With ``law = (C, p)``: the geometric mean of D / (C omega^p) over the
        populated bins of ``fit_range``; else None.
    ratio : ndarray, shape (B,), or None
        D / (C omega^p) per bin (with ``law``).
    law : (float, float) or None
    method : str
        ``histogram``, ``triangle`` or ``tetrahedron``.
    backend : str
        ``numpy`` or ``numba`` (as used).
    supercell : list of list of int
        S (rows: supercell vectors in primitive coordinates).
    k_points : int
        Number of k-points of the supercell (k = 0 included).
    gamma : float
    model : str
        The model's label.
    seconds : float
        Wall time.
    warnings : list of str
    extra : dict
        Diagnostics (``recomputed``: k-points decided by the accurate kernel).
    """

    omega_edges: np.ndarray
    omega: np.ndarray
    D: np.ndarray
    counts: np.ndarray
    modes: int
    negative_modes: int
    zero_modes: int
    below: float
    above: float
    low_omega_exponent: float | None
    fit_range: tuple
    prefactor_ratio: float | None
    ratio: np.ndarray | None
    law: tuple | None
    method: str
    backend: str
    supercell: list
    k_points: int
    gamma: float
    model: str
    seconds: float
    warnings: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    @property
    def integral(self) -> float:
        """sum(D * diff(omega_edges))."""
        return float(np.sum(self.D * np.diff(self.omega_edges)))

    def summary(self) -> dict:
        """JSON-safe summary (no NaN: missing values are None).

        Keys: model, gamma, method, backend, supercell, k_points, modes,
        negative_modes, zero_modes, below, above, integral, omega_range,
        bins, fit_range, low_omega_exponent, law, prefactor_ratio, seconds,
        warnings.
        """
        return {
            "model": self.model, "gamma": _num(self.gamma), "method": self.method, "backend": self.backend,
            "supercell": [[int(x) for x in row] for row in self.supercell], "k_points": int(self.k_points),
            "modes": int(self.modes), "negative_modes": int(self.negative_modes), "zero_modes": int(self.zero_modes),
            "below": _num(self.below), "above": _num(self.above), "integral": _num(self.integral),
            "omega_range": [_num(self.omega_edges[0]), _num(self.omega_edges[-1])], "bins": int(self.omega.size),
            "fit_range": [_num(x) for x in self.fit_range], "low_omega_exponent": _num(self.low_omega_exponent),
            "law": None if self.law is None else [_num(x) for x in self.law],
            "prefactor_ratio": _num(self.prefactor_ratio), "seconds": _num(self.seconds),
            "warnings": [str(w) for w in self.warnings],
        }

    def variables(self) -> dict:
        """omega_edges along ``edge``; omega, D, counts (and the ratio to the law) along ``omega``."""
        out = {"omega_edges": Variable(self.omega_edges, ("edge",), "frequency", "log bin edges"),
               "omega": Variable(self.omega, ("omega",), "frequency", "bin centres"),
               "D": Variable(self.D, ("omega",), "inverse_frequency", "D(omega), integral 1 over stable in-range modes"),
               "counts": Variable(self.counts, ("omega",), "count", "modes per bin")}
        if self.ratio is not None:
            out["ratio"] = Variable(self.ratio, ("omega",), "1", "D / (C omega^p)")
        return out

    def text(self, dgamma=None) -> str:
        """The command line's lines: what was counted and how fast, the low-frequency exponent against Debye's,
        the ratio to the near-yield law, the modes outside the bins (``dgamma``: the Delta_gamma asked for)."""
        ex = self.low_omega_exponent
        dim = len(self.supercell)
        text = (f"VDOS of {self.model}, supercell {self.supercell} at gamma = {self.gamma:.12g}"
                + (f" (dgamma = {dgamma:.3g})" if dgamma is not None else "")
                + f", {self.method} ({self.backend}): {self.modes} modes in {self.seconds:.3f} s\n"
                f"  low-omega exponent: {'undetermined' if ex is None else f'{ex:.4f}'} over omega in "
                f"[{self.fit_range[0]:.3g}, {self.fit_range[1]:.3g}] (Debye: {dim - 1})")
        if self.prefactor_ratio is not None and self.law is not None:
            text += (f"\n  D / (C omega^{self.law[1]:g}) = {self.prefactor_ratio:.4f} there (C = {self.law[0]:.6g}, "
                     "the near-yield law)")
        return text + (f"\n  negative modes: {self.negative_modes}; zero: {self.zero_modes}; below the bins: "
                       f"{self.below:g}; above: {self.above:g}")
