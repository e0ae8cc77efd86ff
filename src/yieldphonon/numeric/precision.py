"""Extended precision for omega_+-^2 near yield, and a float64 path that knows its accuracy.

The float64 kernels are backward stable: omega_-^2 carries an absolute error of
a few ulps of omega_+^2, i.e. a relative error ~ eps omega_+^2 / |omega_-^2|
(:func:`~yieldphonon.numeric.spectrum.relative_error_bound`). Near yield at small
k the ratio omega_-^2 / omega_+^2 falls like Delta_gamma, and below ~1e-10 float64
has lost the digits a user typically needs. Two remedies live here:

- :func:`omega2_precise` evaluates the same generated expressions with mpmath
  (``load(potential, "mpmath")``, the symbolic layer printed once for mpmath) at
  ``dps`` digits. With ``dgamma`` given, gamma = gamma_c - dgamma is formed in
  mpmath from the continuum gamma_c solved at ``dps`` digits, so a
  Delta_gamma of 1e-12 is not rounded away (in float64, gamma = gamma_c - dgamma
  alone costs ulp(gamma_c)/2 / dgamma ~ 7e-6 relative at 1e-12).
- :func:`omega2_checked` returns float64 values with the condition estimate,
  and where that estimate exceeds ``rtol`` it recomputes those points with the
  mpmath path (or warns / raises, as asked): never silent garbage, and never
  NaN for valid input.

np.longdouble does not help
---------------------------
The generated NumPy kernels accept np.longdouble arrays and compute in them, but
their constants are float64 (``numpy.sqrt(3)``, the rational exponents are
exact but sqrt(3) is rounded to 53 bits), and that rounding perturbs the
lattice geometry by ~1e-16 relative, which the near-yield cancellation amplifies
exactly as it amplifies float64 rounding. Measured at h = 0.05 along theta_c
(:mod:`yieldphonon.numeric.work_precision`): longdouble inputs give the same
relative error as float64 to within a factor 1-3 at every Delta_gamma, at ~3x
the cost. (Scalar longdouble inputs are even converted back to float by the
kernels' output shaping.) So no longdouble option is offered; use mpmath.
:func:`omega2_longdouble` exists only so that the work-precision report can show
this.

Units d = m = kappa = 1; k includes 2 pi.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.errors import ParameterError, check_finite, check_positive
from yieldphonon.numeric._checks import check_contacts, check_gamma, resolve
from yieldphonon.numeric.kernels import load
from yieldphonon.numeric.spectrum import KERNEL_ULPS, relative_error_bound  # noqa: F401  (KERNEL_ULPS re-exported)

EPS = np.finfo(float).eps

__all__ = [
    "CheckedOmega2",
    "PrecisionWarning",
    "condition_estimate",
    "gamma_c_precise",
    "omega2_checked",
    "omega2_longdouble",
    "omega2_precise",
]


class PrecisionWarning(UserWarning):
    """float64 cannot give the requested relative accuracy at some points."""


def _mpf(x):
    """An mpmath number from a float, int, str (decimal, read exactly) or mpf."""
    import mpmath as mp

    if isinstance(x, str):
        v = mp.mpf(x)
    elif isinstance(x, (mp.mpf,)):
        v = x
    else:
        v = mp.mpf(float(x)) if not isinstance(x, (int, np.integer)) else mp.mpf(int(x))
    if not mp.isfinite(v):
        raise ValueError(x)
    return v


def _as_checked_array(name, x):
    """Object or float ndarray of the input, after a finiteness check."""
    arr = np.asarray(x, dtype=object) if _has_strings_or_mp(x) else np.asarray(x, dtype=float)
    if arr.dtype == object:
        try:
            arr = np.vectorize(_mpf, otypes=[object])(arr) if arr.size else arr
        except (ValueError, TypeError):
            raise ParameterError(name, f"must be finite real numbers, got {x!r}") from None
    else:
        check_finite(name, arr)
    return arr


def _has_strings_or_mp(x):
    import mpmath as mp

    if isinstance(x, (str, mp.mpf)):
        return True
    if isinstance(x, np.ndarray):
        return x.dtype == object or x.dtype.kind in "US"
    if isinstance(x, (list, tuple)):
        return any(_has_strings_or_mp(v) for v in x)
    return False


@lru_cache(maxsize=64)
def _gamma_c_precise_cached(potential, h, dps):
    from yieldphonon.numeric.yielding import gamma_c_continuum

    c = gamma_c_continuum(h, potential, precise=True, digits=dps)
    return c.precise, c.gamma_c, c.theta_c


def gamma_c_precise(h=None, potential="hertz", dps=50):
    """Continuum (gamma_c, theta_c) as mpmath numbers accurate to ~``dps`` digits (cached).

    Solved with the generated mpmath kernels (:func:`~yieldphonon.numeric.yielding.gamma_c_continuum`
    with ``precise=True``) for the float64 value of ``h`` taken exactly.
    """
    _, h = resolve(potential, h)
    if not isinstance(potential, str):
        raise ParameterError("potential", "gamma_c_precise needs a potential name")
    dps = _check_dps(dps)
    (g, t), _, _ = _gamma_c_precise_cached(potential, float(h), dps)
    return g, t


def _check_dps(dps):
    from yieldphonon.errors import check_int

    dps = check_int("dps", dps, minimum=16)
    if dps > 1000:
        raise ParameterError("dps", f"must be an integer in [16, 1000], got {dps!r}")
    return dps


def _strain(gamma, dgamma, h, potential, dps):
    """gamma as an mpmath number (dgamma subtracted in mpmath from the dps-digit gamma_c)."""
    if (gamma is None) == (dgamma is None):
        raise ParameterError("gamma", "give exactly one of gamma and dgamma")
    if gamma is not None:
        try:
            return _mpf(gamma)
        except (ValueError, TypeError):
            raise ParameterError("gamma", f"must be a finite real number, got {gamma!r}") from None
    try:
        dg = _mpf(dgamma)
    except (ValueError, TypeError):
        raise ParameterError("dgamma", f"must be a finite number > 0 (distance to yield), got {dgamma!r}") from None
    if not dg > 0:
        raise ParameterError("dgamma", f"must be > 0 (distance to yield gamma_c - gamma), got {dgamma!r}")
    gc, _ = gamma_c_precise(h, potential, dps)
    return gc - dg


def omega2_precise(kx, ky, *, gamma=None, dgamma=None, h=None, potential="hertz", dps=50):
    """omega_-^2 and omega_+^2 with the generated mpmath kernels at ``dps`` digits.

    Parameters
    ----------
    kx, ky : float, str, mpmath.mpf or array_like of these
        Cartesian wave vector (1/d, 2 pi included); broadcast together. Floats are
        taken exactly (their binary value); decimal strings are read at ``dps`` digits.
    gamma : float, str or mpmath.mpf, optional
        Shear strain (may exceed gamma_c: omega_-^2 < 0 is returned as is).
    dgamma : float, str or mpmath.mpf, optional
        Delta_gamma = gamma_c - gamma > 0 from the continuum gamma_c at ``dps``
        digits; gamma is formed in mpmath. Exactly one of ``gamma``, ``dgamma``.
    h : float
        Overlap parameter (taken exactly); default from the potential (WCA).
    potential : str
    dps : int
        Decimal digits of the working precision (16 ... 1000).

    Returns
    -------
    (omega2_minus, omega2_plus) : mpmath.mpf, or object ndarrays of mpf with the broadcast shape
        Units kappa d^{alpha-1}/m. Relative accuracy of omega_-^2 ~
        10^-dps omega_+^2 / |omega_-^2| (the float64 analysis with eps = 10^-dps).

    Notes
    -----
    ~0.1-0.3 ms per point at 50 digits; for many points use :func:`omega2_checked`,
    which calls this only where float64 is not accurate enough.
    """
    import mpmath as mp

    mod, h = resolve(potential, h)
    dps = _check_dps(dps)
    KX = _as_checked_array("kx", kx)
    KY = _as_checked_array("ky", ky)
    mm = load(potential, "mpmath")
    with mp.workdps(dps):
        g = _strain(gamma, dgamma, h, potential, dps)
        check_contacts(mod, float(g), h)
        hh = mp.mpf(float(h))
        KX, KY = np.broadcast_arrays(KX, KY)
        wm = np.empty(KX.shape, dtype=object)
        wp = np.empty(KX.shape, dtype=object)
        for idx in np.ndindex(KX.shape):
            a, b = mm.omega2(_mpf(KX[idx]), _mpf(KY[idx]), g, hh)
            wm[idx], wp[idx] = +a, +b
    if wm.ndim == 0:
        return wm[()], wp[()]
    return wm, wp


def omega2_longdouble(kx, ky, *, gamma, h=None, potential="hertz"):
    """The float64 NumPy kernels fed np.longdouble arrays (for the work-precision report only).

    Returns np.longdouble arrays (at least 1-d), but the accuracy is not better
    than float64's: the kernels' constants are float64 (see the module docstring).
    """
    mod, h = resolve(potential, h)
    ld = np.longdouble
    kx = np.atleast_1d(np.asarray(kx, dtype=ld))
    ky = np.atleast_1d(np.asarray(ky, dtype=ld))
    g = np.atleast_1d(np.asarray(gamma, dtype=ld))
    hh = np.atleast_1d(np.asarray(h, dtype=ld))
    return mod.omega2(kx, ky, g, hh)


condition_estimate = relative_error_bound
"""Alias of :func:`yieldphonon.numeric.spectrum.relative_error_bound`."""


@dataclass(frozen=True)
class CheckedOmega2:
    """omega_+-^2 in float64 with their accuracy.

    Attributes
    ----------
    omega2_minus, omega2_plus : ndarray (float64), broadcast shape of the inputs
        Units kappa d^{alpha-1}/m; omega2_minus < 0 past yield.
    error_bound : ndarray
        Estimated relative error of each omega2_minus as returned (float64
        condition estimate, plus the Delta_gamma rounding term with ``dgamma``;
        10^-dps-based where the mpmath path was used).
    flagged : ndarray of bool
        Where the float64 kernels could not give ``rtol``.
    precise : ndarray of bool
        Where the value comes from the mpmath path.
    rtol : float
    gamma : float
        The float64 strain of the float64 evaluation.
    """

    omega2_minus: np.ndarray
    omega2_plus: np.ndarray
    error_bound: np.ndarray
    flagged: np.ndarray
    precise: np.ndarray
    rtol: float
    gamma: float

    @property
    def ok(self):
        """True where the returned omega2_minus meets ``rtol``."""
        return self.error_bound <= self.rtol


def omega2_checked(kx, ky, *, gamma=None, dgamma=None, h=None, potential="hertz", rtol=1e-8,
                   on_loss="precise", dps=50, max_precise=20000):
    """omega_+-^2 in float64, with a condition estimate and a switch to mpmath where needed.

    Parameters
    ----------
    kx, ky : array_like
        Wave vector (1/d, 2 pi included), broadcast together.
    gamma, dgamma : float
        Exactly one; ``dgamma`` = gamma_c - gamma > 0 from the continuum gamma_c.
        In float64, gamma = gamma_c - dgamma costs an absolute error of about
        4 eps gamma_c in Delta_gamma (rounding and the float64 gamma_c), counted
        in the estimate as that over dgamma.
    h : float
    potential : str
    rtol : float
        Relative accuracy wanted for omega_-^2 (omega_+^2 is always accurate to
        a few ulps).
    on_loss : {"precise", "warn", "raise"}
        Where the estimate exceeds ``rtol``: recompute those points with
        :func:`omega2_precise` (at most ``max_precise`` of them, else warn), only
        warn (:class:`PrecisionWarning`; the points stay flagged), or raise
        ParameterError("rtol", ...).
    dps : int
        Digits of the mpmath path.

    Returns
    -------
    CheckedOmega2
    """
    if on_loss not in ("precise", "warn", "raise"):
        raise ParameterError("on_loss", f"must be 'precise', 'warn' or 'raise', got {on_loss!r}")
    check_positive("rtol", rtol)
    mod, h = resolve(potential, h)
    if (gamma is None) == (dgamma is None):
        raise ParameterError("gamma", "give exactly one of gamma and dgamma")
    kx = np.asarray(kx, dtype=float)
    ky = np.asarray(ky, dtype=float)
    check_finite("kx", kx)
    check_finite("ky", ky)
    rounding = 0.0
    if dgamma is not None:
        check_finite("dgamma", dgamma)
        dg = float(dgamma)
        if not dg > 0:
            raise ParameterError("dgamma", f"must be > 0 (distance to yield gamma_c - gamma), got {dgamma!r}")
        from yieldphonon.numeric.yielding import gamma_c_continuum

        gc = gamma_c_continuum(h, potential).gamma_c
        g = gc - dg
        rounding = 4 * EPS * abs(gc) / dg
    else:
        check_gamma(gamma)
        g = float(gamma)
    check_contacts(mod, g, h)
    shape = np.broadcast_shapes(kx.shape, ky.shape)
    kx, ky = (np.broadcast_to(a, shape).ravel() for a in (kx, ky))  # 1-d internally
    wm, wp = mod.omega2(kx, ky, g, h)
    wm = np.array(wm, dtype=float)
    wp = np.array(wp, dtype=float)
    bound = condition_estimate(wm, wp)
    if rounding:
        # omega_-^2 is ~ linear in Delta_gamma near yield: its relative error is the relative error of Delta_gamma
        bound = np.where((wm == 0) & (wp == 0), 0.0, bound + rounding)
    flagged = bound > rtol
    precise = np.zeros(wm.shape, dtype=bool)
    n_bad = int(np.count_nonzero(flagged))
    if n_bad:
        if on_loss == "raise":
            raise ParameterError("rtol", f"float64 cannot give rtol = {rtol:g} at {n_bad} point(s) "
                                         f"(estimated error up to {float(np.max(bound)):.2g}); use omega2_precise")
        if on_loss == "precise" and n_bad <= max_precise:
            import mpmath as mp

            idx = np.nonzero(flagged)
            pm, pp = omega2_precise(kx[idx], ky[idx], gamma=gamma,
                                    dgamma=dgamma, h=h, potential=potential, dps=dps)
            wm = wm.copy()
            wp = wp.copy()
            wm[idx] = [float(v) for v in pm]
            wp[idx] = [float(v) for v in pp]
            # after rounding to float64: half an ulp, plus the mpmath path's own conditioning
            eps_mp = float(mp.mpf(10) ** (-dps))
            bound = bound.copy()
            bound[idx] = EPS / 2 + condition_estimate(wm[idx], wp[idx], eps_mp)
            precise[idx] = True
        else:
            why = (f"more than max_precise = {max_precise} points" if on_loss == "precise" else "on_loss='warn'")
            warnings.warn(f"omega2: float64 misses rtol = {rtol:g} at {n_bad} point(s) (estimated relative error "
                          f"up to {float(np.max(bound)):.2g}); not recomputed ({why}); see .flagged",
                          PrecisionWarning, stacklevel=2)
    wm, wp, bound, flagged, precise = (np.asarray(a).reshape(shape) for a in (wm, wp, bound, flagged, precise))
    return CheckedOmega2(omega2_minus=wm, omega2_plus=wp, error_bound=bound,
                         flagged=flagged, precise=precise,
                         rtol=float(rtol), gamma=float(g))
