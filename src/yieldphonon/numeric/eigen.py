"""Eigenvalues and eigenvectors of the symmetric d x d matrices Lambda (d = 2, 3), from generated kernels.

d = 2: the stable closed form of eqmain:eigenvalue (omega_-^2 = 2 det / (tr +
sqrt(disc))); d = 3: the trigonometric closed form (:mod:`yieldphonon.codegen.kernels`).
Both are backward stable: every eigenvalue carries an absolute error of a few
ulps of the largest, so the soft one's relative error is about
``KERNEL_ULPS * eps * lambda_max / |lambda_min|`` (:func:`relative_error_bound`).
Object arrays of mpmath numbers go through the generated mpmath twins.

Shapes: ``L`` (..., d, d) gives eigenvalues (..., d), ascending.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

import numpy as np

__all__ = ["eigvalsh", "eigvalsh2", "eigh", "screen_min", "relative_error_bound", "KERNEL_ULPS"]

KERNEL_ULPS = 16.0
"""Eigenvalues are within KERNEL_ULPS eps lambda_max of the exact ones (tests/numeric/test_eigen.py)."""
EPS = np.finfo(float).eps


@lru_cache(maxsize=None)
def _mod(name):
    return importlib.import_module(f"yieldphonon.numeric._generated.{name}")


def _entries(L):
    d = L.shape[-1]
    if d == 2:
        return L[..., 0, 0], L[..., 0, 1], L[..., 1, 1]
    return L[..., 0, 0], L[..., 1, 1], L[..., 2, 2], L[..., 0, 1], L[..., 1, 2], L[..., 0, 2]


def eigvalsh(L) -> np.ndarray:
    """Eigenvalues of symmetric matrices, ascending, shape (..., d).

    Parameters
    ----------
    L : ndarray, shape (..., d, d), d = 2 or 3
        Symmetric (only the upper triangle is read); float64 or mpmath objects.
    """
    L = np.asarray(L)
    d = L.shape[-1]
    if L.dtype == object:
        mod = _mod("eig2x2_mp" if d == 2 else "eig3x3_mp")
        fn = np.frompyfunc(mod.omega2_pm if d == 2 else mod.eigvals3, 3 if d == 2 else 6, d)
        out = fn(*_entries(L))
        return np.stack([np.asarray(o, dtype=object) for o in out], axis=-1)
    if d == 2:
        ws = _mod("eig2x2").omega2_pm(*_entries(L))
    elif d == 3:
        ws = _mod("eig3x3").eigvals3(*_entries(L))
    else:
        raise ValueError(f"eigvalsh: d = {d} (2 or 3 only)")
    out = np.empty(L.shape[:-1])  # filled column by column (np.stack costs ~5 times more on small stacks)
    for j, w in enumerate(ws):
        out[..., j] = w
    return out


def eigvalsh2(Lxx, Lxy, Lyy) -> tuple[np.ndarray, np.ndarray]:
    """(lambda_min, lambda_max) of symmetric 2 x 2 matrices given by their entries, float64 arrays of one shape
    (...): :func:`eigvalsh` without the stacking (for entries stored as rows, strains last)."""
    return _mod("eig2x2").omega2_pm(Lxx, Lxy, Lyy)


def screen_min(Lf, d) -> np.ndarray:
    """The smallest eigenvalue of symmetric matrices given flattened, ``Lf`` (..., d*d) row-major, shape (...).

    For screening grids: in 3D the trigonometric form alone (``lmin3_screen``: a few ulps of the largest
    eigenvalue, ~sqrt(eps) of the spread where the two lowest nearly coincide); in 2D the stable closed form.
    """
    if d == 2:
        return np.asarray(_mod("eig2x2").omega2_pm(Lf[..., 0], Lf[..., 1], Lf[..., 3])[0], dtype=float)
    return np.asarray(_mod("eig3x3").lmin3_screen(Lf[..., 0], Lf[..., 4], Lf[..., 8], Lf[..., 1], Lf[..., 5],
                                                  Lf[..., 2])[0], dtype=float)


def eigh(L) -> tuple[np.ndarray, np.ndarray]:
    """(eigenvalues (..., d) ascending, unit eigenvectors (..., d, d) as columns) of symmetric ``L`` (float64)."""
    L = np.asarray(L, dtype=float)
    d = L.shape[-1]
    if d == 2:
        w = eigvalsh(L)
        umx, umy, upx, upy = _mod("eig2x2").eigvec_pm(*_entries(L))
        V = np.stack([np.stack([umx, upx], -1), np.stack([umy, upy], -1)], -2)
        return w, np.asarray(V, dtype=float)
    out = [np.asarray(x, dtype=float) for x in _mod("eig3x3").eigh3(*_entries(L))]
    w = np.stack(out[:3], -1)
    V = np.stack([np.stack(out[3 + 3 * j: 6 + 3 * j], -1) for j in range(3)], -1)
    return w, V


def relative_error_bound(lam_min, lam_max, eps=EPS) -> np.ndarray:
    """Relative accuracy of the soft eigenvalue: KERNEL_ULPS eps |lam_max| / |lam_min| (inf where lam_min = 0)."""
    wm = np.abs(np.asarray(lam_min, dtype=float))
    wp = np.abs(np.asarray(lam_max, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(wm > 0, KERNEL_ULPS * eps * wp / np.where(wm > 0, wm, 1.0), np.inf)
    return np.where((wm == 0) & (wp == 0), 0.0, out)
