"""Numeric layer: NumPy on the generated kernels, for any model (never imports SymPy).

Units d = m = kappa = 1; k includes 2 pi; k = 0 excluded on periodic crystals;
strains are signed (the loading sense). Every function takes a resolved
:class:`yieldphonon.model.Model`. The public names below are imported on first
use (PEP 562), so that the command line starts fast.
"""

from yieldphonon._lazy import lazy

_EXPORTS = {
    # spectra
    "omega2": "spectrum", "eigenvectors": "spectrum", "frequency": "spectrum",
    # yield and stability
    "continuum_yield": "yielding", "ContinuumYield": "yielding", "ellipticity": "yielding",
    "lattice_yield": "lattice", "LatticeYield": "lattice", "lattice_spectrum": "lattice", "k_vectors": "lattice",
    "stability": "stability", "StabilityReport": "stability",
    "near_yield": "asymptotics", "NearYield": "asymptotics",
    # stress
    "stress": "elastic", "elastic_constants": "elastic", "born_matrix": "elastic",
    # strains
    "resolve_strain": "strain", "Strain": "strain",
    # dispersion
    "dispersion_map": "dispersion", "angular": "dispersion", "along_soft_direction": "dispersion",
    "collapse": "dispersion", "zone_polygon": "zone",
    # precision
    "omega2_checked": "precision", "omega2_precise": "precision",
    # modes
    "eigenmode": "eigenmode", "soft_mode_at_yield": "eigenmode", "crystal_positions": "eigenmode",
    # VDOS
    "vdos": "vdos", "VDOS": "vdos",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy("yieldphonon.numeric", _EXPORTS, globals())
