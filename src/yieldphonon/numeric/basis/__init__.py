"""Crystals with a basis: the relaxed path (internal shifts), stress, all branches and the relaxed acoustic tensor.

Modules: :mod:`.state` (bonds at a strain and internal shifts; energy, gradient, Hessian), :mod:`.relax`
(Newton with continuation in gamma; the zone-centre optical instability), :mod:`.path` (the relaxed and affine
energy and stress along the path; the internal-strain tensor),
:mod:`.dynmat` (D(k) with per-species masses; Lambda_2 of the relaxed crystal as a Schur complement).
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

__all__ = ["BasisArrays", "BasisState", "InternalStrain", "OpticalInstability", "RelaxedPath", "affine_tensor",
           "basis_arrays", "basis_state", "dynamical_matrix", "internal_strain", "lam2_affine", "lam2_relaxed",
           "omega2", "relax", "relaxed_path", "relaxed_state", "relaxed_tensor"]
