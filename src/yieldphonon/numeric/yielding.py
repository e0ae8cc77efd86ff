"""Yield strains: finite lattices (Fig. 2a) and the continuum (eqmain:lambda_0).

Finite lattice: gamma_c is the first strain at which min_{k != 0} omega_-^2
vanishes on the Nx x Ny grid (root finding with brentq on that minimum,
bracketed by a vectorised scan). Continuum: gamma_c and theta_c solve
det Lambda_2 = 0 = d_theta det Lambda_2 in the Fourier form
det Lambda_2 = a0 + a2c cos 2t + a2s sin 2t + a4c cos 4t + a4s sin 4t (well
conditioned near theta = pi/2, unlike chi = tan theta), by Newton's method
from the h-series (or a scan), keeping the root where det Lambda_2 is minimal
over theta. ``precise=True`` repeats the solve with the generated mpmath
kernels (the symbolic layer's 30-digit path, without SymPy).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from yieldphonon.errors import ParameterError, check_int, check_positive
from yieldphonon.numeric._checks import check_gamma, resolve
from yieldphonon.numeric import series
from yieldphonon.numeric.kernels import eig2x2, load
from yieldphonon.numeric.lattice import lattice_phase_factors, reciprocal_vectors

GAMMA_SCAN_MAX = 0.6


@dataclass(frozen=True)
class LatticeYield:
    """Finite-size yield point.

    Attributes
    ----------
    gamma_c : float
    k_soft : ndarray, shape (n, 2)
        Wave vectors (1/d, 2 pi included) whose omega_-^2 vanishes at gamma_c,
        folded into the cell m_i/N_i in (-1/2, 1/2] of the reciprocal lattice.
    theta_soft : ndarray, shape (n,)
        Their polar angles in [0, pi) (k and -k share one).
    """

    h: float
    Nx: int
    Ny: int
    potential: str
    gamma_c: float
    k_soft: np.ndarray
    theta_soft: np.ndarray


def _blocks(mod, gamma, h):
    """Bond blocks, shape (n_gamma, 3 bonds, 3 entries)."""
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    K = np.array(mod.bond_blocks(g, h + 0 * g), dtype=float)  # (9, n)
    return K.T.reshape(-1, 3, 3)


SMALL_LATTICE = 40_000
"""Up to this many k-points the phase factors are tabulated whole and the strain
scan is vectorised; larger lattices are processed in row blocks (bounded memory)."""
_BLOCK = 1 << 18


def _phase_blocks(Nx, Ny):
    """Phase factors 4 sin^2(k.R_q/2), shape (3, n_block), over blocks of m1 rows (k = 0 left out).

    Bounded memory for any lattice: each block holds about 2^18 wave vectors.
    """
    rows = max(1, _BLOCK // Ny)
    m2 = np.arange(Ny)
    f2 = 4.0 * np.sin(np.pi * m2 / Ny) ** 2
    for r0 in range(0, Nx, rows):
        m1 = np.arange(r0, min(Nx, r0 + rows))
        f1 = 4.0 * np.sin(np.pi * m1 / Nx) ** 2
        f3 = 4.0 * np.sin(np.pi * (m2[None, :] / Ny - m1[:, None] / Nx)) ** 2
        P = np.stack([np.repeat(f1, Ny), np.tile(f2, m1.size), f3.ravel()])
        if r0 == 0:
            P = P[:, 1:]  # k = 0
        yield P


def _min_blocked(mod, g, h, Nx, Ny):
    K = _blocks(mod, g, h)[0]
    best = np.inf
    for P in _phase_blocks(Nx, Ny):
        L = K.T @ P
        wm, _ = eig2x2().omega2_pm(L[0], L[1], L[2])
        best = min(best, float(wm.min()))
    return best


def min_omega2(Nx, Ny, gamma, h=None, potential="hertz", factors=None):
    """min over k != 0 of omega_-^2 on the Nx x Ny lattice (Fig. 2a).

    Parameters
    ----------
    gamma : float or 1-D array_like

    Returns
    -------
    float or ndarray, shape of ``gamma``
    """
    Nx = check_int("Nx", Nx)
    Ny = check_int("Ny", Ny)
    if Nx * Ny < 2:
        raise ParameterError("N", "the lattice needs at least 2 particles (Nx * Ny >= 2)")
    mod, h = resolve(potential, h)
    check_gamma(gamma)
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    if factors is None and Nx * Ny > SMALL_LATTICE:
        out = np.array([_min_blocked(mod, x, h, Nx, Ny) for x in g])
    else:
        P = lattice_phase_factors(Nx, Ny) if factors is None else factors
        out = np.empty(g.size)
        step = max(1, 4_000_000 // P.shape[1])  # strains per vectorised chunk
        for i in range(0, g.size, step):
            K = _blocks(mod, g[i:i + step], h)
            L = np.einsum("gqe,qn->gen", K, P)
            wm, _ = eig2x2().omega2_pm(L[:, 0], L[:, 1], L[:, 2])
            out[i:i + step] = wm.min(axis=1)
    return float(out[0]) if np.ndim(gamma) == 0 else out


def _bracket(Nx, Ny, h, potential, f):
    """(lo, hi) with f(lo) > 0 > f(hi), the first sign change of f(gamma) = min omega_-^2.

    Small lattices: a vectorised scan over [0, GAMMA_SCAN_MAX]. Large ones: from
    the continuum gamma_c, which bounds the lattice's from below (the lattice
    samples a subset of the continuum's k), stepping up geometrically; a scan if
    that fails.
    """
    if Nx * Ny > SMALL_LATTICE:
        try:
            g0 = gamma_c_continuum(h, potential).gamma_c
        except ParameterError:
            g0 = None
        if g0 is not None and f(g0 * (1 - 1e-9)) > 0:
            lo, step = g0 * (1 - 1e-9), 1e-6 * g0
            while step < GAMMA_SCAN_MAX:
                hi = lo + step
                if f(hi) < 0:
                    return lo, hi
                lo, step = hi, 2 * step
    grid = np.linspace(0.0, GAMMA_SCAN_MAX, 1201 if Nx * Ny <= SMALL_LATTICE else 121)
    vals = min_omega2(Nx, Ny, grid, h, potential)
    neg = np.nonzero(vals < 0)[0]
    if neg.size == 0:
        raise ParameterError("h", f"no yield point found for gamma in [0, {GAMMA_SCAN_MAX}] (h = {h!r}, {Nx} x {Ny})")
    if neg[0] == 0:
        raise ParameterError("h", f"the unsheared crystal is already unstable (h = {h!r})")
    return grid[neg[0] - 1], grid[neg[0]]


def gamma_c_lattice(h=None, Nx=6, Ny=None, potential="hertz", xtol=1e-15) -> LatticeYield:
    """Finite-size yield strain of an Nx x Ny periodic lattice, with the soft k.

    Parameters
    ----------
    h : float
    Nx, Ny : int
        ``Ny`` defaults to ``Nx``.
    potential : str

    Returns
    -------
    LatticeYield

    Notes
    -----
    Memory is bounded for any lattice (row blocks beyond ``SMALL_LATTICE`` k-points);
    a 4000 x 4000 lattice takes some 10 s (about 50 minimum evaluations).
    """
    Nx = check_int("Nx", Nx)
    Ny = Nx if Ny is None else check_int("Ny", Ny)
    if Nx * Ny < 2:
        raise ParameterError("N", "the lattice needs at least 2 particles (Nx * Ny >= 2)")
    check_positive("xtol", xtol)
    mod, h = resolve(potential, h)
    small = Nx * Ny <= SMALL_LATTICE
    P = lattice_phase_factors(Nx, Ny) if small else None

    def f(x):
        return min_omega2(Nx, Ny, x, h, potential, P)

    lo, hi = _bracket(Nx, Ny, h, potential, f)
    from scipy.optimize import brentq  # imported here: keeps the CLI start fast

    g = brentq(f, lo, hi, xtol=xtol, rtol=4 * np.finfo(float).eps)
    # the soft wave vectors: all k with omega_-^2 at the minimum
    K = _blocks(mod, g, h)[0]
    kvec, wms, wps = [], [], []
    b = reciprocal_vectors(g, h)
    offset = 0
    blocks = [P] if small else _phase_blocks(Nx, Ny)
    for Pb in blocks:
        L = K.T @ Pb
        wm, wp = eig2x2().omega2_pm(L[0], L[1], L[2])
        wms.append(wm)
        wps.append(float(np.max(np.abs(wp))))
        idx = np.arange(offset, offset + Pb.shape[1]) + 1  # + 1: k = 0 is left out
        offset += Pb.shape[1]
        keep = wm <= wm.min() + 1e-9 * wps[-1] + 1e-300
        m1, m2 = np.divmod(idx[keep], Ny)
        m1 = np.where(2 * m1 > Nx, m1 - Nx, m1)  # fold into the cell centred on k = 0,
        m2 = np.where(2 * m2 > Ny, m2 - Ny, m2)  # so that k and -k share one polar angle
        kvec.append(np.outer(m1 / Nx, b[0]) + np.outer(m2 / Ny, b[1]))
        wms[-1] = (wm[keep], kvec[-1])
    wmin = min(float(w.min()) for w, _ in wms)
    tol = 1e-9 * max(wps)
    kvec = np.concatenate([kk[w <= wmin + tol] for w, kk in wms])
    theta = np.mod(np.arctan2(kvec[:, 1], kvec[:, 0]), np.pi)
    return LatticeYield(h=float(h), Nx=Nx, Ny=Ny, potential=str(potential), gamma_c=float(g), k_soft=kvec, theta_soft=theta)


def inset_scaling(h=None, Nx=6, Ny=None, dgamma=None, potential="hertz"):
    """min omega_-^2 against Delta_gamma = gamma_c - gamma (Fig. 2a inset).

    Returns
    -------
    dict
        ``dgamma`` (n,), ``min_omega2`` (n,), ``exponent`` (log-log slope, 1 in the paper),
        ``gamma_c`` (the lattice's).
    """
    y = gamma_c_lattice(h, Nx, Ny, potential)
    dg = np.logspace(-8, -4, 9) if dgamma is None else np.asarray(check_positive("dgamma", dgamma), dtype=float)
    w = min_omega2(y.Nx, y.Ny, y.gamma_c - dg, y.h, potential)
    slope = np.polyfit(np.log(dg), np.log(w), 1)[0]
    return {"dgamma": dg, "min_omega2": w, "exponent": float(slope), "gamma_c": y.gamma_c}


@dataclass(frozen=True)
class ContinuumYield:
    """Continuum yield point: gamma_c and theta_c (radians, in (0, pi))."""

    h: float
    potential: str
    gamma_c: float
    theta_c: float
    precise: object = None  # (gamma_c, theta_c) as mpmath numbers with precise=True


def _det_terms(al, t):
    a0, a2c, a2s, a4c, a4s = al
    c2, s2, c4, s4 = np.cos(2 * t), np.sin(2 * t), np.cos(4 * t), np.sin(4 * t)
    F = a0 + a2c * c2 + a2s * s2 + a4c * c4 + a4s * s4
    Ft = -2 * a2c * s2 + 2 * a2s * c2 - 4 * a4c * s4 + 4 * a4s * c4
    Ftt = -4 * a2c * c2 - 4 * a2s * s2 - 16 * a4c * c4 - 16 * a4s * s4
    return F, Ft, Ftt


def _series_guess(potential, h):
    if series.table(potential) is None:
        return None
    return series.evaluate("gamma_c", h, potential), series.evaluate("theta_c", h, potential)


_THETA_GRID = np.linspace(0.0, np.pi, 721)[:-1]


def _scan_guess(mod, h):
    g = np.linspace(0.0, GAMMA_SCAN_MAX, 601)
    out = mod.alphas(g, h + 0 * g)
    al = np.array(out[:5])[:, :, None]
    F, _, _ = _det_terms(al, _THETA_GRID[None, :])
    fmin = F.min(axis=1)
    neg = np.nonzero(fmin < 0)[0]
    if neg.size == 0 or neg[0] == 0:
        raise ParameterError("h", f"no continuum yield point for gamma in [0, {GAMMA_SCAN_MAX}] (h = {h!r})")
    i = neg[0]
    j = np.argmin(F[i])
    return 0.5 * (g[i - 1] + g[i]), _THETA_GRID[j]


def gamma_c_continuum(h=None, potential="hertz", precise=False, digits=30) -> ContinuumYield:
    """Continuum gamma_c(h) and theta_c(h) from the generated quartic kernels.

    Parameters
    ----------
    h : float
    potential : str
    precise : bool
        Also solve with the mpmath kernels at ``digits`` digits (result in ``.precise``).

    Returns
    -------
    ContinuumYield
    """
    mod, h = resolve(potential, h)
    h = float(h)
    guess = _series_guess(potential, h) if isinstance(potential, str) else None
    if guess is None or not np.all(np.isfinite(guess)):
        guess = _scan_guess(mod, h)
    g, t = (float(x) for x in guess)
    for _ in range(60):
        al = mod.alphas(g, h)
        F, Ft, Ftt = _det_terms(al[:5], t)
        Fg, Ftg, _ = _det_terms(al[5:], t)
        J = np.array([[Fg, Ft], [Ftg, Ftt]])
        try:
            step = np.linalg.solve(J, [F, Ft])
        except np.linalg.LinAlgError:
            break
        g -= step[0]
        t -= step[1]
        if abs(step[0]) <= 4e-16 * max(abs(g), 1e-300) and abs(step[1]) <= 4e-16:
            break
    t = float(np.mod(t, np.pi))
    # keep only a minimum of det over theta
    al = mod.alphas(g, h)[:5]
    Fgrid, _, _ = _det_terms(al, _THETA_GRID)
    scale = sum(abs(x) for x in al)
    if Fgrid.min() < -1e-9 * scale or not np.isfinite(g):
        g_scan, _ = _scan_guess(mod, h)
        opened = [q + 1 for q, gap in enumerate(mod.gaps(g_scan, h)) if gap <= 0.01 * abs(h)]
        if opened:
            raise ParameterError(
                "potential",
                f"{mod.NAME} has no smooth continuum yield point at h = {h!r}: det Lambda_2 jumps below 0 near "
                f"gamma = {g_scan:.6g}, where bond {opened[0]} opens (the contact does not soften)",
            )
        raise ParameterError("h", f"continuum yield solve did not converge to the minimum of det Lambda_2 (h = {h!r})")
    precise_val = None
    if precise:
        digits = check_int("digits", digits, minimum=5)
        precise_val = _precise(potential, h, g, t, digits)
    return ContinuumYield(h=h, potential=str(potential), gamma_c=float(g), theta_c=t, precise=precise_val)


def _precise(potential, h, g0, t0, digits):
    import mpmath as mp

    mm = load(potential, "mpmath")
    with mp.workdps(digits + 20):
        hh = mp.mpf(h)

        def eqs(t, g):
            a0, a2c, a2s, a4c, a4s = mm.alphas(g, hh)[:5]
            F = a0 + a2c * mp.cos(2 * t) + a2s * mp.sin(2 * t) + a4c * mp.cos(4 * t) + a4s * mp.sin(4 * t)
            Ft = -2 * a2c * mp.sin(2 * t) + 2 * a2s * mp.cos(2 * t) - 4 * a4c * mp.sin(4 * t) + 4 * a4s * mp.cos(4 * t)
            return F, Ft

        sol = mp.findroot(eqs, (mp.mpf(t0), mp.mpf(g0)), tol=mp.mpf(10) ** (-(2 * digits)))
        return (+sol[1], +sol[0])
