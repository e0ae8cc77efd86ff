"""Crystals with a basis: the relaxed path (internal shifts), stress, all branches and the relaxed acoustic tensor.

Modules: :mod:`.state` (bonds at a strain and internal shifts; energy, gradient, Hessian), :mod:`.relax`
(Newton with continuation in gamma; the zone-centre optical instability), :mod:`.path` (the relaxed and affine
energy and stress along the path; the internal-strain tensor),
:mod:`.dynmat` (D(k) with per-species masses; Lambda_2 of the relaxed crystal as a Schur complement),
:mod:`.track` (the relaxed path of one sense, states at any strain of it), :mod:`.homogeneous` (relaxed and affine
long waves, Born), :mod:`.zone_criteria` (finite-k over the zone, the periodic crystal),
:mod:`.criteria` (all of them side by side: :func:`basis_stability`), :mod:`.nearyield` (u_c, curvatures,
Omega_4 with the optical coupling, the VDOS law: :func:`basis_near_yield`). The last two are imported on first
use (they pull in the Bravais stability code).
"""

from yieldphonon.numeric.basis.dynmat import (
                                              affine_tensor,
                                              dynamical_matrix,
                                              lam2_affine,
                                              lam2_relaxed,
                                              omega2,
                                              relaxed_tensor,
)
from yieldphonon.numeric.basis.path import (
                                              InternalStrain,
                                              RelaxedPath,
                                              internal_strain,
                                              relaxed_path,
)
from yieldphonon.numeric.basis.relax import OpticalInstability, relax, relaxed_state
from yieldphonon.numeric.basis.state import (
                                              BasisArrays,
                                              BasisState,
                                              basis_arrays,
                                              basis_state,
)

_LAZY = {"BasisStability": "criteria", "basis_stability": "criteria", "BasisNearYield": "nearyield",
         "basis_near_yield": "nearyield"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f"yieldphonon.numeric.basis.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "BasisArrays",
    "BasisNearYield",
    "BasisStability",
    "BasisState",
    "InternalStrain",
    "OpticalInstability",
    "RelaxedPath",
    "affine_tensor",
    "basis_arrays",
    "basis_near_yield",
    "basis_stability",
    "basis_state",
    "dynamical_matrix",
    "internal_strain",
    "lam2_affine",
    "lam2_relaxed",
    "omega2",
    "relax",
    "relaxed_path",
    "relaxed_state",
    "relaxed_tensor",
]
