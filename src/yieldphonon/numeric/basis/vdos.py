r"""The vibrational density of states of a periodic crystal with a basis: every branch, every k of the supercell.

The N_1 x ... x N_d supercell of the primitive cell (n_sites particles each) has the wave vectors
k = sum_i (m_i / N_i) b_i(gamma), 0 <= m_i < N_i (b_i the reciprocal vectors of the sheared cell), and at each
the n_sites d eigenvalues omega^2 of the dynamical matrix of the relaxed crystal
(:func:`~yieldphonon.numeric.basis.dynmat.dynamical_matrix`, LAPACK in batches). Every mode is counted in its
logarithmic bin (the histogram method of :mod:`yieldphonon.numeric.vdos`, the same :class:`~yieldphonon.numeric.vdos.result.VDOS`
result and normalisation): ``modes`` = n_sites d N - d (the d acoustic zeros at k = 0 are not modes of the
count), D = counts / (modes width); omega^2 < 0 (past an instability) kept in the normalisation and counted in
``negative_modes``. Optical branches are there: D has a gap or peaks above the acoustic band.

Default range: from a quarter of the lowest acoustic frequency the grid can hold,
sqrt(min_u lambda_min(Lambda_2(u))) min_i |b_i| / N_i (the relaxed long-wave tensor), to a rigorous bound of
omega_max (the largest block-row sum of ||D|| over the bonds, Gershgorin); modes outside are ``below`` /
``above``. Units d = m = kappa = 1; k includes 2 pi.
"""

from __future__ import annotations

import math
import time

import numpy as np

from yieldphonon.errors import ParameterError, check_int, check_real
from yieldphonon.model.basis_model import check_basis_model
from yieldphonon.numeric.basis.dynmat import dynamical_matrix, lam2_relaxed
from yieldphonon.numeric.basis.relax import relaxed_state
from yieldphonon.numeric.vdos.bins import LogBins, check_range, density
from yieldphonon.numeric.vdos.result import VDOS

__all__ = ["basis_vdos", "DEFAULT_BASIS_CELLS", "MAX_BASIS_MODES"]

DEFAULT_BASIS_CELLS = {2: 256, 3: 32}
"""Default cells per primitive direction (2D 256^2, 3D 32^3)."""
MAX_BASIS_MODES = 10**8
"""Most modes (n_sites d N) of one call (LAPACK on every k: about an hour at this size)."""
CHUNK = 4096
"""Wave vectors per LAPACK batch."""


def _cells(cells, dim) -> tuple:
    if cells is None:
        return (DEFAULT_BASIS_CELLS[dim],) * dim
    if isinstance(cells, (str, bytes)):
        raise ParameterError("cells", f"must be an int or {dim} ints (a diagonal supercell), got {cells!r:.60}")
    seq = (cells,) * dim if np.ndim(cells) == 0 else tuple(cells)
    if len(seq) != dim:
        raise ParameterError("cells", f"must be an int or {dim} ints (a diagonal supercell), got {cells!r:.60}")
    return tuple(check_int("cells", n, minimum=1, maximum=10**6) for n in seq)


def _directions(d, n=64) -> np.ndarray:
    """Unit directions covering the half circle / a Fibonacci half sphere (for the default range)."""
    if d == 2:
        t = np.pi * np.arange(n) / n
        return np.stack([np.cos(t), np.sin(t)], -1)
    i = np.arange(4 * n) + 0.5
    z = i / (4 * n)
    phi = np.pi * (1 + 5**0.5) * i
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], -1)


def _default_range(st, B, reps) -> tuple[float, float]:
    """(lo, hi): a quarter of the lowest acoustic frequency on the grid, and a rigorous bound of omega_max."""
    arr = st.arrays
    kmin = float(min(np.linalg.norm(B[i]) / n for i, n in enumerate(reps)))
    lam = np.linalg.eigvalsh(lam2_relaxed(st, _directions(st.dim)))[:, 0]
    soft = float(np.min(lam))
    # Gershgorin on the blocks: a bond adds ||K_b|| / m at most twice to the block rows of each of its sites
    # (the constant diagonal and the phase term; 4 sin^2 <= 4 within a sublattice), m the lighter of the two
    norms = np.linalg.norm(st.K, ord=2, axis=(1, 2)) / np.minimum(arr.masses[arr.p], arr.masses[arr.q])
    row = np.zeros(arr.n_sites)
    np.add.at(row, arr.p, 2 * norms)
    np.add.at(row, arr.q, 2 * norms)
    hi = math.sqrt(float(row.max())) * (1 + 1e-9)
    lo = 0.25 * math.sqrt(soft) * kmin if soft > 0 else 1e-6 * hi
    return max(lo, 1e-12 * hi), hi


def basis_vdos(model, gamma, *, cells=None, bins=200, omega_range=None, fit_range=None, law=None) -> VDOS:
    """D(omega) of the periodic supercell ``cells`` of a crystal with a basis at strain ``gamma`` (all branches).

    Parameters
    ----------
    model : BasisModel
    gamma : float
        The signed strain (the crystal at its relaxed internal shifts there).
    cells : int or sequence of dim ints, optional
        The diagonal supercell N_i (default :data:`DEFAULT_BASIS_CELLS`); at most :data:`MAX_BASIS_MODES` modes.
    bins : int
        Logarithmic bins, 2 .. 10^6.
    omega_range, fit_range : (float, float), optional
        As :func:`yieldphonon.numeric.vdos.vdos`.
    law : (float, float), optional
        (C, p) of a low-omega law D ~ C omega^p for the ratio.

    Returns
    -------
    VDOS
        ``method="histogram"``, ``backend="numpy"``; ``extra["sites"]`` = n_sites.
    """
    t0 = time.perf_counter()
    model = check_basis_model(model)
    d, ns = model.dim, model.n_sites
    gamma = check_real("gamma", gamma)
    model.check_gamma(gamma)
    reps = _cells(cells, d)
    N = math.prod(reps)
    if ns * d * N > MAX_BASIS_MODES:
        raise ParameterError("cells", f"{' x '.join(map(str, reps))} cells x {ns * d} branches = {ns * d * N:.3g} "
                                      f"modes exceeds the limit {MAX_BASIS_MODES:.0e}")
    nbins = check_int("bins", bins, minimum=2, maximum=10**6)
    if law is not None:
        C, p = (check_real("law", x) for x in law)
        law = (C, p)
    st = relaxed_state(model, gamma)
    B = model.reciprocal_vectors(gamma)
    lo, hi = _default_range(st, B, reps) if omega_range is None else check_range(omega_range)
    lb = LogBins(math.log(lo), math.log(hi), nbins)
    edges = lb.edges
    slots = np.zeros(nbins + 2)
    negative = zero = 0
    m = np.indices(reps).reshape(d, -1).T  # (N, d), k = 0 first
    frac = m / np.asarray(reps, dtype=float)
    for start in range(0, N, CHUNK):
        k = frac[start:start + CHUNK] @ B
        w = np.linalg.eigvalsh(dynamical_matrix(st, k))
        if start == 0:  # k = 0: its d acoustic zeros (translations) are not modes of the count
            w = np.concatenate([w[0, d:], w[1:].reshape(-1)])
        w = w.reshape(-1)
        negative += int(np.count_nonzero(w < 0))
        zero += int(np.count_nonzero(w == 0))
        om = np.sqrt(w[w > 0])
        slots += np.bincount(np.searchsorted(edges, om, side="right"), minlength=nbins + 2)[:nbins + 2]
    modes = ns * d * N - d
    centres = lb.centres
    warnings: list = []
    inner, D, fit_range, slope, ratio, pre = density(slots, lb, modes, fit_range, law, warnings)
    if negative:
        warnings.append(f"{negative} modes have omega^2 < 0 (past an instability): kept in the normalisation, "
                        "not in D")
    return VDOS(omega_edges=edges, omega=centres, D=D, counts=inner, modes=int(modes), negative_modes=negative,
                zero_modes=zero, below=float(slots[0]), above=float(slots[-1]), low_omega_exponent=slope,
                fit_range=tuple(fit_range), prefactor_ratio=pre, ratio=ratio, law=law, method="histogram",
                backend="numpy", supercell=np.diag(reps).tolist(), k_points=int(N), gamma=float(gamma),
                model=model.label, seconds=time.perf_counter() - t0, warnings=warnings, extra={"sites": ns})
