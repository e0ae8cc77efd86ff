"""The virial stress of the perfect sheared crystal (eqmain:stress).

Sign convention: sigma = -P (P the virial pressure), so sigma_xy > 0 under
positive shear, like LAMMPS's -pxy; the paper's eqmain:stress taken literally
is -sigma (README, errata). Out-of-plane depth d; units kappa d^{alpha-2}
(kappa / d^{1/2} for Hertz).
"""

from __future__ import annotations

import numpy as np

from yieldphonon.numeric._checks import check_gamma, resolve


def sigma(gamma, h=None, potential="hertz"):
    """sigma_ab, shape (..., 2, 2) (``gamma`` broadcasts)."""
    mod, h = resolve(potential, h)
    check_gamma(gamma)
    sxx, sxy, syy = mod.stress(np.asarray(gamma, dtype=float), h)
    return np.stack([np.stack([sxx, sxy], -1), np.stack([sxy, syy], -1)], -2)


def sigma_xy(gamma, h=None, potential="hertz"):
    """The shear stress sigma_xy(gamma) (Fig. 2b); float or ndarray like ``gamma``."""
    mod, h = resolve(potential, h)
    check_gamma(gamma)
    return mod.stress(np.asarray(gamma, dtype=float) if np.ndim(gamma) else float(gamma), h)[1]
