r"""The relaxed path of one loading sense, followed once and then asked for states at any strain of it.

:class:`PathTrack` relaxes the crystal on a strain scan from gamma = 0 outwards
(:func:`~yieldphonon.numeric.basis.relax._branch`: Newton with continuation and
a tangent predictor), and stops where the relaxed path ends: at the zone-centre
optical instability (``optical``: the :class:`~yieldphonon.numeric.basis.relax.OpticalInstability`,
its strain bracketed to about 1e-13) or where a relative shift reaches the bond
set's skin (``end_note``). A state at a strain between two scan points (a root
solver's) is relaxed by Newton from the nearer scanned neighbour's shifts moved
along the tangent ds/dgamma, never by a second continuation from 0. Every strain
is signed (the loading sense). Units d = m = kappa = 1.
"""

from __future__ import annotations

import bisect
from functools import lru_cache

import numpy as np

from yieldphonon.errors import ConvergenceError
from yieldphonon.model.basis_model import check_basis_model
from yieldphonon.numeric.basis.relax import (
    MAX_STEP,
    OpticalInstability,
    _branch,
    _lowest,
    relax,
    tangent,
)
from yieldphonon.numeric.basis.state import BasisState, basis_arrays, basis_state
from yieldphonon.numeric.geometry import _base_strains, geometry

__all__ = ["PathTrack", "path_track", "scan_grid"]

N_LIN = 121
"""Linear scan points up to gamma_max (a step of 0.005 at the default gamma_max 0.6)."""


def scan_grid(model, n_lin=N_LIN) -> np.ndarray:
    """|gamma| of the criteria's strain scan, ascending from 0, shape (n,).

    The Bravais scan's base (geometric from 1e-14 gamma_max, then linear; :func:`~yieldphonon.numeric.geometry._base_strains`)
    and, below every affine contact opening gamma_b, gamma_b (1 - 10^-j) for j = 1..6 (the relaxed crossings
    are near them; a contact softens the crystal as it opens).
    """
    gmax = model.gamma_max
    parts = [np.asarray(_base_strains(gmax, n_lin))]
    ba = basis_arrays(model).ba
    fine = np.linspace(0.0, gmax, 4001)
    _, _, xi, _ = geometry(ba, model.sense * fine)  # affine gaps (n, nb): a contact opens where xi falls through 0
    i, b = np.nonzero((xi[:-1] > 0) & (xi[1:] <= 0))
    for j, k in zip(i, b):
        gb = fine[j] + (fine[j + 1] - fine[j]) * xi[j, k] / (xi[j, k] - xi[j + 1, k])
        parts.append(float(gb) * (1 - 10.0 ** -np.arange(1, 7)))
    g = np.unique(np.concatenate(parts))
    return g[(g >= 0) & (g <= gmax)]


class PathTrack:
    """The relaxed path of ``model`` along its loading sense.

    Attributes
    ----------
    model : BasisModel
    gammas : ndarray, shape (n,)
        Signed scan strains where the relaxed state exists (gammas[0] = 0).
    states : list of BasisState
        The relaxed states there.
    optical : OpticalInstability or None
        Where the zone-centre Hessian H_ss stops being positive definite (the path ends there).
    end : float or None
        |gamma| where the path ends for another reason (None: it reaches gamma_max, or ``optical``).
    end_note : str or None
        Why it ends there.
    """

    def __init__(self, model, n_lin=N_LIN, max_step=MAX_STEP):
        self.model = model = check_basis_model(model)
        s = model.sense
        grid = scan_grid(model, n_lin)
        self.optical: OpticalInstability | None = None
        self.end: float | None = None
        self.end_note: str | None = None
        targets = [s * float(x) for x in grid]
        try:
            states = _branch(model, targets, max_step)
        except OpticalInstability as exc:
            self.optical = exc
            edge = exc.gamma_stable * (1 - 1e-7)  # the last state, just before it (not at the singular point)
            keep = [g for g in targets if abs(g) < abs(edge)] + ([edge] if edge != 0 else [])
            while True:
                try:
                    states = _branch(model, keep, max_step) if keep else []
                    break
                except OpticalInstability:  # a rerun's rounding stopped a little earlier: drop the last target
                    keep = keep[:-1]
            targets = keep
        except ConvergenceError as exc:
            lo, hi = 0, len(targets)  # the longest prefix that relaxes (bisection on the prefix length)
            while hi - lo > 1:
                mid = (lo + hi) // 2
                try:
                    _branch(model, targets[:mid + 1], max_step)
                    lo = mid
                except (ConvergenceError, OpticalInstability):
                    hi = mid
            targets = targets[:lo + 1]
            states = _branch(model, targets, max_step)
            self.end, self.end_note = abs(targets[-1]), str(exc)
        self.gammas = np.array(targets)
        self.states: list[BasisState] = list(states)
        self._abs = [abs(g) for g in targets]
        self._cache: dict[float, BasisState] = {}

    @property
    def reach(self) -> float:
        """The largest |gamma| with a relaxed state."""
        return float(self._abs[-1]) if self._abs else 0.0

    def covers(self, gamma) -> bool:
        """Whether the relaxed state exists at the signed strain ``gamma`` (same sense, within the reach)."""
        g = float(gamma)
        return (g == 0 or np.sign(g) == self.model.sense) and abs(g) <= self.reach

    def state(self, gamma) -> BasisState:
        """The relaxed state at the signed strain ``gamma`` (Newton from the nearer scanned neighbour)."""
        g = float(gamma)
        if g in self._cache:
            return self._cache[g]
        if not self.covers(g):
            raise ConvergenceError("basis relaxation", f"gamma = {g:.12g} is past the relaxed path's reach "
                                                       f"{self.model.sense * self.reach:.12g}")
        a = abs(g)
        i = bisect.bisect_left(self._abs, a)
        cand = [j for j in (i - 1, i) if 0 <= j < len(self._abs)]
        j = min(cand, key=lambda j: abs(self._abs[j] - a))
        near = self.states[j]
        if near.gamma == g:
            return near
        pred = near.s + tangent(near) * (g - near.gamma)
        st, _ = relax(self.model, g, pred)
        if len(self._cache) > 512:
            self._cache.clear()
        self._cache[g] = st
        return st

    def affine(self, gamma) -> BasisState:
        """The affine (unrelaxed, s = 0) state at ``gamma``."""
        return basis_state(self.model, gamma)

    def h_min(self, gamma) -> float:
        """The lowest eigenvalue of H_ss at the relaxed state (inf for a 1-site basis)."""
        return _lowest(self.state(gamma).reduced_hessian())[0]


@lru_cache(maxsize=32)
def path_track(model) -> PathTrack:
    """The :class:`PathTrack` of ``model`` at the default scan, built once per model and shared by the criteria and
    the near-yield analysis (the states it holds and caches depend on the model only)."""
    return PathTrack(model)
