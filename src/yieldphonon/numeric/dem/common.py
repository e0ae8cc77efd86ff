"""Shared pieces of the DEM engines: lattice, pair sums, result type.

Units are d = m = κ = 1 throughout. The stress convention of the package is
``σ_ab = −P_ab``, with ``P_ab`` the virial pressure tensor normalised by the area
``L_x L_y`` times the depth ``d``::

    σ_xy = −(1 / (L_x L_y d)) Σ_pairs r_ij,x F_ij,y,

``r_ij = r_i − r_j`` and ``F_ij`` the (repulsive) force on ``i`` from ``j``, so that
``σ_xy > 0`` under positive shear, the convention of
:func:`yieldphonon.numeric.stress.sigma_xy` (the perfect lattice's stress, which
the engines are tested against). The paper's eqmain:stress (and its End Matter
virial), read literally with ``R_0q' = R_q' − R_0`` and ``f_0q'`` the force on
particle 0, gives the opposite sign.

The pair sums take a ``potential`` name and evaluate
``yieldphonon.numeric.kernels.load(potential).pair(r)`` (φ, φ′, φ″, zero beyond
the cutoff) on the pairs closer than its ``CUTOFF``; the default is Hertz,
``φ = (2/5) κ δ^{5/2}``, ``δ = d − r``.

The periodic box is the one of the paper (Fig. 1, eqmain:positions): the
supercell spanned by ``N_x s_1`` and ``N_y s_2`` with ``s_1 = a(1, 0)``,
``s_2 = a(1/2 + γ√3/2, √3/2)``, ``a = (1 − h)d``. As a LAMMPS-style triclinic box
its edge vectors are ``A = (L_x, 0)`` and ``B = (xy, L_y)`` with
``xy = xy_0 + γ L_y``; ``xy_0 = N_y a/2`` reduced modulo ``L_x`` into
``[−L_x/2, L_x/2)`` (``B − A`` spans the same supercell), so the tilt moves
towards 0 under positive shear and never needs a box flip.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from yieldphonon._io import atomic_output

from yieldphonon.numeric.lattice import lattice_positions as _core_lattice_positions
from yieldphonon.numeric.kernels import load

__all__ = [
    "DemResult",
    "Box",
    "lattice_box",
    "lattice_positions",
    "wrap",
    "pair_geometry",
    "pair_energy",
    "pair_gradient",
    "pair_hessian",
    "pair_sigma_xy",
    "contact_count",
    "tsuji_alpha",
    "tsuji_eta",
]

SQRT3 = math.sqrt(3.0)


# --------------------------------------------------------------------------- box


@dataclasses.dataclass(frozen=True)
class Box:
    """A 2D triclinic periodic box, LAMMPS convention.

    Attributes
    ----------
    lx, ly : float
        Edge lengths along x of ``A = (lx, 0)`` and along y of ``B = (xy, ly)``.
    xy : float
        Tilt of ``B``.
    """

    lx: float
    ly: float
    xy: float

    @property
    def matrix(self) -> np.ndarray:
        """(2, 2) array whose columns are the edge vectors A and B."""
        return np.array([[self.lx, self.xy], [0.0, self.ly]])

    @property
    def area(self) -> float:
        """Box area ``L_x L_y`` (times depth d = 1: the paper's normalisation)."""
        return self.lx * self.ly


def _tilt0(Nx: int, Ny: int, a: float) -> float:
    lx = Nx * a
    t = Ny * a / 2.0
    # reduce into [-lx/2, lx/2) with a relative tolerance for the exact half
    n = math.floor(t / lx + 0.5 + 1e-12)
    return t - n * lx


def lattice_box(h: float, Nx: int, Ny: int, gamma: float) -> Box:
    """The periodic box of the sheared ``N_x × N_y`` triangular lattice.

    Parameters
    ----------
    h : float
        Overlap parameter; spacing ``a = (1 − h) d``.
    Nx, Ny : int
        Particles along ``s_1`` and ``s_2``.
    gamma : float
        Shear strain relative to the unsheared lattice.

    Returns
    -------
    Box
        ``lx = N_x a``, ``ly = N_y a √3/2``, ``xy = xy_0 + γ ly`` (module docstring).
    """
    a = 1.0 - h
    ly = Ny * a * SQRT3 / 2.0
    return Box(Nx * a, ly, _tilt0(Nx, Ny, a) + gamma * ly)


def lattice_positions(h: float, Nx: int, Ny: int, gamma: float) -> np.ndarray:
    """Reference positions of the affinely sheared perfect lattice, eqmain:positions.

    Returns
    -------
    ndarray, shape (Nx*Ny, 2)
        :func:`yieldphonon.numeric.eigenmode.lattice_positions` (``R_p = n_1 s_1 +
        n_2 s_2(γ)``, index ``p = n_2 N_x + n_1``) shifted by a quarter spacing
        ``(s_1 + s_2)/4``, so that no particle sits on a box face, and wrapped into
        the box of :func:`lattice_box`.
    """
    pos = _core_lattice_positions(Nx, Ny, gamma, h)
    a = 1.0 - h
    shift = 0.25 * np.array([a * (1.5 + gamma * SQRT3 / 2.0), a * SQRT3 / 2.0])
    return wrap(pos + shift, lattice_box(h, Nx, Ny, gamma))


def wrap(pos: np.ndarray, box: Box) -> np.ndarray:
    """Wrap positions (shape (N, 2)) into the box ``[0, 1)²`` in fractional coordinates."""
    m = box.matrix
    frac = np.linalg.solve(m, pos.T).T
    frac -= np.floor(frac)
    return frac @ m.T


# --------------------------------------------------------------------- pair sums

_IMAGES = np.array([(i, j) for j in (-1, 0, 1) for i in (-1, 0, 1)], dtype=float)


def pair_geometry(pos: np.ndarray, box: Box, cutoff: float = 1.0):
    """All pairs (with periodic images) closer than ``cutoff``.

    How it works: every ordered pair ``i < j`` is tried against the 3 × 3 nearest
    images of the box, which is exact whenever ``cutoff`` is below the box's
    inscribed half-widths (true for the ``6 × 6`` box and cutoff ``d``). No
    minimum-image assumption is made, so a pair may appear through two images.

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
    box : Box
    cutoff : float

    Returns
    -------
    i, j : ndarray of int, shape (P,)
        Pair indices, ``i < j``.
    rij : ndarray, shape (P, 2)
        ``r_i − r_j`` with the image shift applied.
    r : ndarray, shape (P,)
        Distances.
    """
    n = pos.shape[0]
    ii, jj = np.triu_indices(n, 1)
    shifts = _IMAGES @ box.matrix.T  # (9, 2)
    d = pos[ii][:, None, :] - pos[jj][:, None, :] + shifts[None, :, :]  # (P0, 9, 2)
    r2 = np.einsum("pka,pka->pk", d, d)
    sel = r2 < cutoff * cutoff
    p, k = np.nonzero(sel)
    rij = d[p, k]
    return ii[p], jj[p], rij, np.sqrt(r2[p, k])


def _pairs(pos: np.ndarray, box: Box, potential: str):
    mod = load(potential)
    i, j, rij, r = pair_geometry(pos, box, mod.CUTOFF)
    phi, dphi, ddphi = (np.asarray(x, dtype=float) for x in mod.pair(r))
    return i, j, rij, r, phi, dphi, ddphi


def pair_energy(pos: np.ndarray, box: Box, potential: str = "hertz") -> float:
    """Total pair energy ``Σ_pairs φ(r_ij)`` of a configuration (units κ d^{α+1}).

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
    box : Box
    potential : str
        A name :func:`yieldphonon.numeric.kernels.load` accepts.
    """
    return float(np.sum(_pairs(pos, box, potential)[4]))


def pair_gradient(pos: np.ndarray, box: Box, potential: str = "hertz") -> np.ndarray:
    """Gradient of :func:`pair_energy`, shape (N, 2) (minus the forces).

    The force on ``i`` from ``j`` is ``−φ′(r) r_ij / r`` (repulsive for φ′ < 0).
    """
    i, j, rij, r, _, dphi, _ = _pairs(pos, box, potential)
    fij = (-dphi / r)[:, None] * rij  # force on i from j
    g = np.zeros_like(pos, dtype=float)
    np.add.at(g, i, -fij)
    np.add.at(g, j, fij)
    return g


def pair_hessian(pos: np.ndarray, box: Box, potential: str = "hertz") -> np.ndarray:
    """Real-space Hessian, shape (2N, 2N), index ``2 p + a``; blocks as eqmain:Kpq.

    Per pair ``D = φ″ n n^T + (φ′/r)(1 − n n^T)``, ``n = r_ij / r``;
    ``H_pq = −D`` (p ≠ q), ``H_pp = Σ_q D_pq``. For Hertz
    ``D = κ[(3/2) δ^{1/2} n n^T − (δ^{3/2}/r)(1 − n n^T)]``.
    """
    n = pos.shape[0]
    i, j, rij, r, _, dphi, ddphi = _pairs(pos, box, potential)
    nu = rij / r[:, None]
    nn = nu[:, :, None] * nu[:, None, :]
    eye = np.eye(2)[None]
    k = ddphi[:, None, None] * nn + (dphi / r)[:, None, None] * (eye - nn)
    H = np.zeros((n, 2, n, 2))
    np.add.at(H, (i, slice(None), i, slice(None)), k)
    np.add.at(H, (j, slice(None), j, slice(None)), k)
    np.add.at(H, (i, slice(None), j, slice(None)), -k)
    np.add.at(H, (j, slice(None), i, slice(None)), -k)
    return H.reshape(2 * n, 2 * n)


def pair_sigma_xy(pos: np.ndarray, box: Box, potential: str = "hertz") -> float:
    """Virial shear stress ``σ_xy = −P_xy`` of a configuration (no kinetic part).

    ``σ_xy = −(1/(L_x L_y d)) Σ_pairs r_ij,x F_ij,y`` with ``F_ij = −φ′(r) r_ij/r``
    (``κ δ^{3/2} r_ij/r`` for Hertz).
    """
    _, _, rij, r, _, dphi, _ = _pairs(pos, box, potential)
    w = -dphi / r
    return float(-np.sum(w * rij[:, 0] * rij[:, 1]) / box.area)


def contact_count(pos: np.ndarray, box: Box, potential: str = "hertz") -> int:
    """Number of interacting pairs (``r`` below the potential's cutoff; ``r < d`` for Hertz)."""
    return int(pair_geometry(pos, box, load(potential).CUTOFF)[3].size)


# ------------------------------------------------------------------- damping


def tsuji_alpha(e: float) -> float:
    """The paper's polynomial α(e) for Tsuji damping (End Matter; Marshall 2009, Eq. 53)."""
    return (
        1.2728
        - 4.2783 * e
        + 11.087 * e**2
        - 22.348 * e**3
        + 27.467 * e**4
        - 18.022 * e**5
        + 4.8218 * e**6
    )


def tsuji_eta(e: float, delta):
    """The paper's damping coefficient ``η = α(e) √(m κ δ^{1/2} / 2)`` (eqmain:eom_dem)."""
    return tsuji_alpha(e) * np.sqrt(np.sqrt(delta) / 2.0)


# -------------------------------------------------------------------- result


@dataclasses.dataclass
class DemResult:
    """A stress–strain curve from a DEM engine (Fig. 2b).

    Attributes
    ----------
    gamma : ndarray, shape (n,)
        Shear strain of each sample, increasing.
    sigma_xy : ndarray, shape (n,)
        Shear stress ``σ_xy = −P_xy`` (units κ/d^{1/2} for Hertz, per d² area and depth d).
    energy : ndarray, shape (n,)
        Total pair energy of the box (units κ d^{5/2} for Hertz).
    contacts : ndarray of int, shape (n,)
        Number of contacts.
    engine : str
        ``"aqs"`` or ``"lammps"``.
    steps : int
        Work done: energy minimisations (AQS) or MD time steps (LAMMPS).
    seconds : float
        Wall-clock time of the run.
    gamma_drop, sigma_before_drop : float
        The last sampled strain before the first stress drop and the stress there
        (NaN if no drop); filled by :meth:`drop` unless an engine sets them.
    meta : dict
        Engine parameters (potential, h, N, rate, seed, LAMMPS version, ...).
    """

    gamma: np.ndarray
    sigma_xy: np.ndarray
    energy: np.ndarray
    contacts: np.ndarray
    engine: str
    steps: int = 0
    seconds: float = 0.0
    gamma_drop: float = float("nan")
    sigma_before_drop: float = float("nan")
    meta: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        self.gamma = np.asarray(self.gamma, dtype=float)
        self.sigma_xy = np.asarray(self.sigma_xy, dtype=float)
        self.energy = np.asarray(self.energy, dtype=float)
        self.contacts = np.asarray(self.contacts, dtype=int)
        if math.isnan(self.gamma_drop):
            self.drop()

    def drop(self, rel: float = 0.05, onset: float = 1e-3):
        """Detect the first stress drop.

        A drop is the first sample ``i + 1`` with
        ``σ[i+1] < σ[i] − rel · max|σ|``: a plastic event relaxes a finite fraction
        of the stress between two samples, while the elastic branch changes by
        ``G Δγ`` only (far below ``rel · max|σ|`` for the sampling used by the
        engines). If a sample landed in the middle of the event, ``i`` is then
        moved back while the samples before it were already falling by more
        than ``onset · max|σ|``, so ``i`` is the last sample before the fall began.

        Parameters
        ----------
        rel : float
            Threshold as a fraction of the largest |σ_xy| of the curve.
        onset : float
            Fall per sample (fraction of max|σ|) that counts as part of the event.

        Returns
        -------
        int or None
            Index ``i`` of the last sample before the drop (None if none); also sets
            ``gamma_drop`` and ``sigma_before_drop``.
        """
        s = self.sigma_xy
        if s.size < 2:
            return None
        thr = rel * np.max(np.abs(s))
        idx = np.nonzero(np.diff(s) < -thr)[0]
        if idx.size == 0:
            self.gamma_drop = float("nan")
            self.sigma_before_drop = float("nan")
            return None
        i = int(idx[0])
        while i > 0 and s[i] < s[i - 1] - onset * np.max(np.abs(s)):
            i -= 1
        self.gamma_drop = float(self.gamma[i])
        self.sigma_before_drop = float(s[i])
        return i

    def summary(self) -> dict:
        """The CLI's JSON keys: engine, gamma_drop, sigma_before_drop, steps, seconds."""

        def f(x):
            return None if not math.isfinite(x) else float(x)

        return {
            "engine": self.engine,
            "gamma_drop": f(self.gamma_drop),
            "sigma_before_drop": f(self.sigma_before_drop),
            "steps": int(self.steps),
            "seconds": float(self.seconds),
        }

    def to_csv(self, path) -> None:
        """Write columns gamma, sigma_xy, energy, contacts (17 significant digits).

        Written to a temporary file in the target directory, then renamed, so a
        reader never sees a half-written file.
        """
        with atomic_output(path, suffix=".csv") as tmp, open(tmp, "w", newline="") as fh:
            fh.write("gamma,sigma_xy,energy,contacts\n")
            for g, s, e, c in zip(self.gamma, self.sigma_xy, self.energy, self.contacts):
                fh.write(f"{g:.17g},{s:.17g},{e:.17g},{int(c)}\n")
