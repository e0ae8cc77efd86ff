"""Optional numba backend of :func:`yieldphonon.numeric.vdos.histogram_counts`.

The same half-zone loop, tabulated phase factors, closed-form eigenvalues and
log-bin index as the NumPy path (which stays the reference), compiled and run
in parallel over rows. The log is mostly avoided: a table over the top
exponent and 10 mantissa bits of the argument gives the bin wherever the whole
table cell lies in one bin (checked with the same log formula at both cell
ends, so the result equals the explicit formula); the log is evaluated only in
the few cells that straddle an edge. Imported lazily; needs ``pip install numba``.
"""

from __future__ import annotations

import math

import numpy as np

try:
    import numba
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError("the numba backend needs numba: pip install 'yieldphonon[numba]'") from exc

from yieldphonon.numeric.vdos import _Grid, _half_zone_rows


MANT_BITS = 10  # table resolution: 2^-10 relative in the log argument
SHIFT = 52 - MANT_BITS


@numba.njit(cache=True)
def _bin(v, off, half_c, shift, nbins):
    x = (math.log(v) + off) * half_c + shift
    if x < 0.0:
        x = 0.0
    if x > nbins + 1.0:
        x = nbins + 1.0
    return int(x)


@numba.njit(cache=True)
def _table(key_lo, key_hi, off, half_c, shift, nbins):
    """Bin of every float64 with top bits ``key`` if the whole cell maps to one bin, else -1."""
    n = key_hi - key_lo + 1
    out = np.empty(n, dtype=np.int32)
    one = np.empty(1, dtype=np.int64)
    for i in range(n):
        one[0] = (key_lo + i) << SHIFT
        a = one.view(np.float64)[0]
        one[0] = ((key_lo + i + 1) << SHIFT) - 1
        b = one.view(np.float64)[0]
        ia = _bin(a, off, half_c, shift, nbins)
        ib = _bin(b, off, half_c, shift, nbins)
        out[i] = ia if ia == ib else -1
    return out


@numba.njit(parallel=True, cache=True)
def _kernel(row_w, rows, cols, tab, L, a_step, b_step, Ny, log_lo, c, nbins, nthreads, tu, tw, key_lo, key_hi):
    nb = nbins + 2
    nrows = rows.shape[1]
    counts = np.zeros((nthreads, nb), dtype=np.int64)
    negs = np.zeros(nthreads, dtype=np.int64)
    zeros = np.zeros(nthreads, dtype=np.int64)
    shift = 1.0 - log_lo * c
    half_c = 0.5 * c
    lh = math.log(0.5)
    l2 = math.log(2.0)
    per = (nrows + nthreads - 1) // nthreads
    for t in numba.prange(nthreads):
        buf = np.empty(2, dtype=np.float64)
        bits = buf.view(np.int64)
        r_start = t * per
        r_end = min(nrows, r_start + per)
        for r in range(r_start, r_end):
            wt = row_w[r]
            if wt == 0:
                continue
            axx = rows[0, r]
            axy = rows[1, r]
            ayy = rows[2, r]
            base = L - r * b_step
            for j in range(Ny):
                if r == 0 and j == 0:
                    continue
                p = base + j * a_step
                lxx = axx + cols[0, j] + tab[0, p]
                lxy = axy + cols[1, j] + tab[1, p]
                lyy = ayy + cols[2, j] + tab[2, p]
                d = lxx - lyy
                u = lxx + lyy + math.sqrt(d * d + 4.0 * lxy * lxy)
                w = (lxx * lyy - lxy * lxy) / u
                buf[0] = u
                buf[1] = w
                k = (bits[0] >> SHIFT) - key_lo
                if k < 0:
                    i = 0
                elif k > key_hi - key_lo:
                    i = nbins + 1
                else:
                    i = tu[k]
                    if i < 0:
                        i = _bin(u, lh, half_c, shift, nbins)
                counts[t, i] += wt
                if w > 0.0:
                    k = (bits[1] >> SHIFT) - key_lo
                    if k < 0:
                        i = 0
                    elif k > key_hi - key_lo:
                        i = nbins + 1
                    else:
                        i = tw[k]
                        if i < 0:
                            i = _bin(w, l2, half_c, shift, nbins)
                    counts[t, i] += wt
                elif w < 0.0:
                    negs[t] += wt
                else:
                    zeros[t] += wt
    return counts.sum(axis=0), negs.sum(), zeros.sum()


def _key(x):
    return int(np.array([x], dtype=np.float64).view(np.int64)[0]) >> SHIFT


def histogram_counts(K, Nx, Ny, bins, half_zone=True):
    """As :func:`yieldphonon.numeric.vdos.histogram_counts` (same return values)."""
    g = _Grid(K, Nx, Ny)
    spans = _half_zone_rows(Nx) if half_zone else [(0, Nx, 1)]
    row_w = np.zeros(Nx, dtype=np.int64)
    for r0, r1, w in spans:
        row_w[r0:r1] = w
    last = max(r1 for _, r1, _ in spans)
    rows = np.ascontiguousarray(np.array(g.row)[:, :last])
    cols = np.ascontiguousarray(np.array(g.col))
    tab = np.ascontiguousarray(np.array(g.tab))
    c = bins.bins / (bins.log_hi - bins.log_lo)
    nthreads = numba.get_num_threads()
    shift = 1.0 - bins.log_lo * c
    # arguments u = 2 omega_+^2 and w = omega_-^2 / 2 of interest: [lo^2 / 8, 8 hi^2]
    key_lo = _key(math.exp(2 * bins.log_lo) / 8)
    key_hi = _key(math.exp(2 * bins.log_hi) * 8)
    tu = _table(key_lo, key_hi, math.log(0.5), 0.5 * c, shift, bins.bins)
    tw = _table(key_lo, key_hi, math.log(2.0), 0.5 * c, shift, bins.bins)
    counts, neg, zero = _kernel(row_w[:last], rows, cols, tab, g.L, g.a_step, g.b_step, Ny, bins.log_lo, c,
                                bins.bins, nthreads, tu, tw, key_lo, key_hi)
    return counts, int(neg), int(zero)
