"""Eigenmodes on the lattice as displacement fields (Fig. 2b inset)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from yieldphonon.errors import ParameterError, check_finite
from yieldphonon.numeric._checks import resolve
from yieldphonon.numeric.lattice import lattice_positions
from yieldphonon.numeric.spectrum import eigenvectors, omega2
from yieldphonon.numeric.yielding import gamma_c_lattice


@dataclass(frozen=True)
class Eigenmode:
    """A real plane-wave mode u_p = U cos(k . R_p) on the lattice.

    Attributes
    ----------
    positions : ndarray, shape (Nx*Ny, 2)
        R_p = n1 s1 + n2 s2, n_i = 0..N_i - 1, units d.
    displacement : ndarray, shape (Nx*Ny, 2)
        Unit-amplitude polarisation U times cos(k . R_p).
    k : ndarray, shape (2,)
    polarisation : ndarray, shape (2,)
    omega2 : float
    """

    positions: np.ndarray
    displacement: np.ndarray
    k: np.ndarray
    polarisation: np.ndarray
    omega2: float
    gamma: float


def eigenmode(Nx, Ny, k, *, gamma, h=None, potential="hertz", branch="minus"):
    """The mode of branch ``minus`` or ``plus`` at wave vector ``k`` as a field."""
    if branch not in ("minus", "plus"):
        raise ParameterError("branch", f"must be 'minus' or 'plus', got {branch!r}")
    k = np.asarray(check_finite("k", k), dtype=float)
    if k.shape != (2,):
        raise ParameterError("k", f"must be one wave vector (kx, ky), got shape {k.shape}")
    _, h = resolve(potential, h)
    um, up = eigenvectors(k[0], k[1], gamma=gamma, h=h, potential=potential)
    wm, wp = omega2(k[0], k[1], gamma=gamma, h=h, potential=potential)
    U, w = (um, wm) if branch == "minus" else (up, wp)
    pos = lattice_positions(Nx, Ny, gamma, h)
    phase = pos @ k
    return Eigenmode(positions=pos, displacement=np.outer(np.cos(phase), U), k=k, polarisation=np.asarray(U),
                     omega2=float(w), gamma=float(gamma))


def soft_mode_at_yield(h=None, Nx=6, Ny=None, potential="hertz"):
    """The minimum-eigenvalue mode at the finite-size gamma_c (Fig. 2b inset)."""
    y = gamma_c_lattice(h, Nx, Ny, potential)
    return eigenmode(y.Nx, y.Ny, y.k_soft[0], gamma=y.gamma_c, h=y.h, potential=potential)
