r"""The linear-triangle method in 2D: D(omega) from the exact integrals of the interpolated frequencies.

Every cell m + [0, 1]^2 of the supercell's k-grid (in the integer coordinates of
:mod:`~yieldphonon.numeric.vdos.grid`, mapped linearly to k) is split along
its shortest diagonal in k-space (for the paper's lattice (0, 0)-(1, 1)) into two
triangles of equal area; each branch's signed
frequency (sign(omega^2) |omega^2|^{1/2}, branches sorted at every vertex) is
interpolated linearly on each triangle, and the exact integral of the resulting
piecewise-linear density over every bin is accumulated
(:class:`~yieldphonon.numeric.vdos.simplex.SimplexAccumulator`). It gives a
smooth D(omega) from a far coarser grid than the histogram needs; at k = 0 the
acoustic frequencies are 0 and the interpolation is exact for omega ~ k.

How it works
------------
The cells are walked in rectangles of at most ``chunk`` cells; Lambda is built on
the (R + 1) x (C + 1) vertices (phases are periodic, so the last row and column
may lie outside the box) and diagonalised in place by the 2 x 2 closed form. The
triangulation is invariant under k -> -k (cell m -> cell -1 - m), so the half
zone of cells (:meth:`~yieldphonon.numeric.vdos.grid.KGrid.plan` with
``cells=True``) carries weight 2. Memory: O(chunk) besides the phase tables.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.numeric.vdos.blockeig import signed_omega2
from yieldphonon.numeric.vdos.grid import KGrid
from yieldphonon.numeric.vdos.simplex import (SimplexAccumulator, block_walk, gather_vertices, simplex_vertices,
                                              sort_network)

__all__ = ["triangle_slots", "CHUNK"]

CHUNK = 16384
"""Cells per block."""


def triangle_slots(grid: KGrid, Kf, bins, *, half_zone=True, chunk=CHUNK, progress=None, diagonal=(1, 1)) -> np.ndarray:
    """Weights per slot of the linear-triangle method, shape (bins.bins + 2,), summing to 2 total.

    Parameters
    ----------
    grid : KGrid
        A 2D k-set.
    Kf : ndarray, shape (nb, 3)
        Bond blocks as entries (xx, xy, yy).
    bins : LogBins
    half_zone : bool
    chunk : int
        Cells per block.
    diagonal : (1, +-1)
        The cell diagonal the triangles share (:meth:`~yieldphonon.numeric.vdos.grid.KGrid.shortest_diagonal`).
    progress : callable, optional
        Called after each block with the fraction of cells done.

    Returns
    -------
    ndarray, shape (bins.bins + 2,)
        Slot 0: weight below the range (negative omega included); 1..B: the
        bins; B + 1: at or above the top. Units: cells x branches (each cell
        carries weight 1 per branch); multiply by n_k / total for modes.
    """
    if grid.dim != 2:
        raise ValueError("triangle_slots is 2D")
    plan, total, R, C, lb = block_walk(grid, Kf, chunk, half_zone)
    nv = (R + 1) * (C + 1)
    ent, work = lb.scratch(nv)
    lo_b, hi_b, tr_b = np.empty(nv), np.empty(nv), np.empty(nv)
    e = [np.empty(2 * R * C) for _ in range(3)]
    acc = SimplexAccumulator(bins, 2)
    verts = simplex_vertices(diagonal)
    done = 0
    for rect in grid.rectangles(plan, chunk):
        r, c = rect.shape
        n = r * c
        m = (r + 1) * (c + 1)
        xx, xy, yy = (x.reshape(-1) for x in lb.fill((), rect.r0, r + 1, rect.c0, c + 1, ent, work))
        lo, hi = signed_omega2(xx, xy, yy, lo_b[:m], hi_b[:m], tr_b[:m])
        for Wb in (lo.reshape(r + 1, c + 1), hi.reshape(r + 1, c + 1)):
            es = gather_vertices(e, verts, (Wb,), r, c)
            acc.add(sort_network(es), 0.5 * rect.weight)
        done += n
        if progress is not None:
            progress(done / total)
    return acc.slots()
