"""Reference k-space dynamics of the sheared triangular crystal (slow and plain).

An independent, deliberately unoptimised transcription of the paper's Theory
section: the six neighbour vectors (``eqmain:positions``), the bond blocks
(``eqmain:Kpq``, for a general pair potential), the 2x2 dynamical matrix
(``eqmain:eigenvalue_equation``) summed over **all six** neighbours with complex
phases, its eigenvalues (``eqmain:eigenvalue``) via :func:`numpy.linalg.eigvalsh`,
its eigenvectors (``eqmain:eigenvector``) via :func:`numpy.linalg.eigh`, and the
virial stress of the perfect lattice (``eqmain:stress``, with the sign fixed;
see :func:`sigma`).

Conventions
-----------
Units d = m = κ = 1 unless passed. Lattice spacing a = (1 - h) d, with d taken
from the potential (``pot.d``). Simple shear γ maps (x, y) -> (x + γ y, y).

- Neighbour vectors R_q = a (cos φ_q + γ sin φ_q, sin φ_q), φ_q = (q - 1) π/3,
  q = 1..6 (row q - 1 of :func:`neighbour_vectors`). R_{q+3} = -R_q.
- Primitive vectors s1 = a (1, 0), s2 = a (1/2 + γ √3/2, √3/2); then
  R_1 = s1, R_2 = s2, R_3 = s2 - s1.
- Reciprocal vectors b_i · s_j = 2π δ_ij; wave vectors include the 2π.
- Bond block K_q = φ''(R) ν ν^T + φ'(R)/R (I - ν ν^T) for R < rc, else 0, with
  ν = R_q / R and R = |R_q|. For Hertz this is ``eqmain:Kpq``.
- Λ(k) = (1/m) Σ_{q=1..6} K_q [1 - exp(i k·R_q)]; this equals the paper's
  (2/m) Σ_{q=1..3} [1 - cos(k·R_q)] K_q because K_{q+3} = K_q.

Only the six nearest neighbours interact; every function that needs this
checks that no other lattice vector lies inside the cutoff and raises
``ValueError`` otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = [
    "PairPotential",
    "pot_hertz",
    "pot_wca",
    "pot_powerlaw",
    "primitive_vectors",
    "reciprocal_vectors",
    "neighbour_vectors",
    "bond_matrix",
    "bond_matrices",
    "dynamical_matrix",
    "omega2",
    "eigvecs",
    "lattice_k",
    "sigma",
]


# --------------------------------------------------------------------------- #
# Pair potentials
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class PairPotential:
    """A radial pair potential φ(r) with a hard cutoff.

    Attributes
    ----------
    name : str
        Short label, e.g. ``"hertz"``.
    phi, dphi, ddphi : callable
        φ(r), φ'(r) and φ''(r). Each takes a float or an array of distances
        r > 0 (any shape) and returns an array of the same shape; each returns
        exactly 0 for r >= ``rc``.
    rc : float
        Cutoff distance: φ = 0 for r >= rc.
    d : float
        The particle diameter (length unit). Sets the lattice spacing
        a = (1 - h) d and the out-of-plane depth used in the stress.
    """

    name: str
    phi: Callable
    dphi: Callable
    ddphi: Callable
    rc: float
    d: float


def pot_powerlaw(alpha, kappa=1.0, d=1.0):
    """Repulsive contact with force magnitude κ (d - r)^α for r < d.

    φ(r) = κ/(α+1) (d - r)^(α+1), φ'(r) = -κ (d - r)^α,
    φ''(r) = κ α (d - r)^(α-1), all zero for r >= d (the Heaviside Θ(d - r)).
    The operand is masked before the fractional power, so contact loss gives 0,
    not NaN.

    Parameters
    ----------
    alpha : float
        Force exponent, > 0 (Hertz is 3/2).
    kappa : float
        Contact stiffness κ.
    d : float
        Particle diameter; also the cutoff.

    Returns
    -------
    PairPotential
    """
    alpha = float(alpha)
    kappa = float(kappa)
    d = float(d)

    def _xi(r):
        # overlap d - r, clipped at 0 so that fractional powers never see < 0
        return np.maximum(d - np.asarray(r, dtype=float), 0.0)

    def phi(r):
        return kappa / (alpha + 1.0) * _xi(r) ** (alpha + 1.0)

    def dphi(r):
        return -kappa * _xi(r) ** alpha

    def ddphi(r):
        xi = _xi(r)
        safe = np.where(xi > 0.0, xi, 1.0)
        return np.where(xi > 0.0, kappa * alpha * safe ** (alpha - 1.0), 0.0)

    return PairPotential(f"powerlaw(alpha={alpha:g})", phi, dphi, ddphi, d, d)


def pot_hertz(kappa=1.0, d=1.0):
    """Hertzian contact: force κ (d - r)^{3/2}, φ = (2/5) κ (d - r)^{5/2}, rc = d.

    Parameters
    ----------
    kappa : float
        Contact stiffness κ.
    d : float
        Particle diameter; also the cutoff.

    Returns
    -------
    PairPotential
    """
    p = pot_powerlaw(1.5, kappa=kappa, d=d)
    return PairPotential("hertz", p.phi, p.dphi, p.ddphi, p.rc, p.d)


def pot_wca(eps=1.0, d=1.0):
    """Weeks-Chandler-Andersen: φ = 4ε[(d/r)^12 - (d/r)^6] + ε for r < 2^{1/6} d.

    Parameters
    ----------
    eps : float
        Energy scale ε.
    d : float
        Length scale (the Lennard-Jones σ); the cutoff is rc = 2^{1/6} d.

    Returns
    -------
    PairPotential
    """
    eps = float(eps)
    d = float(d)
    rc = 2.0 ** (1.0 / 6.0) * d

    def _inside(r):
        r = np.asarray(r, dtype=float)
        inside = r < rc
        return inside, np.where(inside, r, rc)

    def phi(r):
        inside, r = _inside(r)
        x6 = (d / r) ** 6
        return np.where(inside, 4.0 * eps * (x6 * x6 - x6) + eps, 0.0)

    def dphi(r):
        inside, r = _inside(r)
        x6 = (d / r) ** 6
        return np.where(inside, 4.0 * eps * (-12.0 * x6 * x6 + 6.0 * x6) / r, 0.0)

    def ddphi(r):
        inside, r = _inside(r)
        x6 = (d / r) ** 6
        return np.where(inside, 4.0 * eps * (156.0 * x6 * x6 - 42.0 * x6) / r**2, 0.0)

    return PairPotential("wca", phi, dphi, ddphi, rc, d)


# --------------------------------------------------------------------------- #
# Lattice geometry
# --------------------------------------------------------------------------- #
def primitive_vectors(gamma, h, d=1.0):
    """Sheared primitive vectors.

    Parameters
    ----------
    gamma : float
        Shear strain γ.
    h : float
        Overlap parameter; spacing a = (1 - h) d.
    d : float
        Particle diameter.

    Returns
    -------
    ndarray, shape (2, 2)
        Row 0 is s1 = a (1, 0), row 1 is s2 = a (1/2 + γ √3/2, √3/2).
    """
    a = (1.0 - h) * d
    return np.array(
        [
            [a, 0.0],
            [a * (0.5 + gamma * math.sqrt(3.0) / 2.0), a * math.sqrt(3.0) / 2.0],
        ]
    )


def reciprocal_vectors(gamma, h, d=1.0):
    """Reciprocal vectors b_i with b_i · s_j = 2π δ_ij.

    Parameters
    ----------
    gamma, h, d : float
        As in :func:`primitive_vectors`.

    Returns
    -------
    ndarray, shape (2, 2)
        Row i - 1 is b_i (units 1/d; includes the 2π).
    """
    S = primitive_vectors(gamma, h, d)
    # S @ B.T = 2π I  =>  B = 2π (S^{-1}).T
    return 2.0 * math.pi * np.linalg.inv(S).T


def neighbour_vectors(gamma, h, d=1.0):
    """The six nearest-neighbour vectors of ``eqmain:positions``.

    Parameters
    ----------
    gamma, h, d : float
        As in :func:`primitive_vectors`.

    Returns
    -------
    ndarray, shape (6, 2)
        Row q - 1 is R_q = a (cos φ_q + γ sin φ_q, sin φ_q), φ_q = (q - 1) π/3.
    """
    a = (1.0 - h) * d
    R = np.zeros((6, 2))
    for q in range(1, 7):
        ph = (q - 1) * math.pi / 3.0
        R[q - 1, 0] = a * (math.cos(ph) + gamma * math.sin(ph))
        R[q - 1, 1] = a * math.sin(ph)
    return R


def _check_nearest_neighbours_only(gamma, h, pot, nmax=4):
    """Raise ValueError if a lattice vector other than ±R_1..3 lies inside rc."""
    S = primitive_vectors(gamma, h, pot.d)
    nn = {(1, 0), (-1, 0), (0, 1), (0, -1), (-1, 1), (1, -1)}  # ±s1, ±s2, ±(s2-s1)
    for n1 in range(-nmax, nmax + 1):
        for n2 in range(-nmax, nmax + 1):
            if (n1, n2) == (0, 0) or (n1, n2) in nn:
                continue
            r = np.hypot(*(n1 * S[0] + n2 * S[1]))
            if r < pot.rc:
                raise ValueError(
                    f"lattice vector {n1} s1 + {n2} s2 (|r| = {r:.4g}) is inside the "
                    f"cutoff rc = {pot.rc:.4g}: the six-neighbour reference does not apply"
                )


# --------------------------------------------------------------------------- #
# Bond blocks and the dynamical matrix
# --------------------------------------------------------------------------- #
def bond_matrix(Rvec, pot):
    """Bond stiffness block K = φ''(R) ν ν^T + φ'(R)/R (I - ν ν^T), 0 if R >= rc.

    Parameters
    ----------
    Rvec : array_like, shape (2,)
        Bond vector (either orientation; K is even in it).
    pot : PairPotential

    Returns
    -------
    ndarray, shape (2, 2)
        Symmetric. For Hertz it is ``eqmain:Kpq``:
        κ[(3/2) ξ^{1/2} P_∥ - ξ^{3/2}/R P_⊥] Θ(ξ), ξ = d - R.
    """
    Rvec = np.asarray(Rvec, dtype=float)
    R = math.hypot(Rvec[0], Rvec[1])
    if R >= pot.rc:
        return np.zeros((2, 2))
    nu = Rvec / R
    Ppar = np.outer(nu, nu)
    Pperp = np.eye(2) - Ppar
    return float(pot.ddphi(R)) * Ppar + float(pot.dphi(R)) / R * Pperp


def bond_matrices(gamma, h, pot):
    """K_q for the six neighbours.

    Parameters
    ----------
    gamma, h : float
        Shear strain and overlap parameter.
    pot : PairPotential

    Returns
    -------
    ndarray, shape (6, 2, 2)
        Entry q - 1 is K_q (:func:`bond_matrix` of R_q).
    """
    R = neighbour_vectors(gamma, h, pot.d)
    return np.array([bond_matrix(R[q], pot) for q in range(6)])


def dynamical_matrix(kx, ky, gamma, h, pot, m=1.0):
    """Λ(k) = (1/m) Σ_{q=1..6} K_q [1 - exp(i k·R_q)], all six neighbours.

    No symmetry reduction: each neighbour contributes its own complex phase.
    The imaginary part, Σ_q K_q sin(k·R_q) / m, cancels between opposite
    neighbours (R_{q+3} = -R_q, K_{q+3} = K_q); it is checked to vanish to
    rounding and then dropped.

    Parameters
    ----------
    kx, ky : array_like
        Wave-vector components (including 2π, units 1/d); broadcast together
        to a shape ``S``.
    gamma, h : float
        Shear strain and overlap parameter.
    pot : PairPotential
    m : float
        Particle mass.

    Returns
    -------
    ndarray, shape S + (2, 2)
        Real symmetric Λ_ab(k) of ``eqmain:eigenvalue_equation``.
    """
    _check_nearest_neighbours_only(gamma, h, pot)
    kx, ky = np.broadcast_arrays(np.asarray(kx, dtype=float), np.asarray(ky, dtype=float))
    R = neighbour_vectors(gamma, h, pot.d)
    K = bond_matrices(gamma, h, pot)
    lam = np.zeros(kx.shape + (2, 2), dtype=complex)
    for q in range(6):
        phase = kx * R[q, 0] + ky * R[q, 1]
        lam += (1.0 - np.exp(1j * phase))[..., None, None] * K[q]
    lam /= m
    scale = max(1.0, float(np.max(np.abs(lam.real), initial=0.0)))
    if np.max(np.abs(lam.imag), initial=0.0) > 1e-12 * scale:
        raise RuntimeError("Λ(k) has a non-negligible imaginary part")
    return lam.real.copy()


def omega2(kx, ky, gamma, h, pot, m=1.0):
    """Eigenvalues ω²_∓(k) of Λ(k) (``eqmain:eigenvalue``) via eigvalsh.

    Parameters
    ----------
    kx, ky, gamma, h, pot, m
        As in :func:`dynamical_matrix`.

    Returns
    -------
    omega2_minus, omega2_plus : ndarray, shape S
        The smaller and larger eigenvalue (units κ/m when d = 1).
    """
    w = np.linalg.eigvalsh(dynamical_matrix(kx, ky, gamma, h, pot, m=m))
    return w[..., 0], w[..., 1]


def eigvecs(kx, ky, gamma, h, pot, m=1.0):
    """Unit eigenvectors of Λ(k) (``eqmain:eigenvector`` up to overall sign).

    Parameters
    ----------
    kx, ky, gamma, h, pot, m
        As in :func:`dynamical_matrix`.

    Returns
    -------
    ndarray, shape S + (2, 2)
        ``U[..., :, 0]`` is U_- (for ω²_-), ``U[..., :, 1]`` is U_+ (columns,
        NumPy's ``eigh`` convention). The sign of each column is arbitrary.
    """
    _, U = np.linalg.eigh(dynamical_matrix(kx, ky, gamma, h, pot, m=m))
    return U


def lattice_k(Nx, Ny, gamma, h, d=1.0):
    """All wave vectors allowed by an Nx x Ny periodic sheared lattice.

    k = (m1/Nx) b1 + (m2/Ny) b2 with m1 = 0..Nx-1 (outer loop) and
    m2 = 0..Ny-1 (inner loop). **k = 0 is included** (row 0), unlike the
    package convention; its two eigenvalues are the zero translation modes.
    These are exactly the Bloch vectors of the real-space box with periods
    L1 = Nx s1 and L2 = Ny s2 (k·L_i ∈ 2π Z).

    Parameters
    ----------
    Nx, Ny : int
        Number of cells along s1 and s2.
    gamma, h, d : float
        As in :func:`primitive_vectors`.

    Returns
    -------
    ndarray, shape (Nx*Ny, 2)
        Row m1*Ny + m2 is (kx, ky), including 2π.
    """
    B = reciprocal_vectors(gamma, h, d)
    ks = []
    for m1 in range(Nx):
        for m2 in range(Ny):
            ks.append(m1 / Nx * B[0] + m2 / Ny * B[1])
    return np.array(ks)


# --------------------------------------------------------------------------- #
# Stress
# --------------------------------------------------------------------------- #
def sigma(gamma, h, pot, depth=None):
    """Virial stress tensor of the perfect lattice, σ = -P.

    P_ab = (1/(A d_z)) Σ_pairs r_pq,a f_pq,b with r_pq = r_p - r_q and f_pq the
    force on p from q (P > 0 under compression); A is the area and d_z the
    out-of-plane depth. Per particle A_p = |s1 × s2| = (√3/2) a² and each
    particle owns half of its six bonds, so

        σ_ab = -(1/(2 A_p d_z)) Σ_{q=1..6} (-R_q,a) f_q,b,

    where, for the bond to neighbour q, r_pq = -R_q and
    f_q = -φ'(R) (-R_q)/R is the force on the centre particle. With this sign,
    σ_xy > 0 for small γ > 0 and σ_xx, σ_yy < 0 (compressed crystal).

    Note: ``eqmain:stress`` taken literally, -(2/(√3 (1-h)² d³)) Σ_{q=1..3}
    R_{0q,a} f_{0q,b} with R_{0q} = R_q - R_0 and f_{0q} = -κ ξ^{3/2} R_{0q}/R
    (the force on 0), equals **+P**, i.e. the opposite sign to this function
    (its σ_xy < 0 for γ > 0). Its normalisation (per-particle area (√3/2) a²,
    depth d, three bonds) agrees with this one.

    Parameters
    ----------
    gamma, h : float
        Shear strain and overlap parameter.
    pot : PairPotential
    depth : float, optional
        Out-of-plane depth d_z; ``pot.d`` if omitted (the paper's choice).

    Returns
    -------
    ndarray, shape (2, 2)
        σ_ab, symmetric (units κ/d² for Hertz when d = 1).
    """
    _check_nearest_neighbours_only(gamma, h, pot)
    depth = pot.d if depth is None else float(depth)
    S = primitive_vectors(gamma, h, pot.d)
    area = abs(S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0])
    P = np.zeros((2, 2))
    for Rq in neighbour_vectors(gamma, h, pot.d):
        R = math.hypot(Rq[0], Rq[1])
        r_pq = -Rq  # r_0 - r_q
        f_pq = -float(pot.dphi(R)) * r_pq / R  # force on 0 from q
        P += np.outer(r_pq, f_pq)
    P /= 2.0 * area * depth
    return -P
