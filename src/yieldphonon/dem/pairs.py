r"""Pair sums of a periodic box: energy, forces, sparse Hessian, virial stress, contacts (eqmain:stress, eqmain:Kpq).

For particles at ``x_p`` in a box with edge rows H (any triclinic box, 2D or
3D), a pair is ``(i, j, m)``: particle i and the image of j shifted by the
integer box translation ``m H``, with separation

    r_ij = x_i - x_j - m H,   r = |r_ij|,   gap xi = r_c - r,

kept once (i < j for every m; i = j only for m in the positive half-space,
the self-images of a small box). The energy is ``sum phi``, the force on i
from j is ``-phi'(r) r_ij / r``, the Hessian block of a pair

    K = phi'' nu nu^T + (phi' / r) (1 - nu nu^T),   nu = r_ij / r,

(-K off the diagonal, +K on it, eqmain:Kpq) and the virial (Cauchy) stress

    sigma_ab = (1 / V) sum_pairs phi'(r) r_a r_b / r,   V = |det H|,

which is -P (sigma_xy > 0 under positive shear: LAMMPS's -pxy and
:func:`yieldphonon.numeric.elastic.stress`; the paper's eqmain:stress read
literally has the opposite sign). In 2D V is the area times the depth d = 1.
phi and its r-derivatives come from the model's generated kernel
``model.kernel.pair(xi)`` (zero for xi <= 0). Units d = m = kappa = 1.

How the pairs are found
-----------------------
Positions are wrapped into the box (fractional coordinates in [0, 1)); then
every image ``m`` with ``|m_k| <= floor(r_max / w_k) + 1`` (w_k the box
height across face k) is searched with ``scipy.spatial.cKDTree``
(``sparse_distance_matrix`` of the box against its shifted copy). That is
exact for any cutoff, also beyond half the box (self-images and several
images of one neighbour), e.g. ``lj:2.5`` in a small box. :class:`PairSystem`
keeps a Verlet list with a skin and rebuilds it when a particle has moved by
more than half the skin.

Every sum checks that the positions and the pair kernel's phi, phi', phi'' are
finite: a potential that is NaN or infinite at a distance the particles reach
stops the run at once with a ParameterError naming ``potential`` (a minimiser
fed NaN energies never converges and never stops).
"""

from __future__ import annotations

import itertools

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from yieldphonon.dem.periodic import wrap
from yieldphonon.errors import ConvergenceError, ParameterError

__all__ = ["find_pairs", "PairSystem", "SKIN"]

SKIN = 0.3
"""Verlet skin (units d), as the LAMMPS runs' ``neighbor 0.3 bin``."""


def _heights(H):
    """Box heights across each face, shape (dim,): V / |area of the face|."""
    inv = np.linalg.inv(H)  # columns are reciprocal vectors / 1
    return 1.0 / np.linalg.norm(inv, axis=0)


def find_pairs(pos, H, rmax):
    """All pairs closer than ``rmax`` (module docstring).

    Parameters
    ----------
    pos : ndarray, shape (n, dim)
        Positions (need not be wrapped).
    H : ndarray, shape (dim, dim)
        Box edges as rows.
    rmax : float

    Returns
    -------
    i, j : ndarray of int, shape (P,)
    img : ndarray of int, shape (P, dim)
        Image coefficients m: ``r_ij = pos[i] - pos[j] - img @ H`` (for the
        *given*, unwrapped positions).
    """
    pos = np.asarray(pos, dtype=float)
    n, dim = pos.shape
    w = wrap(pos, H)
    # integer shift between the given and the wrapped positions: pos = w + c H
    c = np.rint(np.linalg.solve(H.T, (pos - w).T).T).astype(np.int64)
    M = np.floor(rmax / _heights(H)).astype(int) + 1
    tree = cKDTree(w)
    I, J, IMG = [], [], []
    for m in itertools.product(*[range(-k, k + 1) for k in M]):
        m = np.array(m, dtype=np.int64)
        shifted = cKDTree(w + m @ H)
        dm = tree.sparse_distance_matrix(shifted, rmax, output_type="ndarray")
        if dm.size == 0:
            continue
        i, j = dm["i"].astype(np.int64), dm["j"].astype(np.int64)
        nz = m[np.nonzero(m)[0][0]] if np.any(m) else 0
        keep = (i < j) | ((i == j) & (nz > 0))
        i, j = i[keep], j[keep]
        I.append(i)
        J.append(j)
        # w_i - (w_j + m H) = pos_i - pos_j - (c_i - c_j + m) H
        IMG.append(m[None, :] + c[i] - c[j])
    if not I:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, dim), np.int64)
    return np.concatenate(I), np.concatenate(J), np.concatenate(IMG)


class PairSystem:
    """The pair sums of ``model``'s potential in a fixed box, with a Verlet list.

    Parameters
    ----------
    model : Model
        Supplies ``kernel.pair`` and ``potential.cutoff_value``.
    H : ndarray, shape (dim, dim)
        Box edges (rows).
    skin : float
        Verlet skin; the list holds pairs closer than ``r_c + skin``.
    kinds : ndarray of int, shape (n,), optional
        Crystals with a basis (:mod:`yieldphonon.dem.basis_cell`): the species
        of each particle. With it, a pair of species (s, t) interacts with the
        potential shifted to its contact diameter d_st (units d), at the gap
        ``xi = r_c + offsets[s, t] - r`` (``offsets = d_st - d``), and only if
        ``active[s, t]`` (as :mod:`yieldphonon.model.basis`). None: one
        species, ``xi = r_c - r`` (the Bravais code path, unchanged).
    offsets : ndarray, shape (n_species, n_species), optional
    active : ndarray of bool, shape (n_species, n_species), optional

    Notes
    -----
    Every method takes positions ``pos`` of shape (n, dim) (lab frame, units d)
    and evaluates at those positions; the pair list is rebuilt automatically.
    """

    def __init__(self, model, H, skin=SKIN, *, kinds=None, offsets=None, active=None):
        self.model = model
        self.H = np.array(H, dtype=float)
        self.dim = self.H.shape[0]
        self.cutoff = float(model.potential.cutoff_value)
        self.kinds = None if kinds is None else np.asarray(kinds, dtype=np.int64)
        self.offsets = np.zeros((1, 1)) if offsets is None else np.asarray(offsets, dtype=float)
        self.active = np.ones((1, 1), dtype=bool) if active is None else np.asarray(active, dtype=bool)
        self.reach = self.cutoff if self.kinds is None else self.cutoff + max(0.0, float(self.offsets.max()))
        self.skin = float(skin)
        self.volume = float(abs(np.linalg.det(self.H)))
        self._ref = None
        self._pairs = None
        self.rebuilds = 0

    # ------------------------------------------------------------------ list
    def pairs(self, pos):
        """The Verlet list (i, j, img), rebuilt if a particle moved more than skin/2 since the last build."""
        if self._ref is not None and self._ref.shape == pos.shape:
            d = np.max(np.abs(pos - self._ref)) if pos.size else 0.0
            if d * np.sqrt(self.dim) < 0.5 * self.skin:
                return self._pairs
        self._pairs = find_pairs(pos, self.H, self.reach + self.skin)
        self._ref = np.array(pos, dtype=float)
        self.rebuilds += 1
        return self._pairs

    def _geometry(self, pos):
        """Interacting pairs at ``pos``: i, j (P,), r_ij (P, dim), r (P,), and the kernel (phi, phi', phi'')."""
        pos = np.asarray(pos, dtype=float)
        if not np.all(np.isfinite(pos)):
            raise ConvergenceError("DEM pair sums", "the positions became non-finite (a minimiser or integrator "
                                                   "diverged)")
        i, j, img = self.pairs(pos)
        rij = pos[i] - pos[j] - img @ self.H
        r = np.sqrt(np.einsum("pa,pa->p", rij, rij))
        if self.kinds is None:
            rc = self.cutoff
            sel = r < rc
        else:
            ki, kj = self.kinds[i], self.kinds[j]
            rc = self.cutoff + self.offsets[ki, kj]
            sel = (r < rc) & self.active[ki, kj]
            rc = rc[sel]
        i, j, rij, r = i[sel], j[sel], rij[sel], r[sel]
        with np.errstate(all="ignore"):
            phi, dphi, ddphi, _ = (np.broadcast_to(np.asarray(x, dtype=float), r.shape)
                                   for x in self.model.kernel.pair(rc - r))
        ok = np.isfinite(phi) & np.isfinite(dphi) & np.isfinite(ddphi)
        if not np.all(ok):
            b = int(np.flatnonzero(~ok)[0])
            vals = ", ".join(f"{n} = {float(v[b])!r}" for n, v in (("phi", phi), ("phi'", dphi), ("phi''", ddphi)))
            raise ParameterError("potential", f"{self.model.potential.name} is not finite at r = {float(r[b]):.9g} d "
                                              f"({vals}; particles {int(i[b])} and {int(j[b])}), a distance the run "
                                              "reaches: a DEM potential must be finite wherever particles can be")
        return i, j, rij, r, phi, dphi, ddphi

    # ---------------------------------------------------------------- sums
    def energy(self, pos) -> float:
        """Total pair energy ``sum_pairs phi(r)`` (units kappa d^{alpha+1})."""
        return float(np.sum(self._geometry(pos)[4]))

    def energy_gradient(self, pos):
        """(energy, gradient of shape (n, dim)); the gradient is minus the forces."""
        n = pos.shape[0]
        i, j, rij, r, phi, dphi, _ = self._geometry(pos)
        f = (dphi / r)[:, None] * rij  # dE/dx_i of this pair
        g = np.empty((n, self.dim))
        for a in range(self.dim):
            g[:, a] = np.bincount(i, f[:, a], minlength=n) - np.bincount(j, f[:, a], minlength=n)
        return float(np.sum(phi)), g

    def gradient(self, pos) -> np.ndarray:
        """Gradient of :meth:`energy`, shape (n, dim)."""
        return self.energy_gradient(pos)[1]

    def hessian(self, pos) -> sp.csr_matrix:
        """Real-space Hessian, sparse (n dim, n dim), index ``dim p + a`` (eqmain:Kpq blocks)."""
        n = pos.shape[0]
        d = self.dim
        i, j, rij, r, _, dphi, ddphi = self._geometry(pos)
        nu = rij / r[:, None]
        nn = nu[:, :, None] * nu[:, None, :]
        K = ddphi[:, None, None] * nn + (dphi / r)[:, None, None] * (np.eye(d)[None] - nn)
        a, b = np.meshgrid(np.arange(d), np.arange(d), indexing="ij")
        rows, cols, vals = [], [], []
        for p, q, s in ((i, i, 1.0), (j, j, 1.0), (i, j, -1.0), (j, i, -1.0)):
            rows.append((d * p[:, None, None] + a[None]).ravel())
            cols.append((d * q[:, None, None] + b[None]).ravel())
            vals.append((s * K).ravel())
        return sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(n * d, n * d)).tocsr()

    def stress(self, pos) -> np.ndarray:
        """Virial (Cauchy) stress sigma = -P, shape (dim, dim) (no kinetic part; module docstring)."""
        _, _, rij, r, _, dphi, _ = self._geometry(pos)
        return np.einsum("p,pa,pb->ab", dphi / r, rij, rij) / self.volume

    def contacts(self, pos) -> int:
        """Number of interacting pairs (r below the cutoff: overlapping contacts for Hertz)."""
        return int(self._geometry(pos)[0].size)
