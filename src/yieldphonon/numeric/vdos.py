"""Vibrational density of states of an Nx x Ny lattice (Fig. 3d, eqmain:analytical_vdos).

D(omega) = (2 Nx Ny)^{-1} sum_i delta(omega - omega_i) over both branches omega_+-
of every k != 0 of the periodic lattice, on logarithmic bins, normalised by the
number of modes M = 2 (Nx Ny - 1) so that the integral of D over omega is 1
when every mode is stable. Modes with omega_-^2 < 0 (past gamma_c) have no real
frequency: they are counted (``negative_modes``), kept in the normalisation,
and the integral of D is then 1 - negative_modes / M. Units d = m = kappa = 1.

How it works (histogram)
------------------------
On the grid k = (m1/Nx) b1 + (m2/Ny) b2 the bond phases are 2 pi m1/Nx,
2 pi m2/Ny and 2 pi (m2/Ny - m1/Nx), so Lambda = sum_q' P_q' K_q' with the
half-angle factors P = 4 sin^2(phase/2) (no 1 - cos cancellation at small k).
P_1 depends on m1 only, P_2 on m2 only, and P_3 on (m2 Nx - m1 Ny) mod L
(L = lcm(Nx, Ny)): it is a Toeplitz array, read as a zero-copy strided view of
one table of 2L values. Each entry of Lambda on a block of rows is then two
additions. omega(k) = omega(-k) halves the work: rows 0 < m1 < Nx/2 carry
weight 2, the self-conjugate rows m1 = 0 and m1 = Nx/2 (Nx even) weight 1,
and the other rows are skipped. The eigenvalues are the stable closed form of
:func:`yieldphonon.numeric.kernels.eig2x2` (omega_+^2 = u/2,
omega_-^2 = 2 det/u, u = tr + sqrt((Lxx - Lyy)^2 + 4 Lxy^2)), the log-bin index
is computed (floor of an affine function of log omega^2) and counted with
``np.bincount``; blocks of ~32 k entries keep the temporaries in cache and the
memory bounded (O(Nx + Ny + L) besides the blocks).

How it works (triangle)
-----------------------
The linear-triangle (2D tetrahedron) method: every cell of the (m1, m2) grid
is split into two triangles of equal area, each branch's signed frequency is
interpolated linearly on each triangle, and the exact integral of the
resulting piecewise-linear density over each bin is accumulated (the
cumulative fraction of a triangle below omega is piecewise quadratic). It
gives a smooth D(omega) from a far coarser grid than the histogram needs.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from numpy.lib.stride_tricks import as_strided

from yieldphonon.errors import ParameterError, check_int
from yieldphonon.numeric._checks import check_contacts, resolve

CHUNK = 32768  # entries per block (rows x Ny)
DEFAULT_N = 4000
DEFAULT_BINS = 200


# --------------------------------------------------------------------------- #
# Strain: gamma or Delta_gamma
# --------------------------------------------------------------------------- #
def resolve_strain(h, gamma=None, dgamma=None, potential="hertz", reference="continuum", Nx=None, Ny=None):
    """(gamma, dgamma, gamma_c) from exactly one of ``gamma`` and ``dgamma``.

    Parameters
    ----------
    h : float
    gamma : float, optional
        The shear strain.
    dgamma : float, optional
        Delta_gamma = gamma_c - gamma, measured from the continuum gamma_c
        (``reference="continuum"``, as in Fig. 3) or the Nx x Ny lattice's own
        finite-size gamma_c (``reference="lattice"``).

    Returns
    -------
    (gamma, dgamma, gamma_c) : floats
        ``gamma_c`` is None when ``gamma`` was given and no reference is needed.
        With ``dgamma`` given, ``gamma = gamma_c - dgamma`` is rounded to float64
        and the returned ``dgamma`` is the realised ``gamma_c - gamma`` (exact in
        float64 by Sterbenz's lemma for dgamma <= gamma_c / 2).
    """
    if (gamma is None) == (dgamma is None):
        raise ParameterError("gamma", "give exactly one of gamma and dgamma")
    if reference not in ("continuum", "lattice"):
        raise ParameterError("reference", f"must be 'continuum' or 'lattice', got {reference!r}")
    if gamma is not None:
        from yieldphonon.errors import check_finite

        check_finite("gamma", gamma)
        return float(gamma), None, None
    from yieldphonon.errors import check_finite

    check_finite("dgamma", dgamma)
    gc = gamma_c_reference(h, potential, reference, Nx, Ny)
    g = gc - float(dgamma)
    return g, gc - g, gc


def gamma_c_reference(h, potential="hertz", reference="continuum", Nx=None, Ny=None):
    """The yield strain Delta_gamma is measured from (continuum or lattice)."""
    from yieldphonon.numeric.yielding import gamma_c_continuum, gamma_c_lattice

    if reference == "continuum":
        return gamma_c_continuum(h, potential).gamma_c
    if Nx is None:
        raise ParameterError("reference", "'lattice' needs Nx (and Ny)")
    return gamma_c_lattice(h, Nx, Ny if Ny is not None else Nx, potential).gamma_c


# --------------------------------------------------------------------------- #
# The grid of Lambda on blocks of rows
# --------------------------------------------------------------------------- #
class _Grid:
    """Tabulated phase factors and bond-block products of an Nx x Ny lattice.

    ``block(r0, r1)`` gives (Lxx, Lxy, Lyy) of rows m1 = r0..r1-1, shape (r1-r0, Ny).
    """

    def __init__(self, K, Nx, Ny):
        self.Nx, self.Ny = Nx, Ny
        K = np.asarray(K, dtype=float).reshape(3, 3)  # (bond, entry xx xy yy)
        s1 = 4.0 * np.sin(np.pi * np.arange(Nx) / Nx) ** 2  # P_1(m1)
        s2 = 4.0 * np.sin(np.pi * np.arange(Ny) / Ny) ** 2  # P_2(m2)
        L = math.lcm(Nx, Ny)
        self.a_step, self.b_step = L // Ny, L // Nx
        t = 4.0 * np.sin(np.pi * np.arange(L) / L) ** 2  # P_3 at phase 2 pi j / L
        tt = np.concatenate([t, t])
        self.L = L
        self.row = [K[0, e] * s1 for e in range(3)]
        self.col = [K[1, e] * s2 for e in range(3)]
        self.tab = [K[2, e] * tt for e in range(3)]
        self.K = K

    def _toeplitz(self, e, r0, r1):
        # P_3[m1, m2] = T[(m2 a - m1 b) mod L] = TT[L - m1 b + m2 a]
        tab = self.tab[e]
        base = tab[self.L - r0 * self.b_step:]
        s = tab.strides[0]
        return as_strided(base, shape=(r1 - r0, self.Ny), strides=(-self.b_step * s, self.a_step * s), writeable=False)

    def block(self, r0, r1, out=None):
        n = r1 - r0
        if out is None:
            out = [np.empty((n, self.Ny)) for _ in range(3)]
        else:
            out = [o[:n] for o in out]
        for e in range(3):
            np.add(self.row[e][r0:r1, None], self.col[e][None, :], out=out[e])
            out[e] += self._toeplitz(e, r0, r1)
        return out


def _half_zone_rows(Nx):
    """[(r0, r1, weight)]: rows of the half zone with their multiplicities."""
    half = Nx // 2
    spans = [(0, 1, 1)]
    if Nx % 2 == 0:
        if half > 1:
            spans.append((1, half, 2))
        if half >= 1:
            spans.append((half, half + 1, 1))
    else:
        if half >= 1:
            spans.append((1, half + 1, 2))
    return spans


def _eig_block(Lxx, Lxy, Lyy, u, w):
    """In place: u <- omega_+^2 * 2 (= tr + sqrt disc), w <- omega_-^2 / 2 (= det / u).

    Clobbers Lxy. The same closed form as ``eig2x2().omega2_pm``.
    """
    np.subtract(Lxx, Lyy, out=u)
    u *= u
    np.multiply(Lxy, Lxy, out=Lxy)
    np.multiply(Lxx, Lyy, out=w)
    w -= Lxy
    Lxy *= 4.0
    u += Lxy
    np.sqrt(u, out=u)
    u += Lxx
    u += Lyy
    with np.errstate(invalid="ignore", divide="ignore"):
        w /= u


def _blocks(grid, spans, chunk):
    rows_per = max(1, chunk // grid.Ny)
    for r0, r1, wt in spans:
        for a in range(r0, r1, rows_per):
            yield a, min(r1, a + rows_per), wt


def _spectrum_blocks(grid, spans, chunk, progress=None):
    """Yield (r0, r1, weight, U, W) with U = 2 omega_+^2, W = omega_-^2 / 2 (k = 0 set to nan)."""
    rows_per = max(1, chunk // grid.Ny)
    tmp = [np.empty((rows_per, grid.Ny)) for _ in range(5)]
    for r0, r1, wt in _blocks(grid, spans, chunk):
        n = r1 - r0
        Lxx, Lxy, Lyy = grid.block(r0, r1, out=tmp[:3])
        U, W = tmp[3][:n], tmp[4][:n]
        _eig_block(Lxx, Lxy, Lyy, U, W)
        if r0 == 0:
            U[0, 0] = np.nan
            W[0, 0] = np.nan
        yield r0, r1, wt, U, W
        if progress is not None:
            progress(n)


def _omega_bounds(K):
    """A rigorous upper bound of omega_+ (P_q <= 4): sqrt(4 sum_q ||K_q||_2)."""
    K = np.asarray(K, dtype=float).reshape(3, 3)
    s = 0.0
    for xx, xy, yy in K:
        s += 0.5 * abs(xx + yy) + math.sqrt(0.25 * (xx - yy) ** 2 + xy**2)
    return math.sqrt(4.0 * s)


def _min_omega_estimate(grid, chunk):
    """min of omega_-^2 > 0 over the rows nearest k = 0 (a 1/8 slice of the zone)."""
    Nx = grid.Nx
    r = max(1, Nx // 16)
    spans = [(0, min(Nx, r + 1), 1)]
    if Nx - r > r + 1:
        spans.append((Nx - r, Nx, 1))
    best = np.inf
    for _, _, _, U, W in _spectrum_blocks(grid, spans, chunk):
        pos = W[W > 0]
        if pos.size:
            best = min(best, float((2 * pos).min()))
    return best


# --------------------------------------------------------------------------- #
# Binning
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class LogBins:
    """Logarithmic bins in omega: edges exp(log_lo + j (log_hi - log_lo)/bins), j = 0..bins."""

    log_lo: float
    log_hi: float
    bins: int

    @property
    def edges(self):
        return np.exp(self.log_lo + (self.log_hi - self.log_lo) * np.arange(self.bins + 1) / self.bins)

    @property
    def centres(self):
        e = self.edges
        return np.sqrt(e[1:] * e[:-1])

    def index_w2(self, logw2, out):
        """In place on ``logw2`` (log omega^2): bin index + 1, clipped to [0, bins + 1] (0 = below, bins+1 = above)."""
        c = self.bins / (self.log_hi - self.log_lo)
        logw2 *= 0.5 * c
        logw2 += 1.0 - self.log_lo * c
        np.maximum(logw2, 0.0, out=logw2)  # also below-range, before the cast
        np.minimum(logw2, self.bins + 1.0, out=logw2)
        np.copyto(out, logw2, casting="unsafe")
        return out


def _check_range(omega_range):
    lo, hi = (float(x) for x in omega_range)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError("omega_range", f"must be 0 < lo < hi, got {omega_range!r}")
    return lo, hi


def histogram_counts(K, Nx, Ny, bins, *, chunk=CHUNK, progress=None, half_zone=True):
    """Mode counts of an Nx x Ny lattice on log bins (the NumPy reference path).

    Parameters
    ----------
    K : array_like, shape (9,) or (3, 3)
        Bond blocks (``bond_blocks(gamma, h)``), units kappa d^{alpha-1}.
    Nx, Ny : int
    bins : LogBins
    half_zone : bool
        Use omega(k) = omega(-k) (False: every row, for testing).

    Returns
    -------
    counts : ndarray of int64, shape (bins.bins + 2,)
        ``counts[0]``: modes with 0 < omega < lo; ``counts[-1]``: omega >= hi;
        ``counts[1:-1]``: the bins. Modes with omega^2 <= 0 are not in it.
    negative, zero : int
        Modes with omega^2 < 0 and omega^2 == 0 (k = 0 excluded).
    """
    grid = _Grid(K, Nx, Ny)
    spans = _half_zone_rows(Nx) if half_zone else [(0, Nx, 1)]
    nb = bins.bins + 2
    trash = nb  # an extra slot for k = 0 and omega^2 <= 0, dropped at the end
    counts = np.zeros(nb + 1, dtype=np.int64)
    rows_per = max(1, chunk // Ny)
    lg = np.empty((rows_per, Ny))
    idx = np.empty((rows_per, Ny), dtype=np.intp)
    neg = zero = 0
    log_half, log_two = math.log(0.5), math.log(2.0)
    for r0, r1, wt, U, W in _spectrum_blocks(grid, spans, chunk, progress):
        n = r1 - r0
        g, ix = lg[:n], idx[:n]
        if r0 == 0:
            U[0, 0] = 1.0  # k = 0: a placeholder sent to the trash slot
            W[0, 0] = 1.0
        bad = None
        if not W.min() > 0:  # omega_-^2 <= 0: counted, then sent to the trash slot
            bad = ~(W > 0)
            neg += wt * int(np.count_nonzero(W < 0))
            # W == 0, or NaN where both eigenvalues vanish (Lambda = 0 at k != 0): zero modes
            zero += wt * int(np.count_nonzero(~(W < 0) & ~(W > 0)))
            W[bad] = 1.0
        for arr, off in ((U, log_half), (W, log_two)):
            np.log(arr, out=g)
            g += off
            bins.index_w2(g, ix)
            if r0 == 0:
                ix[0, 0] = trash
            if bad is not None and arr is W:
                ix[bad] = trash
            c = np.bincount(ix.ravel(), minlength=nb + 1)
            if wt != 1:
                c *= wt
            counts += c
    return counts[:nb], neg, zero


# --------------------------------------------------------------------------- #
# Triangle method
# --------------------------------------------------------------------------- #
def _signed_omega_rows(grid, r0, r1, chunk):
    """Signed omega_- and omega_+ on rows r0..r1-1 (wrapping mod Nx), shape (r1-r0, Ny) each."""
    rows = np.arange(r0, r1) % grid.Nx
    out_m, out_p = [], []
    # evaluate contiguous runs (wrap at most once)
    runs = []
    start = rows[0]
    prev = rows[0]
    for r in rows[1:]:
        if r != prev + 1:
            runs.append((start, prev + 1))
            start = r
        prev = r
    runs.append((start, prev + 1))
    for a, b in runs:
        for _, _, _, U, W in _spectrum_blocks(grid, [(a, b, 1)], chunk):
            wp = 0.5 * U
            wm = 2.0 * W
            if a == 0 and np.isnan(wm[0, 0]):
                wm[0, 0] = 0.0
                wp[0, 0] = 0.0
            out_m.append(np.sign(wm) * np.sqrt(np.abs(wm)))
            out_p.append(np.sqrt(np.abs(wp)))
    return np.concatenate(out_m), np.concatenate(out_p)


def _triangle_accumulate(e, bins, acc):
    """Add the exact bin integrals of linear triangles to ``acc`` (shape bins + 2).

    e : ndarray, shape (n, 3): vertex values (signed omega) of n triangles, weight 1 each.
    acc[0] collects the weight below lo (including negative omega), acc[-1] above hi.
    """
    e = np.sort(e, axis=1)
    e1, e2, e3 = e[:, 0], e[:, 1], e[:, 2]
    edges = bins.edges
    nb = bins.bins
    # index of the bin containing a value: 0 below, 1..nb inside, nb+1 above
    def bidx(v):
        with np.errstate(divide="ignore", invalid="ignore"):
            lv = np.where(v > 0, np.log(np.where(v > 0, v, 1.0)), -np.inf)
        k = np.floor((lv - bins.log_lo) / (bins.log_hi - bins.log_lo) * nb) + 1
        return np.clip(np.nan_to_num(k, neginf=0.0), 0, nb + 1).astype(np.intp)

    i1, i3 = bidx(e1), bidx(e3)
    # the whole weight in bin i3, then move F(E_j) from bin j to bin j - 1 for each edge j in (e1, e3]
    acc += np.bincount(i3, minlength=nb + 2)
    n = i3 - i1
    sel = np.nonzero(n > 0)[0]
    if sel.size == 0:
        return
    reps = n[sel]
    t = np.repeat(sel, reps)
    # edge numbers j = i1 + 1 .. i3 (edge j is the lower edge of bin j, i.e. edges[j - 1])
    start = np.repeat(i1[sel], reps)
    offs = np.arange(t.size) - np.repeat(np.cumsum(reps) - reps, reps)
    j = start + 1 + offs
    E = edges[j - 1]
    a, b, c = e1[t], e2[t], e3[t]
    d31 = c - a
    with np.errstate(divide="ignore", invalid="ignore"):
        f_lo = np.where(E <= b, (E - a) ** 2 / ((b - a) * d31), 0.0)
        f_hi = np.where(E > b, 1.0 - (c - E) ** 2 / (d31 * (c - b)), 0.0)
    f = np.where(E <= a, 0.0, np.where(E >= c, 1.0, np.where(E <= b, f_lo, f_hi)))
    f = np.nan_to_num(f, nan=0.0)
    acc += np.bincount(j - 1, weights=f, minlength=nb + 2)
    acc -= np.bincount(j, weights=f, minlength=nb + 2)


def triangle_weights(K, Nx, Ny, bins, *, chunk=CHUNK, progress=None):
    """Bin weights of the linear-triangle method, shape (bins.bins + 2,), summing to 1.

    Each of the 2 Nx Ny triangles (two per grid cell, equal areas) and each
    branch carries weight 1 / (4 Nx Ny); the signed frequency is interpolated
    linearly (omega = 0 at k = 0). Entry 0 holds the weight below lo
    (including omega < 0 of unstable modes), entry -1 the weight above hi.
    """
    grid = _Grid(K, Nx, Ny)
    nb = bins.bins + 2
    acc = np.zeros(nb)
    rows_per = max(1, chunk // Ny)
    for r0 in range(0, Nx, rows_per):
        r1 = min(Nx, r0 + rows_per)
        wm, wp = _signed_omega_rows(grid, r0, r1 + 1, chunk)  # one extra row (wrapping)
        for w in (wm, wp):
            a = w[:-1]
            b = w[1:]
            a1 = np.roll(a, -1, axis=1)  # (i, j + 1)
            b1 = np.roll(b, -1, axis=1)  # (i + 1, j + 1)
            lower = np.stack([a.ravel(), b.ravel(), b1.ravel()], axis=1)
            upper = np.stack([a.ravel(), a1.ravel(), b1.ravel()], axis=1)
            _triangle_accumulate(lower, bins, acc)
            _triangle_accumulate(upper, bins, acc)
        if progress is not None:
            progress(r1 - r0)
    return acc / (4.0 * Nx * Ny)


# --------------------------------------------------------------------------- #
# The public function
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class VDOS:
    """A binned vibrational density of states.

    Attributes
    ----------
    omega_edges : ndarray, shape (B + 1,)
        Logarithmic bin edges, units sqrt(kappa/m).
    omega : ndarray, shape (B,)
        Bin centres (geometric means of the edges).
    D : ndarray, shape (B,)
        D(omega), normalised by all 2 (Nx Ny - 1) modes (sum(D * diff(edges)) =
        1 - (negative + zero + below + above) / modes).
    counts : ndarray, shape (B,)
        Modes per bin (integers for the histogram, fractional for triangles).
    modes : int
        2 (Nx Ny - 1).
    negative_modes, zero_modes : int
        Modes with omega_-^2 < 0 (past gamma_c) and == 0 on the grid.
    below, above : float
        Modes with 0 < omega < omega_edges[0] and omega >= omega_edges[-1]
        (triangle method: weight in modes, negative omega included in ``below``).
    low_omega_exponent : float
        Least-squares slope of log D against log omega over ``fit_range``.
    prefactor_ratio : float
        Geometric mean over ``fit_range`` of D / (c h^{-7/8} omega^{1/2})
        (eqmain:analytical_vdos, c from the leading vdos_prefactor term); 1 at
        yield in the paper's asymptotic regime.
    fit_range : (float, float)
    gamma, dgamma, gamma_c : float or None
    seconds : float
        Wall time of the computation.
    """

    omega_edges: np.ndarray
    omega: np.ndarray
    D: np.ndarray
    counts: np.ndarray
    modes: int
    negative_modes: int
    zero_modes: int
    below: float
    above: float
    low_omega_exponent: float
    prefactor_ratio: float
    fit_range: tuple
    h: float
    Nx: int
    Ny: int
    gamma: float
    dgamma: object
    gamma_c: object
    potential: str
    method: str
    seconds: float
    extra: dict = field(default_factory=dict)

    def summary(self):
        """The JSON summary: seconds, modes, low_omega_exponent, prefactor_ratio, negative_modes."""
        return {
            "seconds": self.seconds,
            "modes": self.modes,
            "low_omega_exponent": self.low_omega_exponent,
            "prefactor_ratio": self.prefactor_ratio,
            "negative_modes": self.negative_modes,
        }


def vdos_prefactor_leading(potential="hertz"):
    """Leading coefficient c of D ~ c h^{-7/8} omega^{1/2} (eqmain:analytical_vdos), or None."""
    from yieldphonon.numeric import series

    if series.table(potential) is None:
        return None
    c, p = series.leading("vdos_prefactor", potential)
    return float(c), p


def fit_low_omega(omega, D, fit_range):
    """Slope of log D against log omega for omega in ``fit_range`` (bins with D > 0)."""
    lo, hi = fit_range
    m = (omega >= lo) & (omega <= hi) & (D > 0)
    if np.count_nonzero(m) < 2:
        return float("nan")
    return float(np.polyfit(np.log(omega[m]), np.log(D[m]), 1)[0])


def default_fit_range(omega, counts_cum, min_modes=1000, span=5.0):
    """(lo, span * lo), lo the first bin centre with at least ``min_modes`` modes at or below it.

    The lowest window with small counting noise (~3 %): at N = 4000, h = 0.05 it
    sits in the Debye regime at gamma = 0 and in the omega^{1/2} regime near yield.
    """
    j = int(np.searchsorted(counts_cum, min_modes))
    lo = float(omega[min(j, len(omega) - 1)])
    return lo, span * lo


def vdos(h=None, *, gamma=None, dgamma=None, Nx=DEFAULT_N, Ny=None, potential="hertz", method="histogram",
         bins=DEFAULT_BINS, omega_range=None, fit_range=None, reference="continuum", backend="numpy",
         chunk=CHUNK, progress=None) -> VDOS:
    """D(omega) of the Nx x Ny lattice at strain ``gamma`` or ``gamma_c - dgamma`` (Fig. 3d).

    Parameters
    ----------
    h : float
    gamma, dgamma : float
        Exactly one; ``dgamma`` is measured from ``reference`` (see :func:`resolve_strain`).
    Nx, Ny : int
        ``Ny`` defaults to ``Nx``. Nx = Ny = 4000 is the paper's 32 M modes.
    method : {"histogram", "triangle"}
    bins : int
        Number of logarithmic bins.
    omega_range : (float, float), optional
        Bin range; default: from a lower estimate of the smallest omega_- (the
        rows nearest k = 0) to a rigorous upper bound of omega_+. Modes outside
        are counted in ``below`` / ``above``.
    fit_range : (float, float), optional
        The low-omega window of the exponent fit and the prefactor ratio
        (default :func:`default_fit_range`: the lowest well-populated
        factor-5 window).
    backend : {"numpy", "numba"}
        The histogram's engine; "numba" needs the optional numba package.
    chunk : int
        Entries per block (memory ~ 10 chunk * 8 bytes).
    progress : callable, optional
        Called with the number of grid rows done (e.g. a ``tqdm.update``).

    Returns
    -------
    VDOS
    """
    t0 = time.perf_counter()
    Nx = check_int("N", Nx, minimum=1)
    Ny = Nx if Ny is None else check_int("Ny", Ny, minimum=1)
    if Nx * Ny < 2:
        raise ParameterError("N", "the lattice needs at least 2 particles (Nx * Ny >= 2)")
    bins_n = check_int("bins", bins, minimum=1)
    if method not in ("histogram", "triangle"):
        raise ParameterError("method", f"must be 'histogram' or 'triangle', got {method!r}")
    if backend not in ("numpy", "numba"):
        raise ParameterError("backend", f"must be 'numpy' or 'numba', got {backend!r}")
    if backend == "numba" and method != "histogram":
        raise ParameterError("backend", "the numba backend implements method='histogram' only")
    chunk = check_int("chunk", chunk, minimum=1)
    mod, h = resolve(potential, h)
    g, dg, gc = resolve_strain(h, gamma, dgamma, potential, reference, Nx, Ny)
    check_contacts(mod, g, h)
    K = np.asarray(mod.bond_blocks(g, h), dtype=float)
    w_top = _omega_bounds(K)
    if omega_range is None:
        wmin2 = _min_omega_estimate(_Grid(K, Nx, Ny), chunk)
        lo = 0.5 * math.sqrt(wmin2) if math.isfinite(wmin2) else w_top * 1e-8
        lo = min(lo, 0.5 * w_top)
        omega_range = (lo, w_top)
    lo, hi = _check_range(omega_range)
    lb = LogBins(math.log(lo), math.log(hi), bins_n)
    modes = 2 * (Nx * Ny - 1)
    if method == "histogram":
        if backend == "numba":
            from yieldphonon.numeric import _vdos_numba

            counts, neg, zero = _vdos_numba.histogram_counts(K, Nx, Ny, lb)
        else:
            counts, neg, zero = histogram_counts(K, Nx, Ny, lb, chunk=chunk, progress=progress)
        counts = counts.astype(float)
    else:
        wts = triangle_weights(K, Nx, Ny, lb, chunk=chunk, progress=progress)
        counts = wts * modes
        # negative / zero grid modes are still counted at the grid points
        _, neg, zero = histogram_counts(K, Nx, Ny, LogBins(lb.log_lo, lb.log_hi, 1), chunk=chunk)
    edges = lb.edges
    centres = lb.centres
    inner = counts[1:-1]
    D = inner / (modes * np.diff(edges))
    if fit_range is None:
        fit_range = default_fit_range(centres, np.cumsum(inner) + counts[0])
    fit_range = _check_range(fit_range)
    slope = fit_low_omega(centres, D, fit_range)
    pre = vdos_prefactor_leading(potential if isinstance(potential, str) else "")
    ratio = float("nan")
    if pre is not None:
        c, power = pre
        m = (centres >= fit_range[0]) & (centres <= fit_range[1]) & (D > 0)
        if np.any(m):
            ratio = float(np.exp(np.mean(np.log(D[m] / (c * h**power * np.sqrt(centres[m]))))))
    return VDOS(
        omega_edges=edges, omega=centres, D=D, counts=inner, modes=modes, negative_modes=int(neg),
        zero_modes=int(zero), below=float(counts[0]), above=float(counts[-1]), low_omega_exponent=slope,
        prefactor_ratio=ratio, fit_range=tuple(fit_range), h=float(h), Nx=Nx, Ny=Ny, gamma=g, dgamma=dg,
        gamma_c=gc, potential=str(potential), method=method, seconds=time.perf_counter() - t0,
    )
