"""Numeric layer: NumPy on the generated kernels (never imports SymPy).

Units d = m = kappa = 1; k includes 2 pi; k = 0 excluded on lattices.
"""

from yieldphonon.numeric.eigenmode import Eigenmode, eigenmode, lattice_positions, soft_mode_at_yield
from yieldphonon.numeric.kernels import load
from yieldphonon.numeric.lattice import (
    along,
    cartesian_grid,
    lattice_k,
    lattice_phase_factors,
    polar,
    primitive_vectors,
    reciprocal_vectors,
)
from yieldphonon.numeric.spectrum import eigenvectors, frequency, lattice_spectrum, omega2, relative_error_bound
from yieldphonon.numeric.stress import sigma, sigma_xy
from yieldphonon.numeric.yielding import (
    ContinuumYield,
    LatticeYield,
    gamma_c_continuum,
    gamma_c_lattice,
    inset_scaling,
    min_omega2,
)

__all__ = [
    "ContinuumYield", "Eigenmode", "LatticeYield", "along", "cartesian_grid", "eigenmode", "eigenvectors",
    "frequency", "gamma_c_continuum", "gamma_c_lattice", "inset_scaling", "lattice_k", "lattice_phase_factors",
    "lattice_positions", "lattice_spectrum", "load", "min_omega2", "omega2", "polar", "primitive_vectors",
    "reciprocal_vectors", "relative_error_bound", "sigma", "sigma_xy", "soft_mode_at_yield",
]
