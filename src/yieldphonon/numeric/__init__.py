"""Numeric layer: NumPy on the generated kernels (never imports SymPy).

Units d = m = kappa = 1; k includes 2 pi; k = 0 excluded on lattices.
The public names below are imported on first use (PEP 562), so that the
command line starts fast.
"""

import importlib

_EXPORTS = {
    "Eigenmode": "eigenmode", "eigenmode": "eigenmode", "lattice_positions": "lattice",
    "soft_mode_at_yield": "eigenmode",
    "load": "kernels",
    "along": "lattice", "cartesian_grid": "lattice", "lattice_k": "lattice", "lattice_phase_factors": "lattice",
    "polar": "lattice", "primitive_vectors": "lattice", "reciprocal_vectors": "lattice",
    "eigenvectors": "spectrum", "frequency": "spectrum", "lattice_spectrum": "spectrum", "omega2": "spectrum",
    "relative_error_bound": "spectrum",
    "sigma": "stress", "sigma_xy": "stress",
    "ContinuumYield": "yielding", "LatticeYield": "yielding", "gamma_c_continuum": "yielding",
    "gamma_c_lattice": "yielding", "inset_scaling": "yielding", "min_omega2": "yielding",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    mod = _EXPORTS.get(name)
    if mod is None:
        raise AttributeError(f"module 'yieldphonon.numeric' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"yieldphonon.numeric.{mod}"), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(list(globals()) + __all__)
