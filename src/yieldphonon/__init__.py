"""yieldphonon: phonons of sheared athermal crystals near yielding.

Start from a model, then ask it questions::

    >>> import yieldphonon as yp
    >>> m = yp.Model("triangular", "hertz", h=0.05)     # the paper's crystal
    >>> c = yp.continuum_yield(m)                      # gamma_c, theta_c (Eq. (A7))
    >>> round(c.gamma_c, 8), round(c.theta_c / 3.141592653589793, 5)
    (0.11140673, 0.531)
    >>> yp.stability(yp.Model("square", "hertz", h=0.05)).stable_at_rest
    False

The model
    :class:`Model` (crystal ``triangular``, ``square``, ``sc``, ``bcc``, ``fcc`` or
    primitive vectors; potential ``hertz``, ``hooke``, ``wca``, ``powerlaw:ALPHA``,
    ``lj:RC`` or :func:`custom`; ``h`` or ``spacing``; ``orientation``; ``loading``;
    ``sense``). Its bond set is the single source of the physics.
Exact series (SymPy)
    :func:`yield_series` (gamma_c, theta_c, d_gamma Omega_2, d_theta^2 Omega_2,
    Omega_4, the VDOS prefactor as series in h; variables ``yieldphonon.symbolic.symbols``).
Yield and stability
    :func:`continuum_yield`, :func:`lattice_yield`, :func:`stability` (long-wave,
    finite-k and Born criteria side by side), :func:`near_yield` (A, B, curvatures,
    the VDOS law D ~ C omega^{d-3/2}).
Spectra and dispersion
    :func:`omega2`, :func:`eigenvectors`, :func:`omega2_checked`, :func:`omega2_precise`,
    :func:`dispersion_map`, :func:`angular`, :func:`along_soft_direction`, :func:`collapse`.
VDOS
    :func:`vdos` (histogram, triangle (2D), tetrahedron (3D)).
Stress
    :func:`stress` (virial, Eq. (2) with sigma = -P), :func:`born_matrix`.
DEM
    :func:`run_dem` (quasistatic engine or LAMMPS, 2D and 3D, MPI ranks).
Maps
    :func:`sweep` (any quantity over model parameters on dask.distributed, into an
    xarray Dataset written incrementally to zarr; :mod:`yieldphonon.sweep`).
Figures and reports
    :mod:`yieldphonon.scenes` (one function per figure, returning matplotlib Figures),
    :func:`reproduce`, ``yieldphonon report precision``.

Units d = m = kappa = 1; k includes 2 pi. Errors: :class:`ParameterError` (bad
input, named), :class:`ConvergenceError`, :class:`NoYieldError`, all
:class:`YieldphononError`. Importing the package imports neither SymPy nor
matplotlib; each name is loaded on first use.
"""

from yieldphonon._lazy import lazy
from yieldphonon._version import __version__
from yieldphonon.errors import ConvergenceError, NoYieldError, ParameterError, YieldphononError

_LAZY = {
    "Model": "yieldphonon.model", "custom": "yieldphonon.model", "Lattice": "yieldphonon.model",
    "get_potential": "yieldphonon.model",
    "yield_series": "yieldphonon.symbolic.cache:cached_yield_series",
    "continuum_yield": "yieldphonon.numeric.yielding", "lattice_yield": "yieldphonon.numeric.lattice",
    "stability": "yieldphonon.numeric.stability", "near_yield": "yieldphonon.numeric.asymptotics",
    "omega2": "yieldphonon.numeric.spectrum", "eigenvectors": "yieldphonon.numeric.spectrum",
    "omega2_checked": "yieldphonon.numeric.precision", "omega2_precise": "yieldphonon.numeric.precision",
    "dispersion_map": "yieldphonon.numeric.dispersion", "angular": "yieldphonon.numeric.dispersion",
    "along_soft_direction": "yieldphonon.numeric.dispersion", "collapse": "yieldphonon.numeric.dispersion",
    "resolve_strain": "yieldphonon.numeric.strain", "vdos": "yieldphonon.numeric.vdos",
    "stress": "yieldphonon.numeric.elastic", "born_matrix": "yieldphonon.numeric.elastic",
    "eigenmode": "yieldphonon.numeric.eigenmode", "run_dem": "yieldphonon.dem",
    "reproduce": "yieldphonon.scenes:run", "sweep": "yieldphonon.sweep:_package",
    "to_phonopy": "yieldphonon.interop", "write_phonopy": "yieldphonon.interop", "read_phonopy": "yieldphonon.interop",
    "to_ase": "yieldphonon.interop", "lattice_from_ase": "yieldphonon.interop", "model_from_ase": "yieldphonon.interop",
    "band_path": "yieldphonon.numeric.bandpath", "write_band_yaml": "yieldphonon.numeric.modefile",
    "write_extxyz": "yieldphonon.numeric.modefile",
}

__all__ = ["__version__", "ConvergenceError", "NoYieldError", "ParameterError", "YieldphononError", *sorted(_LAZY)]


__getattr__, __dir__ = lazy("yieldphonon", _LAZY, globals())
