r"""The linear-tetrahedron method in 3D (Bloechl, Jepsen & Andersen 1994; Lambin & Vigneron 1984).

Every cell m + [0, 1]^3 of the supercell's k-grid (integer coordinates of
:mod:`~yieldphonon.numeric.vdos.grid`, mapped linearly to k) is split into the
6 tetrahedra of equal volume that share its shortest main diagonal in k-space
(for the fcc primitive cell (0,0,0)-(1,1,1): vertices 000, e_a, e_a + e_b, 111
for the 6 orders (a, b, c) of the axes; :func:`~yieldphonon.numeric.vdos.simplex.simplex_vertices`);
each branch's signed frequency (branches sorted at every vertex) is
interpolated linearly on each tetrahedron, and the exact integral of the
resulting piecewise-linear density over every bin is accumulated (the
cumulative fraction of a tetrahedron below E is the piecewise cubic of
Bloechl et al., App. A: :func:`~yieldphonon.numeric.vdos.simplex.F_tetrahedron`).

How it works
------------
The cells are walked in rectangles (prefix m_0, rows, columns) of at most
``chunk`` cells. Lambda is built on two planes of (R + 1) x (C + 1) vertices
(m_0 and m_0 + 1; phases are periodic, so vertices may lie outside the box),
diagonalised in place by the fast trigonometric form (its error, at most
~1e-7 of omega^2 at exact degeneracies, moves weight continuously and
negligibly), and a plane is reused when the next rectangle starts where the
last one ended. The triangulation is invariant under k -> -k (cell m -> cell
-1 - m): the half zone of cells carries weight 2. Memory: O(chunk).
"""

from __future__ import annotations

import numpy as np

from yieldphonon.numeric.vdos.blockeig import Eig3Work, eig3_inplace, signed_sqrt
from yieldphonon.numeric.vdos.grid import KGrid
from yieldphonon.numeric.vdos.simplex import (SimplexAccumulator, block_walk, gather_vertices, simplex_vertices,
                                              sort_network)

__all__ = ["tetrahedron_slots", "CHUNK"]

CHUNK = 8192
"""Cells per block."""


class _Planes:
    """Signed frequencies (3 branches) on vertex planes, with a one-plane cache."""

    def __init__(self, lb, nv):
        self.lb = lb
        self.ent, self.work = lb.scratch(nv)
        self.eig = Eig3Work(nv)
        self.err = np.empty(nv)
        self.buf = {0: [np.empty(nv) for _ in range(3)], 1: [np.empty(nv) for _ in range(3)]}
        self.key = {0: None, 1: None}

    def get(self, slot, key) -> list[np.ndarray]:
        if self.key[slot] == key:
            return self.buf[slot]
        other = 1 - slot
        if self.key[other] == key:  # swap buffers
            self.buf[slot], self.buf[other] = self.buf[other], self.buf[slot]
            self.key[slot], self.key[other] = self.key[other], None
            return self.buf[slot]
        p, r0, R, c0, C = key
        m = R * C
        ent = [x.reshape(-1) for x in self.lb.fill((p,), r0, R, c0, C, self.ent, self.work)]
        out = [x[:m] for x in self.buf[slot]]
        eig3_inplace(*ent, self.eig, out[0], out[1], out[2], self.err[:m])  # type: ignore[call-arg]  # *ent: 6 entries
        for x in out:
            signed_sqrt(x)
        self.key[slot] = key
        return self.buf[slot]


def tetrahedron_slots(grid: KGrid, Kf, bins, *, half_zone=True, chunk=CHUNK, progress=None,
                      diagonal=(1, 1, 1)) -> np.ndarray:
    """Weights per slot of the linear-tetrahedron method, shape (bins.bins + 2,), summing to 3 total.

    Parameters
    ----------
    grid : KGrid
        A 3D k-set.
    Kf : ndarray, shape (nb, 6)
        Bond blocks as entries (xx, yy, zz, xy, yz, xz).
    bins : LogBins
    half_zone : bool
    chunk : int
        Cells per block.
    diagonal : (1, +-1, +-1)
        The main diagonal the 6 tetrahedra share (:meth:`~yieldphonon.numeric.vdos.grid.KGrid.shortest_diagonal`).
    progress : callable, optional
        Called with the fraction of cells done.

    Returns
    -------
    ndarray, shape (bins.bins + 2,)
        The slots of :func:`~yieldphonon.numeric.vdos.triangle.triangle_slots`
        (below the range, the bins, at or above the top), in cells x branches.
    """
    if grid.dim != 3:
        raise ValueError("tetrahedron_slots is 3D")
    plan, total, R, C, lb = block_walk(grid, Kf, chunk, half_zone)
    nv = (R + 1) * (C + 1)
    planes = _Planes(lb, nv)
    e = [np.empty(6 * R * C) for _ in range(4)]
    verts = simplex_vertices(diagonal)
    acc = SimplexAccumulator(bins, 3)
    done = 0
    for rect in grid.rectangles(plan, chunk):
        r, c = rect.shape
        n = r * c
        p = rect.prefix[0]
        P = (planes.get(0, (p, rect.r0, r + 1, rect.c0, c + 1)), planes.get(1, (p + 1, rect.r0, r + 1, rect.c0, c + 1)))
        for br in range(3):
            nv = (r + 1) * (c + 1)
            grids = (P[0][br][:nv].reshape(r + 1, c + 1), P[1][br][:nv].reshape(r + 1, c + 1))
            es = gather_vertices(e, verts, grids, r, c)
            acc.add(sort_network(es), rect.weight / 6.0)
        done += n
        if progress is not None:
            progress(done / total)
    return acc.slots()
