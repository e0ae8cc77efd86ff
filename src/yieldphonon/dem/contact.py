"""The DEM contact law of the paper: Hertz repulsion and Tsuji damping (eqmain:eom_dem).

Between overlapping particles (overlap delta = d - r > 0)

    F = kappa delta^{3/2} + eta v_n,   eta = alpha(e) sqrt(m kappa delta^{1/2} / 2),

with alpha(e) the polynomial of Marshall (2009, Eq. 53) quoted in the End
Matter, alpha(0.5) = 0.34074. In LAMMPS this is ``pair_style granular`` with
``hertz k_n e damping tsuji``: LAMMPS's Hertz force is ``k_n a delta`` with the
contact radius ``a = sqrt(R_eff delta)`` and ``R_eff = R_i R_j / (R_i + R_j) =
d/4`` for equal spheres (the same expression in 2D and 3D), so
``k_n = 2 kappa`` (:data:`KN`) gives ``F = kappa delta^{3/2}`` exactly; Tsuji's
``eta = alpha sqrt(m_eff F / delta)`` with ``m_eff = m/2`` is the paper's eta.
LAMMPS versions after the pinned 22 Jul 2025 multiply alpha by sqrt(2)
("effective mass convention"); :func:`restitution_for` gives the restitution
e' with ``sqrt(2) alpha(e') = alpha(e)`` so that the physics stays the paper's.
The two-particle probe in :mod:`yieldphonon.dem.lammps` measures both.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["KN", "RESTITUTION", "tsuji_alpha", "tsuji_eta", "restitution_for", "version_factor"]

KN = 2.0
"""LAMMPS ``hertz`` k_n for kappa = 1, d = 1 (F = k_n sqrt(delta d/4) delta = kappa delta^{3/2})."""
RESTITUTION = 0.5
"""The paper's restitution coefficient e."""


def tsuji_alpha(e):
    """alpha(e) of the paper's Tsuji damping (End Matter; Marshall 2009, Eq. 53)."""
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4 - 18.022 * e**5
            + 4.8218 * e**6)


def tsuji_eta(e, delta):
    """The paper's damping coefficient ``eta = alpha(e) sqrt(m kappa delta^{1/2} / 2)``, m = kappa = 1."""
    return tsuji_alpha(e) * np.sqrt(np.sqrt(delta) / 2.0)


def version_factor(eta_ratio, tol=1e-6):
    """The factor (1 or sqrt 2) LAMMPS puts on alpha, from a measured eta / eta_paper.

    Raises
    ------
    RuntimeError
        If the ratio is neither (an unknown LAMMPS convention).
    """
    for f in (1.0, math.sqrt(2.0)):
        if abs(eta_ratio - f) < tol:
            return f
    raise RuntimeError(f"LAMMPS tsuji damping is {eta_ratio!r} times the paper's eta; unknown LAMMPS convention")


def restitution_for(e, factor):
    """Restitution e' with ``factor * alpha(e') = alpha(e)`` (alpha decreases on [0, 1])."""
    if abs(factor - 1.0) < 1e-12:
        return float(e)
    from scipy.optimize import brentq

    target = tsuji_alpha(e) / factor
    return float(brentq(lambda x: tsuji_alpha(x) - target, 0.0, 1.0, xtol=1e-15))
