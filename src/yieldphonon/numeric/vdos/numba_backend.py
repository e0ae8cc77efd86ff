r"""Optional compiled histogram (numba): the counts of :func:`~yieldphonon.numeric.vdos.histogram.histogram_counts`.

Imported only when ``backend="numba"`` (or ``"auto"`` on a large job) is used;
needs ``pip install 'yieldphonon[numba]'``. Kernels are compiled with
``cache=True`` (first call ~20 s, then loaded from ``__pycache__``).

How it works
------------
The plan (half zone, rectangles, exact phase indices j_b = coef_b . m mod L)
is the NumPy path's (:mod:`~yieldphonon.numeric.vdos.grid`). The kernel runs
over the rows of many rectangles in parallel (rows split evenly between
threads, one private histogram per thread): per row the row-only bonds are
summed once; along the row every other bond's index advances by gamma_b (mod
L) and its table entry is multiplied into the d(d + 1)/2 entries of Lambda.
Eigenvalues: the closed forms of :mod:`~yieldphonon.numeric.vdos.blockeig`
(2D exact; 3D trigonometric with the same error bound), slot from the log
formula. In 3D a k-point with an eigenvalue within its error (solver and
summation of Lambda, :func:`~yieldphonon.numeric.vdos.blockeig.sum_margin`)
of a bin edge or of 0 is not counted by the kernel but returned, and counted by
:func:`~yieldphonon.numeric.vdos.histogram.recount_points` (the accurate
kernel), exactly as on the NumPy path; so both backends give identical counts.
The work is cut into calls of about :data:`CALL_POINTS` k-points (a few tens
of milliseconds), so progress is reported and Ctrl-C is honoured between calls.

Ctrl-C during the first compilation
-----------------------------------
Measured (fresh ``NUMBA_CACHE_DIR``, fcc 400^3, SIGINT 21 s into the 30 s
compile): LLVM runs in C for seconds, the signal stays pending, and Python's
handler runs at the next bytecode, which is often inside llvmlite's ctypes
callback ``ExecutionEngine._raw_object_cache_notify``; ctypes prints the
KeyboardInterrupt ("Exception ignored on calling ctypes callback function")
and drops it, and the run goes on to exit 0. :func:`~.numba_interrupt.interruptible` (around
every compile and kernel call here) records a SIGINT before passing it on,
(and a KeyboardInterrupt that ctypes drops, through ``sys.unraisablehook``,
without printing it) and re-raises it at the next numba compiler event
(``numba:run_pass``, ``numba:compile``, ``numba:llvm_lock``: Python code
outside any callback, many times a second) or when the call returns: the
interrupt is never lost.
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

try:
    import numba
except ImportError as exc:  # pragma: no cover - depends on the environment
    from yieldphonon.errors import ParameterError

    raise ParameterError("backend", "'numba' needs the optional numba package: "
                                    "pip install 'yieldphonon[numba]'") from exc

from llvmlite import ir
import numba.core.event
from numba import njit, prange, types
from numba.extending import intrinsic

from yieldphonon.numeric.vdos.bins import CELL_BITS, slot_table
from yieldphonon.numeric.vdos.blockeig import CUBIC_ROOT, EPS, KAPPA, sum_margin
from yieldphonon.numeric.vdos.grid import KGrid
from yieldphonon.numeric.vdos.histogram import Counts, count_rects, recount_points
from yieldphonon.numeric.vdos.numba_interrupt import interruptible as _interruptible

__all__ = ["histogram_counts", "CALL_POINTS", "FLAG_CAP"]

CALL_POINTS = 1 << 22
"""k-points per kernel call for a few bonds (~0.1 s; scaled down for many bonds, so Ctrl-C and progress
are seen between calls well within a second)."""
SEG = 256
"""Points per row segment inside the kernels (buffers in L1; the eigenvalue loop over a segment vectorises)."""
FLAG_CAP = 1 << 12
"""Undecided k-points a row group may return per call (more: the call is redone on the NumPy path)."""
GROUPS_PER_THREAD = 8
"""Row groups per thread in a call (scheduled dynamically, see ``numba.set_parallel_chunksize``)."""


SHIFT = 52 - CELL_BITS
"""The cell of a float64 (its top bits, :func:`~yieldphonon.numeric.vdos.bins.slot_table`)."""


@intrinsic
def _bits(typingctx, x):  # pragma: no cover - compiled
    """The int64 bit pattern of a float64 (an LLVM bitcast: no memory round trip)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args) -> ir.Value:
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@njit(cache=True, inline="always")
def _decide(v, err, table, key_lo, key_hi, s, t, B, margin):  # pragma: no cover
    """Slot of an eigenvalue v known to +-err: >= 0 decided, -2 negative, -1 undecided (recount).

    With err = 0 and margin < 0 (2D: the closed form is the reference) every v > 0 is decided.
    """
    if abs(v) <= err:
        return -1
    if v < 0.0:
        return -2
    k1 = _bits(v - err) >> SHIFT
    if k1 == (_bits(v + err) >> SHIFT):  # [v - err, v + err] in one cell
        if k1 < key_lo:
            return 0
        if k1 > key_hi:
            return B + 1
        i1 = table[k1 - key_lo]
        if i1 >= 0:
            return i1
    x = math.log(v) * s + t
    if x < 0.5:
        x = 0.5
    elif x > B + 1.5:
        x = B + 1.5
    if abs(x - math.floor(x + 0.5)) < s * err / v + margin:
        return -1
    return int(x)


@njit(cache=True, inline="always")
def _row_setup(tab, L, Kf, rowb, othb, beta, gam, alpha, q, r, cs, j, ne, arow):  # pragma: no cover
    for e in range(ne):
        arow[e] = 0.0
    for b in rowb:
        f = tab[(alpha[q, b] + beta[b] * r) % L]
        for e in range(ne):
            arow[e] += f * Kf[b, e]
    for k in range(othb.size):
        b = othb[k]
        j[k] = (alpha[q, b] + beta[b] * r + gam[b] * cs) % L


@njit(cache=True, inline="always")
def _row_bonds(Kf, othb, gam, ne):  # pragma: no cover
    """Thread-local copies of the blocks and index steps of the bonds summed along a row (no aliasing)."""
    no = othb.size
    kk = np.empty((no, ne))
    step = np.empty(no, dtype=np.int64)
    for k in range(no):
        for e in range(ne):
            kk[k, e] = Kf[othb[k], e]
        step[k] = gam[othb[k]]
    return kk, step


@njit(cache=True, inline="always")
def _build(tab, L, kk, step, j, arow, X, n, ne):  # pragma: no cover
    """Lambda entries of n consecutive points along a row into X[:, :n] (indices j advance in place)."""
    no = j.size
    for c in range(n):
        for e in range(ne):
            X[e, c] = arow[e]
        for k in range(no):
            f = tab[j[k]]
            for e in range(ne):
                X[e, c] += f * kk[k, e]
            jk = j[k] + step[k]
            if jk >= L:
                jk -= L
            j[k] = jk


@njit(parallel=True, cache=True)
def _hist2(tab, L, Kf, rowb, othb, beta, gam, alpha, rr, rq, c0, nc, wt, s, t, B, ngroups, table, key_lo,
           key_hi):  # pragma: no cover
    nrows = rr.size
    counts = np.zeros((ngroups, B + 2), dtype=np.int64)
    negs = np.zeros(ngroups, dtype=np.int64)
    zeros = np.zeros(ngroups, dtype=np.int64)
    per = (nrows + ngroups - 1) // ngroups
    no = othb.size
    for th in prange(ngroups):
        j = np.empty(no, dtype=np.int64)
        kk, step = _row_bonds(Kf, othb, gam, 3)
        arow = np.empty(3)
        X = np.empty((3, SEG))
        U = np.empty(SEG)
        V = np.empty(SEG)
        for i in range(th * per, min(nrows, (th + 1) * per)):
            q = rq[i]
            w = wt[q]
            _row_setup(tab, L, Kf, rowb, othb, beta, gam, alpha, q, rr[i], c0[q], j, 3, arow)
            for s0 in range(0, nc[q], SEG):
                n = min(SEG, nc[q] - s0)
                _build(tab, L, kk, step, j, arow, X, n, 3)
                for c in range(n):  # branch-free: vectorised
                    xx = X[0, c]
                    xy = X[1, c]
                    yy = X[2, c]
                    dd = xx - yy
                    tr = xx + yy
                    u = tr + math.copysign(math.sqrt(dd * dd + 4.0 * xy * xy), tr)
                    U[c] = 0.5 * u
                    V[c] = 2.0 * (xx * yy - xy * xy) / u
                for c in range(n):
                    la = U[c]
                    lb = V[c]
                    if la == 0.0:  # Lambda = 0: both modes zero
                        zeros[th] += 2 * w
                        continue
                    if la > 0.0:
                        counts[th, _decide(la, 0.0, table, key_lo, key_hi, s, t, B, -1.0)] += w
                    else:
                        negs[th] += w
                    if lb > 0.0:
                        counts[th, _decide(lb, 0.0, table, key_lo, key_hi, s, t, B, -1.0)] += w
                    elif lb < 0.0:
                        negs[th] += w
                    else:
                        zeros[th] += w
    return counts.sum(axis=0), negs.sum(), zeros.sum()


_SQRT2 = math.sqrt(2.0)


@njit(cache=True, inline="always")
def _cubic_root(u):  # pragma: no cover
    x = _SQRT2 * u - 1.0
    v = CUBIC_ROOT[18]
    for i in range(17, -1, -1):
        v = v * x + CUBIC_ROOT[i]
    return v


@njit(cache=True, inline="always")
def _eig3(a, b, c, d, e, f, kappa, eps):  # pragma: no cover
    """(l1, l2, l3, err): the trigonometric form of blockeig, branch-free, without acos / cos (see CUBIC_ROOT)."""
    q = (a + b + c) * (1.0 / 3.0)
    a -= q
    b -= q
    c -= q
    t1 = d * d
    t2 = e * e
    t3 = f * f
    p2 = (a * a + b * b + c * c + 2.0 * (t1 + t2 + t3)) * (1.0 / 6.0)
    det = a * (b * c - t2) - c * t1 - b * t3 + 2.0 * d * e * f
    p = math.sqrt(p2)
    aq = abs(q)
    ps = p if p > 1e-300 else 1e-300
    r = det / (2.0 * ps * ps * ps)
    r = 1.0 if r > 1.0 else r
    r = -1.0 if r < -1.0 else r
    g = 1.0 - abs(r)
    g2 = kappa * (1.0 + aq / ps)
    g = g2 if g2 > g else g
    err = (4.0 / 3.0) * kappa * (p + aq) / math.sqrt(g) + 16.0 * eps * aq + 32.0 * eps * p
    fu = _cubic_root(math.sqrt(1.0 + r))
    fv = _cubic_root(math.sqrt(1.0 - r))
    tp = 2.0 * p
    return q - tp * fv, q + tp * (fv - fu), q + tp * fu, err


@njit(parallel=True, cache=True)
def _hist3(tab, L, Kf, rowb, othb, beta, gam, alpha, rr, rq, c0, nc, wt, s, t, B, margin, ngroups, cap,
           kappa, eps, table, key_lo, key_hi, mq, mc):  # pragma: no cover
    nrows = rr.size
    counts = np.zeros((ngroups, B + 2), dtype=np.int64)
    negs = np.zeros(ngroups, dtype=np.int64)
    fq = np.zeros((ngroups, cap), dtype=np.int64)
    fl = np.zeros((ngroups, cap), dtype=np.int64)
    nf = np.zeros(ngroups, dtype=np.int64)
    per = (nrows + ngroups - 1) // ngroups
    no = othb.size
    for th in prange(ngroups):
        j = np.empty(no, dtype=np.int64)
        kk, step = _row_bonds(Kf, othb, gam, 6)
        arow = np.empty(6)
        X = np.empty((6, SEG))
        E = np.empty((4, SEG))
        for i in range(th * per, min(nrows, (th + 1) * per)):
            q = rq[i]
            w = wt[q]
            _row_setup(tab, L, Kf, rowb, othb, beta, gam, alpha, q, rr[i], c0[q], j, 6, arow)
            for s0 in range(0, nc[q], SEG):
                n = min(SEG, nc[q] - s0)
                _build(tab, L, kk, step, j, arow, X, n, 6)
                for c in range(n):  # branch-free: vectorised
                    l1, l2, l3, er = _eig3(X[0, c], X[1, c], X[2, c], X[3, c], X[4, c], X[5, c], kappa, eps)
                    E[0, c] = l1
                    E[1, c] = l2
                    E[2, c] = l3
                    E[3, c] = er + mq * abs(l1 + l2 + l3) * (1.0 / 3.0) + mc
                for c in range(n):
                    er = E[3, c]
                    k1 = _decide(E[0, c], er, table, key_lo, key_hi, s, t, B, margin)
                    k2 = _decide(E[1, c], er, table, key_lo, key_hi, s, t, B, margin)
                    k3 = _decide(E[2, c], er, table, key_lo, key_hi, s, t, B, margin)
                    if k1 == -1 or k2 == -1 or k3 == -1:
                        m = nf[th]
                        if m < cap:
                            fq[th, m] = q
                            fl[th, m] = i * (1 << 32) + s0 + c  # row (index into rr) and column offset
                        nf[th] = m + 1
                        continue
                    for kx in (k1, k2, k3):
                        if kx >= 0:
                            counts[th, kx] += w
                        else:
                            negs[th] += w
    return counts.sum(axis=0), negs.sum(), fq, fl, nf


def _kernel_inputs(grid, Kf):
    """(row-only bonds, the other live bonds, beta, gamma), as in :class:`~.grid.LambdaBlocks`."""
    d = grid.dim
    live = np.flatnonzero(np.any(Kf != 0, axis=1))
    gam = np.ascontiguousarray(grid.coef[:, d - 1])
    rowb = np.array([b for b in live if gam[b] == 0], dtype=np.int64)
    othb = np.array([b for b in live if gam[b] != 0], dtype=np.int64)
    return rowb, othb, np.ascontiguousarray(grid.coef[:, d - 2]), gam


def histogram_counts(grid: KGrid, Kf, bins, *, half_zone=True, chunk=1 << 20, progress=None) -> Counts:
    """As :func:`yieldphonon.numeric.vdos.histogram.histogram_counts` (same arguments and result), compiled."""
    with _interruptible():
        return _histogram_counts(grid, Kf, bins, half_zone=half_zone, chunk=chunk, progress=progress)


def _histogram_counts(grid, Kf, bins, *, half_zone, chunk, progress):
    d = grid.dim
    plan = grid.plan(half_zone=half_zone)
    total = sum(e - s for s, e, _ in plan)
    rowb, othb, beta, gam = _kernel_inputs(grid, Kf)
    tab = np.ascontiguousarray(grid.table.table)
    Kc = np.ascontiguousarray(Kf)
    s, t = bins.w2_affine()
    B = bins.bins
    nthreads = numba.get_num_threads()
    # row groups handed out dynamically (one at a time): a thread on a busy core does not hold up the call
    ngroups = max(nthreads, min(GROUPS_PER_THREAD * nthreads, (1 << 22) // (bins.bins + 2)))
    key_lo, table = slot_table(s, t, B)  # no max_cells: never None
    key_hi = key_lo + table.size - 1
    mq, mc = sum_margin(Kf, d) if d == 3 else (0.0, 0.0)
    c = Counts.empty(bins)
    per_call = max(1 << 14, CALL_POINTS * 4 // (4 + othb.size + rowb.size // 8))
    rects = [r for big in grid.rectangles(plan, chunk) for r in _split(big, per_call)]
    done = 0
    i = 0
    while i < len(rects):
        batch, pts = [], 0
        while i < len(rects) and (not batch or pts + rects[i].size <= per_call):
            batch.append(rects[i])
            pts += rects[i].size
            i += 1
        alpha = np.stack([grid.alpha(rc.prefix) for rc in batch])
        nr = np.array([rc.r1 - rc.r0 for rc in batch], dtype=np.int64)
        rq = np.repeat(np.arange(len(batch), dtype=np.int64), nr)
        rr = np.concatenate([np.arange(rc.r0, rc.r1, dtype=np.int64) for rc in batch])
        c0 = np.array([rc.c0 for rc in batch], dtype=np.int64)
        nc = np.array([rc.c1 - rc.c0 for rc in batch], dtype=np.int64)
        wt = np.array([rc.weight for rc in batch], dtype=np.int64)
        if d == 2:
            with _dynamic():
                cnt, neg, zero = _hist2(tab, grid.L, Kc, rowb, othb, beta, gam, alpha, rr, rq, c0, nc, wt, s, t, B,
                                        ngroups, table, key_lo, key_hi)
            c.slots += cnt
            c.negative += int(neg)
            c.zero += int(zero)
        else:
            margin = 64 * EPS * (B + 2)
            with _dynamic():
                cnt, neg, fq, fl, nf = _hist3(tab, grid.L, Kc, rowb, othb, beta, gam, alpha, rr, rq, c0, nc, wt, s, t,
                                              B, margin, ngroups, FLAG_CAP, KAPPA, EPS, table, key_lo, key_hi, mq, mc)
            if np.any(nf > FLAG_CAP):  # too many undecided points: redo this batch on the NumPy path
                c.add(count_rects(grid, Kf, bins, batch))
            else:
                c.slots += cnt
                c.negative += int(neg)
                und = [(batch[int(fq[g, k])], int(fl[g, k])) for g in range(ngroups) for k in range(int(nf[g]))]
                if und:  # (rectangle, row index into rr << 32 | column offset) of the undecided k-points
                    m = [rc.points([(int(rr[code >> 32]) - rc.r0) * (rc.c1 - rc.c0) + (code & 0xFFFFFFFF)])
                         for rc, code in und]
                    recount_points(grid, Kf, np.concatenate(m), np.array([rc.weight for rc, _ in und]), bins, c)
        done += pts
        if progress is not None:
            progress(done / total)
    return c


def _split(rect, n):
    """Row bands of ``rect`` of about ``n`` points (whole rows; a single row may be longer)."""
    rows = max(1, n // max(1, rect.c1 - rect.c0))
    if rect.r1 - rect.r0 <= rows:
        return [rect]
    return [type(rect)(rect.prefix, a, min(rect.r1, a + rows), rect.c0, rect.c1, rect.weight)
            for a in range(rect.r0, rect.r1, rows)]


@contextlib.contextmanager
def _dynamic():
    """Dynamic scheduling of the kernels' prange (chunks of one row group), restored on exit."""
    old = numba.set_parallel_chunksize(1)
    try:
        yield
    finally:
        numba.set_parallel_chunksize(old)
