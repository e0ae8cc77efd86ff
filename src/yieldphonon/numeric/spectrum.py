r"""omega^2(k) of every branch and the eigenvectors, for any model (eqmain:eigenvalue, eqmain:eigenvector).

Frequencies: past gamma_c the lowest omega^2 < 0 is returned as such;
:func:`frequency` reports omega = sign(omega^2) sqrt(|omega^2|) (the signed
square root), so an unstable mode shows up as a negative frequency and
nothing is NaN. Units d = m = kappa = 1; k includes 2 pi.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.errors import ParameterError, check_finite
from yieldphonon.numeric.dynmat import lam, state
from yieldphonon.numeric.eigen import eigh, eigvalsh
from yieldphonon.numeric.geometry import bond_arrays

__all__ = ["omega2", "eigenvectors", "frequency", "wave_vectors"]

MAX_POINTS = 50_000_000
"""Most wave vectors one call evaluates (memory ~ 100 bytes each)."""


def wave_vectors(model, k, name="k") -> np.ndarray:
    """``k`` as a float array of shape (..., dim): finite, real, within the size limit."""
    check_finite(name, k)
    arr = np.asarray(k, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != model.dim:
        raise ParameterError(name, f"must have a last axis of length {model.dim} (the wave vector), got shape {arr.shape}")
    if arr.size // model.dim > MAX_POINTS:
        raise ParameterError(name, f"at most {MAX_POINTS:.0e} wave vectors per call, got {arr.size // model.dim}")
    return arr


def _state(model, gamma):
    g = model.check_gamma(gamma)
    if np.ndim(g) != 0:
        raise ParameterError("gamma", "must be one strain (loop over strains)")
    return state(bond_arrays(model), float(g))


def omega2(model, k, gamma) -> np.ndarray:
    """omega^2 of the d branches at wave vectors ``k``, ascending.

    Parameters
    ----------
    model : Model
    k : array_like, shape (..., dim)
        Cartesian wave vectors, units 1/d, 2 pi included.
    gamma : float
        Shear strain (signed).

    Returns
    -------
    ndarray, shape (..., dim)
        Units kappa d^{alpha-1}/m; the lowest is < 0 past yield.

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> w = omega2(Model("triangular", "hertz", h=0.05), [0.1, 0.2], gamma=0.0)
    >>> w.shape, bool(0 < w[0] < w[1])
    ((2,), True)
    """
    st = _state(model, gamma)
    return eigvalsh(lam(st, wave_vectors(model, k)))


def eigenvectors(model, k, gamma) -> tuple[np.ndarray, np.ndarray]:
    """(omega^2 (..., dim) ascending, unit eigenvectors (..., dim, dim) as columns) at wave vectors ``k``."""
    st = _state(model, gamma)
    return eigh(lam(st, wave_vectors(model, k)))


def frequency(omega2_values) -> np.ndarray:
    """The signed square root sign(w2) sqrt(|w2|) (negative = unstable mode)."""
    w2 = np.asarray(omega2_values, dtype=float)
    return np.sign(w2) * np.sqrt(np.abs(w2))
