r"""Vibrational density of states of a periodic supercell of any model, 2D or 3D (Fig. 3d, eqmain:analytical_vdos).

D(omega) = (d n_k)^{-1} sum_{k != 0} sum_branches delta(omega - omega_s(k)) on
logarithmic bins, normalised by all d n_k modes of the k-set of the supercell
(n_k = number of k != 0), so that the integral of D is 1 when every mode is
stable and in range. Units d = m = kappa = 1; k includes 2 pi.

Modules (one concept each; none imports SymPy, matplotlib or numba, except the
compiled backend, imported only when used):

``grid``
    The k-set (:class:`KGrid`) walked in bounded rectangles, the half zone,
    Lambda(k) from exact tabulated phases (:class:`LambdaBlocks`).
``blockeig``
    In-place closed-form eigenvalues of the 2 x 2 / 3 x 3 blocks (3D with an error bound).
``bins``
    Logarithmic bins, the default range, the low-omega fit.
``histogram``
    Mode counts (the NumPy reference path).
``simplex``, ``triangle``, ``tetrahedron``
    The linear-triangle (2D) and linear-tetrahedron (3D) methods.
``numba_backend``
    The optional compiled histogram.
``result``, ``core``
    :class:`VDOS` and :func:`vdos`.
"""

from yieldphonon.numeric.vdos.bins import LogBins, default_fit_range, fit_low_omega
from yieldphonon.numeric.vdos.core import (AUTO_SECONDS, BACKENDS, DEFAULT_BINS, DEFAULT_CELLS, METHODS, cache_present,
                                           vdos)
from yieldphonon.numeric.vdos.grid import KGrid, LambdaBlocks
from yieldphonon.numeric.vdos.result import VDOS

__all__ = ["vdos", "VDOS", "LogBins", "KGrid", "LambdaBlocks", "fit_low_omega", "default_fit_range", "cache_present",
           "AUTO_SECONDS", "BACKENDS", "DEFAULT_BINS", "DEFAULT_CELLS", "METHODS"]
