r"""The continuum (long-wave) yield strain of any model, with its error bound (eqmain:lambda_0).

gamma_c is the first strain on the loading path (gamma > 0 for the positive
sense, < 0 for the negative) at which E(gamma) = min_u lambda_min(Lambda_2(u))
vanishes (:mod:`~yieldphonon.numeric.longwave`); u_c is the minimiser (theta_c
in 2D, eqmain:lambda_theta_0).

How it works
------------
1. *Bracket from the physics.* E is evaluated, vectorised, on a grid of
   strains that is geometric from 1e-14 gamma_max (so h = 1e-12 is resolved)
   and linear up to gamma_max; the first sign change brackets gamma_c, and a
   crystal with E(0) <= 0 is unstable at rest. No sign change: no long-wave
   yield on the path (:class:`~yieldphonon.errors.NoYieldError`).
2. *Root.* :func:`scipy.optimize.brentq` on E with the direction polished by
   Newton's method on the sphere at every step; the root cannot leave the
   bracket, so it is never the mirror root of the other shear sense and E
   changes sign across it by construction.
3. *Contact loss.* If a bond crosses its cutoff inside the final bracket,
   the "softening" is a jump of its stiffness (Hooke, alpha <= 1): refused.
4. *Error bound.* A first-order bound on the float64 error of E at the root
   (rounding of the eigenvalue, and of every bond gap propagated through the
   pair kernel) divided by |dE/dgamma| (analytic, Hellmann-Feynman) bounds
   the error of gamma_c. Where it exceeds ``rtol`` (small h: the gap of the
   bond that nearly opens is h^3-small and costs digits), or with
   ``precise=True``, the root is refined with mpmath at the digits needed
   (:func:`~yieldphonon.numeric.yield_precise.refine_precise`), using the same geometry code on the model's
   exact definition and the generated mpmath pair kernels.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.errors import ConvergenceError, NoYieldError, ParameterError, check_int, check_positive
from yieldphonon.numeric.dynmat import dgamma_omega2, state
from yieldphonon.numeric.eigen import KERNEL_ULPS, eigvalsh
from yieldphonon.numeric.geometry import EPS, bond_arrays, bond_blocks, gap_error, geometry, scan_strains
from yieldphonon.numeric.longwave import min_over_sphere, soft_direction, sphere_grid

__all__ = ["ContinuumYield", "continuum_yield", "ellipticity", "UnstableAtRest"]


class UnstableAtRest(NoYieldError):
    """The unsheared crystal is already unstable (``.mode`` describes the most unstable long wave)."""

    def __init__(self, name, message, mode=None):
        super().__init__(name, message)
        self.mode = mode


@dataclass(frozen=True)
class ContinuumYield:
    """The continuum yield point of a model.

    Attributes
    ----------
    model : Model
    gamma_c : float
        Signed yield strain (negative for the negative loading sense).
    u_c : ndarray, shape (dim,)
        Unit soft direction of k (lab frame).
    theta_c : float or None
        2D: the polar angle of u_c in [0, pi) radians.
    polarisation : ndarray, shape (dim,)
        Soft eigenvector of Lambda_2(u_c) at gamma_c.
    error : float
        Bound on the relative error of gamma_c.
    method : str
        ``"float64"`` or ``"mpmath (N digits)"``.
    precise : tuple or None
        (gamma_c, u_c) as mpmath numbers when refined.
    dgamma_E : float
        dE/dgamma at gamma_c (d_gamma Omega_2 along u_c), for error propagation.
    seconds : float
    """

    model: object
    gamma_c: float
    u_c: np.ndarray
    theta_c: float | None
    polarisation: np.ndarray
    error: float
    method: str
    precise: tuple | None
    dgamma_E: float
    seconds: float

    @property
    def h(self):
        return self.model.h

    def summary(self) -> dict:
        """JSON-ready summary."""
        return {"gamma_c": self.gamma_c, "theta_c": self.theta_c, "soft_direction": self.u_c.tolist(),
                "polarisation": self.polarisation.tolist(), "relative_error": self.error, "method": self.method}


def ellipticity(model, gamma, n_grid=None, polish=False):
    """E(gamma) = min_u lambda_min(Lambda_2(u)), shape (n_gamma,) for ``gamma`` (1-D).

    ``polish=False``: the sphere grid only (vectorised; an upper bound of E);
    ``polish=True``: the grid minima polished by Newton's method (exact E).
    """
    ba = bond_arrays(model)
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    if polish:
        return np.array([_E(ba, float(x))[0] for x in g])
    R, _, _, _ = geometry(ba, g)  # (ng, nb, d)
    K = bond_blocks(ba, g)  # (ng, nb, d, d)
    T = np.einsum("gbj,gbl,gbik->gjlik", R, R, K)
    U = sphere_grid(model.dim, n_grid)
    L = np.einsum("uj,ul,gjlik->guik", U, U, T)
    return eigvalsh(L)[..., 0].min(axis=1)


def _E(ba, gamma, u0=None):
    """(E, SoftDirection, State) at one strain: the grid min (or ``u0``) polished."""
    st = state(ba, gamma)
    if u0 is None:
        sd = min_over_sphere(st.T)
    else:
        sd = soft_direction(st.T, u0)
        glob = min_over_sphere(st.T, polish=1)
        if glob.value < sd.value - 1e-12 * abs(sd.eigenvalues[-1]):
            sd = glob
    return sd.value, sd, st


def _bracket(model):
    s = model.sense
    grid = scan_strains(model)
    E = ellipticity(model, s * grid)
    scale = float(np.max(np.abs(E)))
    if not E[0] > 1e-12 * scale:
        raise _unstable_at_rest(model)
    neg = np.nonzero(E <= 0)[0]
    if neg.size == 0:
        raise NoYieldError("gamma", f"no long-wave softening of {model.label} for |gamma| <= {model.gamma_max:g} "
                                    f"(min over directions of lambda_min(Lambda_2) stays > 0)")
    return s * grid, int(neg[0])


def _unstable_at_rest(model):
    ba = bond_arrays(model)
    st = state(ba, 0.0)
    sd = min_over_sphere(st.T)
    mode = {"k_direction": sd.u.tolist(), "polarisation": sd.polarisation.tolist(), "lambda_min": sd.value}
    return UnstableAtRest("lattice", f"{model.label} is unstable at rest: lambda_min(Lambda_2) = {sd.value:.4g} "
                                     f"along u = {np.round(sd.u, 6).tolist()} (polarisation "
                                     f"{np.round(sd.polarisation, 6).tolist()})", mode)


def _error_bound(ba, st, sd, dE):
    """Relative error bound of gamma_c from the float64 errors at the root.

    How it works: a rounding error delta xi_b in the gap of bond b acts like a
    strain error delta xi_b / |d xi_b / d gamma| on that bond alone, so it moves
    the root by at most that times the bond's share of dE/dgamma; with
    c_b = (dE/d xi_b)(d xi_b/d gamma) the shares add up to
    C = (sum |c_b| + |c_geo|) / |dE/dgamma| (c_geo: the rest of dE/dgamma),
    so delta gamma <= C max_b delta gamma_b + delta E_rounding / |dE/dgamma|.
    This stays valid when the gap of the bond that nearly opens (h^3-small at
    small h) is below its own rounding: the root is pinned by that bond's
    geometry, linear in gamma, not by its stiffness.
    """
    u, v = sd.u, sd.polarisation
    R, r, g = st.R, st.r, st.gamma
    lam_max = abs(float(sd.eigenvalues[-1]))
    s_ = np.sqrt(1 + g * (ba.lin + g * ba.quad))
    dxi_dg = -ba.a * ba.norm * (ba.lin + 2 * ba.quad * g) / (2 * s_)
    dxi = gap_error(ba, g)
    _, dphi, ddphi, dddphi = ba.pair(st.xi)
    nu = R / r[:, None]
    # dK/dr at fixed direction, projected on the soft polarisation
    a_r = dddphi - ddphi / r + dphi / r**2
    t_r = ddphi / r - dphi / r**2
    vKv_r = a_r * (nu @ v) ** 2 + t_r
    dE_dxi = -((R @ u) ** 2) * vKv_r
    c = dE_dxi * dxi_dg
    with np.errstate(divide="ignore", invalid="ignore"):
        dg_b = np.where(dxi_dg != 0, dxi / np.abs(dxi_dg), 0.0)
        static = np.where(dxi_dg == 0, np.abs(dE_dxi) * dxi, 0.0)  # gaps that do not move with gamma: noise in E
    c_geo = dE - float(np.sum(c))
    C = (float(np.sum(np.abs(c))) + abs(c_geo)) / max(abs(dE), 1e-300)
    mu2 = (R @ u) ** 2
    err_E = KERNEL_ULPS * EPS * lam_max + (len(r) + 4) * EPS * float(np.sum(mu2 * np.abs(st.K).max(axis=(1, 2))))
    err_E += float(np.sum(static))
    dg = C * float(np.max(dg_b, initial=0.0)) + err_E / max(abs(dE), 1e-300) + 4 * EPS * abs(g)
    return dg / abs(g)


def continuum_yield(model, *, rtol=1e-12, precise=None, digits=None) -> ContinuumYield:
    """The continuum yield strain (cached per model and options; see :func:`_continuum_yield`)."""
    return _continuum_yield_cached(model, float(rtol) if isinstance(rtol, (int, float)) else rtol, precise, digits)


@lru_cache(maxsize=256)
def _continuum_yield_cached(model, rtol, precise, digits):
    return _continuum_yield(model, rtol=rtol, precise=precise, digits=digits)


def _continuum_yield(model, *, rtol=1e-12, precise=None, digits=None) -> ContinuumYield:
    """The continuum yield strain gamma_c, the soft direction u_c and a bound on the error of gamma_c.

    Parameters
    ----------
    model : Model
    rtol : float
        Relative accuracy wanted for gamma_c; where the float64 bound exceeds it
        the root is refined with mpmath (unless ``precise=False``).
    precise : bool or None
        True: always refine with mpmath (to ``digits``); False: never (the bound
        is reported as it is); None: as ``rtol`` requires.
    digits : int, optional
        Decimal digits of the refined root (default: what ``rtol`` needs, at least 30).

    Returns
    -------
    ContinuumYield

    Raises
    ------
    UnstableAtRest, NoYieldError
        The crystal is unstable unsheared / does not soften on the path.

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> c = continuum_yield(Model("triangular", "hertz", h=0.05))
    >>> round(c.gamma_c, 10), round(c.theta_c / 3.141592653589793, 6)
    (0.1114067326, 0.531003)
    """
    t0 = time.perf_counter()
    check_positive("rtol", rtol)
    if not rtol < 1:
        raise ParameterError("rtol", f"must be in (0, 1), got {rtol!r}")
    if digits is not None:
        digits = check_int("digits", digits, minimum=16, maximum=400)
    ba = bond_arrays(model)
    grid, i = _bracket(model)
    from scipy.optimize import brentq

    cache = {}

    def f(g):
        if g not in cache:
            u0 = cache.get("u")
            val, sd, st = _E(ba, g, u0)
            cache[g] = (val, sd, st)
            cache["u"] = sd.u
        return cache[g][0]

    # the grid's E is an upper bound (a minimum over grid directions): where the polished minimum is already
    # <= 0 at the last positive grid point, step back along the grid to the last strain where it is > 0
    j = i - 1
    while j > 0 and not f(grid[j]) > 0:
        j -= 1
    if not f(grid[j]) > 0:
        raise _unstable_at_rest(model)
    lo, hi = grid[j], grid[j + 1]
    if not f(hi) <= 0:
        # the grid saw a sign change the polished minimum does not: walk up
        g = hi
        while abs(g) < model.gamma_max and not f(g) <= 0:
            g = hi + 2 * (g - lo) if g != hi else hi + (hi - lo)
            g = math.copysign(min(abs(g), model.gamma_max), g)
        if not f(g) <= 0:
            raise ConvergenceError("continuum yield", f"no sign change of E confirmed on [{lo:.6g}, {g:.6g}]")
        hi = g
    try:
        g_c = brentq(f, lo, hi, xtol=1e-300, rtol=4 * EPS, maxiter=200)
    except (RuntimeError, ValueError) as exc:
        raise ConvergenceError("continuum yield (brentq on min_u lambda_min)", f"bracket [{lo:.17g}, {hi:.17g}]: {exc}") from None
    _, sd, st = _E(ba, g_c, cache.get("u"))
    dE = float(dgamma_omega2(st, sd.u))
    err = _error_bound(ba, st, sd, dE)
    theta = None if model.dim != 2 else float(np.mod(np.arctan2(sd.u[1], sd.u[0]), np.pi))
    res = ContinuumYield(model=model, gamma_c=float(g_c), u_c=sd.u, theta_c=theta, polarisation=sd.polarisation,
                         error=float(err), method="float64", precise=None, dgamma_E=dE,
                         seconds=time.perf_counter() - t0)
    if precise or (precise is None and err > rtol):
        need = digits or max(30, int(math.ceil(math.log10(max(err, 1e-300) / (EPS * rtol)))) + 16)
        need = max(need, _contact_digits(model))
        if need > 400:
            a = float(model.potential.exponent)
            raise NoYieldError("h", f"the long-wave yield point of {model.label} lies within h^(1 + 1/(alpha - 1)) = "
                                    f"1e{-_contact_digits(model) + 20} of the opening of a contact (alpha = {a:g}): "
                                    "beyond 400 digits; use a larger h or the h-series (yieldphonon series)")
        # bracket: the float64 root widened by 100 times its bound, inside the polished bracket; else that bracket
        w = max(100 * err, 1e-10) * abs(g_c)
        near = (max(abs(lo), abs(g_c) - w), min(abs(hi), abs(g_c) + w))
        try:
            res = _refine(res, need, bracket=(model.sense * near[0], model.sense * near[1]))
        except ConvergenceError:
            res = _refine(res, need, bracket=(lo, hi))
        return ContinuumYield(**{**res.__dict__, "seconds": time.perf_counter() - t0})
    if err > rtol:  # precise=False: the bound says how rough the root is
        return res
    # a jump of a bond's stiffness where it crosses its cutoff (alpha <= 1), not a softening: just below the
    # root E stays a finite fraction of its value at rest however close one gets, while a softening, however
    # abrupt (E ~ delta^(alpha-1) for alpha -> 1), falls as the distance delta shrinks
    E0 = float(ellipticity(model, [0.0])[0])
    near = [_E(ba, g_c - model.sense * f * abs(g_c), sd.u)[0] for f in (1e-6, 1e-12)]
    if near[0] > 1e-3 * E0 and near[1] > 0.9 * near[0]:
        w = 1e-6 * abs(g_c)
        x_lo, x_hi = geometry(ba, g_c - model.sense * w)[2], geometry(ba, g_c + model.sense * w)[2]
        cross = np.nonzero(np.sign(x_lo) != np.sign(x_hi))[0]
        which = f"the bond n = {model.bonds.n[cross[0]].tolist()} crosses the cutoff" if cross.size else "a bond opens"
        raise NoYieldError("potential", f"{model.potential.name} has no smooth long-wave yield point on {model.label}: "
                                        f"lambda_min(Lambda_2) jumps below 0 at gamma = {g_c:.6g}, where {which} "
                                        f"(the contact does not soften)")
    return res


def _contact_digits(model):
    """Digits needed to resolve the overlap of the bond that nearly opens at yield, ~ h^(1 + 1/(alpha - 1)) (contacts)."""
    pot = model.potential
    if not (pot.is_contact and pot.exponent is not None and pot.exponent > 1 and 0 < model.h < 1):
        return 0
    beta = 1 / float(pot.exponent - 1)
    return int(math.ceil((1 + beta) * -math.log10(model.h))) + 20


def _refine(cy, digits, bracket=None):
    from yieldphonon.numeric.yield_precise import refine_precise

    return refine_precise(cy, digits, bracket)
