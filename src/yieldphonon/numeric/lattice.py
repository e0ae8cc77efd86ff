r"""Periodic crystals of N_1 x N_2 (x N_3) primitive cells: their wave vectors, spectra and yield strain.

A periodic crystal of N_i cells along the deformed primitive vectors s_i allows
k = sum_i (m_i / N_i) b_i, m_i = 0..N_i - 1 (b_i reciprocal to s_i, 2 pi
included); k = 0 (uniform translation) is excluded. For the bond R = sum_i n_i s_i,

    k . R = 2 pi sum_i n_i m_i / N_i,

independent of the strain, so the phase factors 4 sin^2(k.R / 2) of
Lambda(k) are looked up exactly in a table of 4 sin^2(pi j / L) with the
integer j = sum_i n_i m_i (L / N_i) mod L, L = lcm(N_i) (:class:`PhaseTable`).
Every routine here walks the k-set in blocks of at most :data:`BLOCK` wave
vectors, so memory is bounded in every N_i.

Finite-size yield (Fig. 2a): gamma_c of the crystal is the first strain on the
path at which min_{k != 0} lambda_min(Lambda(k)) vanishes (:func:`lattice_yield`),
with the soft wave vectors there.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.model.model import Model, check_model
from yieldphonon.errors import NoYieldError, ParameterError, check_int
from yieldphonon.numeric.dynmat import lam_from_factors, state
from yieldphonon.numeric.eigen import eigvalsh
from yieldphonon.numeric.geometry import (CROSSING_GAP, bond_arrays, bond_blocks, cutoff_crossings, scan_strains,
                                          simultaneous_crossings, sorted_set)
from yieldphonon.outputs import Described, Variable
from yieldphonon.numeric.roots import bracketed_root

if TYPE_CHECKING:
    from collections.abc import Iterator

__all__ = ["PhaseTable", "parse_cells", "k_vectors", "lattice_spectrum", "min_eigenvalue", "LatticeYield",
           "lattice_yield", "BLOCK", "MAX_KPOINTS"]

BLOCK = 1 << 16
"""Wave vectors per block (memory ~ BLOCK x (bonds + d^2) x 8 bytes)."""
MAX_KPOINTS = 10**9
"""Largest k-set a finite-crystal computation accepts (time, not memory, is the limit)."""


def parse_cells(N, dim, name="N") -> np.ndarray:
    """The supercell as an integer matrix S (rows: supercell vectors in primitive coordinates), shape (dim, dim).

    ``N`` may be an int (N cells along every primitive vector: S = N I), a
    sequence of ``dim`` ints (S = diag), or a ``dim x dim`` integer matrix (any
    periodic supercell, e.g. an orthogonal box of an oriented crystal).
    """
    arr = np.asarray(N, dtype=object) if not isinstance(N, np.ndarray) else N
    if np.ndim(arr) == 0:
        S = np.eye(dim, dtype=np.int64) * check_int(name, N, minimum=1)
    elif np.ndim(arr) == 1:
        if len(arr) != dim:
            raise ParameterError(name, f"needs {dim} numbers of cells, got {len(arr)}")
        S = np.diag([check_int(name, n, minimum=1) for n in arr]).astype(np.int64)
    elif np.shape(arr) == (dim, dim):
        S = np.array([[check_int(name, x, minimum=-10**9) for x in row] for row in arr], dtype=np.int64)
    else:
        raise ParameterError(name, f"must be an int, {dim} ints or a {dim} x {dim} integer matrix")
    total = abs(round(np.linalg.det(S.astype(float))))
    if total < 2:
        raise ParameterError(name, "the crystal needs at least 2 cells")
    if total > MAX_KPOINTS:
        raise ParameterError(name, f"{total:.3g} cells exceeds the limit {MAX_KPOINTS:.0e} (about an hour of work)")
    return S


def _hnf_lower(S):
    """Lower-triangular column Hermite form H = S U (U unimodular) with positive diagonal (exact integers)."""
    H = [list(map(int, row)) for row in S]
    d = len(H)
    for i in range(d):
        # make H[i][j] = 0 for j > i by column operations between column i and j
        for j in range(i + 1, d):
            while H[i][j] != 0:
                q = H[i][i] // H[i][j] if H[i][j] else 0
                for r in range(d):
                    H[r][i] -= q * H[r][j]
                for r in range(d):
                    H[r][i], H[r][j] = H[r][j], H[r][i]
        if H[i][i] < 0:
            for r in range(d):
                H[r][i] = -H[r][i]
    return H


class PhaseTable:
    """Exact phase factors 4 sin^2(k.R/2) of the bonds on the k-set of a supercell.

    The k-set of the supercell S (rows A_j = S_ji a_i) is k = x.b with reduced
    coordinates x = S^{-1} m mod 1; with L the exponent of Z^d / S Z^d (the
    smallest L with L S^{-1} integral; lcm(N_i) for S = diag(N)), x = P m / L with
    the integer matrix P = L S^{-1}, so k.R = 2 pi (n.P m) / L exactly.

    Parameters
    ----------
    n : ndarray of int, shape (nb, dim)
        Bond coordinates in the primitive basis.
    S : ndarray of int, shape (dim, dim), or an int / tuple (see :func:`parse_cells`)
    """

    def __init__(self, n, S):
        n = np.asarray(n, dtype=np.int64)
        dim = n.shape[1]
        S = parse_cells(S, dim) if np.ndim(S) != 2 else np.asarray(S, dtype=np.int64)
        self.S = S
        from fractions import Fraction

        Sf = [[Fraction(int(x)) for x in row] for row in S]
        inv = _inverse_fraction(Sf)
        self.L = math.lcm(*[x.denominator for row in inv for x in row])
        self.P = np.array([[int(x * self.L) for x in row] for row in inv], dtype=np.int64)
        H = _hnf_lower(S.tolist())  # column Hermite form of S: m_i in [0, H_ii) represent Z^d / S Z^d
        self.H = np.array(H, dtype=np.int64)
        self.box = tuple(int(H[i][i]) for i in range(dim))
        self.total = math.prod(self.box)
        self.diagonal = bool(np.array_equal(S, np.diag(np.diag(S))))
        self.cells = tuple(int(x) for x in np.diag(S)) if self.diagonal else None
        self.coef = (n @ self.P) % self.L  # (nb, dim): j_b = coef_b . m mod L
        # 4 sin^2(pi j / L), j = 0..L-1; for a huge L (coprime N_i) the factors are computed from j directly
        self.table = 4.0 * np.sin(np.pi * np.arange(self.L) / self.L) ** 2 if self.L <= self.TABLE_MAX else None

    TABLE_MAX = 1 << 25
    """Largest L tabulated (256 MB)."""

    def indices(self, start, stop) -> np.ndarray:
        """m (n, dim) of the flattened indices start..stop-1 (C order over the representative box)."""
        return np.stack(np.unravel_index(np.arange(start, stop), self.box), -1)

    def factors(self, m) -> np.ndarray:
        """4 sin^2(k.R/2), shape (n, nb), for integer coordinates ``m`` (n, dim)."""
        q = (m.astype(np.int64) @ self.coef.T) % self.L
        if self.table is None:
            return 4.0 * np.sin(np.pi * (q / self.L)) ** 2  # q exact, one rounding in q / L
        return self.table[q]

    def reduced(self, m) -> np.ndarray:
        """Reduced k coordinates x = P m / L folded into (-1/2, 1/2]^d, shape (n, dim)."""
        x = ((m.astype(np.int64) @ self.P.T) % self.L) / self.L
        return np.where(x > 0.5, x - 1.0, x)

    def blocks(self, block=BLOCK, skip_zero=True) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield (m, factors) over the whole k-set in blocks (k = 0, the first index, left out)."""
        for s in range(0, self.total, block):
            e = min(self.total, s + block)
            m = self.indices(s, e)
            if s == 0 and skip_zero:
                m = m[1:]
            if m.shape[0]:
                yield m, self.factors(m)

    def k(self, m, b) -> np.ndarray:
        """Cartesian k of coordinates m (n, dim), folded into the reduced cell (-1/2, 1/2]^d, for reciprocal rows ``b``."""
        return self.reduced(m) @ b

    def describe(self) -> dict:
        """The k-set convention, for JSON outputs."""
        return {"supercell": self.S.tolist(), "k_points": self.total,
                "k_set": "k = x_i b_i, x = S^-1 m mod 1 (S: supercell vectors as rows in the primitive basis; for S = "
                         "diag(N) this is m_i / N_i), b_i reciprocal to the deformed primitive vectors, 2 pi included; "
                         "k = 0 excluded"}


def _inverse_fraction(A):
    """Exact inverse of a small square matrix of Fractions (Gauss-Jordan)."""
    from fractions import Fraction

    d = len(A)
    M = [list(row) + [Fraction(int(i == j)) for j in range(d)] for i, row in enumerate(A)]
    for c in range(d):
        p = next(r for r in range(c, d) if M[r][c] != 0)
        M[c], M[p] = M[p], M[c]
        piv = M[c][c]
        M[c] = [x / piv for x in M[c]]
        for r in range(d):
            if r != c and M[r][c] != 0:
                f = M[r][c]
                M[r] = [x - f * y for x, y in zip(M[r], M[c])]
    return [row[d:] for row in M]


def k_vectors(model, cells, gamma=0.0) -> np.ndarray:
    """All allowed k != 0 of the periodic crystal, shape (n, dim), folded into the reduced cell (-1/2, 1/2]^d."""
    pt = PhaseTable(model.bonds.n, parse_cells(cells, model.dim))
    if pt.total > 10**7:
        raise ParameterError("N", "k_vectors returns every k at once: use at most 1e7 (the routines here work in blocks)")
    m = pt.indices(1, pt.total)
    return pt.k(m, model.reciprocal_vectors(gamma))


def lattice_spectrum(model, cells, gamma) -> np.ndarray:
    """omega^2 of every branch at every k != 0, shape (n, dim) ascending (C order of m; at most 1e7 k)."""
    pt = PhaseTable(model.bonds.n, parse_cells(cells, model.dim))
    if pt.total > 10**7:
        raise ParameterError("N", "lattice_spectrum returns every mode: use at most 1e7 cells")
    st = state(bond_arrays(model), float(model.check_gamma(gamma)))
    return np.concatenate([eigvalsh(lam_from_factors(st, f)) for _, f in pt.blocks()])


def min_eigenvalue(model, cells, gamma, table=None) -> tuple[np.ndarray, np.ndarray]:
    """min over k != 0 of lambda_min(Lambda(k)) (and its scale max lambda), vectorised over ``gamma`` (1-D).

    Returns
    -------
    (ndarray, ndarray), shape (n_gamma,) each
    """
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    pt = table or PhaseTable(model.bonds.n, cells)
    ba = bond_arrays(model)
    K = bond_blocks(ba, g)  # (ng, nb, d, d)
    d = model.dim
    Kf = K.reshape(K.shape[0], K.shape[1], d * d)
    best = np.full(g.shape, np.inf)
    top = np.zeros(g.shape)
    per = max(1, BLOCK // max(1, len(g)))
    for _, f in pt.blocks(per):
        L = np.einsum("nb,gbe->gne", f, Kf).reshape(len(g), f.shape[0], d, d)
        w = eigvalsh(L)
        best = np.minimum(best, w[..., 0].min(axis=1))
        top = np.maximum(top, w[..., -1].max(axis=1))
    return best, top


def supercell_text(S) -> str:
    """A supercell as text: ``"6 x 6"`` for a diagonal one, else ``"supercell [[...]]"``."""
    S = np.asarray(S)
    diagonal = np.count_nonzero(S - np.diag(np.diag(S))) == 0
    return " x ".join(str(int(x)) for x in np.diag(S)) if diagonal else f"supercell {S.tolist()}"


@dataclass(frozen=True)
class LatticeYield(Described):
    """Finite-size yield point of a periodic crystal.

    Attributes
    ----------
    model : Model
    supercell : ndarray of int, shape (dim, dim)
        The periodic crystal (rows: supercell vectors in primitive coordinates).
    gamma_c : float
        Signed yield strain.
    k_soft : ndarray, shape (n, dim)
        Wave vectors (1/d, 2 pi included) whose lowest eigenvalue vanishes at
        gamma_c, with reduced coordinates folded into (-1/2, 1/2] (k and -k both
        listed where both are on the grid).
    x_soft : ndarray, shape (n, dim)
        Their reduced coordinates.
    theta_soft : ndarray or None
        2D: polar angles of k_soft in [0, pi).
    seconds : float
    kind : str
        ``"softening"`` (the lowest eigenvalue falls through 0) or ``"stiffness-jump"`` (it jumps below 0 where
        a bond crosses its cutoff, as for Hooke contacts; gamma_c is then that crossing strain exactly).
    bond : tuple of int or None
        The bond that crosses its cutoff (stiffness jump).
    """

    model: Model
    supercell: np.ndarray
    gamma_c: float
    k_soft: np.ndarray
    x_soft: np.ndarray
    theta_soft: np.ndarray | None
    seconds: float
    kind: str = "softening"
    bond: tuple | None = None

    @property
    def h(self) -> float:
        return self.model.h

    def summary(self) -> dict:
        """JSON-ready summary (with the k-set convention)."""
        th = self.theta_soft
        theta = float(th[0]) if th is not None and th.size and np.ptp(th) < 1e-9 else None
        return {"gamma_c": self.gamma_c, "kind": self.kind, "bond": None if self.bond is None else list(self.bond),
                "theta_c": theta, "k_soft": self.k_soft.tolist(),
                **PhaseTable(self.model.bonds.n, self.supercell).describe()}

    @property
    def size(self) -> str:
        """The supercell as text (:func:`supercell_text`)."""
        return supercell_text(self.supercell)

    def variables(self) -> dict:
        """gamma_c as a number, the soft wave vectors and their reduced coordinates along ``soft`` x ``dim``."""
        return {"gamma_c": Variable(self.gamma_c, (), "1", "yield strain of the periodic crystal (signed)"),
                "k_soft": Variable(self.k_soft, ("soft", "dim"), "wavenumber", "soft wave vectors (2 pi included)"),
                "x_soft": Variable(self.x_soft, ("soft", "dim"), "1", "their reduced coordinates"),
                "supercell": Variable(np.asarray(self.supercell), ("row", "column"), "count",
                                      "supercell vectors in primitive coordinates (rows)")}

    def text(self) -> str:
        """gamma_c, how, along which angle (2D) and the soft wave vectors, one per line."""
        text = f"{self.size} crystal ({self.model.label}): gamma_c = {self.gamma_c:.15g}; {len(self.k_soft)} soft wave vectors"
        if self.kind == "stiffness-jump":
            text += f" (a stiffness jump: the bond n = {list(self.bond or ())} crosses its cutoff)"
        theta = self.summary()["theta_c"]
        if theta is not None:
            text += f" along theta = {theta / np.pi:.12g} pi"
        for kv in self.k_soft:
            text += "\n  k = (" + ", ".join(f"{x: .12g}" for x in kv) + ")"
        return text


def _scan(model, pt):
    s = model.sense
    gmax = model.gamma_max
    n = 241 if pt.total <= 40_000 else 41
    grid = scan_strains(model, n)
    if pt.total > 40_000:  # large crystals: start from the infinite crystal's first instability
        from yieldphonon.numeric.stability import first_instability

        try:
            g0 = abs(first_instability(model))
            grid = sorted_set([0.0], g0 * (1 - np.geomspace(1e-2, 1e-9, 8)), g0 * (1 + np.geomspace(1e-9, 1e-1, 17)),
                              grid[grid > 1.2 * g0])
        except NoYieldError:
            pass
    vals = []
    for i in range(0, len(grid), 60):
        w, top = min_eigenvalue(model, pt.S, s * grid[i:i + 60], pt)
        vals.append(w)
        if np.any(w <= 0):
            break
    vals = np.concatenate(vals)
    size = " x ".join(map(str, pt.cells)) if pt.cells else f"supercell {pt.S.tolist()}"
    if not vals[0] > 0:
        raise NoYieldError("lattice", f"the {size} crystal of {model.label} is unstable at rest")
    neg = np.nonzero(vals <= 0)[0]
    if neg.size == 0:
        raise NoYieldError("gamma", f"the {size} crystal of {model.label} does not yield for |gamma| <= {gmax:g}")
    i = int(neg[0])
    return s * grid[i - 1], s * grid[i]


@logged
def lattice_yield(model, N=6) -> LatticeYield:
    """Yield strain of the periodic crystal (cached per model and supercell; see :func:`_lattice_yield`)."""
    model = check_model(model)
    S = parse_cells(N, model.dim)
    return _lattice_yield_cached(model, tuple(map(tuple, S.tolist())))


@lru_cache(maxsize=64)
def _lattice_yield_cached(model, S):
    return _lattice_yield(model, np.array(S, dtype=np.int64))


def _lattice_yield(model, N=6) -> LatticeYield:
    """Yield strain of the periodic crystal of ``N`` cells per direction (or a tuple), with the soft k.

    Parameters
    ----------
    model : Model
    N : int, tuple of int or integer matrix
        Cells along each primitive vector (the paper: 6 x 6), or a supercell
        matrix (:func:`parse_cells`).

    Returns
    -------
    LatticeYield

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> round(lattice_yield(Model("triangular", "hertz", h=0.05), 6).gamma_c, 12)
    0.111837508581
    """
    t0 = time.perf_counter()
    cells = parse_cells(N, model.dim)
    pt = PhaseTable(model.bonds.n, cells)
    lo, hi = _scan(model, pt)
    def f(x) -> float:
        return float(min_eigenvalue(model, cells, [x], pt)[0][0])

    g, _, _ = bracketed_root(f, lo, hi, method="lattice yield (regula falsi on min_k lambda_min)")
    jump = _jump_at(model, pt, g)
    # the soft wave vectors: every k within rounding of the minimum (just past a jump)
    st = state(bond_arrays(model), g)
    if jump is not None:
        g, bond, st = jump
    b = model.reciprocal_vectors(g)
    found_m, found_w, top = [], [], 0.0
    for m, fac in pt.blocks():
        w = eigvalsh(lam_from_factors(st, fac))
        top = max(top, float(np.abs(w[:, -1]).max()))
        keep = np.argsort(w[:, 0])[:64]
        found_m.append(m[keep])
        found_w.append(w[keep, 0])
    mm = np.concatenate(found_m)
    ww = np.concatenate(found_w)
    sel = ww <= ww.min() + 1e-9 * top + 1e-300
    x = pt.reduced(mm[sel])
    k = x @ b
    theta = np.mod(np.arctan2(k[:, 1], k[:, 0]), np.pi) if model.dim == 2 else None
    extra: dict[str, Any] = ({} if jump is None else
                             {"kind": "stiffness-jump", "bond": tuple(int(v) for v in model.bonds.n[bond])})
    return LatticeYield(model=model, supercell=cells, gamma_c=float(g), k_soft=k, x_soft=x, theta_soft=theta,
                        seconds=time.perf_counter() - t0, **extra)


def _kset_min(st, pt):
    """(min over the k-set of lambda_min(Lambda(k)), max of lambda_max) at one state."""
    best, top = np.inf, 0.0
    for _, fac in pt.blocks():
        w = eigvalsh(lam_from_factors(st, fac))
        best, top = min(best, float(w[:, 0].min())), max(top, float(np.abs(w[:, -1]).max()))
    return best, top


def _jump_at(model, pt, g):
    """(gamma, bond, state just past) if the root g is a bond crossing its cutoff with a stiffness jump, else None.

    The crossing strain is exact (:func:`~yieldphonon.numeric.geometry.cutoff_crossings`); the spectrum is taken
    with the bond's gap at 0+ and at 0 there (the two sides of the crossing), so a contact whose stiffness
    vanishes continuously (alpha > 1) is never mistaken for a jump.
    """
    from yieldphonon.numeric.yielding import JUMP_RTOL

    ba = bond_arrays(model)
    for gb, bonds, opens in simultaneous_crossings(cutoff_crossings(ba, model.sense, model.gamma_max)):
        if abs(gb - abs(g)) <= 1e-9 * abs(g):  # (bonds that cross together, e.g. a mirror pair, on one side each)
            st = state(ba, model.sense * float(gb))
            before = st.with_gap(bonds, CROSSING_GAP if opens else 0.0)
            after = st.with_gap(bonds, 0.0 if opens else CROSSING_GAP)
            wb, top = _kset_min(before, pt)
            wa, _ = _kset_min(after, pt)
            if wb > 0 >= wa and wb - wa > JUMP_RTOL * top:
                return model.sense * float(gb), int(bonds[0]), after
    return None
