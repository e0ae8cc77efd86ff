r"""The public function :func:`vdos`: validation, backend choice, the passes, and the assembled :class:`VDOS`.

How it works
------------
1. Validate every argument (ParameterError naming it), build the k-set
   (:class:`~yieldphonon.numeric.vdos.grid.KGrid`) and the bond blocks K_b at
   ``gamma``.
2. Bin range: ``omega_range`` or the default (:func:`~yieldphonon.numeric.vdos.bins.default_range`).
3. Counts: the histogram of every mode (NumPy or compiled backend); the
   simplex methods add their exact bin integrals and still take
   ``negative_modes`` / ``zero_modes`` from a histogram pass, so the
   classification of grid modes is the same for every method.
4. D = counts / (d n_k width), the low-omega fit, and with ``law = (C, p)``
   the ratio D / (C omega^p).

The compiled backend (:mod:`~yieldphonon.numeric.vdos.numba_backend`) is
imported only when used. ``backend="auto"`` takes it only when numba is
installed, its compiled cache exists, and the NumPy path would take longer
than :data:`AUTO_SECONDS` (importing numba, ~0.45 s, and its first call of a
cached kernel, ~0.45 s, cost more than the NumPy path needs at the default
sizes), or, without a cache (a first compile takes ~30 s), longer than
:data:`AUTO_SECONDS_COLD`. The choice is recorded in ``VDOS.backend``.
"""

from __future__ import annotations

import importlib.util
import math
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.model.model import check_model
from yieldphonon.errors import ParameterError, check_int, check_real
from yieldphonon.numeric.vdos import histogram as _hist
from yieldphonon.numeric.vdos.bins import MAX_BINS, LogBins, check_range, default_range, density
from yieldphonon.numeric.vdos.grid import MAX_BUFFER_BYTES, KGrid, bond_matrix
from yieldphonon.numeric.vdos.result import VDOS

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["vdos", "cache_present", "DEFAULT_CELLS", "DEFAULT_BINS", "METHODS", "BACKENDS", "AUTO_SECONDS",
           "AUTO_SECONDS_COLD", "numpy_seconds_estimate"]

DEFAULT_CELLS = {2: 4000, 3: 128}
"""Default cells per primitive direction: 2D 4000 x 4000 (the paper's 32 M modes), 3D 128^3 (6.3 M modes)."""
DEFAULT_BINS = 200
METHODS = {2: ("histogram", "triangle"), 3: ("histogram", "tetrahedron")}
BACKENDS = ("auto", "numpy", "numba")
AUTO_SECONDS = 1.5
"""``backend="auto"`` uses numba (cache present) when the NumPy path is estimated to take longer than this."""
AUTO_SECONDS_COLD = 60.0
"""... and, with no compiled cache yet, longer than this."""
MAX_CHUNK = 1 << 24
# NumPy-path seconds per k-point of the whole zone (half zone included), measured on one core (see benchmarks)
_COST = {("histogram", 2): 1.2e-8, ("histogram", 3): 4.5e-8, ("triangle", 2): 1e-7, ("tetrahedron", 3): 8e-7}


def numpy_seconds_estimate(method, dim, k_points) -> float:
    """Rough NumPy-path time (seconds) of a VDOS of ``k_points`` k-points."""
    t = _COST[(method, dim)] * k_points
    if method != "histogram":
        t += _COST[("histogram", dim)] * k_points
    return t


def _check_law(law):
    if law is None:
        return None
    try:
        C, p = law
        C, p = check_real("law", C), check_real("law", p)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ParameterError):
            raise
        raise ParameterError("law", f"must be a pair (C, p) with D ~ C omega^p, got {law!r}") from None
    if not C > 0:
        raise ParameterError("law", f"the prefactor C must be > 0, got {C!r}")
    return float(C), float(p)


def _numba_available():
    return importlib.util.find_spec("numba") is not None


def cache_present() -> bool:
    """Whether numba's on-disk cache of the compiled kernels exists (checked without importing numba)."""
    import glob
    import os

    here = os.path.dirname(os.path.abspath(__file__))
    if glob.glob(os.path.join(here, "__pycache__", "numba_backend.*.nbi")):
        return True
    root = os.environ.get("NUMBA_CACHE_DIR")
    return bool(root and glob.glob(os.path.join(root, "**", "numba_backend.*.nbi"), recursive=True))


def _resolve_backend(backend, method, dim, k_points):
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ParameterError("backend", f"must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if backend == "numpy":
        return "numpy"
    compiled = method == "histogram"
    if backend == "numba":
        if not _numba_available():
            raise ParameterError("backend", "'numba' needs the optional numba package: "
                                            "pip install 'yieldphonon[numba]' "
                                            "(or use backend='numpy')")
        if not compiled:
            raise ParameterError("backend", f"the numba backend implements method='histogram' only, not {method!r}")
        return "numba"
    if not compiled or not _numba_available():
        return "numpy"
    est = numpy_seconds_estimate(method, dim, k_points)
    return "numba" if est > (AUTO_SECONDS if cache_present() else AUTO_SECONDS_COLD) else "numpy"


@logged
def vdos(model, gamma, *, cells=None, method="histogram", bins=DEFAULT_BINS, omega_range=None, fit_range=None,
         backend="auto", law=None, progress=None, chunk=None, half_zone=True, threads=None, omega=None,
         rtol=1e-6):
    """D(omega) of the periodic supercell ``cells`` of ``model`` at strain ``gamma`` (Fig. 3d, eqmain:analytical_vdos).

    Parameters
    ----------
    model : Model
        Any model, 2D or 3D (:class:`yieldphonon.model.Model`).
    gamma : float
        The signed strain itself (resolve Delta_gamma before calling).
    cells : int, sequence of int or integer (d, d) matrix, optional
        The supercell (:func:`~yieldphonon.numeric.lattice.parse_cells`);
        default :data:`DEFAULT_CELLS`.
    method : {"histogram", "triangle", "tetrahedron", "adaptive"}
        ``histogram``: every mode counted in its bin (exact counts);
        ``triangle`` (2D) / ``tetrahedron`` (3D): the linear-simplex method
        (smooth D from a coarse grid); ``adaptive``: N(< omega) and D(omega)
        of the infinite crystal at the low frequencies ``omega``, by rays and
        adaptive quadrature with error estimates
        (:func:`~yieldphonon.numeric.vdos.adaptive.cumulative`; ``law`` there is
        True/False, and it returns a :class:`~yieldphonon.numeric.vdos.adaptive.Cumulative`).
    bins : int
        Number of logarithmic bins, 2..1e6.
    omega_range : (float, float), optional
        Bin range; default from half a lower estimate of the smallest omega
        near k = 0 to a rigorous upper bound of omega_max. Modes outside are
        counted in ``below`` / ``above``.
    fit_range : (float, float), optional
        Window of the low-omega fit (default: the lowest factor-5 window with
        at least 1000 modes below it, :func:`~yieldphonon.numeric.vdos.bins.default_fit_range`).
    backend : {"auto", "numpy", "numba"}
        Engine of the histogram; ``auto``: see the module notes.
    law : (float, float), optional
        (C, p): an analytic low-omega law D ~ C omega^p (p = (d - 1) / 2 near
        yield, d - 1 in the Debye regime), for ``prefactor_ratio`` and ``ratio``.
    progress : callable, optional
        Called after each block with the fraction of the work done (0..1].
    chunk : int, optional
        k-points (cells) per block; memory is O(chunk) whatever the supercell.
    half_zone : bool
        Use omega(k) = omega(-k) (halves the work; False for testing).
    threads : int, optional
        Threads of the NumPy histogram (default: the cores this process may use, at most 4; 1 inside a sweep,
        whose workers are the parallelism). The counts do not depend on it.
    omega : sequence of float, optional
        ``method="adaptive"`` only: the frequencies.
    rtol : float
        ``method="adaptive"`` only: the relative accuracy asked of each value.

    Returns
    -------
    VDOS

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> r = vdos(Model("triangular", "hertz", h=0.05), 0.0, cells=64, bins=40, backend="numpy")
    >>> r.modes, r.negative_modes, round(r.integral, 12)
    (8190, 0, 1.0)
    """
    if method == "adaptive":
        from yieldphonon.numeric.vdos.adaptive import cumulative

        unused = {"cells": cells, "omega_range": omega_range, "fit_range": fit_range, "progress": progress,
                  "chunk": chunk, "threads": threads}
        for name, value in unused.items():
            if value is not None:
                raise ParameterError(name, "does not apply to method='adaptive' (the infinite crystal, no grid)")
        if omega is None:
            raise ParameterError("omega", "method='adaptive' needs the frequencies omega")
        return cumulative(model, gamma, omega, rtol=rtol, law=True if law is None else law)
    if omega is not None:
        raise ParameterError("omega", f"is for method='adaptive', not {method!r}")
    t0 = time.perf_counter()
    model = check_model(model)
    d = model.dim
    gamma = check_real("gamma", gamma)
    model.check_gamma(gamma)
    if not isinstance(method, str) or method not in ("histogram", "triangle", "tetrahedron"):
        raise ParameterError("method", f"must be 'histogram', 'triangle' (2D), 'tetrahedron' (3D) or 'adaptive', "
                                       f"got {method!r}")
    if method not in METHODS[d]:
        raise ParameterError("method", f"{method!r} is for {'2D' if method == 'triangle' else '3D'} models; "
                                       f"this model is {d}D (use {' or '.join(repr(m) for m in METHODS[d])})")
    nbins = check_int("bins", bins, minimum=2, maximum=MAX_BINS)
    if progress is not None and not callable(progress):
        raise ParameterError("progress", f"must be a callable or None, got {progress!r}")
    if not isinstance(half_zone, (bool, np.bool_)):
        raise ParameterError("half_zone", f"must be True or False, got {half_zone!r}")
    law = _check_law(law)
    if chunk is not None:
        chunk = check_int("chunk", chunk, minimum=1, maximum=MAX_CHUNK)
    if threads is not None:
        threads = check_int("threads", threads, minimum=1, maximum=256)
    grid = KGrid(model, DEFAULT_CELLS[d] if cells is None else cells, name="cells")
    be = _resolve_backend(backend, method, d, grid.total)
    if chunk is None:
        hist = _hist.CHUNK_2D if d == 2 else _hist.CHUNK
        chunk = {"histogram": hist, "triangle": 16384, "tetrahedron": 8192}[method]
        if be == "numba":
            chunk = 1 << 20
    _check_memory(grid, chunk, nbins, method)
    Kf = bond_matrix(model, gamma)
    warnings = []
    if omega_range is None:
        lo, hi, w = default_range(grid, Kf)
        warnings += w
    else:
        lo, hi = check_range(omega_range)
    lb = LogBins(math.log(lo), math.log(hi), nbins)
    n_k = grid.n_k
    modes = d * n_k
    split = 0.2 if method != "histogram" else 1.0  # share of the progress bar for the histogram pass

    def prog(start, share) -> Callable[[float], Any] | None:
        if progress is None:
            return None
        return lambda f: progress(start + share * f)

    if be == "numba":
        from yieldphonon.numeric.vdos import numba_backend

        c = numba_backend.histogram_counts(grid, Kf, lb, half_zone=half_zone, chunk=chunk, progress=prog(0.0, split))
    else:
        c = _hist.histogram_counts(grid, Kf, lb, half_zone=half_zone, chunk=chunk, progress=prog(0.0, split),
                                   threads=threads)
    if method == "histogram":
        slots = c.slots.astype(float)
    else:
        if method == "triangle":
            from yieldphonon.numeric.vdos.triangle import triangle_slots as fn
        else:
            from yieldphonon.numeric.vdos.tetrahedron import tetrahedron_slots as fn
        diag = grid.shortest_diagonal(model.reciprocal_vectors(gamma))
        slots = fn(grid, Kf, lb, half_zone=half_zone, chunk=chunk, progress=prog(split, 1.0 - split), diagonal=diag)
        slots = slots * (n_k / grid.total)
    edges, centres = lb.edges, lb.centres
    inner, D, fit_range, slope, ratio, pre = density(slots, lb, modes, fit_range, law, warnings)
    if c.negative:
        warnings.append(f"{c.negative} modes have omega^2 < 0 (past yield): kept in the normalisation, not in D")
    return VDOS(
        omega_edges=edges, omega=centres, D=D, counts=inner, modes=int(modes), negative_modes=int(c.negative),
        zero_modes=int(c.zero), below=float(slots[0]), above=float(slots[-1]), low_omega_exponent=slope,
        fit_range=tuple(fit_range), prefactor_ratio=pre, ratio=ratio, law=law, method=method, backend=be,
        supercell=grid.S.tolist(), k_points=int(grid.total), gamma=float(gamma), model=model.label,
        seconds=time.perf_counter() - t0, warnings=warnings, extra={"recomputed": int(c.recomputed)},
    )


def _check_memory(grid, chunk, nbins, method):
    """Largest single buffer of the computation (bytes) within :data:`MAX_BUFFER_BYTES`, else ParameterError."""
    R, C = grid.max_rect(chunk)
    n = (R + 1) * (C + 1)
    per_point = {"histogram": 8 * 3, "triangle": 8 * 2, "tetrahedron": 8 * 6}[method]
    sizes = {"chunk": per_point * n, "bins": 8 * _hist.LANES * (nbins + 3)}
    name, largest = max(sizes.items(), key=lambda kv: kv[1])
    if largest > MAX_BUFFER_BYTES:
        raise ParameterError(name, f"a buffer of {largest / 2**20:.0f} MiB would exceed the limit "
                                   f"{MAX_BUFFER_BYTES >> 20} MiB: lower {name}")
