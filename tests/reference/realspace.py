"""Reference real-space mechanics of a small sheared periodic crystal (slow and plain).

Everything here is built from explicit pair sums over all particle pairs and
all periodic images of a sheared (triclinic) box; nothing assumes the lattice
is perfect or that only nearest neighbours interact. It is independent of
:mod:`reference.kspace` except for the :class:`~reference.kspace.PairPotential`
objects it consumes.

Conventions
-----------
Units d = m = κ = 1 unless passed. Spacing a = (1 - h) d with d = ``pot.d``.

- Positions R_p = n1 s1 + n2 s2, n1 = 0..Nx-1, n2 = 0..Ny-1, particle index
  p = n2 * Nx + n1, with s1 = a (1, 0), s2 = a (1/2 + γ √3/2, √3/2).
- Box (periodicity) vectors L1 = Nx s1 and L2 = Ny s2, stored as the rows of a
  (2, 2) array. Shearing the box with the crystal (tilt Ny a γ √3/2 of L2) is
  what makes the lattice compatible with the periodic cell at every γ.
- Energy E = (1/2) Σ_p Σ_(q, n) φ(|r_p - r_q - n|) over images
  n = i L1 + j L2, i, j ∈ {-2..2}, excluding q = p with n = 0.
- Hessian degrees of freedom are ordered (x_0, y_0, x_1, y_1, ...), i.e.
  index 2 p + a.
- Forces f_pq on p from q; r_pq = r_p - r_q (nearest-image separation shifted
  by n). Virial pressure P_ab = (1/(A d_z)) Σ_pairs r_pq,a f_pq,b and stress
  σ = -P (σ_xy > 0 for small γ > 0).

How the image sum works
-----------------------
Each separation r_p - r_q is first reduced to the nearest image in fractional
(box) coordinates, |c_i| <= 1/2, and then shifted by all 25 images
i L1 + j L2 with i, j ∈ {-2..2}. These shifts are distinct images, so nothing
is double counted, and every image with |r| < rc is found whenever rc is less
than 1.5 times the smallest box height |L1 × L2| / |L_i|; a ``ValueError`` is
raised otherwise.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "positions",
    "box_vectors",
    "pair_list",
    "energy",
    "forces",
    "hessian_at",
    "hessian",
    "virial_stress_at",
    "virial_stress",
]

_NIMG = 2  # images -2..2 along each box vector


def positions(Nx, Ny, gamma, h, d=1.0):
    """Reference lattice positions of the Nx x Ny sheared crystal.

    Parameters
    ----------
    Nx, Ny : int
        Number of cells along s1 and s2.
    gamma : float
        Shear strain γ.
    h : float
        Overlap parameter; a = (1 - h) d.
    d : float
        Particle diameter.

    Returns
    -------
    ndarray, shape (Nx*Ny, 2)
        Row p = n2 * Nx + n1 is R_p = n1 s1 + n2 s2 (``eqmain:positions`` for
        the neighbours of any site).
    """
    a = (1.0 - h) * d
    s1 = np.array([a, 0.0])
    s2 = np.array([a * (0.5 + gamma * math.sqrt(3.0) / 2.0), a * math.sqrt(3.0) / 2.0])
    pos = np.zeros((Nx * Ny, 2))
    for n2 in range(Ny):
        for n1 in range(Nx):
            pos[n2 * Nx + n1] = n1 * s1 + n2 * s2
    return pos


def box_vectors(Nx, Ny, gamma, h, d=1.0):
    """Periodic box vectors of the sheared crystal.

    Parameters
    ----------
    Nx, Ny, gamma, h, d
        As in :func:`positions`.

    Returns
    -------
    ndarray, shape (2, 2)
        Row 0 is L1 = Nx s1 = (Nx a, 0); row 1 is
        L2 = Ny s2 = Ny a (1/2 + γ √3/2, √3/2).
    """
    a = (1.0 - h) * d
    return np.array(
        [
            [Nx * a, 0.0],
            [Ny * a * (0.5 + gamma * math.sqrt(3.0) / 2.0), Ny * a * math.sqrt(3.0) / 2.0],
        ]
    )


def _box_area(box):
    return abs(box[0, 0] * box[1, 1] - box[0, 1] * box[1, 0])


def pair_list(pos, box, pot):
    """All ordered interacting pairs (p, q, image) with separation inside rc.

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
        Particle positions.
    box : ndarray, shape (2, 2)
        Box vectors L1, L2 as rows.
    pot : PairPotential
        Only ``pot.rc`` is used.

    Returns
    -------
    p, q : ndarray of int, shape (M,)
        Particle indices; both orderings of every pair are present, and
        p == q marks a particle interacting with its own periodic image.
    rvec : ndarray, shape (M, 2)
        r_p - r_q - n for that image n, with 0 < |rvec| < rc.
    """
    pos = np.asarray(pos, dtype=float)
    box = np.asarray(box, dtype=float)
    area = _box_area(box)
    heights = [area / np.hypot(*box[0]), area / np.hypot(*box[1])]
    if pot.rc >= 1.5 * min(heights):
        raise ValueError(
            f"cutoff rc = {pot.rc:.4g} too large for the box (smallest height "
            f"{min(heights):.4g}); the image loop -2..2 would miss images"
        )
    inv = np.linalg.inv(box)
    shifts = []
    for i in range(-_NIMG, _NIMG + 1):
        for j in range(-_NIMG, _NIMG + 1):
            shifts.append(i * box[0] + j * box[1])
    shifts = np.array(shifts)  # (25, 2)

    P, Q, RV = [], [], []
    N = len(pos)
    for p in range(N):
        for q in range(N):
            dr = pos[p] - pos[q]
            c = dr @ inv  # fractional coordinates: dr = c @ box
            dr = (c - np.round(c)) @ box  # nearest image
            cand = dr[None, :] + shifts  # (25, 2), all distinct images
            r = np.hypot(cand[:, 0], cand[:, 1])
            for k in range(len(shifts)):
                if p == q and r[k] == 0.0:
                    continue  # the particle itself
                if r[k] < pot.rc:
                    P.append(p)
                    Q.append(q)
                    RV.append(cand[k])
    return np.array(P, dtype=int), np.array(Q, dtype=int), np.array(RV).reshape(-1, 2)


def energy(pos, box, pot):
    """Total potential energy E = (1/2) Σ_ordered φ(|r_p - r_q - n|).

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
    box : ndarray, shape (2, 2)
    pot : PairPotential

    Returns
    -------
    float
        Energy (units κ d^{5/2} for Hertz; includes self-image bonds, which are
        configuration-independent).
    """
    _, _, rv = pair_list(pos, box, pot)
    r = np.hypot(rv[:, 0], rv[:, 1])
    return 0.5 * float(np.sum(pot.phi(r)))


def forces(pos, box, pot):
    """Forces F_p = -∂E/∂r_p = Σ_(q, n) -φ'(r) r̂, r = r_p - r_q - n.

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
    box : ndarray, shape (2, 2)
    pot : PairPotential

    Returns
    -------
    ndarray, shape (N, 2)
        Force on each particle. Self-image terms cancel and are skipped.
    """
    pos = np.asarray(pos, dtype=float)
    p, q, rv = pair_list(pos, box, pot)
    F = np.zeros_like(pos)
    for k in range(len(p)):
        if p[k] == q[k]:
            continue
        r = math.hypot(rv[k, 0], rv[k, 1])
        F[p[k]] += -float(pot.dphi(r)) * rv[k] / r
    return F


def hessian_at(pos, box, pot):
    """Full real-space Hessian ∂²E/∂r_{p,a}∂r_{q,b}, assembled pair by pair.

    For every ordered pair (p, q), p != q, and every image n with
    r = r_p - r_q - n inside the cutoff, the off-diagonal block gets
    -D(r), D_ab(r) = φ''(r) r_a r_b / r² + φ'(r)/r (δ_ab - r_a r_b / r²).
    Each diagonal block is then minus the sum of the off-diagonal blocks in its
    block row. Self-image bonds (q = p) contribute nothing.

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
    box : ndarray, shape (2, 2)
    pot : PairPotential

    Returns
    -------
    ndarray, shape (2N, 2N)
        Symmetric; index 2 p + a. Divide by m for the dynamical matrix.
    """
    pos = np.asarray(pos, dtype=float)
    N = len(pos)
    H = np.zeros((2 * N, 2 * N))
    p_idx, q_idx, rv = pair_list(pos, box, pot)
    for k in range(len(p_idx)):
        p, q = p_idx[k], q_idx[k]
        if p == q:
            continue
        rx, ry = rv[k]
        r = math.hypot(rx, ry)
        d1 = float(pot.dphi(r))
        d2 = float(pot.ddphi(r))
        D = np.empty((2, 2))
        comps = (rx, ry)
        for a in range(2):
            for b in range(2):
                nn = comps[a] * comps[b] / r**2
                D[a, b] = d2 * nn + d1 / r * ((1.0 if a == b else 0.0) - nn)
        H[2 * p : 2 * p + 2, 2 * q : 2 * q + 2] -= D
    for p in range(N):
        block = np.zeros((2, 2))
        for q in range(N):
            if q != p:
                block -= H[2 * p : 2 * p + 2, 2 * q : 2 * q + 2]
        H[2 * p : 2 * p + 2, 2 * p : 2 * p + 2] = block
    return H


def hessian(Nx, Ny, gamma, h, pot):
    """Real-space Hessian of the perfect Nx x Ny sheared crystal.

    Parameters
    ----------
    Nx, Ny : int
    gamma, h : float
    pot : PairPotential

    Returns
    -------
    ndarray, shape (2 Nx Ny, 2 Nx Ny)
        :func:`hessian_at` at :func:`positions` in :func:`box_vectors`.
    """
    return hessian_at(
        positions(Nx, Ny, gamma, h, pot.d), box_vectors(Nx, Ny, gamma, h, pot.d), pot
    )


def virial_stress_at(pos, box, pot, depth=None):
    """Virial stress σ = -P, P_ab = (1/(A d_z)) Σ_pairs r_pq,a f_pq,b.

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
    box : ndarray, shape (2, 2)
    pot : PairPotential
    depth : float, optional
        Out-of-plane depth d_z; ``pot.d`` if omitted.

    Returns
    -------
    ndarray, shape (2, 2)
        σ_ab with A = |L1 × L2|; each unordered pair counted once (half the
        ordered sum), self-image bonds included.
    """
    depth = pot.d if depth is None else float(depth)
    _, _, rv = pair_list(pos, box, pot)
    P = np.zeros((2, 2))
    for k in range(len(rv)):
        r_pq = rv[k]
        r = math.hypot(r_pq[0], r_pq[1])
        f_pq = -float(pot.dphi(r)) * r_pq / r  # force on p from q
        P += 0.5 * np.outer(r_pq, f_pq)
    P /= _box_area(box) * depth
    return -P


def virial_stress(Nx, Ny, gamma, h, pot, depth=None):
    """Virial stress of the perfect Nx x Ny sheared crystal.

    Parameters
    ----------
    Nx, Ny : int
    gamma, h : float
    pot : PairPotential
    depth : float, optional
        Out-of-plane depth d_z; ``pot.d`` if omitted.

    Returns
    -------
    ndarray, shape (2, 2)
        :func:`virial_stress_at` at :func:`positions` in :func:`box_vectors`.
    """
    return virial_stress_at(
        positions(Nx, Ny, gamma, h, pot.d), box_vectors(Nx, Ny, gamma, h, pot.d), pot, depth
    )
