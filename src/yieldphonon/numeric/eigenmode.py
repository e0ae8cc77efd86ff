"""Plane-wave eigenmodes of a periodic crystal as displacement fields (Fig. 2b inset)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from yieldphonon.errors import ParameterError, check_int
from yieldphonon.numeric.lattice import PhaseTable, lattice_yield, parse_cells
from yieldphonon.numeric.spectrum import eigenvectors, wave_vectors

__all__ = ["Eigenmode", "eigenmode", "soft_mode_at_yield", "crystal_positions"]


def crystal_positions(model, cells, gamma=0.0) -> np.ndarray:
    """Reference positions R_p = sum_i n_i s_i(gamma) of one representative per site of the supercell, shape (n, dim).

    For cells = diag(N) these are n_i = 0..N_i - 1 (C order, the last index fastest).
    """
    S = parse_cells(cells, model.dim)
    pt = PhaseTable(model.bonds.n, S)
    if pt.total > 10**6:
        raise ParameterError("N", "positions of at most 1e6 particles")
    n = pt.indices(0, pt.total)
    return n @ model.primitive_vectors(gamma)


@dataclass(frozen=True)
class Eigenmode:
    """A real plane-wave mode u_p = U cos(k . R_p) on the crystal.

    Attributes
    ----------
    positions : ndarray, shape (n, dim)
    displacement : ndarray, shape (n, dim)
        Unit-amplitude polarisation U times cos(k . R_p).
    k : ndarray, shape (dim,)
    polarisation : ndarray, shape (dim,)
    omega2 : float
    gamma : float
    branch : int
        0 = the lowest.
    """

    positions: np.ndarray
    displacement: np.ndarray
    k: np.ndarray
    polarisation: np.ndarray
    omega2: float
    gamma: float
    branch: int


def eigenmode(model, cells, k, *, gamma, branch=0) -> Eigenmode:
    """The mode of ``branch`` (0 = lowest) at wave vector ``k`` as a field on the crystal of ``cells``."""
    k = wave_vectors(model, k)
    if k.shape != (model.dim,):
        raise ParameterError("k", f"must be one wave vector of length {model.dim}, got shape {k.shape}")
    branch = check_int("branch", branch, minimum=0, maximum=model.dim - 1)
    w, V = eigenvectors(model, k, gamma)
    U = V[:, branch]
    pos = crystal_positions(model, cells, gamma)
    return Eigenmode(positions=pos, displacement=np.outer(np.cos(pos @ k), U), k=k, polarisation=U,
                     omega2=float(w[branch]), gamma=float(gamma), branch=branch)


def soft_mode_at_yield(model, cells=6) -> Eigenmode:
    """The lowest mode at the finite-size gamma_c (Fig. 2b inset)."""
    y = lattice_yield(model, cells)
    return eigenmode(model, cells, y.k_soft[0], gamma=y.gamma_c)
