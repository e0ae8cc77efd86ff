r"""Mode counts on logarithmic bins over the k-set of a supercell (the NumPy path, the reference).

Every branch of every k != 0 is counted once (with the half zone's weight):
modes with omega^2 < 0 (past yield) in ``negative``, omega^2 == 0 in
``zero``, the others in the slots of :class:`~yieldphonon.numeric.vdos.bins.LogBins`
(0: below the range, 1..B: the bins, B + 1: at or above the last edge), so
that ``slots.sum() + negative + zero = d n_k``.

How it works
------------
The k-set is walked in rectangles of at most ``chunk`` points
(:mod:`~yieldphonon.numeric.vdos.grid`); on each the d x d blocks Lambda are
built from the exact phase tables and their eigenvalues computed in place
(:mod:`~yieldphonon.numeric.vdos.blockeig`). The slot of omega^2 is the floor
of x = (bins / log range) (log(omega^2) / 2 - log lo) + 1, clipped, counted
with ``np.bincount``. In 2D the closed form is the reference itself, and the
slot is looked up from the top bits of omega^2 in
:func:`~yieldphonon.numeric.vdos.bins.slot_table` (the log formula only on
the cells a bin edge cuts, ~0.5 % of the modes): the same slots bit for bit,
at about half the cost of the log (whose ~5 ns a value was a third of the count). In 3D the
fast trigonometric form comes with an error bound err (plus the rounding of
Lambda's summation, :func:`~yieldphonon.numeric.vdos.blockeig.sum_margin`,
so that the decision does not depend on how Lambda was summed): an eigenvalue whose
x lies within (bins / log range) err / omega^2 (+ rounding) of an edge, or
with |omega^2| <= err, is not decided from it; the whole k-point is recomputed
with the accurate generated kernel (:func:`yieldphonon.numeric.eigen.eigvalsh`,
on Lambda rebuilt from ``PhaseTable.factors``). Such points are rare (about
err / (omega^2 x bin width) of the modes, ~1e-9 at gamma = 0), and the counts
are those of the accurate kernel.
"""

from __future__ import annotations

import math
import os
import threading
from dataclasses import dataclass

import numpy as np

from yieldphonon.numeric.eigen import eigvalsh
from yieldphonon.numeric.vdos.bins import CELL_BITS, LogBins, _square, slot_table
from yieldphonon.numeric.vdos.blockeig import EPS, Eig3Work, eig2_fix, eig2_inplace, eig3_inplace, sum_margin
from yieldphonon.numeric.vdos.grid import KGrid, LambdaBlocks, Rect, lambda_entries_at

__all__ = ["Counts", "histogram_counts", "count_rects", "recount_points", "default_threads", "CHUNK", "CHUNK_2D",
           "LANES", "MAX_THREADS"]

CHUNK = 65536
"""Points per block of the NumPy path in 3D (buffers ~ 200 chunk bytes: ~13 MB, per thread)."""
CHUNK_2D = 131072
"""Points per block in 2D (buffers ~ 90 chunk bytes: ~12 MB per thread; half the blocks of :data:`CHUNK`, so half
the per-block Python, which holds the GIL while the other thread waits: 0.12 against 0.145 s at 4000 x 4000 on two
cores)."""
MAX_THREADS = 4
"""Most threads of the NumPy histogram by default (the blocks are memory-bound beyond a few)."""
_LOG2 = math.log(2.0)
MAX_TABLE_CELLS = 1 << 16
"""Largest slot table of the 2D counter (128 kB in int16: in cache beside the block's buffers); a wider
range or finer binning counts by the log formula alone."""


@dataclass
class Counts:
    """Accumulated mode counts.

    Attributes
    ----------
    slots : ndarray of int64, shape (bins + 2,)
        Slot 0 below the range, 1..bins the bins, bins + 1 at or above the top.
    negative, zero : int
        Modes with omega^2 < 0 and == 0 (k = 0 excluded).
    recomputed : int
        k-points decided by the accurate kernel (3D, near a bin edge or 0).
    """

    slots: np.ndarray
    negative: int = 0
    zero: int = 0
    recomputed: int = 0

    @classmethod
    def empty(cls, bins: LogBins) -> Counts:
        return cls(np.zeros(bins.bins + 2, dtype=np.int64))

    def add(self, other: "Counts") -> None:
        self.slots += other.slots
        self.negative += other.negative
        self.zero += other.zero
        self.recomputed += other.recomputed


def recount_points(grid: KGrid, Kf, m, weights, bins: LogBins, counts: Counts) -> None:
    """Count the modes at integer coordinates ``m`` (n, d) with ``weights`` (n,) exactly (accurate kernel)."""
    m = np.asarray(m, dtype=np.int64).reshape(-1, grid.dim)
    if m.shape[0] == 0:
        return
    w = np.repeat(np.asarray(weights, dtype=np.int64), grid.dim)
    lam = eigvalsh(_square(lambda_entries_at(grid, Kf, m), grid.dim)).ravel()
    counts.negative += int(w[lam < 0].sum())
    counts.zero += int(w[lam == 0].sum())
    pos = lam > 0
    s, t = bins.w2_affine()
    x = np.log(lam[pos]) * s + t
    np.clip(x, 0.5, bins.bins + 1.5, out=x)
    counts.slots += np.bincount(x.astype(np.intp), weights=w[pos], minlength=bins.bins + 2).astype(np.int64)
    counts.recomputed += m.shape[0]


THR_CAP = 1e-3
"""Largest block-wide edge distance (in slot units) below which a 3D eigenvalue is recounted."""
LANES = 4
"""Independent sub-histograms in each bincount (neighbouring k share bins; this breaks the store chain)."""


def _lanes(n, B):
    return (np.arange(n, dtype=np.intp) % LANES) * (B + 3)


def _bincount(idx, lanes, B):
    idx += lanes[:idx.size]
    return _lane_counts(idx, B)


def _lane_counts(idx, B):
    """Slot counts of ``idx`` that already carry their lane offsets (trash slots dropped)."""
    return np.bincount(idx, minlength=LANES * (B + 3)).reshape(LANES, B + 3).sum(axis=0)[:B + 2]


class _Block2:
    """Counter of 2 x 2 blocks (buffers for ``n`` points)."""

    def __init__(self, n, bins):
        self.U, self.W, self.g = np.empty(n), np.empty(n), np.empty(n)
        self.idx = np.empty(2 * n, dtype=np.intp)
        self.lanes = _lanes(2 * n, bins.bins)
        self.bins = bins
        s, t = bins.w2_affine()
        self.s, self.tU, self.tW = s, t - s * _LOG2, t + s * _LOG2
        # slots by table look-up where the range and the binning allow it (else, and on cut cells, the log formula)
        B = bins.bins
        dt = np.int16 if B + 2 < 2**15 else np.int32
        tabs = [slot_table(s, tb, B, dtype=dt, max_cells=MAX_TABLE_CELLS) for tb in (self.tU, self.tW)]
        self.tables = None if None in tabs else tabs
        if self.tables is not None:
            self.key, self.slot = np.empty(n, dtype=np.int64), np.empty(n, dtype=dt)

    def count(self, xx, xy, yy, w, c: Counts) -> None:
        n = xx.size
        B = self.bins.bins
        trash = B + 2
        xx, xy, yy = xx.reshape(-1), xy.reshape(-1), yy.reshape(-1)
        U, W = eig2_inplace(xx, xy, yy, self.U[:n], self.W[:n])
        g = self.g[:n]
        bad = None
        if not (U.min() > 0 and W.min() > 0):
            np.add(xx, yy, out=g)
            if g.min() < 0:
                eig2_fix(xx, xy, yy, U, W, g)
            # omega^2 <= 0 (or Lambda = 0): counted here, then sent to the trash slot
            c.negative += w * int(np.count_nonzero(U < 0) + np.count_nonzero(W < 0))
            c.zero += w * int(np.count_nonzero(U == 0) + np.count_nonzero(~(W < 0) & ~(W > 0)))
            bad = (~(U > 0), ~(W > 0))
            U[bad[0]] = 1.0
            W[bad[1]] = 1.0
        for k, (arr, t) in enumerate(((U, self.tU), (W, self.tW))):
            ix = self.idx[k * n:(k + 1) * n]
            if self.tables is None:
                self._log_slots(arr, t, g, ix)
                if bad is not None:
                    ix[bad[k]] = trash
                ix += self.lanes[k * n:(k + 1) * n]
                continue
            key_lo, table = self.tables[k]
            key, slot = self.key[:n], self.slot[:n]
            np.right_shift(arr.view(np.int64), 52 - CELL_BITS, out=key)
            key -= key_lo
            np.clip(key, 0, table.size - 1, out=key)
            np.take(table, key, out=slot)
            if slot.min() < 0:  # cells a bin edge cuts: the formula itself
                cut = np.flatnonzero(slot < 0)
                v = arr[cut]
                slot[cut] = self._log_slots(v, t, np.empty_like(v), np.empty(v.size, dtype=np.intp))
            if bad is not None:
                slot[bad[k]] = trash
            np.add(slot, self.lanes[k * n:(k + 1) * n], out=ix)
        cnt = _lane_counts(self.idx[:2 * n], B)
        c.slots += cnt * w if w != 1 else cnt

    def _log_slots(self, v, t, g, out):
        """``out`` <- floor(clip(s log v + t, 0, bins + 1)) (``g`` scratch of v's shape); returns ``out``."""
        np.log(v, out=g)
        g *= self.s
        g += t
        np.clip(g, 0.0, self.bins.bins + 1.0, out=g)
        np.copyto(out, g, casting="unsafe")
        return out


class _Block3:
    """Counter of 3 x 3 blocks (buffers for ``n`` points); undecided points are queued for :func:`recount_points`."""

    def __init__(self, n, bins, margin=(0.0, 0.0)):
        self.work = Eig3Work(n)
        self.sum_margin = margin
        self.l = [np.empty(n) for _ in range(3)]
        self.err = np.empty(n)
        self.idx = np.empty(3 * n, dtype=np.intp)
        self.lanes = _lanes(3 * n, bins.bins)
        self.bins = bins
        self.s, self.t = bins.w2_affine()
        self.margin = 64 * EPS * (bins.bins + 2)

    def count(self, ent, w, c: Counts, rect: Rect, pending) -> None:
        n = ent[0].size
        B = self.bins.bins
        trash = B + 2
        a, b, cc, d, e, f = (x.reshape(-1) for x in ent)
        l1, l2, l3 = (x[:n] for x in self.l)
        err = self.err[:n]
        eig3_inplace(a, b, cc, d, e, f, self.work, l1, l2, l3, err, self.sum_margin)
        # a..f are scratch from here on
        ls = (l1, l2, l3)
        flag = None
        bad = []  # (branch, omega^2 <= err, definite negative)
        for k, lj in enumerate(ls):  # ascending: stop at the first branch that is safely positive
            np.subtract(lj, err, out=a)
            if a.min() > 0:
                break
            np.abs(lj, out=b)
            amb = b <= err
            flag = amb if flag is None else flag | amb
            np.add(lj, err, out=a)
            bad.append((k, ~(lj > err), a < 0))
        for k, mask, _ in bad:
            ls[k][mask] = 1.0
        # one threshold per block: s max(err / omega^2) over its points (l1 smallest) + rounding of x;
        # points with a larger relative error than THR_CAP / s are flagged outright
        np.divide(err, l1, out=a)
        a *= self.s
        thr = float(a.max())
        if thr > THR_CAP:
            hard = a > THR_CAP
            flag = hard if flag is None else flag | hard
            thr = THR_CAP
        thr += self.margin
        x, fr = d, e
        for k, lj in enumerate(ls):
            np.log(lj, out=x)
            x *= self.s
            x += self.t
            np.clip(x, 0.5, B + 1.5, out=x)
            np.rint(x, out=fr)
            fr -= x
            np.abs(fr, out=fr)
            near = fr < thr
            if near.any():
                flag = near if flag is None else flag | near
            np.copyto(self.idx[k * n:(k + 1) * n], x, casting="unsafe")
        idx = self.idx[:3 * n]
        for k, mask, _ in bad:
            idx[k * n:(k + 1) * n][mask] = trash
        if flag is not None and flag.any():
            loc = np.flatnonzero(flag)
            for k in range(3):
                idx[k * n + loc] = trash
            pending.append((rect, loc))
            for _, _, neg in bad:
                c.negative += w * int(np.count_nonzero(neg & ~flag))
        else:
            for _, _, neg in bad:
                c.negative += w * int(np.count_nonzero(neg))
        cnt = _bincount(idx, self.lanes, B)
        c.slots += cnt * w if w != 1 else cnt


def default_threads(blocks) -> int:
    """Threads of the NumPy histogram for ``blocks`` blocks: the cores this process may use, at most
    :data:`MAX_THREADS`, one block each at least (NumPy releases the GIL inside the ufuncs of a block)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # not on Linux
        cores = os.cpu_count() or 1
    return max(1, min(cores, MAX_THREADS, blocks // 2))


def histogram_counts(grid: KGrid, Kf, bins: LogBins, *, half_zone=True, chunk=CHUNK, progress=None,
                     threads=None) -> Counts:
    """Mode counts of the supercell on ``bins`` (NumPy path).

    Parameters
    ----------
    grid : KGrid
    Kf : ndarray, shape (nb, n_e)
        Bond blocks as entries (:func:`~yieldphonon.numeric.vdos.grid.bond_matrix`).
    bins : LogBins
    half_zone : bool
        Use omega(k) = omega(-k) (False: every k, for testing).
    chunk : int
        Points per block.
    progress : callable, optional
        Called after each block with the fraction of k-points done (0..1].
    threads : int, optional
        Threads counting blocks side by side (default :func:`default_threads`); the counts are integers,
        the same for any number of threads.

    Returns
    -------
    Counts
    """
    plan = grid.plan(half_zone=half_zone)
    total = sum(e - s for s, e, _ in plan)
    R, C = grid.max_rect(chunk)
    rects = [r for big in grid.rectangles(plan, chunk) for r in _cut(big, R, C)]
    n = default_threads(len(rects)) if threads is None else threads
    if n <= 1:
        return count_rects(grid, Kf, bins, rects, chunk=chunk, progress=progress, total=total)
    return _count_threaded(grid, Kf, bins, rects, n, chunk, progress, total)


def _count_threaded(grid, Kf, bins, rects, n, chunk, progress, total):
    """:func:`count_rects` on ``n`` threads, each with its own buffers and counts over every n-th block; a
    Ctrl-C (or an error) in any of them stops the others at their next block."""
    from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait

    stop = threading.Event()
    lock = threading.Lock()
    done = [0]

    def tick(size) -> None:
        with lock:  # one caller at a time (a progress bar need not be thread-safe)
            if stop.is_set():
                raise _Stopped
            done[0] += size
            if progress is not None:
                try:
                    progress(done[0] / total)
                except BaseException:  # a callback's KeyboardInterrupt stops every thread, as in the serial loop
                    stop.set()
                    raise

    def part(i) -> Counts:
        try:
            return count_rects(grid, Kf, bins, rects[i::n], chunk=chunk, tick=tick)
        except BaseException:  # stop the others at once, not when this thread polls the futures
            stop.set()
            raise

    ex = ThreadPoolExecutor(n, thread_name_prefix="yieldphonon-vdos")
    futs = [ex.submit(part, i) for i in range(n)]
    try:
        while True:  # a timeout, so that Ctrl-C reaches this thread while the others count
            finished, running = wait(futs, timeout=0.1, return_when=FIRST_EXCEPTION)
            errors = sorted((f.exception() for f in finished if f.exception() is not None),
                            key=lambda e: isinstance(e, _Stopped))  # the cause first, not a stopped thread
            if errors:
                stop.set()
                raise errors[0]
            if not running:
                break
        c = Counts.empty(bins)
        for f in futs:
            c.add(f.result())
        return c
    finally:
        stop.set()
        ex.shutdown(wait=True)


class _Stopped(Exception):
    """A counting thread was told to stop (another failed, or Ctrl-C)."""


def count_rects(grid: KGrid, Kf, bins: LogBins, rects, *, chunk=CHUNK, progress=None, total=None,
                tick=None) -> Counts:
    """Mode counts of the k-points of ``rects`` (an iterable of :class:`Rect`, each cut to at most ``chunk`` points).

    ``progress(fraction)`` after each block (with ``total`` the k-points of the whole job), or ``tick(size)``.
    """
    R, C = grid.max_rect(chunk)
    lb = LambdaBlocks(grid, Kf, R, C)
    ent, work = lb.scratch(R * C)
    c = Counts.empty(bins)
    blk = _Block2(R * C, bins) if grid.dim == 2 else _Block3(R * C, bins, sum_margin(Kf, 3))
    done = 0
    pending: list[tuple[Rect, np.ndarray]] = []
    for big in rects:
        for rect in _cut(big, R, C):
            r, cc = rect.shape
            out = lb.fill(rect.prefix, rect.r0, r, rect.c0, cc, ent, work)
            if isinstance(blk, _Block2):  # grid.dim == 2
                xx, xy, yy = out
                blk.count(xx, xy, yy, rect.weight, c)
            else:
                blk.count(out, rect.weight, c, rect, pending)
                if pending:
                    _flush(grid, Kf, bins, c, pending)
            done += rect.size
            if tick is not None:
                tick(rect.size)
            if progress is not None and total:
                progress(done / total)
    return c


def _cut(rect: Rect, R, C):
    """Sub-rectangles of at most R rows and C columns."""
    if rect.r1 - rect.r0 <= R and rect.c1 - rect.c0 <= C:
        yield rect
        return
    for a in range(rect.r0, rect.r1, R):
        for b in range(rect.c0, rect.c1, C):
            yield Rect(rect.prefix, a, min(rect.r1, a + R), b, min(rect.c1, b + C), rect.weight)


def _flush(grid, Kf, bins, c, pending):
    ms, ws = [], []
    for rect, loc in pending:
        ms.append(rect.points(loc))
        ws.append(np.full(loc.size, rect.weight))
    pending.clear()
    recount_points(grid, Kf, np.concatenate(ms), np.concatenate(ws), bins, c)
