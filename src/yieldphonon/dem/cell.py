r"""The periodic box of a DEM run, built from the model (eqmain:positions; End Matter "DEM simulation").

A DEM box is a supercell of the model's Bravais lattice: the integer matrix
S (rows: the box vectors in the primitive basis, the convention of
:func:`yieldphonon.numeric.lattice.parse_cells`) spans the box

    H(gamma) = S P(gamma),   P(gamma) = model.primitive_vectors(gamma)  (rows s_i, lab frame, units d),

so H(gamma) = H(0) F(gamma)^T for the model's loading F = I + gamma G. The
box holds |det S| particles, one per lattice site, and its phonon k-set is
exactly the one :func:`~yieldphonon.numeric.lattice.lattice_yield` uses for the
same S: the Hessian yield strain of *this* crystal is ``lattice_yield(model, S)``.

Which S (:func:`~yieldphonon.dem.boxes.build_cell`)
----------------------------
* 2D, the crystal's first primitive vector along the lab x axis (the paper's
  triangular crystal): the paper's box ``N_x s_1, N_y s_2``, S = diag(N_x, N_y),
  default 6 x 6 (Fig. 1).
* otherwise, if the lab axes are lattice directions (any Miller orientation of
  the cubic lattices, e.g. fcc with x || [1-10], y || [111]): the orthogonal
  cell whose rows are the shortest lattice vectors along +x, +y (+z), repeated
  ``N_x x N_y (x N_z)`` times (:func:`orthogonal_supercell`);
* otherwise a triclinic box of N x N (x N) primitive cells (AQS only: its
  first edge is not along x, which LAMMPS requires).
* ``cells`` may also be an explicit integer matrix S.

LAMMPS form
-----------
LAMMPS wants A = (lx, 0, 0), B = (xy, ly, 0), C = (xz, yz, lz). Simple shear
x -> x + gamma y keeps that form (A fixed, xy += gamma ly, xz += gamma yz), so
the box deforms by tilts only. The rows of S are combined by unimodular
integer operations (same superlattice, same k-set) so that the tilts start in
[-lx/2, lx/2] (and xz, yz likewise), on the side from which the loading moves
them towards 0: for the paper's 6 x 6 box xy_0 = -3a under positive shear,
+3a under negative shear, and no box flip is ever needed.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from fractions import Fraction
from typing import TYPE_CHECKING

import numpy as np

from yieldphonon.dem.periodic import wrap  # noqa: F401  (re-exported: the box's wrap)
from yieldphonon.errors import ParameterError, check_int

if TYPE_CHECKING:
    from yieldphonon.model.model import Model

__all__ = ["Cell", "box_spec", "orthogonal_supercell", "MAX_PARTICLES", "DEFAULT_CELLS_2D", "DEFAULT_EDGE"]

MAX_PARTICLES = 10_000_000
"""Largest box :func:`~yieldphonon.dem.boxes.build_cell` builds (the engines have their own, lower limits)."""
DEFAULT_CELLS_2D = 6
"""The paper's N_x = N_y = 6."""
DEFAULT_EDGE = 4.0
"""Orthogonal boxes: each edge at least this long (units d) when ``cells`` is None."""
_MAX_ORTHO_DET = 512
"""Largest orthogonal cell (in primitive cells) the search accepts before falling back."""


@dataclasses.dataclass(frozen=True, eq=False)
class Cell:
    """A periodic box of lattice sites and how it deforms.

    Attributes
    ----------
    model : Model
    supercell : ndarray of int, shape (dim, dim)
        S as built (rows: box vectors in the primitive basis), before the
        unimodular reduction; pass it to ``lattice_yield``.
    basis : ndarray of int, shape (dim, dim)
        The rows actually used as box edges, U S with U unimodular
        (``box(gamma) = basis @ model.primitive_vectors(gamma)``).
    kind : str
        ``"paper"``, ``"orthogonal"``, ``"triclinic"`` or ``"given"``.
    repeats : tuple of int
        N_x, N_y (, N_z) of the repeated unit (paper/orthogonal), else ().
    unit : ndarray of int or None
        The orthogonal unit cell's rows (primitive basis) before repetition.
    sites : ndarray of int, shape (n, dim)
        Lattice sites in the primitive basis, one per particle (enumerated
        when first used: a Cell's size is known, and checked, before any
        memory is spent on it).
    """

    model: Model
    supercell: np.ndarray
    basis: np.ndarray
    kind: str
    repeats: tuple
    unit: np.ndarray | None

    @property
    def dim(self) -> int:
        return self.model.dim

    @property
    def particles(self) -> int:
        """|det S|, the number of lattice sites (known without enumerating them)."""
        return abs(_int_det(self.supercell))

    @functools.cached_property
    def sites(self) -> np.ndarray:
        return _sites(self.basis)

    @property
    def frac_sites(self) -> np.ndarray:
        """Fractional (box) coordinates of the particles, shape (n, dim), in [0, 1).

        The sites ``m`` shifted by a quarter of ``sum_i a_i`` (so that no particle
        sits on a box face), ``(m + 1/4) basis^{-1}`` folded into [0, 1).
        """
        f = (self.sites + 0.25) @ np.linalg.inv(self.basis.astype(float))
        f -= np.floor(f)
        f[f >= 1.0] = 0.0
        return f

    def box(self, gamma=0.0) -> np.ndarray:
        """Box edge vectors (rows A, B(, C)) at strain ``gamma``, shape (dim, dim), units d.

        ``H(0) F(gamma)^T`` with ``H(0) = basis @ model.primitive_vectors(0)``;
        entries of H(0) below 1e-13 of its largest are rounding of the rotation
        and set to 0 (so that a LAMMPS box is exactly A = (lx, 0, 0), ...).
        """
        H0 = self.basis @ self.model.primitive_vectors(0.0)
        H0[np.abs(H0) < 1e-13 * np.abs(H0).max()] = 0.0
        return H0 @ self.model.loading.F(self.model.check_gamma(gamma)).T

    def volume(self) -> float:
        """|det H| (area times the depth d = 1 in 2D); constant under simple shear."""
        return float(abs(np.linalg.det(self.box(0.0))))

    @property
    def lammps_compatible(self) -> bool:
        """True if the box is LAMMPS's A = (lx,0,0), B = (xy,ly,0) form and the loading is simple shear."""
        H = self.box(0.0)
        ok = H[0, 1] == 0 and H[0, 0] > 0 and H[1, 1] > 0
        if self.dim == 3:
            ok = ok and H[0, 2] == 0 and H[1, 2] == 0 and H[2, 2] > 0
        G = self.model.loading.G
        simple = np.zeros_like(G)
        simple[0, 1] = 1.0
        return bool(ok and np.array_equal(G, simple))

    def lammps_box(self, gamma=0.0) -> dict:
        """LAMMPS box parameters at ``gamma``: lx, ly, lz, xy, xz, yz (2D: lz = 1, xz = yz = 0)."""
        H = self.box(gamma)
        if self.dim == 2:
            return {"lx": H[0, 0], "ly": H[1, 1], "lz": 1.0, "xy": H[1, 0], "xz": 0.0, "yz": 0.0}
        return {"lx": H[0, 0], "ly": H[1, 1], "lz": H[2, 2], "xy": H[1, 0], "xz": H[2, 0], "yz": H[2, 1]}

    def positions(self, gamma=0.0, noise=0.0, seed=0) -> np.ndarray:
        """Particle positions at ``gamma``, shape (n, dim): the affinely sheared perfect crystal.

        :attr:`frac_sites` times :meth:`box` (the sites ``m P(gamma)`` up to a
        common shift, wrapped into the box), plus uniform random displacements
        in ``[-noise, noise]^dim`` (``numpy.random.default_rng(seed)``).
        """
        H = self.box(gamma)
        pos = self.frac_sites @ H
        if noise:
            pos = wrap(pos + np.random.default_rng(seed).uniform(-noise, noise, size=pos.shape), H)
        return pos

    def pair_system(self, H):
        """The :class:`~yieldphonon.dem.pairs.PairSystem` of this crystal in the box ``H`` (one species)."""
        from yieldphonon.dem.pairs import PairSystem

        return PairSystem(self.model, H)

    def describe(self) -> dict:
        """JSON-ready description: box vectors at gamma = 0, S, the reduced basis, kind."""
        return {"kind": self.kind, "supercell": self.supercell.tolist(), "basis": self.basis.tolist(),
                "repeats": list(self.repeats), "unit": None if self.unit is None else self.unit.tolist(),
                "particles": self.particles, "box": self.box(0.0).tolist(),
                "box_convention": "rows are the box edges A, B(, C) in the lab frame (units d) at gamma = 0; "
                                  "box(gamma) = basis @ primitive_vectors(gamma)"}


def _direction(w):
    """The smallest integer vector parallel to the float vector ``w`` (None if not rational, modest)."""
    w = np.asarray(w, dtype=float)
    w = w / np.abs(w).max()
    fr = [Fraction(float(x)).limit_denominator(1000) for x in w]
    if any(abs(float(f) - x) > 1e-9 for f, x in zip(fr, w)):
        return None
    den = math.lcm(*[f.denominator for f in fr])
    n = [int(f * den) for f in fr]
    g = math.gcd(*[abs(x) for x in n])
    return np.array([x // g for x in n], dtype=np.int64)


def orthogonal_supercell(model):
    """The orthogonal cell of the oriented crystal: rows are lattice vectors along +x, +y (+z).

    How it works: lab axis j is the crystal direction ``Q[j]`` (lab = Q crystal),
    i.e. the primitive coordinates ``Q[j] A^{-1}`` (A: primitive rows); the
    smallest integer multiple of that direction is the shortest lattice vector
    along the axis.

    Returns
    -------
    ndarray of int, shape (dim, dim), or None
        None if some lab axis is not a lattice direction, or the cell exceeds
        512 primitive cells.
    """
    A = model.lattice.primitive
    Q = model.orientation.Q
    inv = np.linalg.inv(A)
    rows = []
    for j in range(model.dim):
        n = _direction(Q[j] @ inv)
        if n is None:
            return None
        v = (n @ A) @ Q.T
        if v[j] < 0:
            n = -n
        rows.append(n)
    S = np.array(rows, dtype=np.int64)
    det = round(float(np.linalg.det(S.astype(float))))
    if det <= 0 or det > _MAX_ORTHO_DET:
        return None
    return S


def _reps(cells, dim, name):
    if np.ndim(cells) == 0:
        n = check_int(name, cells, minimum=1, maximum=MAX_PARTICLES)
        return (n,) * dim
    vals = list(np.asarray(cells, dtype=object).ravel()) if np.ndim(cells) == 1 else None
    if vals is None or len(vals) != dim:
        raise ParameterError(name, f"must be an int, {dim} ints or a {dim} x {dim} integer matrix S, got {cells!r}")
    return tuple(check_int(name, v, minimum=1, maximum=MAX_PARTICLES) for v in vals)


def _int_det(S) -> int:
    """Exact determinant of a small integer matrix (Python integers, Laplace expansion)."""
    M = [[int(x) for x in row] for row in S]
    if len(M) == 1:
        return M[0][0]
    return sum((-1) ** j * M[0][j] * _int_det([r[:j] + r[j + 1:] for r in M[1:]]) for j in range(len(M)))


def _reduce(basis, P0, sense):
    """Unimodular row operations putting the tilts in [-l/2, l/2] on the side the loading empties."""
    B = [list(map(int, r)) for r in basis]
    dim = len(B)

    def H():
        return np.array(B, dtype=float) @ P0

    def fold(t, length):
        x = t / length
        k = math.floor(x + 0.5 + 1e-12) if sense > 0 else math.ceil(x - 0.5 - 1e-12)
        return k

    def sub(i, j, k):
        if k:
            B[i] = [a - k * b for a, b in zip(B[i], B[j])]

    h = H()
    tiny = 1e-13 * np.abs(h).max()
    upper = [h[0, 1]] if dim == 2 else [h[0, 1], h[0, 2], h[1, 2]]
    if max(abs(x) for x in upper) > tiny or h[0, 0] <= 0:  # not LAMMPS's form: nothing to fold
        return np.array(B, dtype=np.int64)
    if dim == 3:
        sub(2, 1, round(h[2, 1] / h[1, 1]))
        h = H()
        sub(2, 0, round(h[2, 0] / h[0, 0]))
        h = H()
    sub(1, 0, fold(h[1, 0], h[0, 0]))
    return np.array(B, dtype=np.int64)


def _sites(S):
    """Integer points m with m S^{-1} in [0, 1)^dim: one per lattice site of the supercell."""
    dim = S.shape[0]
    corners = np.array(np.meshgrid(*[[0, 1]] * dim, indexing="ij")).reshape(dim, -1).T @ S
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    det = abs(round(float(np.linalg.det(S.astype(float)))))
    if np.prod((hi - lo + 1).astype(float)) > 64 * det + 4096:
        raise ParameterError("cells", f"the supercell {S.tolist()} is too skewed to enumerate; give a reduced basis")
    grids = np.meshgrid(*[np.arange(a, b + 1) for a, b in zip(lo, hi)], indexing="ij")
    m = np.stack([g.ravel() for g in grids], axis=-1).astype(np.int64)
    f = m @ np.linalg.inv(S.astype(float))
    tol = 1e-9
    keep = np.all((f > -tol) & (f < 1 - tol), axis=1)
    m, f = m[keep], f[keep]
    order = np.lexsort(tuple(f[:, k] for k in range(dim)))  # last axis slowest
    return m[order]


def box_spec(model, cells=None, name="cells", max_particles=MAX_PARTICLES, limit_note="") -> dict:
    """The keywords of the :class:`Cell` (or :class:`~yieldphonon.dem.basis_cell.BasisCell`) of ``model``'s box:
    model, supercell S, reduced basis, kind, repeats, unit (:func:`yieldphonon.dem.boxes.build_cell` documents
    ``cells`` and the limits).

    Raises
    ------
    ParameterError
        Malformed ``cells``, a singular S, or more than ``max_particles``.
    """
    dim = model.dim
    A = model.lattice.primitive
    Q = model.orientation.Q
    unit = None
    repeats: tuple = ()
    try:
        ndim = np.ndim(cells)
    except ValueError:
        raise ParameterError(name, f"must be an int, {dim} ints or a {dim} x {dim} integer matrix S") from None
    if isinstance(cells, (str, bytes)) or ndim > 2:
        raise ParameterError(name, f"must be an int, {dim} ints or a {dim} x {dim} integer matrix S, got {cells!r}")
    if cells is not None and ndim == 2:
        arr = np.asarray(cells, dtype=object)
        if arr.shape != (dim, dim):
            raise ParameterError(name, f"a supercell matrix must be {dim} x {dim}, got shape {arr.shape}")
        S = np.array([[check_int(name, x, minimum=-10**6, maximum=10**6) for x in row] for row in arr], dtype=np.int64)
        kind = "given"
    else:
        first = (A[0] @ Q.T)
        paper = dim == 2 and abs(first[1]) <= 1e-14 * abs(first[0]) and first[0] > 0
        ortho = None if paper else orthogonal_supercell(model)
        if paper:
            repeats = _reps(DEFAULT_CELLS_2D if cells is None else cells, dim, name)
            S = np.diag(repeats).astype(np.int64)
            kind = "paper"
        elif ortho is not None:
            unit = ortho
            if cells is None:
                lengths = np.linalg.norm(ortho @ model.primitive_vectors(0.0), axis=1)
                repeats = tuple(max(1, math.ceil(DEFAULT_EDGE / x - 1e-9)) for x in lengths)
            else:
                repeats = _reps(cells, dim, name)
            S = np.diag(repeats).astype(np.int64) @ ortho
            kind = "orthogonal"
        else:
            repeats = _reps((DEFAULT_CELLS_2D if dim == 2 else 3) if cells is None else cells, dim, name)
            S = np.diag(repeats).astype(np.int64)
            kind = "triclinic"
    det = _int_det(S)
    if det == 0:
        raise ParameterError(name, f"the supercell matrix {S.tolist()} is singular")
    if det < 0:
        raise ParameterError(name, f"the supercell matrix {S.tolist()} is left-handed (det < 0): reverse one row")
    n_sites = int(getattr(model, "n_sites", 1))  # a BasisModel: n_sites particles per primitive cell
    if det * n_sites < 2:
        raise ParameterError(name, "the box needs at least 2 particles")
    limit = min(int(max_particles), MAX_PARTICLES)
    if det * n_sites > limit:
        reps = " x ".join(map(str, repeats)) + " repeats, " if repeats else ""
        per = f" x {n_sites} sites" if n_sites > 1 else ""
        raise ParameterError(name, f"{det * n_sites:.4g} particles ({reps}|det S| = {det}{per}) exceeds "
                                   f"max_particles = {limit}{limit_note}")
    basis = _reduce(S, model.primitive_vectors(0.0), model.sense)
    return {"model": model, "supercell": S, "basis": basis, "kind": kind, "repeats": tuple(int(r) for r in repeats),
            "unit": unit}
