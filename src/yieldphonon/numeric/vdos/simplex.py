r"""Exact bin integrals of piecewise-linear densities: the accumulator of the linear-simplex methods.

A simplex (triangle in 2D, tetrahedron in 3D) of weight w with a branch's
frequency linear on it, vertex values e_1 <= ... <= e_{d+1}, contributes the
fraction F(E) of its volume where omega < E. With edges E_0..E_B the
accumulator keeps

    C_j = sum_simplices w F(E_j),  j = 0..B,

and the weight in slot 0 (below E_0; negative omega included), bin j
(E_{j-1} <= omega < E_j) and slot B + 1 (omega >= E_B) are C_0, C_j - C_{j-1}
and W_total - C_B: exact integrals of the interpolated density, for any number
of edges a simplex spans.

How it works
------------
F = 0 at edges below e_1 and F = 1 above e_{d+1}: the second part is a
``bincount`` of the slot of e_{d+1} followed by a cumulative sum. Only the
(simplex, edge) pairs with e_1 < E_j <= e_{d+1} need F itself. F is a
piecewise polynomial of degree d in E (:data:`PIECES`), one piece per interval
[e_k, e_{k+1}); the edges of piece k are exactly the j with
slot(e_k) <= j < slot(e_{k+1}), so the pairs of each piece are enumerated
directly, without a Python loop over simplices and without masks
(``np.repeat`` of the spans, or ``searchsorted`` on their cumulative sum), in
pieces of at most :data:`PAIR_CHUNK` pairs: memory stays bounded even when
coarse simplices span many of 10^6 bins. Each piece is evaluated from the
differences E - e_i (no cancellation) and clipped to [0, 1].
"""

from __future__ import annotations

import itertools

import numpy as np

from yieldphonon.numeric.vdos.grid import LambdaBlocks

__all__ = ["SimplexAccumulator", "F_triangle", "F_tetrahedron", "PIECES", "simplex_vertices", "sort_network",
           "PAIR_CHUNK"]

PAIR_CHUNK = 1 << 18
"""Most (simplex, edge) pairs expanded at once."""


def simplex_vertices(diagonal) -> list[list[tuple[int, ...]]]:
    """The d! simplices of a cell m + [0, 1]^d sharing the main diagonal with signs ``diagonal``.

    Returns a list of d! vertex lists (d + 1 corners in {0, 1}^d each): from the corner
    o_i = (1 - s_i) / 2, one axis after the other is flipped (each order of the axes
    gives one simplex) up to the opposite corner 1 - o. The simplices have equal
    volume, tile the cell, and the tiling is invariant under k -> -k (cell m -> -1 - m).
    """
    d = len(diagonal)
    o = tuple((1 - int(s)) // 2 for s in diagonal)
    out = []
    for order in itertools.permutations(range(d)):
        v = list(o)
        vs = [tuple(v)]
        for a in order:
            v[a] = 1 - v[a]
            vs.append(tuple(v))
        out.append(vs)
    return out


def sort_network(vals) -> list[np.ndarray]:
    """Sort a list of equally shaped arrays elementwise in place (ascending), returning the list."""
    n = len(vals)
    pairs = {3: [(0, 1), (1, 2), (0, 1)], 4: [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)]}[n]
    for i, j in pairs:
        lo = np.minimum(vals[i], vals[j])
        np.maximum(vals[i], vals[j], out=vals[j])
        vals[i] = lo
    return vals


def _finish(F):
    np.clip(F, 0.0, 1.0, out=F)
    if not np.isfinite(F).all():  # coincident vertex values that straddle an edge by rounding
        np.nan_to_num(F, copy=False, nan=0.0, posinf=1.0, neginf=0.0)
    return F


def _tri0(E, e1, e2, e3):
    return (E - e1) ** 2 / ((e2 - e1) * (e3 - e1))


def _tri1(E, e1, e2, e3):
    return 1.0 - (e3 - E) ** 2 / ((e3 - e1) * (e3 - e2))


def _tet0(E, e1, e2, e3, e4):
    return (E - e1) ** 3 / ((e2 - e1) * (e3 - e1) * (e4 - e1))


def _tet1(E, e1, e2, e3, e4):
    e21, e31, e41, e32, e42 = e2 - e1, e3 - e1, e4 - e1, e3 - e2, e4 - e2
    y = E - e2
    return (e21 * e21 + 3.0 * e21 * y + 3.0 * y * y - (e31 + e42) / (e32 * e42) * y ** 3) / (e31 * e41)


def _tet2(E, e1, e2, e3, e4):
    return 1.0 - (e4 - E) ** 3 / ((e4 - e1) * (e4 - e2) * (e4 - e3))


PIECES = {2: (_tri0, _tri1), 3: (_tet0, _tet1, _tet2)}
"""The cumulative fraction F(E) on each interval [e_k, e_{k+1}) of the sorted vertex values.

Triangle: (E - e1)^2 / (e21 e31), then 1 - (e3 - E)^2 / (e31 e32).
Tetrahedron (Bloechl et al. 1994, App. A; e_ij = e_i - e_j): (E - e1)^3 / (e21 e31 e41),
then [e21^2 + 3 e21 (E - e2) + 3 (E - e2)^2 - (e31 + e42) / (e32 e42) (E - e2)^3] / (e31 e41),
then 1 - (e4 - E)^3 / (e41 e42 e43).
"""


def _F(dim, E, *e):
    E, *e = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (E, *e)))
    F = np.empty(E.shape)
    bounds = [-np.inf] + list(e[1:-1]) + [np.inf]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for k, piece in enumerate(PIECES[dim]):
            m = (E >= bounds[k]) & (E < bounds[k + 1])
            F[m] = piece(E[m], *(v[m] for v in e))
    F[E <= e[0]] = 0.0
    F[E >= e[-1]] = 1.0
    return _finish(F)


def F_triangle(E, e1, e2, e3) -> np.ndarray:
    """Fraction of a linear triangle with value below E (vertex values sorted), shape of E (:data:`PIECES`)."""
    return _F(2, E, e1, e2, e3)


def F_tetrahedron(E, e1, e2, e3, e4) -> np.ndarray:
    """Fraction of a linear tetrahedron with value below E (vertex values sorted; :data:`PIECES`)."""
    return _F(3, E, e1, e2, e3, e4)


class SimplexAccumulator:
    """Accumulates the exact bin integrals of linear simplices on :class:`~yieldphonon.numeric.vdos.bins.LogBins`.

    Parameters
    ----------
    bins : LogBins
    dim : int
        2 (triangles) or 3 (tetrahedra).
    """

    def __init__(self, bins, dim):
        self.bins = bins
        self.B = bins.bins
        self.edges = bins.edges
        self.pieces = PIECES[dim]
        self.cum = np.zeros(self.B + 1)
        self.full = np.zeros(self.B + 2)
        self.total = 0.0

    def add(self, vals, weight) -> None:
        """Add simplices with sorted vertex values ``vals`` (d + 1 arrays, shape (n,)) of equal ``weight``.

        The edges E_j with slot(e_k) <= j < slot(e_{k+1}) lie in [e_k, e_{k+1}) and take piece k.
        """
        n = vals[0].size
        if n == 0:
            return
        slots = [self.bins.slot_omega(v) for v in vals]
        self.full += np.bincount(slots[-1], minlength=self.B + 2) * weight
        self.total += n * weight
        for k, piece in enumerate(self.pieces):
            span = slots[k + 1] - slots[k]
            sel = np.flatnonzero(span > 0)
            if sel.size == 0:
                continue
            span = span[sel]
            start = slots[k][sel]
            vs = [v[sel] for v in vals]
            ends = np.cumsum(span)
            P = int(ends[-1])
            for p0 in range(0, P, PAIR_CHUNK):
                p1 = min(P, p0 + PAIR_CHUNK)
                if p0 == 0 and p1 == P:
                    t = np.repeat(np.arange(sel.size), span)
                    args = [np.repeat(v, span) for v in vs]
                else:
                    t = np.searchsorted(ends, np.arange(p0, p1), side="right")
                    args = [v[t] for v in vs]
                j = start[t] + (np.arange(p0, p1) - (ends[t] - span[t]))
                with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                    Fv = _finish(piece(self.edges[j], *args))
                self.cum += np.bincount(j, weights=Fv, minlength=self.B + 1)[:self.B + 1] * weight

    def slots(self) -> np.ndarray:
        """Weights per slot, shape (B + 2,): below, the bins, at or above the top (sum = total weight)."""
        C = np.cumsum(self.full)[:self.B + 1] + self.cum
        out = np.empty(self.B + 2)
        out[0] = C[0]
        out[1:self.B + 1] = np.diff(C)
        out[self.B + 1] = self.total - C[-1]
        return out


def block_walk(grid, Kf, chunk, half_zone) -> tuple[list[tuple[int, int, int]], int, int, int, LambdaBlocks]:
    """(plan, total cells, R, C, LambdaBlocks) of a cell walk over ``grid`` in blocks of at most ``chunk`` cells.

    The blocks hold the (R + 1) x (C + 1) vertices of R x C cells (the triangle
    and tetrahedron methods need every cell's corners).
    """
    plan = grid.plan(cells=True, half_zone=half_zone)
    total = sum(e - s for s, e, _ in plan)
    R, C = grid.max_rect(chunk)
    return plan, total, R, C, LambdaBlocks(grid, Kf, R + 1, C + 1)


def gather_vertices(e, verts, grids, r, c) -> list[np.ndarray]:
    """Vertex values of every simplex of an r x c block of cells, as views of the buffers ``e``.

    ``verts`` is :func:`simplex_vertices` (2D offsets (o1, o2) into ``grids[0]``;
    3D (plane, o1, o2)), ``grids`` the vertex values of the block, each of shape
    (r + 1, c + 1). Returns one array per simplex vertex, shape (n_simplex r c,).
    """
    n = r * c
    es = [x[:len(verts) * n] for x in e]
    for t, vs in enumerate(verts):
        for k, o in enumerate(vs):
            g = grids[o[0]] if len(o) == 3 else grids[0]
            o1, o2 = o[-2:]
            es[k][t * n:(t + 1) * n].reshape(r, c)[...] = g[o1:o1 + r, o2:o2 + c]
    return es
