r"""The periodic k-set of a supercell, walked in bounded blocks, and Lambda(k) on each block.

The k-set of the supercell S (:class:`~yieldphonon.numeric.lattice.PhaseTable`)
is represented by integer coordinates m in the box prod_i [0, H_ii) of the
lower-triangular Hermite form H of S (S = diag(N) gives H = S, k = sum_i
(m_i / N_i) b_i). For the bond R_b the phase index is
j_b(m) = coef_b . m mod L, exact in integers, and the phase factor
4 sin^2(k.R_b / 2) is the table entry ``table[j_b]`` of 4 sin^2(pi j / L).
j_b is well defined for every integer m (periodic under S), so blocks may
reach outside the box (the corners of the simplex methods do).

Units d = m = kappa = 1; k includes 2 pi; k = 0 is excluded from every count.

How it works (blocks)
---------------------
In C order over the box, a flat index f is (prefix, r, c): the first d - 2
coordinates (none in 2D), then a row r along axis d - 2 and a column c along
axis d - 1. A *rectangle* is a prefix, a row range and a column range of at
most ``chunk`` points; any flat range is cut into rectangles, so a block never
holds more than ``chunk`` points whatever the N_i (a row longer than
``chunk`` is split into column pieces). On a rectangle every bond's phase index
is affine, j_b = alpha_b + beta_b r + gamma_b c (mod L) with alpha_b from the
prefix; so each bond is a constant, a function of the row only, of the column
only, or a two-dimensional *Toeplitz* array. Row and column bonds are summed
once per rectangle into per-row and per-column parts of Lambda (an (R, n_e)
and a (C, n_e) array); Lambda = rows[:, None] + cols[None, :] plus, for each
2D bond, a zero-copy strided view of a table pre-multiplied by K_b (one
addition per entry; "view" strategy), or, when that table would be large, a
gather from a doubled phase table (the "gather" strategy). Bonds with at most
two nonzero coordinates on a diagonal supercell (the triangular and fcc
nearest neighbours) have step sizes +-L/N_i, so their view tables hold a few L
numbers; nothing else is assumed about the bond set or the supercell.

How it works (half zone)
------------------------
omega(k) = omega(-k). The map m -> c - m (mod S), with c = 0 for points and
c = (-1, ..., -1) for the cells of the simplex methods (cell m has corners
m + {0, 1}^d; it maps to the cell -1 - m), is an involution on the box. It is
resolved one coordinate at a time: with the first i coordinates fixed by the
map, coordinate i goes to (a - m_i) mod H_ii for an integer a known from H;
the values strictly between a / 2 and (a + H_ii) / 2 form one half of the
pairs (weight 2, a contiguous flat range), the at most two fixed values
recurse to the next coordinate, and a fixed point of the whole map has weight
1. The result is a short list of flat ranges with weights 1 or 2 covering
every point (cell) once up to the map.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.lib.stride_tricks import as_strided

from yieldphonon.errors import ParameterError
from yieldphonon.numeric.dynmat import state
from yieldphonon.numeric.geometry import bond_arrays
from yieldphonon.numeric.lattice import PhaseTable, parse_cells

if TYPE_CHECKING:
    from collections.abc import Iterator

__all__ = ["KGrid", "LambdaBlocks", "Rect", "ENTRIES", "MAX_BUFFER_BYTES", "VIEW_TABLE_BYTES", "lambda_entries_at"]

ENTRIES = {2: ("xx", "xy", "yy"), 3: ("xx", "yy", "zz", "xy", "yz", "xz")}
"""Order of the independent entries of Lambda (the argument order of the generated eigen kernels)."""
_INDEX = {2: ((0, 0), (0, 1), (1, 1)), 3: ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2))}
MAX_BUFFER_BYTES = 1 << 30
"""Largest single buffer (bytes) a VDOS computation allocates; larger requests raise ParameterError."""
VIEW_TABLE_BYTES = 64 << 20
"""Budget (bytes) of the K-premultiplied tables of the "view" strategy; bonds beyond it are gathered."""


@dataclass(frozen=True)
class Rect:
    """A block of the box: fixed ``prefix`` (d - 2 coordinates), rows [r0, r1), columns [c0, c1).

    ``weight`` is the multiplicity (1 or 2 in the half zone); ``size`` = (r1 - r0) (c1 - c0).
    """

    prefix: tuple
    r0: int
    r1: int
    c0: int
    c1: int
    weight: int

    @property
    def shape(self) -> tuple[int, int]:
        return (self.r1 - self.r0, self.c1 - self.c0)

    @property
    def size(self) -> int:
        return (self.r1 - self.r0) * (self.c1 - self.c0)

    def points(self, local) -> np.ndarray:
        """Integer coordinates m (n, d) of flat positions ``local`` (C order) in the rectangle."""
        i, j = np.divmod(np.asarray(local, dtype=np.int64), self.c1 - self.c0)
        pre = np.broadcast_to(np.array(self.prefix, dtype=np.int64), (i.size, len(self.prefix)))
        return np.column_stack([pre, self.r0 + i, self.c0 + j]).astype(np.int64)


def _lcm_exponent(S) -> int:
    """The exponent L of Z^d / S Z^d (largest invariant factor): |det S| / gcd of the adjugate's entries."""
    M = [[int(x) for x in row] for row in S]
    d = len(M)

    def det(A) -> int:
        if len(A) == 1:
            return A[0][0]
        return sum((-1) ** j * A[0][j] * det([row[:j] + row[j + 1:] for row in A[1:]]) for j in range(len(A)))

    D = abs(det(M))
    if d == 1:
        return D
    g = 0
    for i in range(d):
        for j in range(d):
            g = math.gcd(g, det([row[:j] + row[j + 1:] for k, row in enumerate(M) if k != i]))
    return D // math.gcd(D, g) if g else D


class KGrid:
    """The k-set of a supercell of ``model``: box, phase indices, half-zone plans and rectangles.

    Parameters
    ----------
    model : Model
    cells : int, sequence of int or integer (d, d) matrix
        The supercell (:func:`~yieldphonon.numeric.lattice.parse_cells`).
    name : str
        Public name of ``cells`` in error messages.

    Attributes
    ----------
    table : PhaseTable
    dim : int
    box : tuple of int
        Representative box (the diagonal of H).
    H : list of list of int
        Lower-triangular Hermite form of S.
    total : int
        Number of k-points (k = 0 included); ``n_k = total - 1``.
    L : int
    coef : ndarray of int64, shape (nb, d)
        Phase index coefficients, j_b = coef_b . m mod L.
    """

    def __init__(self, model, cells, name="cells"):
        d = model.dim
        S = parse_cells(cells, d, name)
        L = _lcm_exponent(S)
        # PhaseTable builds 4 sin^2(pi j / L) for all L (with ~5 temporaries of 8 L bytes)
        if 40 * L > MAX_BUFFER_BYTES:
            raise ParameterError(name, f"the supercell's phase table would hold L = {L} entries "
                                       f"({40 * L / 2**20:.0f} MiB "
                                       f"while built; limit {MAX_BUFFER_BYTES >> 20} MiB): choose cell counts with a "
                                       "smaller least common multiple")
        self.table = PhaseTable(model.bonds.n, S)
        self.dim = d
        self.S = S
        self.H = self.table.H.tolist()
        self.box = tuple(int(self.H[i][i]) for i in range(d))
        assert self.box == tuple(self.table.box)
        self.total = int(self.table.total)
        self.L = int(self.table.L)
        self.coef = np.asarray(self.table.coef, dtype=np.int64) % self.L

    @property
    def n_k(self) -> int:
        """Number of k != 0."""
        return self.total - 1

    # ------------------------------------------------------------------ plans
    def plan(self, *, cells=False, half_zone=True) -> list[tuple[int, int, int]]:
        """Flat ranges [(start, stop, weight)] covering every point (or cell) once, up to k -> -k.

        Points (``cells=False``) exclude k = 0; cells (``cells=True``) are all
        ``total`` cells m with corners m + {0, 1}^d. The weights sum to
        ``n_k`` (points) or ``total`` (cells).
        """
        if not half_zone:
            return [(0 if cells else 1, self.total, 1)]
        d, H, box = self.dim, self.H, self.box
        stride = [math.prod(box[i + 1:]) for i in range(d)]
        offset = [-1] * d if cells else [0] * d
        out = []

        def rec(i, flat0, z) -> None:
            n = box[i]
            a_full = offset[i] + sum(H[i][l] * z[l] for l in range(i))
            a = a_full % n
            lo, hi = a // 2 + 1, (a + n + 1) // 2
            if hi > lo:
                out.append((flat0 + lo * stride[i], flat0 + hi * stride[i], 2))
            fixed = sorted({v for v in ((a // 2) if a % 2 == 0 else None, ((a + n) // 2) if (a + n) % 2 == 0 else None)
                            if v is not None})
            for v in fixed:
                zi = (2 * v - a_full) // n
                if i == d - 1:
                    out.append((flat0 + v, flat0 + v + 1, 1))
                else:
                    rec(i + 1, flat0 + v * stride[i], z + [zi])

        rec(0, 0, [])
        if not cells:
            out = [(max(s, 1), e, w) for s, e, w in out if e > max(s, 1)]
        return sorted(out)

    def rectangles(self, ranges, chunk) -> Iterator[Rect]:
        """Cut flat ranges [(start, stop, weight)] into :class:`Rect` of at most ``chunk`` points (a generator)."""
        d, box = self.dim, self.box
        Hr, Hc = box[d - 2], box[d - 1]
        plane = Hr * Hc
        rows_per = max(1, chunk // Hc)
        for s, e, w in ranges:
            while s < e:
                p, rem = divmod(s, plane)
                r, c = divmod(rem, Hc)
                prefix = tuple(int(x) for x in np.unravel_index(p, box[:d - 2])) if d > 2 else ()
                if c != 0 or e - s < Hc or Hc > chunk:
                    c1 = min(Hc, c + (e - s), c + chunk)
                    yield Rect(prefix, r, r + 1, c, c1, w)
                    s += c1 - c
                else:
                    n = min((e - s) // Hc, Hr - r, rows_per)
                    yield Rect(prefix, r, r + n, 0, Hc, w)
                    s += n * Hc

    def max_rect(self, chunk) -> tuple[int, int]:
        """(rows, columns): the largest rectangle :meth:`rectangles` yields for ``chunk``."""
        d = self.dim
        Hr, Hc = self.box[d - 2], self.box[d - 1]
        if Hc > chunk:
            return 1, chunk
        return min(Hr, max(1, chunk // Hc)), Hc

    def alpha(self, prefix) -> np.ndarray:
        """Phase offsets alpha_b = coef_b[:d-2] . prefix mod L, shape (nb,) int64."""
        if not prefix:
            return np.zeros(self.coef.shape[0], dtype=np.int64)
        return (self.coef[:, :len(prefix)] @ np.asarray(prefix, dtype=np.int64)) % self.L

    def shortest_diagonal(self, b) -> tuple[int, ...]:
        """Signs s (s_0 = +1) of the shortest main diagonal sum_i s_i g_i of a grid cell in k-space.

        g_i = sum_j (S^-1)_ji b_j is the k-step of m -> m + e_i for reciprocal rows ``b``
        (shape (d, d), 2 pi included); splitting cells along their shortest diagonal is
        the usual choice of the tetrahedron method (Bloechl et al. 1994).
        """
        g = np.linalg.inv(self.S.astype(float)).T @ np.asarray(b, dtype=float)
        best = None
        for rest in np.ndindex(*(2,) * (self.dim - 1)):
            s = np.array((1,) + tuple(1 - 2 * x for x in rest))
            n = float(np.linalg.norm(s @ g))
            if best is None or n < best[0] * (1 - 1e-12):
                best = (n, tuple(int(x) for x in s))
        return best[1]  # type: ignore[index]  # set by the first of the 2^(d-1) >= 2 diagonals

    def is_zero(self, m) -> np.ndarray:
        """Whether the integer coordinates m (n, d) are k = 0 (mod the supercell), shape (n,) bool."""
        return np.all((np.asarray(m, dtype=np.int64) @ self.table.P.T) % self.L == 0, axis=-1)


def bond_matrix(model, gamma) -> np.ndarray:
    """Bond blocks K_b at ``gamma`` as independent entries, shape (nb, n_e) (order :data:`ENTRIES`)."""
    K = state(bond_arrays(model), float(gamma)).K
    idx = _INDEX[model.dim]
    return np.ascontiguousarray(np.stack([K[:, i, j] for i, j in idx], axis=-1), dtype=float)


def lambda_entries_at(grid: KGrid, Kf, m) -> np.ndarray:
    """Lambda(k) entries at integer coordinates m (n, d), shape (n, n_e): exact factors @ K (PhaseTable.factors)."""
    return grid.table.factors(np.asarray(m, dtype=np.int64)) @ Kf


class LambdaBlocks:
    """Lambda(k) of one strain on rectangles of a :class:`KGrid`.

    Parameters
    ----------
    grid : KGrid
    Kf : ndarray, shape (nb, n_e)
        Bond blocks as entries (:func:`bond_matrix`); units kappa d^{alpha - 1}.
    rmax, cmax : int
        Largest rectangle (rows, columns) that :meth:`fill` will be asked for.

    Attributes
    ----------
    kinds : dict
        Bond indices by kind: ``"row"`` (incl. constants), ``"col"``, ``"view"``, ``"gather"``.
    """

    def __init__(self, grid: KGrid, Kf, rmax, cmax):
        self.grid = grid
        L = grid.L
        d = grid.dim
        self.ne = Kf.shape[1]
        live = np.nonzero(np.any(Kf != 0, axis=1))[0]  # open bonds (K = 0) contribute nothing
        beta = grid.coef[:, d - 2]
        gam = grid.coef[:, d - 1]
        self.Kf = Kf
        self.beta, self.gam = beta, gam
        self.kinds: dict[str, list[np.intp]] = {"row": [], "col": [], "view": [], "gather": []}
        self.rmax, self.cmax = int(rmax), int(cmax)
        tab = grid.table.table
        self.tab = tab
        budget = VIEW_TABLE_BYTES
        self.views = {}
        for b in live:
            if gam[b] == 0:
                self.kinds["row"].append(b)
            elif beta[b] == 0:
                self.kinds["col"].append(b)
            else:
                sb = int(beta[b]) if beta[b] <= L // 2 else int(beta[b]) - L
                sc = int(gam[b]) if gam[b] <= L // 2 else int(gam[b]) - L
                # sigma = sign making the column stride positive (contiguous rows):
                # T[i] = K table[sigma (i - shift) mod L];
                # entry (r, c) at shift + (sigma j0 mod L) + sigma (sb r + sc c)
                sig = 1 if sc > 0 else -1
                sb2, sc2 = sig * sb, sig * sc
                neg = max(0, -sb2) * (self.rmax - 1)
                pos = max(0, sb2) * (self.rmax - 1) + sc2 * (self.cmax - 1)
                q = -(-neg // L)
                length = L + q * L + pos
                nbytes = 8 * length * self.ne
                if nbytes <= budget:
                    budget -= nbytes
                    base = tab[(sig * (np.arange(length, dtype=np.int64) - q * L)) % L]
                    T = np.stack([Kf[b, e] * base for e in range(self.ne)])  # (n_e, length)
                    self.views[b] = (T, q * L, sig, sb2, sc2)
                    self.kinds["view"].append(b)
                else:
                    self.kinds["gather"].append(b)
        self.tab2 = np.concatenate([tab, tab]) if self.kinds["gather"] else None
        self.Krow = Kf[self.kinds["row"]]
        self.Kcol = Kf[self.kinds["col"]]
        self.Kgather = Kf[self.kinds["gather"]]

    def scratch(self, n) -> tuple[list[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
        """Buffers for :meth:`fill` of up to ``n`` points: (n_e float arrays, two work arrays)."""
        ent = [np.empty(n) for _ in range(self.ne)]
        work = (np.empty(n), np.empty(n, dtype=np.int64), np.empty(n)) if self.kinds["gather"] else None
        return ent, work

    def fill(self, prefix, r0, R, c0, C, ent, work=None) -> list[np.ndarray]:
        """Lambda entries on rows r0..r0+R-1 and columns c0..c0+C-1 at ``prefix``: n_e arrays (R, C) (views of ``ent``).

        Rows and columns may lie outside the box (phases are periodic).
        R <= rmax and C <= cmax are required for the view strategy.
        """
        g = self.grid
        L = g.L
        alpha = g.alpha(prefix)
        rows = np.arange(r0, r0 + R, dtype=np.int64)
        cols = np.arange(c0, c0 + C, dtype=np.int64)
        out = [e[:R * C].reshape(R, C) for e in ent]
        kr, kc = self.kinds["row"], self.kinds["col"]
        if kr:
            j = (alpha[kr][None, :] + rows[:, None] * self.beta[kr][None, :]) % L
            A = (self.tab[j] @ self.Krow).T  # (n_e, R)
        else:
            A = np.zeros((self.ne, R))
        if kc:
            j = (alpha[kc][None, :] + cols[:, None] * self.gam[kc][None, :]) % L
            B = (self.tab[j] @ self.Kcol).T  # (n_e, C)
        else:
            B = np.zeros((self.ne, C))
        for e in range(self.ne):
            np.add(A[e][:, None], B[e][None, :], out=out[e])
        for b in self.kinds["view"]:
            T, shift, sig, sb, sc = self.views[b]
            base = int((sig * ((alpha[b] + self.beta[b] * r0 + self.gam[b] * c0) % L)) % L) + shift
            st = T.strides[1]
            for e in range(self.ne):
                v = as_strided(T[e, base:], shape=(R, C), strides=(sb * st, sc * st), writeable=False)
                out[e] += v
        if self.kinds["gather"]:
            f, jj, t = work
            f2 = f[:R * C].reshape(R, C)
            t2 = t[:R * C].reshape(R, C)
            j2 = jj[:R * C].reshape(R, C)
            for i, b in enumerate(self.kinds["gather"]):
                ar = (alpha[b] + self.beta[b] * rows) % L
                ac = (self.gam[b] * cols) % L
                np.add(ar[:, None], ac[None, :], out=j2)
                np.take(self.tab2, j2, out=f2)  # type: ignore[arg-type]  # tab2 is set where there are gather bonds
                for e in range(self.ne):
                    Kbe = self.Kgather[i, e]
                    if Kbe != 0:
                        np.multiply(f2, Kbe, out=t2)
                        out[e] += t2
        return out
