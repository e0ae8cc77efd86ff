r"""Rays through k = 0: where each branch reaches a frequency along a direction (the radial half of the adaptive
low-frequency count, :mod:`~yieldphonon.numeric.vdos.adaptive`).

Along the ray k = k u (u a unit direction, k > 0) the sorted eigenvalues lambda_j(k u) of Lambda(k)
(eqmain:eigenvalue_equation; j = 0 .. d - 1, omega_j^2 = lambda_j) start as mu_j(u) k^2 (mu_j the
eigenvalues of Lambda_2(u), eqmain:lambda_expansion). For a low frequency omega each branch crosses
omega^2 once, at k_j(u): the modes of branch j with omega_j < omega along the ray are those with
k < k_j, and the count N(< omega) is an integral over directions of k_j^d / d. Its derivative
(the density of states) needs dk_j / d omega = 2 omega / (d lambda_j / dk), with
d lambda_j / dk = v_j . (d Lambda / dk) v_j (Hellmann-Feynman), d Lambda / dk = sum_R 2 sin(k R.u) (R.u) K_R.

How the roots are found: a bracket [lo, hi] of k_j with lambda_j(lo) < omega^2 < lambda_j(hi) about the
long-wave guess, the root of mu_j k^2 - nu_j k^4 = omega^2 (nu_j = v_j . Lambda_4(u) v_j; omega / sqrt(mu_j)
where that has none), halving and doubling until it holds, then the Illinois regula
falsi in s = log k, all directions and branches in one batch per step, to ``rtol`` in k. Above the root
the branch must stay above omega^2 out to the zone's inscribed sphere (checked on a geometric set of
radii): otherwise omega is not low enough for a count along rays, and that is refused (ParameterError).
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.errors import ConvergenceError, ParameterError
from yieldphonon.numeric.dynmat import lam, lam2, lam4
from yieldphonon.numeric.eigen import EPS, KERNEL_ULPS, eigh, eigvalsh

__all__ = ["inscribed_radius", "branch_roots", "REENTRY_RADII", "MAX_ROUNDING"]

REENTRY_RADII = 4
"""Radii from 2 k_j to the inscribed sphere (geometric) at which a branch is checked to stay above omega^2."""
MAX_ROUNDING = 1e-3
"""The largest relative rounding of lambda_j at its crossing (KERNEL_ULPS eps lambda_max / omega^2) a count takes:
below that frequency float64 does not resolve the soft branch (near yield lambda_soft ~ k^4 sits under the hard
branches' k^2, so the rounding grows like 1 / omega there) and the frequency is refused."""


def inscribed_radius(reciprocal) -> float:
    """Half the shortest nonzero reciprocal lattice vector: the radius of the sphere inside the first zone.

    ``reciprocal`` (d, d): the rows b_i of the (deformed) reciprocal lattice (units 1/d, 2 pi included).
    """
    B = np.asarray(reciprocal, dtype=float)
    d = len(B)
    n = np.stack(np.meshgrid(*[np.arange(-3, 4)] * d, indexing="ij"), -1).reshape(-1, d)
    n = n[np.any(n != 0, axis=1)]
    return 0.5 * float(np.min(np.linalg.norm(n @ B, axis=1)))


def _check_rounding(omega, rounding, limit):
    """Refuse omega where the relative rounding of lambda_j = omega^2 (``rounding``, per ray) exceeds ``limit``."""
    worst = float(np.max(rounding))
    if worst <= limit:
        return
    why = (f"at its crossing the eigenvalue omega^2 is within {worst:.1e} (relative) of the rounding of the "
           f"largest one (at most {MAX_ROUNDING:g}); use omega >= about {omega * worst / limit:.1g}"
           if math.isfinite(worst) else "omega^2 and the eigenvalues at its crossing underflow")
    raise ParameterError("omega", f"omega = {omega:g} is below what float64 resolves for this crystal at this "
                                    f"strain: {why}")


def _branch(st, k, U, j, with_max=False):
    """lambda_j(k u) for rows k (n,), U (n, d), branch indices j (n,) (and the largest eigenvalue, ``with_max``)."""
    w = eigvalsh(lam(st, k[:, None] * U))
    out = w[np.arange(len(k)), j]
    return (out, np.abs(w).max(axis=1)) if with_max else out


def branch_roots(st, U, omega, k_max, *, rtol=1e-13, max_iter=200) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(k_j(u), dk_j/d omega, the relative uncertainty of k_j) for every direction and branch, each (m, d).

    A root is converged when its bracket is ``rtol`` wide, or when lambda_j there is within its own rounding
    of omega^2 (KERNEL_ULPS eps of the largest eigenvalue: the soft branch near yield, where lambda_j is
    ~ k^4 against the others' k^2); its uncertainty is then that rounding / 2 (lambda_j grows at least as k^2).

    Parameters
    ----------
    st : State
        The crystal at the strain (:func:`~yieldphonon.numeric.dynmat.state`).
    U : ndarray, shape (m, d)
        Unit directions (lab frame).
    omega : float
        The frequency (> 0), units sqrt(kappa / m).
    k_max : float
        The radius the rays may reach (the zone's inscribed sphere, :func:`inscribed_radius`).
    rtol : float
        Relative accuracy of k_j.

    Raises
    ------
    ParameterError
        A branch does not reach omega^2 inside k_max or comes back below it there (omega is not a low
        frequency of this crystal for a count along rays, or the crystal is unstable along a ray), or
        omega is so low that lambda_j at the crossing is within :data:`MAX_ROUNDING` of the rounding of the
        largest eigenvalue (float64 does not resolve it).
    ConvergenceError
        The roots do not converge.
    """
    m, d = U.shape
    mu, V2 = eigh(lam2(st.T, U))  # (m, d): lambda_j ~ mu_j k^2 - nu_j k^4, nu_j = v_j . Lambda_4(u) v_j
    nu = np.einsum("mij,mik,mkj->mj", V2, lam4(st, U), V2)
    w2 = omega * omega
    j = np.tile(np.arange(d), m)
    Ur = np.repeat(U, d, axis=0)
    mu, nu = mu.reshape(-1), nu.reshape(-1)
    with np.errstate(divide="ignore", invalid="ignore"):  # the root of mu k^2 - nu k^4 = omega^2 (nu < 0: stiffening)
        quartic = np.sqrt(2 * w2 / (mu + np.sqrt(mu * mu - 4 * nu * w2)))
        guess = np.where(np.isfinite(quartic) & (quartic > 0), quartic,
                         np.where(mu > 0, omega / np.sqrt(np.where(mu > 0, mu, 1.0)), k_max))
    hi = np.minimum(1.25 * guess, k_max)
    lo = np.minimum(0.8 * guess, 0.5 * hi)
    lam_hi, lmax = _branch(st, hi, Ur, j, with_max=True)
    with np.errstate(divide="ignore", invalid="ignore"):  # at the long-wave guess (1.25 x the root, lambda_max
        _check_rounding(omega, KERNEL_ULPS * EPS * lmax / w2 / 1.5625, 2 * MAX_ROUNDING)  # ~1.25^2 x): at once
    f_lo, f_hi = _branch(st, lo, Ur, j) - w2, lam_hi - w2
    for _ in range(200):  # lo down until below omega^2, hi up until above (or at k_max: refused below)
        down, up = ~(f_lo < 0), ~(f_hi > 0) & (hi < k_max)
        if not (down.any() or up.any()):
            break
        hi[down], f_hi[down] = lo[down], f_lo[down]
        lo[down] *= 0.5
        lo[up] = hi[up]
        f_lo[up] = f_hi[up]
        hi[up] = np.minimum(2 * hi[up], k_max)
        idx = np.nonzero(down | up)[0]
        f_lo[idx] = _branch(st, lo[idx], Ur[idx], j[idx]) - w2
        f_hi[idx] = _branch(st, hi[idx], Ur[idx], j[idx]) - w2
    if not (np.all(f_lo < 0) and np.all(f_hi > 0)):
        bad = int(np.count_nonzero(~(f_lo < 0) | ~(f_hi > 0)))
        raise ParameterError("omega", f"omega = {omega:g} is not reached below it on {bad} of {m * d} rays within "
                                        f"the zone's inscribed sphere (k = {k_max:.4g}): not a low frequency of this "
                                        f"crystal, or it is unstable along a ray (use method='histogram')")
    a, b = np.log(lo), np.log(hi)
    fa, fb = f_lo / w2, f_hi / w2
    side = np.zeros(len(a), dtype=int)
    unc = np.full(len(a), rtol)
    done = np.zeros(len(a), dtype=bool)
    for _ in range(max_iter):  # Illinois: the end that stays twice in a row has its value halved
        active = ~done & (np.abs(np.expm1(b - a)) > rtol)
        if not active.any():
            break
        s = np.where(active, (a * fb - b * fa) / (fb - fa), a)
        idx = np.nonzero(active)[0]
        fs = np.zeros(len(a))
        lj, lmax = _branch(st, np.exp(s[idx]), Ur[idx], j[idx], with_max=True)
        fs[idx] = lj / w2 - 1
        noise = KERNEL_ULPS * EPS * lmax / w2
        hit = np.abs(fs[idx]) <= noise  # within rounding of the root: converged there
        done[idx[hit]] = True
        unc[idx[hit]] = np.maximum(rtol, noise[hit] / 2)
        a[idx[hit]] = b[idx[hit]] = s[idx[hit]]
        active[idx[hit]] = False
        left = active & (fs < 0)
        right = active & ~(fs < 0)
        fb = np.where(left & (side == -1), 0.5 * fb, fb)
        fa = np.where(right & (side == 1), 0.5 * fa, fa)
        a, fa = np.where(left, s, a), np.where(left, fs, fa)
        b, fb = np.where(right, s, b), np.where(right, fs, fb)
        side = np.where(left, -1, np.where(right, 1, side))
    else:
        raise ConvergenceError("omega", f"the ray roots at omega = {omega:g} did not converge in {max_iter} steps")
    k = np.exp(0.5 * (a + b))
    Kv = k[:, None] * Ur
    W, V = eigh(lam(st, Kv))
    rounding = KERNEL_ULPS * EPS * np.abs(W).max(axis=1) / w2  # relative, of lambda_j = omega^2 at the root
    _check_rounding(omega, rounding, MAX_ROUNDING)  # checked first: rounding also fakes a re-entry below
    unc = np.maximum(unc, rounding / 2)  # lambda_j grows at least like k^2 about its crossing
    # no re-entry: lambda_j stays above omega^2 from k_j out to k_max
    rad = (2 * k)[:, None] * (k_max / (2 * k))[:, None] ** (np.arange(REENTRY_RADII) / (REENTRY_RADII - 1))
    rad = np.minimum(rad, k_max)
    n = rad.shape[1]
    wr = _branch(st, rad.reshape(-1), np.repeat(Ur, n, axis=0), np.repeat(j, n)).reshape(-1, n)
    if not np.all(wr > w2):
        raise ParameterError("omega", f"omega = {omega:g}: a branch comes back below omega^2 between its first "
                                        f"crossing and the zone's inscribed sphere: not a low frequency for a count "
                                        f"along rays (use method='histogram')")
    # dk/d omega = 2 omega / (d lambda_j / dk), d lambda_j / dk = v_j . (sum_R 2 sin(k R.u) (R.u) K_R) v_j
    v = V[np.arange(len(k)), :, j]
    Ru = Ur @ st.R.T  # (n, nb)
    c = 2 * np.sin(k[:, None] * Ru) * Ru
    vKv = np.einsum("ni,bik,nk->nb", v, st.K, v)
    dlam = np.sum(c * vKv, axis=1)
    with np.errstate(divide="ignore"):
        dk = 2 * omega / dlam
    return k.reshape(m, d), dk.reshape(m, d), unc.reshape(m, d)
