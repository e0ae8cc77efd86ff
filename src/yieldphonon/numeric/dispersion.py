"""Dispersion near yielding: Fig. 3a-c and the collapse of Fig. 4 (eqmain:scaled_omega).

Continuum: omega_-(k) from the exact eigenvalue formula (eqmain:eigenvalue) at
any real k (the Nx, Ny -> infinity limit of the paper's Figs. 3a-c). Lattice:
the allowed k of an Nx x Ny lattice (:func:`lattice_dispersion`). Frequencies
are signed (negative = unstable, omega_-^2 < 0). Units d = m = kappa = 1; k
includes 2 pi.

Delta_gamma
-----------
Every function takes ``gamma=`` or ``dgamma=`` (Delta_gamma = gamma_c - gamma),
measured by default from the continuum gamma_c, optionally
(``reference="lattice"``, with ``Nx`` and ``Ny``) from the Nx x Ny lattice's own gamma_c. The kernels
take gamma itself, so gamma = gamma_c - dgamma is rounded to float64: the
realised Delta_gamma (gamma_c - gamma, exact in float64) differs from the
requested one by at most ulp(gamma_c)/2 (~7e-18 at h = 0.05), a relative error
~ 7e-18 / dgamma (7e-6 at dgamma = 1e-12). The scaled variables use the
realised value, so that rounding does not bias the collapse. What remains is
the float64 accuracy of gamma_c itself and of omega_-^2 near zero: both act as
an absolute error in Delta_gamma of a few 1e-17 (see
:func:`dgamma_error_estimate`), i.e. ~1e-5 relative at dgamma = 1e-12 and
negligible at the paper's 1e-4 ... 1e-8; ``precise=True`` in
:func:`along_theta_c` evaluates with the generated mpmath kernels instead.

The collapse (Fig. 4)
---------------------
Along theta_c, omega_-^2 ~ A Delta_gamma k^2 + B k^4 (eqmain:lambda_expansion_yielding,
A = -d_gamma Omega_2(theta_c, gamma_c; h), B = Omega_4(theta_c, gamma_c; h)). In
x = k Delta_gamma^{-1/2} h^2 and y = omega_- Delta_gamma^{-1} h^{11/4},
y = x sqrt(A h^{3/2} + B h^{-5/2} x^2); with the paper's leading coefficients
(eqmain:O2g, eqmain:O4) this is F(x) = x sqrt(c + x^2), c = sqrt(3/2) 243/4096
(eqmain:scaled_omega). :func:`collapse` reports the deviation of the numerics
from three versions of the curve: ``"leading"`` (the paper's), ``"next"``
(two terms of the exact h-series of d_gamma Omega_2 and Omega_4) and
``"exact"`` (A and B evaluated at the given h from the generated kernels).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from yieldphonon.errors import ParameterError, check_finite, check_h, check_int, check_positive
from yieldphonon.numeric import series
from yieldphonon.numeric._checks import check_contacts, resolve
from yieldphonon.numeric.lattice import lattice_k, reciprocal_vectors
from yieldphonon.numeric.spectrum import KERNEL_ULPS, frequency
from yieldphonon.numeric.vdos import resolve_strain
from yieldphonon.numeric.yielding import _det_terms, gamma_c_continuum

# eqmain:scaled_omega: F(x) = x sqrt(C + B x^2), C = -(leading d_gamma Omega_2 coefficient)
# = sqrt(3/2) 243/4096 and B = leading Omega_4 coefficient = 1, from the derived series
C_SCALED = -series.leading("dgamma_Omega2")[0]
B_SCALED = series.leading("Omega4")[0]
EPS = np.finfo(float).eps


def crossover_length(h, dgamma):
    """l_c = h^2 Delta_gamma^{-1/2} (units d): the crossover k ~ 1/l_c of Fig. 4."""
    check_h(h)
    check_positive("dgamma", dgamma)
    return np.asarray(h, dtype=float) ** 2 / np.sqrt(np.asarray(dgamma, dtype=float))


def scaled_omega(x, c=C_SCALED, b=B_SCALED):
    """y = x sqrt(c + b x^2); with the defaults F(x) of eqmain:scaled_omega."""
    x = np.asarray(x, dtype=float)
    return x * np.sqrt(c + b * x**2)


def _strains(h, potential, gamma, dgamma, reference, Nx=None, Ny=None):
    """List of (gamma, realised dgamma or None, gamma_c or None) for scalar-or-sequence input."""
    if (gamma is None) == (dgamma is None):
        raise ParameterError("gamma", "give exactly one of gamma and dgamma")
    vals = gamma if gamma is not None else dgamma
    seq = np.atleast_1d(np.asarray(vals, dtype=float))
    out = []
    for v in seq:
        g, dg, gc = resolve_strain(h, float(v) if gamma is not None else None, float(v) if dgamma is not None else None,
                                   potential, reference, Nx, Ny)
        if dg is None:
            gc = gamma_c_continuum(h, potential).gamma_c if reference == "continuum" else None
            dg = None if gc is None else gc - g
        out.append((g, dg, gc))
    return out, np.ndim(vals) == 0


def _omega_minus(mod, kx, ky, g, h):
    wm, _ = mod.omega2(np.asarray(kx, dtype=float), np.asarray(ky, dtype=float), g, h)
    return frequency(wm)


# --------------------------------------------------------------------------- #
# Fig. 3a: the 2D map
# --------------------------------------------------------------------------- #
@dataclass(frozen=True)
class DispersionMap:
    """omega_-(kx, ky) on a regular grid (Fig. 3a).

    Attributes
    ----------
    kx, ky : ndarray, shape (n,)
        Grid axes, units 1/d (2 pi included).
    omega_minus : ndarray, shape (n_strain, n, n)
        Signed omega_-, indexed [strain, iy, ix]; nan at k = 0.
    gamma, dgamma : ndarray, shape (n_strain,)
        ``dgamma`` is nan where no reference gamma_c was used.
    b : ndarray, shape (n_strain, 2, 2)
        Reciprocal vectors b_1, b_2 (rows) of each sheared lattice (the first
        Brillouin zone is their Voronoi cell).
    """

    kx: np.ndarray
    ky: np.ndarray
    omega_minus: np.ndarray
    gamma: np.ndarray
    dgamma: np.ndarray
    b: np.ndarray
    h: float


def dispersion_map(h=0.05, *, gamma=None, dgamma=None, kmax=None, n=201, potential="hertz",
                   reference="continuum", Nx=None, Ny=None) -> DispersionMap:
    """The continuum omega_-(kx, ky) over [-kmax, kmax]^2 (Fig. 3a).

    Parameters
    ----------
    gamma, dgamma : float or sequence
        Exactly one (Fig. 3a: ``gamma=0`` and ``dgamma=[1e-4, 1e-8]``).
    kmax : float, optional
        Default 1.25 |b_1| (the first zone and beyond).
    n : int
        Points per axis.
    """
    mod, h = resolve(potential, h)
    n = check_int("n", n, minimum=2)
    strains, _ = _strains(h, potential, gamma, dgamma, reference, Nx, Ny)
    if kmax is None:
        kmax = 1.25 * float(np.linalg.norm(reciprocal_vectors(0.0, h)[0]))
    check_finite("kmax", kmax)
    if not kmax > 0:
        raise ParameterError("kmax", f"must be > 0, got {kmax!r}")
    ax = np.linspace(-kmax, kmax, n)
    KX, KY = np.meshgrid(ax, ax, indexing="xy")
    out, bs = [], []
    for g, _, _ in strains:
        check_contacts(mod, g, h)
        w = _omega_minus(mod, KX, KY, g, h)
        w[(KX == 0) & (KY == 0)] = np.nan
        out.append(w)
        bs.append(reciprocal_vectors(g, h))
    return DispersionMap(kx=ax, ky=ax, omega_minus=np.array(out), gamma=np.array([s[0] for s in strains]),
                         dgamma=np.array([np.nan if s[1] is None else s[1] for s in strains]), b=np.array(bs), h=float(h))


# --------------------------------------------------------------------------- #
# Fig. 3b: angle; Fig. 3c: along theta_c
# --------------------------------------------------------------------------- #
def angular(h=0.05, *, k=(0.01, 0.1, 1.0), gamma=None, dgamma=None, theta=None, potential="hertz",
            reference="continuum", Nx=None, Ny=None):
    """omega_-/k against theta at several k and strains (Fig. 3b).

    Returns
    -------
    dict
        ``theta`` (n_theta,) radians in (0, pi); ``k`` (n_k,); ``omega_over_k``
        (n_strain, n_k, n_theta); ``gamma``, ``dgamma`` (n_strain,); ``theta_c``
        (the continuum critical angle).
    """
    mod, h = resolve(potential, h)
    strains, _ = _strains(h, potential, gamma, dgamma, reference, Nx, Ny)
    theta = np.linspace(0.0, np.pi, 721)[1:-1] if theta is None else np.asarray(theta, dtype=float)
    kk = np.atleast_1d(np.asarray(check_finite("k", k), dtype=float))
    if np.any(kk <= 0):
        raise ParameterError("k", "must be > 0")
    out = []
    for g, _, _ in strains:
        check_contacts(mod, g, h)
        kx = kk[:, None] * np.cos(theta)[None, :]
        ky = kk[:, None] * np.sin(theta)[None, :]
        out.append(_omega_minus(mod, kx, ky, g, h) / kk[:, None])
    return {"theta": theta, "k": kk, "omega_over_k": np.array(out), "gamma": np.array([s[0] for s in strains]),
            "dgamma": np.array([np.nan if s[1] is None else s[1] for s in strains]),
            "theta_c": gamma_c_continuum(h, potential).theta_c}


def along_theta_c(h=0.05, *, k=None, gamma=None, dgamma=None, theta=None, potential="hertz",
                  reference="continuum", precise=False, digits=30, Nx=None, Ny=None):
    """omega_- against k along theta_c (Fig. 3c).

    Parameters
    ----------
    k : array_like, optional
        Default: 200 values, log-spaced from 1e-4 to pi.
    theta : float, optional
        Direction; default the continuum theta_c.
    precise : bool
        Evaluate with the generated mpmath kernels at ``digits`` digits, with
        gamma = gamma_c - dgamma formed in mpmath from the precise gamma_c (no
        float64 rounding of gamma; slow, ~1 ms per point).

    Returns
    -------
    dict
        ``k`` (n_k,); ``omega_minus`` (n_strain, n_k), signed; ``gamma``,
        ``dgamma`` (n_strain,); ``theta``.
    """
    mod, h = resolve(potential, h)
    strains, _ = _strains(h, potential, gamma, dgamma, reference, Nx, Ny)
    kk = np.logspace(-4, math.log10(math.pi), 200) if k is None else np.atleast_1d(np.asarray(check_finite("k", k), dtype=float))
    cy = gamma_c_continuum(h, potential, precise=precise, digits=digits)
    th = cy.theta_c if theta is None else float(theta)
    out = []
    if precise:
        import mpmath as mp

        from yieldphonon.numeric.kernels import load

        mm = load(potential, "mpmath")
        with mp.workdps(digits):
            gc_p, tc_p = cy.precise
            tp = tc_p if theta is None else mp.mpf(th)
            requested = np.atleast_1d(np.asarray(dgamma if dgamma is not None else gamma, dtype=float))
            for (g, _, _), v in zip(strains, requested):
                gp = gc_p - mp.mpf(float(v)) if (dgamma is not None and reference == "continuum") else mp.mpf(g)
                row = []
                for kv in kk:
                    kx, ky = mp.mpf(kv) * mp.cos(tp), mp.mpf(kv) * mp.sin(tp)
                    wm, _ = mm.omega2(kx, ky, gp, mp.mpf(h))
                    row.append(float(mp.sign(wm) * mp.sqrt(abs(wm))))
                out.append(row)
        out = np.array(out)
    else:
        for g, _, _ in strains:
            check_contacts(mod, g, h)
            out.append(_omega_minus(mod, kk * math.cos(th), kk * math.sin(th), g, h))
        out = np.array(out)
    return {"k": kk, "omega_minus": out, "gamma": np.array([s[0] for s in strains]),
            "dgamma": np.array([np.nan if s[1] is None else s[1] for s in strains]), "theta": th}


def dgamma_error_estimate(h=0.05, dgamma=1e-8, potential="hertz"):
    """Float64 error budget of Delta_gamma at the continuum yield point.

    Returns
    -------
    dict
        ``rounding``: |realised - requested| / dgamma (gamma = gamma_c - dgamma
        rounded); ``gamma_c``: |gamma_c(float64) - gamma_c(30 digits)| / dgamma;
        ``kernel``: the float64 error of omega_-^2 near yield expressed as an
        error in Delta_gamma, ~ KERNEL_ULPS eps omega_+^2 / (A k^2) at small k
        (A = -d_gamma Omega_2), relative to dgamma.
    """
    check_positive("dgamma", dgamma)
    c = gamma_c_continuum(h, potential, precise=True)
    g = c.gamma_c - dgamma
    realised = c.gamma_c - g
    gcp = float(c.precise[0])
    co = exact_coefficients(h, potential)
    return {"rounding": abs(realised - dgamma) / dgamma, "gamma_c": abs(c.gamma_c - gcp) / dgamma,
            "kernel": KERNEL_ULPS * EPS * co["trL2"] / co["A"] / dgamma}


# --------------------------------------------------------------------------- #
# Coefficients A, B three ways, and the collapse (Fig. 4)
# --------------------------------------------------------------------------- #
def exact_coefficients(h, potential="hertz"):
    """A = -d_gamma Omega_2, B = Omega_4 and (1/2) d_theta^2 Omega_2 at (theta_c, gamma_c) for this h.

    d_gamma Omega_2 = d_gamma det Lambda_2 / tr Lambda_2 (det Lambda_2 = 0 there),
    d_theta^2 Omega_2 = d_theta^2 det Lambda_2 / tr Lambda_2, from the Fourier
    coefficients ``alphas`` and ``lam2_lam4``; Omega_4 from ``omega2_omega4``.

    Returns
    -------
    dict
        ``A``, ``B``, ``C_perp`` (= (1/2) d_theta^2 Omega_2), ``trL2``, ``gamma_c``, ``theta_c``.
    """
    mod, h = resolve(potential, h)
    c = gamma_c_continuum(h, potential)
    al = mod.alphas(c.gamma_c, h)
    _, _, Ftt = _det_terms(al[:5], c.theta_c)
    Fg, _, _ = _det_terms(al[5:], c.theta_c)
    L = mod.lam2_lam4(c.theta_c, c.gamma_c, h)
    tr = L[0] + L[2]
    _, om4 = mod.omega2_omega4(c.theta_c, c.gamma_c, h)
    return {"A": -float(Fg / tr), "B": float(om4), "C_perp": float(0.5 * Ftt / tr), "trL2": float(tr),
            "gamma_c": c.gamma_c, "theta_c": c.theta_c}


def coefficients(h, how="exact", potential="hertz"):
    """(A, B) of omega_-^2 ~ A Delta_gamma k^2 + B k^4 along theta_c.

    how : {"leading", "next", "exact"}
        The paper's leading terms, two terms of the exact h-series, or the
        exact values at this h (:func:`exact_coefficients`).
    """
    if how == "exact":
        e = exact_coefficients(h, potential)
        return e["A"], e["B"]
    if how not in ("leading", "next"):
        raise ParameterError("how", f"must be 'leading', 'next' or 'exact', got {how!r}")
    if series.table(potential) is None:
        raise ParameterError("potential", f"no h-series for {potential!r}; use how='exact'")
    n = 1 if how == "leading" else 2
    A = -series.evaluate("dgamma_Omega2", h, potential, n)
    B = series.evaluate("Omega4", h, potential, n)
    return float(A), float(B)


@dataclass(frozen=True)
class Collapse:
    """The scaled dispersion of Fig. 4.

    Attributes
    ----------
    h, dgamma : ndarray, shape (n_curves,)
        Each curve's h and realised Delta_gamma.
    x, y : ndarray, shape (n_curves, n_x)
        x = k Delta_gamma^{-1/2} h^2, y = omega_- Delta_gamma^{-1} h^{11/4}.
    l_c : ndarray, shape (n_curves,)
        h^2 Delta_gamma^{-1/2}.
    curves : dict
        ``"leading"``, ``"next"``, ``"exact"`` -> predicted y, shape (n_curves, n_x).
    deviation : dict
        Same keys -> max over x of |y / y_pred - 1|, shape (n_curves,).
    rms : dict
        Same keys -> rms over x of y / y_pred - 1, shape (n_curves,).
    """

    h: np.ndarray
    dgamma: np.ndarray
    x: np.ndarray
    y: np.ndarray
    l_c: np.ndarray
    curves: dict
    deviation: dict
    rms: dict


def collapse(hs=(0.02, 0.05, 0.1), dgammas=(1e-6, 1e-7, 1e-8), *, x=None, potential="hertz") -> Collapse:
    """omega_- Delta_gamma^{-1} h^{11/4} against k Delta_gamma^{-1/2} h^2 along theta_c (Fig. 4).

    Parameters
    ----------
    hs, dgammas : sequences
        Every pair (h, dgamma) gives one curve (Delta_gamma from the continuum gamma_c).
    x : array_like, optional
        Scaled wave numbers; default 60 values log-spaced in [0.01, 10].

    Returns
    -------
    Collapse
    """
    xs = np.logspace(-2, 1, 60) if x is None else np.atleast_1d(np.asarray(x, dtype=float))
    rows = []
    for h in np.atleast_1d(hs):
        h = float(h)
        mod, _ = resolve(potential, h)
        cy = gamma_c_continuum(h, potential)
        coef = {how: coefficients(h, how, potential) for how in (("leading", "next", "exact") if series.table(potential) else ("exact",))}
        for dg in np.atleast_1d(dgammas):
            dg = float(dg)
            if not dg > 0:
                raise ParameterError("dgamma", f"must be > 0 for the collapse, got {dg!r}")
            g = cy.gamma_c - dg
            dr = cy.gamma_c - g  # realised
            k = xs * math.sqrt(dr) / h**2
            w = _omega_minus(mod, k * math.cos(cy.theta_c), k * math.sin(cy.theta_c), g, h)
            y = w * h**2.75 / dr
            pred = {how: scaled_omega(xs, A * h**1.5, B * h**-2.5) for how, (A, B) in coef.items()}
            rows.append((h, dr, y, pred))
    hh = np.array([r[0] for r in rows])
    dd = np.array([r[1] for r in rows])
    Y = np.array([r[2] for r in rows])
    keys = rows[0][3].keys()
    curves = {kk: np.array([r[3][kk] for r in rows]) for kk in keys}
    rel = {kk: Y / curves[kk] - 1 for kk in keys}
    return Collapse(h=hh, dgamma=dd, x=np.broadcast_to(xs, Y.shape).copy(), y=Y, l_c=crossover_length(hh, dd),
                    curves=curves, deviation={kk: np.max(np.abs(v), axis=1) for kk, v in rel.items()},
                    rms={kk: np.sqrt(np.mean(v**2, axis=1)) for kk, v in rel.items()})


# --------------------------------------------------------------------------- #
# Lattice
# --------------------------------------------------------------------------- #
def lattice_dispersion(Nx, Ny=None, h=0.05, *, gamma=None, dgamma=None, potential="hertz", reference="lattice"):
    """omega_-+ at the allowed k != 0 of an Nx x Ny lattice.

    ``dgamma`` is measured from the lattice's own finite-size gamma_c by default
    (``reference="continuum"`` for the continuum's).

    Returns
    -------
    dict
        ``k`` (n, 2); ``omega_minus``, ``omega_plus`` (n,) signed; ``gamma``, ``dgamma``, ``gamma_c``.
    """
    from yieldphonon.numeric.spectrum import lattice_spectrum

    Nx = check_int("Nx", Nx)
    Ny = Nx if Ny is None else check_int("Ny", Ny)
    mod, h = resolve(potential, h)
    g, dg, gc = resolve_strain(h, gamma, dgamma, potential, reference, Nx, Ny)
    wm, wp = lattice_spectrum(Nx, Ny, gamma=g, h=h, potential=potential)
    return {"k": lattice_k(Nx, Ny, g, h), "omega_minus": frequency(wm), "omega_plus": frequency(wp),
            "gamma": g, "dgamma": dg, "gamma_c": gc}
