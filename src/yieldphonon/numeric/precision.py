r"""omega^2 with a bound that holds, and the 50-digit path where float64 cannot give it.

:func:`omega2_precise` runs the same geometry and dynamical-matrix code as the
float64 path on the model's exact definition with mpmath (the generated mpmath
pair kernels and eigen-solvers), at ``dps`` digits; with ``dgamma`` the strain
gamma_c - s Delta_gamma is formed in mpmath from the continuum gamma_c solved
at those digits, so Delta_gamma = 1e-14 is not rounded away.

:func:`omega2_checked` returns float64 values with a first-order bound on the
error of every eigenvalue, and recomputes with mpmath where the bound exceeds
``rtol``.

How the bound is built
----------------------
Each input error is propagated to Lambda(k) and then to the eigenvalues by
Weyl's inequality |delta lambda_j| <= ||delta Lambda||_2 <= ||delta Lambda||_F:

* the gap xi_b of every bond: its rounding (a few ulps of each of its three
  terms, :func:`~yieldphonon.numeric.geometry.gap_error`) and the strain's own
  error (d xi_b/d gamma times the strain error: rounding of gamma_c - s
  Delta_gamma and the error bound of gamma_c), taken through the pair kernel
  at xi_b +- delta xi_b (not linearised: near contact loss the overlap of the
  bond that nearly opens is smaller than its own rounding at small h, which is
  where float64 stops being usable);
* the bond vectors and the phase factors 4 sin^2(k.R/2) (a few ulps);
* the sum over bonds and the eigen-solver (KERNEL_ULPS ulps of the largest
  eigenvalue).

The bound is what the inputs' rounding can do to the result, with a safety
factor of 4; it is tested against 50-digit values on a stiff grid (h in
[1e-8, 0.3], Delta_gamma in [1e-14, 1e-1], |k| from 1e-8 to the zone edge).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from yieldphonon.errors import ParameterError, check_choice, check_int, check_positive
from yieldphonon.numeric.dynmat import lam, state
from yieldphonon.numeric.eigen import KERNEL_ULPS, eigvalsh
from yieldphonon.numeric.geometry import EPS, bond_arrays, bond_arrays_mp, blocks_from, gap_error
from yieldphonon.numeric.spectrum import wave_vectors
from yieldphonon.numeric.strain import resolve_strain

__all__ = ["CheckedOmega2", "PrecisionWarning", "omega2_checked", "omega2_precise", "omega2_error_bound",
           "gamma_c_precise", "SAFETY"]

SAFETY = 4.0
"""Factor on the first-order bound (covers second-order terms and the rounding of the bound itself)."""


class PrecisionWarning(UserWarning):
    """float64 cannot give the requested relative accuracy at some points."""


def _check_dps(dps):
    return check_int("dps", dps, minimum=16, maximum=1000)


def gamma_c_precise(model, dps=50) -> tuple[Any, Any]:  # (mpf, mpf theta_c or list of mpf u_c)
    """The continuum (gamma_c, u_c or theta_c) as mpmath numbers to ``dps`` digits."""
    from yieldphonon.numeric.yielding import continuum_yield

    return continuum_yield(model, precise=True, digits=_check_dps(dps)).precise


def _mp_strain(model, gamma, dgamma, dps):
    import mpmath as mp

    if (gamma is None) == (dgamma is None):
        raise ParameterError("gamma", "give exactly one of gamma and dgamma")
    if gamma is not None:
        return mp.mpf(float(model.check_gamma(gamma))) if not isinstance(gamma, (str, mp.mpf)) else mp.mpf(gamma)
    st = resolve_strain(model, dgamma=float(dgamma))  # validates dgamma
    del st
    gc, _ = gamma_c_precise(model, dps)
    return gc - model.sense * mp.mpf(dgamma)


def omega2_precise(model, k, *, gamma=None, dgamma=None, dps=50) -> np.ndarray:
    """omega^2 of every branch at wave vectors ``k`` with mpmath at ``dps`` digits.

    Parameters
    ----------
    model : Model
    k : array_like, shape (..., dim)
        Wave vectors (floats taken at their exact binary value).
    gamma, dgamma : float
        Exactly one; ``dgamma`` is subtracted in mpmath from the ``dps``-digit gamma_c.
    dps : int
        16 ... 1000.

    Returns
    -------
    ndarray of mpmath.mpf, shape (..., dim), ascending
        Relative accuracy of the soft branch ~ 10^-dps lambda_max / |lambda_min|.
    """
    import mpmath as mp

    dps = _check_dps(dps)
    kk = wave_vectors(model, k)
    if kk.size // model.dim > 100_000:
        raise ParameterError("k", "the mpmath path takes at most 1e5 wave vectors (~0.3 ms each)")
    with mp.workdps(dps):
        g = _mp_strain(model, gamma, dgamma, dps)
        ba = bond_arrays_mp(model, dps)
        st = state(ba, g)
        ko = np.vectorize(lambda x: mp.mpf(float(x)), otypes=[object])(kk)
        return eigvalsh(lam(st, ko))


def omega2_error_bound(model, k, gamma, w, strain_error=0.0) -> np.ndarray:
    """The absolute error bound of the float64 eigenvalues ``w`` (..., dim) at ``k`` and ``gamma`` (see the module)."""
    ba = bond_arrays(model)
    st = state(ba, gamma)
    R, r, xi = st.R, st.r, st.xi
    dxi = gap_error(ba, gamma, dgamma_abs=strain_error)
    dK = np.zeros_like(st.K)
    for sgn in (1.0, -1.0):
        _, dphi, ddphi, _ = ba.pair(xi + sgn * dxi)
        dK = np.maximum(dK, np.abs(blocks_from(R, r, np.asarray(dphi), np.asarray(ddphi)) - st.K))
    Kn = np.sqrt(np.einsum("bij,bij->b", st.K, st.K))
    dKn = np.sqrt(np.einsum("bij,bij->b", dK, dK)) + 4 * EPS * Kn + Kn * np.linalg.norm(ba.Ge, axis=1) * strain_error
    phase = k @ R.T
    f = 4 * np.sin(phase / 2) ** 2
    df = 2 * np.abs(np.sin(phase)) * (4 * EPS * (np.abs(k) @ np.abs(R).T) + np.abs(k) @ np.abs(ba.a * ba.Ge).T
                                      * strain_error) + 4 * EPS * f
    dL = f @ dKn + df @ Kn + (len(r) + 2) * EPS * (f @ Kn)
    lam_max = np.max(np.abs(w), axis=-1)
    return SAFETY * (dL + KERNEL_ULPS * EPS * lam_max)


@dataclass(frozen=True)
class CheckedOmega2:
    """omega^2 in float64 with their error bounds.

    Attributes
    ----------
    omega2 : ndarray, shape (..., dim)
        All branches, ascending (the lowest < 0 past yield).
    error_bound : ndarray, shape (..., dim)
        Bound on the relative error of each value as returned (inf where the value is 0).
    precise : ndarray of bool, shape (...)
        Where the mpmath path was used.
    rtol : float
    gamma : float
    warnings : list of str
    """

    omega2: np.ndarray
    error_bound: np.ndarray
    precise: np.ndarray
    rtol: float
    gamma: float
    warnings: list

    @property
    def ok(self) -> np.ndarray:
        """True where every branch meets ``rtol``."""
        return np.all(self.error_bound <= self.rtol, axis=-1)

    @property
    def omega2_minus(self) -> np.ndarray:
        return self.omega2[..., 0]


def omega2_checked(model, k, *, gamma=None, dgamma=None, rtol=1e-8, on_loss="precise", dps=50,
                   max_precise=20000) -> CheckedOmega2:
    """omega^2 in float64 with an error bound; mpmath where the bound exceeds ``rtol``.

    Parameters
    ----------
    model : Model
    k : array_like, shape (..., dim)
    gamma, dgamma : float
        Exactly one (:func:`~yieldphonon.numeric.strain.resolve_strain`).
    rtol : float
        Relative accuracy wanted for every branch.
    on_loss : {"precise", "warn", "raise"}
        Where the bound exceeds ``rtol``: recompute those points with mpmath (at
        most ``max_precise`` of them, else warn), warn (:class:`PrecisionWarning`),
        or raise ParameterError("rtol").

    Returns
    -------
    CheckedOmega2

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> c = omega2_checked(Model("triangular", "hertz", h=0.05), [[-1e-4, 1e-3]], dgamma=1e-12, rtol=1e-8)
    >>> bool(c.precise[0]), bool(c.ok[0])
    (True, True)
    """
    check_choice("on_loss", on_loss, ("precise", "warn", "raise"))
    check_positive("rtol", rtol)
    st = resolve_strain(model, gamma, dgamma)
    kk = wave_vectors(model, k)
    shape = kk.shape[:-1]
    flat = kk.reshape(-1, model.dim)
    w = eigvalsh(lam(state(bond_arrays(model), st.gamma), flat))
    err = omega2_error_bound(model, flat, st.gamma, w, st.abs_error)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.where(w != 0, err[:, None] / np.abs(w), np.where(err[:, None] > 0, np.inf, 0.0))
    bad = np.any(rel > rtol, axis=-1)
    precise = np.zeros(flat.shape[0], dtype=bool)
    msgs = list(st.warnings)
    n_bad = int(np.count_nonzero(bad))
    if n_bad:
        if on_loss == "raise":
            raise ParameterError("rtol", f"float64 cannot give rtol = {rtol:g} at {n_bad} point(s) (bound up to "
                                         f"{float(np.max(rel[bad])):.2g}); use omega2_precise")
        if on_loss == "precise" and n_bad <= max_precise:
            import mpmath as mp

            idx = np.nonzero(bad)[0]
            wp = omega2_precise(model, flat[idx], gamma=gamma, dgamma=dgamma, dps=dps)
            w = w.copy()
            w[idx] = np.array([[float(x) for x in row] for row in wp])
            # the mpmath value rounded to float64, and the mpmath path's own conditioning
            with mp.workdps(dps):
                eps_mp = float(mp.mpf(10) ** (-dps + 5))
            lam_max = np.max(np.abs(w[idx]), axis=-1, keepdims=True)
            with np.errstate(divide="ignore", invalid="ignore"):
                rel[idx] = EPS / 2 + eps_mp * lam_max / np.abs(w[idx])
            precise[idx] = True
        else:
            why = f"more than max_precise = {max_precise} points" if on_loss == "precise" else "on_loss='warn'"
            text = (f"omega2: float64 misses rtol = {rtol:g} at {n_bad} point(s) (bound up to "
                    f"{float(np.max(rel[bad])):.2g}); not recomputed ({why})")
            warnings.warn(text, PrecisionWarning, stacklevel=2)
            msgs.append(text)
    return CheckedOmega2(omega2=w.reshape(shape + (model.dim,)), error_bound=rel.reshape(shape + (model.dim,)),
                         precise=precise.reshape(shape), rtol=float(rtol), gamma=st.gamma, warnings=msgs)
