"""Athermal quasistatic (AQS) shear of the periodic crystal (issue 5, Fig. 2b).

The embedded DEM engine: no LAMMPS, seconds per run, any pair potential of the
numeric core (Hertz by default, ``Σ (2/5) κ δ^{5/2}``; also WCA, Hooke,
power laws). Each strain step maps the current configuration affinely into the
sheared box (fractional coordinates fixed, box tilt ``xy → xy + Δγ L_y``) and
minimises the pair energy with SciPy's ``trust-exact`` (analytic gradient and
Hessian, eqmain:Kpq blocks, from the generated ``pair(r)`` kernel), holding
particle 0 fixed to remove the two translation zero modes. Units
d = m = κ = 1; stress ``σ_xy = −P_xy`` (see :mod:`yieldphonon.numeric.dem.common`).

How the drop is detected
------------------------
Below the yield point the perfect, affinely sheared lattice is an exact
stationary point (every particle is an inversion centre, so all forces
cancel) and its minimum: the seeded ``1e-8 d`` initial displacements relax away
and the state stays *on the lattice branch*, where σ_xy equals eqmain:stress
(:func:`yieldphonon.numeric.stress.sigma_xy`).
Past γc the same lattice is still stationary but a saddle, and a minimiser
started on it (zero gradient up to rounding) has nothing to push it off. So
after every minimisation the engine diagonalises the Hessian of the relaxed
state (70 × 70 for 36 particles) and, if its lowest eigenvalue is below
``-neg_tol``, displaces the state along that eigenvector (the sign of lower
energy) and minimises again, until the relaxed state is a true minimum. This
makes the detection independent of the perturbation's size and of the
minimiser's tolerance. A step *leaves the branch* when the relaxed state
differs from the affinely mapped previous state by more than ``branch_tol``
(a non-affine rearrangement; on the branch the difference is rounding); the
first such step is then bisected from the last stable state until the bracket
is narrower than ``gamma_tol``. ``gamma_drop`` is the stable end of that
bracket and ``sigma_before_drop`` its stress; the other end's relaxed state
(the one after the plastic event) is recorded next, and plain steps resume.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
from scipy.optimize import minimize

from yieldphonon.errors import ParameterError, check_finite, check_int, check_positive
from yieldphonon.numeric._checks import resolve
from yieldphonon.numeric.dem.common import (
    Box,
    DemResult,
    contact_count,
    lattice_box,
    lattice_positions,
    pair_energy,
    pair_gradient,
    pair_hessian,
    pair_sigma_xy,
    wrap,
)
from yieldphonon.numeric.yielding import gamma_c_lattice

__all__ = ["run_aqs", "relax", "default_gamma_end"]


def default_gamma_end(h=None, Nx: int = 6, Ny: int | None = None, potential: str = "hertz") -> float:
    """``1.25 γc``, with γc the finite-size yield strain of the numeric core.

    :func:`yieldphonon.numeric.yielding.gamma_c_lattice` of the ``N_x × N_y``
    lattice (``h`` None: the potential's default spacing); for Hertz at small h
    this is about ``1.25 × (4/√3) h``, past the paper's leading-order yield strain.
    """
    return 1.25 * gamma_c_lattice(h, Nx, Ny, potential).gamma_c


def _shear_to(pos: np.ndarray, box: Box, gamma_new: float, h: float, Nx: int, Ny: int):
    """Affine map into the box at ``gamma_new`` keeping fractional coordinates."""
    new_box = lattice_box(h, Nx, Ny, gamma_new)
    frac = np.linalg.solve(box.matrix, pos.T).T
    return frac @ new_box.matrix.T, new_box


def relax(
    pos: np.ndarray,
    box: Box,
    *,
    potential: str = "hertz",
    gtol: float = 1e-13,
    neg_tol: float = 1e-10,
    push: float = 1e-2,
    max_restarts: int = 50,
):
    """Minimise the pair energy at a fixed box, escaping saddles.

    Parameters
    ----------
    pos : ndarray, shape (N, 2)
        Starting positions (lab frame).
    box : Box
    potential : str
        Pair potential (:func:`yieldphonon.numeric.kernels.load`).
    gtol : float
        Gradient tolerance of ``scipy.optimize.minimize(method="trust-exact")``.
    neg_tol : float
        A relaxed state whose lowest Hessian eigenvalue (particle 0 held fixed) is
        below ``-neg_tol`` is a saddle: it is displaced along that eigenvector by
        ``push`` (Euclidean norm) and minimised again.
    push : float
    max_restarts : int

    Returns
    -------
    pos : ndarray, shape (N, 2)
        Relaxed positions, wrapped into the box.
    info : dict
        ``iterations`` (minimiser iterations, summed), ``restarts`` (saddle
        escapes), ``lam_min`` (lowest Hessian eigenvalue at the result).
    """
    n = pos.shape[0]
    p0 = pos[0].copy()

    def full(x):
        return np.vstack([p0, x.reshape(n - 1, 2)])

    def fun(x):
        return pair_energy(full(x), box, potential)

    def jac(x):
        return pair_gradient(full(x), box, potential)[1:].ravel()

    def hess(x):
        return pair_hessian(full(x), box, potential)[2:, 2:]

    x = pos[1:].ravel().copy()
    iters = 0
    restarts = 0
    while True:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = minimize(fun, x, jac=jac, hess=hess, method="trust-exact", options={"gtol": gtol, "maxiter": 2000})
        x = res.x
        iters += int(res.nit)
        w, v = np.linalg.eigh(hess(x))
        if w[0] >= -neg_tol or restarts >= max_restarts:
            break
        restarts += 1
        step = push * v[:, 0]
        x = x + step if fun(x + step) <= fun(x - step) else x - step
    return wrap(full(x), box), {"iterations": iters, "restarts": restarts, "lam_min": float(w[0])}


def _nonaffine(a: np.ndarray, b: np.ndarray, box: Box) -> float:
    """Largest displacement between two configurations, modulo box vectors and a translation."""
    d = a - b
    frac = np.linalg.solve(box.matrix, d.T).T
    frac -= np.round(frac)
    d = frac @ box.matrix.T
    d -= d.mean(axis=0)
    return float(np.max(np.hypot(d[:, 0], d[:, 1])))


def run_aqs(
    h: float | None = None,
    N: int = 6,
    gamma_start: float | None = None,
    gamma_end: float | None = None,
    *,
    Ny: int | None = None,
    dgamma: float = 1e-3,
    gamma_tol: float = 1e-8,
    noise: float = 1e-8,
    branch_tol: float = 1e-6,
    seed: int = 0,
    progress: bool = False,
    potential: str = "hertz",
) -> DemResult:
    """Quasistatic shear from ``gamma_start`` to ``gamma_end`` (engine ``"aqs"``).

    Parameters
    ----------
    h : float, optional
        Overlap parameter; spacing ``a = (1 − h) d``. Validated by
        :func:`yieldphonon.numeric._checks.resolve`: ``0 < h < 1`` for contact
        potentials (required), the potential's ``DEFAULT_H`` when None (WCA).
    N : int
        ``N_x`` (and ``N_y`` unless given); the paper uses 6.
    gamma_start : float, optional
        Initial strain; the run starts from the affinely sheared perfect lattice
        there plus seeded random displacements of amplitude ``noise``. Default 0.
    gamma_end : float, optional
        Final strain; default :func:`default_gamma_end`.
    Ny : int, optional
    dgamma : float
        Plain strain step.
    gamma_tol : float
        Width to which the first departure from the lattice branch is bisected.
    noise : float
        Amplitude (in d) of the uniform random initial displacements in
        ``[−noise, noise]²``.
    branch_tol : float
        Non-affine displacement (in d) that marks a departure from the branch.
    seed : int
        Seed of ``numpy.random.default_rng`` for the displacements.
    progress : bool
        Show a tqdm bar on stderr (needs the optional ``tqdm``).
    potential : str
        Pair potential: ``"hertz"``, ``"wca"``, ``"hooke"`` or ``"powerlaw:ALPHA"``.

    Returns
    -------
    DemResult
        ``energy`` is the pair energy of ``potential``; ``steps`` counts energy
        minimisations; ``meta`` holds the parameters, the
        number of saddle escapes and ``lam_min_before_drop`` (lowest Hessian
        eigenvalue at ``gamma_drop``, ≥ 0 and → 0 as ``gamma_tol`` → 0).

    Notes
    -----
    The algorithm and the drop detection are described in the module docstring.
    """
    h = float(resolve(potential, h)[1])
    Nx = check_int("N", N, minimum=3)
    Ny = Nx if Ny is None else check_int("Ny", Ny, minimum=3)
    g0 = 0.0 if gamma_start is None else float(check_finite("gamma_start", gamma_start))
    if gamma_end is None:
        g1 = default_gamma_end(h, Nx, Ny, potential)
    else:
        g1 = float(check_finite("gamma_end", gamma_end))
    if not g1 > g0:
        raise ParameterError("gamma_end", f"must be > gamma_start = {g0:g}, got {g1!r}")
    check_positive("dgamma", dgamma)
    check_positive("gamma_tol", gamma_tol)
    if not (np.isfinite(noise) and noise >= 0):
        raise ParameterError("noise", f"must be finite and >= 0, got {noise!r}")

    t_start = time.perf_counter()
    rng = np.random.default_rng(seed)
    box = lattice_box(h, Nx, Ny, g0)
    pos = lattice_positions(h, Nx, Ny, g0) + rng.uniform(-noise, noise, size=(Nx * Ny, 2))
    pos, info = relax(pos, box, potential=potential)
    n_min = 1
    restarts = info["restarts"]

    gam, sig, ene, con = [], [], [], []

    def record(g, p, b):
        gam.append(g)
        sig.append(pair_sigma_xy(p, b, potential))
        ene.append(pair_energy(p, b, potential))
        con.append(contact_count(p, b, potential))

    record(g0, pos, box)
    on_branch = _nonaffine(pos, lattice_positions(h, Nx, Ny, g0), box) < branch_tol
    gamma_drop = math.nan
    sigma_drop = math.nan
    lam_drop = math.nan

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=g1 - g0, desc="aqs", unit="strain", leave=False, bar_format="{l_bar}{bar}| {n:.4f}/{total:.4f}")

    g = g0
    while g < g1 - 1e-15:
        g_next = min(g + dgamma, g1)
        trial, tbox = _shear_to(pos, box, g_next, h, Nx, Ny)
        new, info = relax(trial, tbox, potential=potential)
        n_min += 1
        restarts += info["restarts"]
        if on_branch and _nonaffine(new, trial, tbox) > branch_tol:
            # bisect the departure from the lattice branch between g (stable) and g_next
            lo, pos_lo, box_lo, lam_lo = g, pos, box, math.nan
            hi, pos_hi, box_hi = g_next, new, tbox
            while hi - lo > gamma_tol:
                mid = 0.5 * (lo + hi)
                t_mid, b_mid = _shear_to(pos_lo, box_lo, mid, h, Nx, Ny)
                r_mid, info = relax(t_mid, b_mid, potential=potential)
                n_min += 1
                restarts += info["restarts"]
                if _nonaffine(r_mid, t_mid, b_mid) > branch_tol:
                    hi, pos_hi, box_hi = mid, r_mid, b_mid
                else:
                    lo, pos_lo, box_lo, lam_lo = mid, r_mid, b_mid, info["lam_min"]
                    record(lo, pos_lo, box_lo)
            gamma_drop, sigma_drop, lam_drop = lo, pair_sigma_xy(pos_lo, box_lo, potential), lam_lo
            on_branch = False
            record(hi, pos_hi, box_hi)
            if bar is not None:
                bar.update(hi - g)
            g, pos, box = hi, pos_hi, box_hi
            continue
        record(g_next, new, tbox)
        if bar is not None:
            bar.update(g_next - g)
        g, pos, box = g_next, new, tbox
    if bar is not None:
        bar.close()

    res = DemResult(
        gamma=np.array(gam),
        sigma_xy=np.array(sig),
        energy=np.array(ene),
        contacts=np.array(con),
        engine="aqs",
        steps=n_min,
        seconds=time.perf_counter() - t_start,
        gamma_drop=gamma_drop,
        sigma_before_drop=sigma_drop,
        meta={
            "potential": str(potential),
            "h": h,
            "Nx": Nx,
            "Ny": Ny,
            "gamma_start": g0,
            "gamma_end": g1,
            "dgamma": dgamma,
            "gamma_tol": gamma_tol,
            "noise": noise,
            "seed": seed,
            "saddle_escapes": restarts,
            "lam_min_before_drop": lam_drop,
        },
    )
    return res
