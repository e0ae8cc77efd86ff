"""Wave vectors: periodic Nx x Ny lattices and continuum sampling.

Conventions: spacing a = (1 - h) d (d = 1), primitive vectors
s_1 = a (1, 0), s_2 = a (1/2 + gamma sqrt(3)/2, sqrt(3)/2), reciprocal vectors
b_i . s_j = 2 pi delta_ij (k includes 2 pi). A periodic Nx x Ny lattice (box
Nx s_1, Ny s_2) allows k = (m_1/Nx) b_1 + (m_2/Ny) b_2, m_i = 0..N_i - 1;
k = 0 (uniform translation) is excluded.

On such a grid the bond phases k . R_{0q'} are 2 pi m_1/Nx, 2 pi m_2/Ny and
2 pi (m_2/Ny - m_1/Nx) for q' = 1, 2, 3 (R_1 = s_1, R_2 = s_2, R_3 = s_2 - s_1),
independent of gamma and h: :func:`lattice_phase_factors` tabulates
4 sin^2(phase/2) once per grid.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.errors import ParameterError, check_finite, check_int


def primitive_vectors(gamma, h):
    """Rows s_1, s_2, shape (2, 2), units d."""
    check_finite("gamma", gamma)
    check_finite("h", h)
    a = 1.0 - h
    if a <= 0:
        raise ParameterError("h", f"spacing a = 1 - h must be > 0, got h = {h!r}")
    return np.array([[a, 0.0], [a * (0.5 + gamma * np.sqrt(3) / 2), a * np.sqrt(3) / 2]])


def reciprocal_vectors(gamma, h):
    """Rows b_1, b_2 with b_i . s_j = 2 pi delta_ij, shape (2, 2), units 1/d."""
    S = primitive_vectors(gamma, h)
    return 2 * np.pi * np.linalg.inv(S).T


def lattice_indices(Nx, Ny, include_zero=False):
    """(m1, m2) integer arrays, shape (Nx*Ny - 1,) each (or Nx*Ny), row-major in m1."""
    Nx = check_int("Nx", Nx)
    Ny = check_int("Ny", Ny)
    m1, m2 = np.meshgrid(np.arange(Nx), np.arange(Ny), indexing="ij")
    m1, m2 = m1.ravel(), m2.ravel()
    if not include_zero:
        keep = (m1 != 0) | (m2 != 0)
        m1, m2 = m1[keep], m2[keep]
    return m1, m2


def lattice_k(Nx, Ny, gamma, h, include_zero=False):
    """The allowed wave vectors of the periodic lattice, shape (n, 2).

    Parameters
    ----------
    Nx, Ny : int
    gamma, h : float
    include_zero : bool
        Keep k = 0 as the first row.

    Returns
    -------
    ndarray, shape (Nx*Ny - 1, 2) (or (Nx*Ny, 2))
        Cartesian k, units 1/d, 2 pi included.
    """
    check_finite("gamma", gamma)
    m1, m2 = lattice_indices(Nx, Ny, include_zero)
    b = reciprocal_vectors(gamma, h)
    return np.outer(m1 / Nx, b[0]) + np.outer(m2 / Ny, b[1])


def lattice_phases(Nx, Ny, include_zero=False):
    """Bond phases k . R_{0q'} on the grid, shape (3, n) (q' = 1, 2, 3)."""
    m1, m2 = lattice_indices(Nx, Ny, include_zero)
    p1 = 2 * np.pi * m1 / Nx
    p2 = 2 * np.pi * m2 / Ny
    return np.stack([p1, p2, p2 - p1])


def lattice_phase_factors(Nx, Ny, include_zero=False):
    """4 sin^2(k . R_{0q'} / 2), shape (3, n): Lambda = sum_q' factor_q' K_q' (m = 1)."""
    return 4.0 * np.sin(lattice_phases(Nx, Ny, include_zero) / 2) ** 2


def polar(k, theta):
    """(kx, ky) = k (cos theta, sin theta), broadcast."""
    k = np.asarray(k, dtype=float)
    theta = np.asarray(theta, dtype=float)
    return k * np.cos(theta), k * np.sin(theta)


def cartesian_grid(kx_range, ky_range, n):
    """A regular (n, n) grid: (KX, KY) arrays, shape (n, n) (indexing "xy")."""
    n = check_int("n", n, minimum=2)
    kx = np.linspace(*kx_range, n)
    ky = np.linspace(*ky_range, n)
    return np.meshgrid(kx, ky, indexing="xy")


def along(theta, k):
    """Points along direction ``theta`` at magnitudes ``k`` (1-D): (kx, ky), shape (n,)."""
    return polar(np.asarray(k, dtype=float), float(theta))


def lattice_positions(Nx, Ny, gamma, h):
    """Reference positions, shape (Nx*Ny, 2), index p = n2 * Nx + n1."""
    Nx, Ny = check_int("Nx", Nx), check_int("Ny", Ny)
    S = primitive_vectors(gamma, h)
    n1, n2 = np.meshgrid(np.arange(Nx), np.arange(Ny), indexing="xy")
    return np.outer(n1.ravel(), S[0]) + np.outer(n2.ravel(), S[1])
