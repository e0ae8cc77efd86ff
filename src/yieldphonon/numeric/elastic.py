r"""Stress and elastic stiffness of the homogeneously deformed crystal (eqmain:stress; Born criterion).

Per particle (V the volume of the *deformed* cell, V(gamma) = V(0) |det F(gamma)| from
:meth:`Model.volume`: the cell area times the depth d in 2D, the cell volume in 3D),

    sigma_ij = (1/V) sum_R phi'(r) R_i R_j / r                          (Cauchy stress, tension > 0)
    C_ijkl   = (1/V) sum_R (phi'' - phi'/r) R_i R_j R_k R_l / r^2        (Born-Huang, at the current state)
    A_ijkl   = C_ijkl + delta_ik sigma_jl = (1/V) sum_R R_j R_l K_R,ik   (acoustic tensor: Lambda_2 / V)
    B_ijkl   = C_ijkl + (delta_ik sigma_jl + delta_jk sigma_il + delta_il sigma_jk + delta_jl sigma_ik
                         - 2 delta_kl sigma_ij) / 2                       (Wallace's stress-strain coefficients)

sums over bond pairs. sigma = -P (the virial pressure), so sigma_xy > 0 under
positive simple shear, as LAMMPS's -pxy; the paper's eqmain:stress taken
literally is -sigma (README, errata). Born's criterion for the stressed
crystal (Wang, Li, Yip and Phillpot, PRB 52, 12627 (1995); Mouhat and
Coudert, PRB 90, 224104 (2014) for the unstressed case) is that the
symmetrised B, as a 3 x 3 (2D) or 6 x 6 (3D) matrix on symmetric strains
in Mandel notation, be positive definite. Units kappa d^(alpha-2) in 2D.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from yieldphonon.numeric.geometry import bond_arrays

__all__ = ["stress", "elastic_constants", "born_matrix", "born_matrix_from", "born_min_eigenvalue", "born_min_from",
           "mandel_pairs"]


def stress(model, gamma) -> np.ndarray:
    """Cauchy stress sigma_ij of the affinely deformed crystal, shape (..., d, d) (``gamma`` broadcasts).

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> round(float(stress(Model("triangular", "hertz", h=0.05), 0.1)[0, 1]), 8)
    0.01161217
    """
    ba = bond_arrays(model)
    g = np.asarray(model.check_gamma(gamma), dtype=float)
    from yieldphonon.numeric.geometry import geometry

    R, r, xi, _ = geometry(ba, g)
    _, dphi, _, _ = ba.pair(xi)
    dphi = np.asarray(dphi)
    vol = model.volume(g)  # the deformed cell, V(0) |det F|
    return np.einsum("...b,...bi,...bj->...ij", dphi / r, R, R) / np.asarray(vol)[..., None, None]


def elastic_constants(model, gamma) -> np.ndarray:
    """C_ijkl at the deformed state, shape (..., d, d, d, d) (``gamma`` broadcasts)."""
    ba = bond_arrays(model)
    g = np.asarray(model.check_gamma(gamma), dtype=float)
    from yieldphonon.numeric.geometry import geometry

    R, r, xi, _ = geometry(ba, g)
    _, dphi, ddphi, _ = ba.pair(xi)
    c = (np.asarray(ddphi) - np.asarray(dphi) / r) / r**2
    vol = np.asarray(model.volume(g))
    d = R.shape[-1]
    RR = (R[..., :, None] * R[..., None, :]).reshape(R.shape[:-1] + (d * d,))  # (..., nb, d*d)
    C = np.swapaxes(c[..., None] * RR, -1, -2) @ RR  # sum_b c_b (R R)_ij (R R)_kl: one matrix product
    return C.reshape(C.shape[:-2] + (d, d, d, d)) / vol[..., None, None, None, None]


def mandel_pairs(d) -> tuple[list[tuple[int, int]], np.ndarray]:
    """Index pairs (i, j) of the Mandel basis of symmetric d x d tensors and their weights (1 or sqrt 2)."""
    pairs = [(i, i) for i in range(d)] + ([(0, 1)] if d == 2 else [(1, 2), (0, 2), (0, 1)])
    w = [1.0] * d + [np.sqrt(2.0)] * (len(pairs) - d)
    return pairs, np.array(w)


def born_matrix(model, gamma) -> np.ndarray:
    """The symmetrised stress-strain coefficients B in Mandel notation, shape (..., 3, 3) in 2D, (..., 6, 6) in 3D."""
    return born_matrix_from(elastic_constants(model, gamma), stress(model, gamma))


def born_matrix_from(C, s) -> np.ndarray:
    """B in Mandel notation from elastic constants C (..., d, d, d, d) and the Cauchy stress s (..., d, d) (any
    crystal: a crystal with a basis passes its relaxed C), shape (..., 3, 3) in 2D, (..., 6, 6) in 3D."""
    d = C.shape[-1]
    I = np.eye(d)
    B = C + 0.5 * (np.einsum("ik,...jl->...ijkl", I, s) + np.einsum("jk,...il->...ijkl", I, s)
                   + np.einsum("il,...jk->...ijkl", I, s) + np.einsum("jl,...ik->...ijkl", I, s)
                   - 2 * np.einsum("kl,...ij->...ijkl", I, s))
    pairs, w = mandel_pairs(d)
    ij = np.array(pairs)
    M = B[..., ij[:, 0][:, None], ij[:, 1][:, None], ij[:, 0][None, :], ij[:, 1][None, :]] * np.outer(w, w)
    return 0.5 * (M + np.swapaxes(M, -1, -2))


def born_min_eigenvalue(model, gamma) -> tuple[Any, np.ndarray]:  # (float or ndarray (...), eps)
    """(smallest eigenvalue of the Born matrix, its eigen-strain as a symmetric d x d tensor).

    ``gamma`` may be an array: then arrays of shape (...) and (..., d, d).
    """
    return born_min_from(born_matrix(model, gamma), model.dim)


def born_min_from(M, d) -> tuple[Any, np.ndarray]:
    """(smallest eigenvalue, its eigen-strain (..., d, d)) of Born matrices M (..., 3, 3) or (..., 6, 6)."""
    w, V = np.linalg.eigh(M)
    pairs, wt = mandel_pairs(d)
    eps = np.zeros(np.shape(w)[:-1] + (d, d))
    for a, (i, j) in enumerate(pairs):
        eps[..., i, j] = eps[..., j, i] = V[..., a, 0] / wt[a]
    if np.ndim(w) == 1:
        return float(w[0]), eps
    return w[..., 0], eps
