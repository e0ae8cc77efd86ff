"""omega_+-^2(k) and eigenvectors (eqmain:eigenvalue, eqmain:eigenvector).

Frequencies: past gamma_c, omega_-^2 < 0 is returned as such; :func:`frequency`
reports omega = sign(omega^2) sqrt(|omega^2|) (the signed square root), so an
unstable mode shows up as a negative frequency and nothing is NaN.
Units d = m = kappa = 1; k includes 2 pi.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.numeric._checks import check_contacts, check_gamma, resolve
from yieldphonon.numeric.kernels import eig2x2
from yieldphonon.numeric.lattice import lattice_phase_factors

EPS = np.finfo(float).eps


def _k(name, value):
    """A finite real wave-vector component as a float array."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, f"must be a real number or array, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise ParameterError(name, "must be finite")
    return arr


def omega2(kx, ky, *, gamma, h=None, potential="hertz"):
    """omega_-^2 and omega_+^2 at wave vectors (kx, ky).

    Parameters
    ----------
    kx, ky : array_like
        Cartesian wave vector, units 1/d, 2 pi included; broadcast together.
    gamma : float or array_like
        Shear strain (broadcasts with k).
    h : float, optional
        Overlap parameter (spacing (1 - h) d); default from the potential where it
        has one (WCA).
    potential : str

    Returns
    -------
    (omega2_minus, omega2_plus) : ndarray (or float), shape broadcast(kx, ky, gamma)
        Units kappa d^{alpha-1}/m. omega2_minus < 0 past yield.

    References
    ----------
    eqmain:eigenvalue_equation, eqmain:eigenvalue.
    """
    mod, h = resolve(potential, h)
    check_gamma(gamma)
    check_contacts(mod, gamma, h)
    return mod.omega2(_k("kx", kx), _k("ky", ky), gamma, h)


def eigenvectors(kx, ky, *, gamma, h=None, potential="hertz"):
    """Unit eigenvectors U_- and U_+ (eqmain:eigenvector), shape (..., 2) each.

    The degenerate case (Lambda a multiple of the identity, e.g. at k = 0) gives
    U_- = (1, 0), U_+ = (0, 1).
    """
    mod, h = resolve(potential, h)
    check_gamma(gamma)
    check_contacts(mod, gamma, h)
    umx, umy, upx, upy = mod.eigvec(_k("kx", kx), _k("ky", ky), gamma, h)
    return np.stack([umx, umy], axis=-1), np.stack([upx, upy], axis=-1)


def frequency(omega2_values):
    """The signed square root sign(w2) sqrt(|w2|) (negative = unstable mode)."""
    w2 = np.asarray(omega2_values, dtype=float)
    return np.sign(w2) * np.sqrt(np.abs(w2))


KERNEL_ULPS = 16.0
"""omega_-^2 of the float64 kernels is within KERNEL_ULPS eps omega_+^2 of the exact
value (measured up to ~10 at |k| ~ 1e-8; tests/numeric/test_stiff_cases.py)."""


def relative_error_bound(omega2_minus, omega2_plus, eps=EPS):
    """Relative accuracy estimate of omega_-^2: KERNEL_ULPS eps omega_+^2 / |omega_-^2|.

    The stable form is backward stable (error of a few ulps of omega_+^2), so its
    relative error grows like the condition number omega_+^2 / |omega_-^2|. Where
    this exceeds the accuracy you need (it passes 1e-6 near omega_-^2/omega_+^2 ~ 1e-10),
    use :func:`yieldphonon.numeric.precision.omega2_checked` or the mpmath path.
    0 where both vanish (the k = 0 mode: exact), inf where only omega_-^2 does.
    """
    wm = np.abs(np.asarray(omega2_minus, dtype=float))
    wp = np.abs(np.asarray(omega2_plus, dtype=float))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(wm > 0, KERNEL_ULPS * eps * wp / np.where(wm > 0, wm, 1.0), np.inf)
    return np.where((wm == 0) & (wp == 0), 0.0, out)


def lattice_spectrum(Nx, Ny, *, gamma, h=None, potential="hertz", factors=None):
    """omega_-^2, omega_+^2 at every k != 0 of an Nx x Ny periodic lattice.

    Uses the tabulated phase factors of :func:`~yieldphonon.numeric.lattice.lattice_phase_factors`
    and the bond blocks (Lambda = sum_q' 4 sin^2(k.R_q'/2) K_q'), which is exact on
    the grid.

    Returns
    -------
    (omega2_minus, omega2_plus) : ndarray, shape (Nx*Ny - 1,)
        Ordered as :func:`~yieldphonon.numeric.lattice.lattice_k`.
    """
    mod, h = resolve(potential, h)
    check_gamma(gamma)
    check_contacts(mod, gamma, h)
    P = lattice_phase_factors(Nx, Ny) if factors is None else factors
    K = np.asarray(mod.bond_blocks(gamma, h), dtype=float).reshape(3, 3)  # (bond, entry)
    L = K.T @ P  # (3 entries, n)
    return eig2x2().omega2_pm(L[0], L[1], L[2])
