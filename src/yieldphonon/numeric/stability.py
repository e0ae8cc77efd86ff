r"""Three stability criteria of the infinite crystal along the loading path, side by side.

``long-wave``
    Strong ellipticity: min over unit u of lambda_min(Lambda_2(u)) > 0
    (:mod:`~yieldphonon.numeric.yielding`); fails at the continuum gamma_c.
``finite-k``
    min over the Brillouin zone, away from k = 0, of lambda_min(Lambda(k)) > 0:
    a zone-interior or zone-boundary phonon may go soft first (as in the
    ideal-strength literature on fcc metals).
``born``
    Born's criterion for the stressed crystal: the symmetrised stress-strain
    coefficients positive definite (:mod:`~yieldphonon.numeric.elastic`). It
    concerns homogeneous strains and is not a dynamical instability; under
    stress it differs from the long-wave criterion.

The crystal yields at the first of long-wave and finite-k (``instability``);
Born's strain is reported beside them. Every strain is signed (the loading sense).

How the finite-k scan works: lambda_min(Lambda(k)) / |k|^2 on an M^d grid of
the zone (reduced coordinates of the deformed reciprocal lattice), along the
strain scan; only local minima of the grid away from |k| < 0.15 |b|_min (the
long-wave region, which the first criterion covers) count. At the first strain
where one is <= 0 it is polished by a local minimisation in k (kept outside
the long-wave region) and the strain refined by brentq with it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from yieldphonon.errors import NoYieldError
from yieldphonon.numeric.dynmat import lam, lam_from_factors, state
from yieldphonon.numeric.eigen import eigvalsh
from yieldphonon.numeric.elastic import born_min_eigenvalue
from yieldphonon.numeric.geometry import EPS, bond_arrays, bond_blocks, scan_strains
from yieldphonon.numeric.longwave import min_over_sphere

__all__ = ["Criterion", "StabilityReport", "stability", "first_instability", "finite_k_yield", "born_yield",
           "criteria_curves", "KEEP_OUT"]

KEEP_OUT = 0.15
TIE_RTOL = 1e-11
"""Criteria whose failure strains agree to this relative tolerance fail together (``simultaneous``): the finite-k
and Born strains are float64 roots, good to about 1e-12 relative (the long-wave one is refined with mpmath)."""
"""The finite-k scan leaves out |k| < KEEP_OUT |b|_min (the long-wave criterion's domain)."""


@dataclass(frozen=True)
class Criterion:
    """One criterion: where it fails on the path (``gamma`` None: not for |gamma| <= gamma_max) and how."""

    name: str
    gamma: float | None
    detail: dict = field(default_factory=dict)


def _zone_grid(model, M):
    """Reduced coordinates x (M^d, d) of a periodic grid of the zone, and the keep-out mask |k| < KEEP_OUT |b|_min."""
    d = model.dim
    ax = (np.arange(M) - M // 2) / M
    X = np.stack(np.meshgrid(*([ax] * d), indexing="ij"), -1).reshape(-1, d)
    b = model.reciprocal_vectors(0.0)
    bmin = float(np.min(np.linalg.norm(b, axis=1)))
    out = np.linalg.norm(X @ b, axis=1) < KEEP_OUT * bmin
    return X, out


def _normalised(model, gammas, X):
    """s(k) = lambda_min(Lambda(k)) / |k|^2 on the reduced grid X for each strain, shape (n_gamma, n)."""
    ba = bond_arrays(model)
    n = model.bonds.n
    f = 4 * np.sin(np.pi * (X @ n.T)) ** 2  # k.R = 2 pi x.n, independent of the strain
    g = np.atleast_1d(np.asarray(gammas, dtype=float))
    K = bond_blocks(ba, g)
    d = model.dim
    L = np.einsum("nb,gbe->gne", f, K.reshape(K.shape[0], K.shape[1], d * d)).reshape(len(g), -1, d, d)
    w = eigvalsh(L)[..., 0]
    k2 = np.stack([np.einsum("ni,ni->n", X @ model.reciprocal_vectors(x), X @ model.reciprocal_vectors(x))
                   for x in g])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(k2 > 0, w / np.where(k2 > 0, k2, 1.0), np.inf)


def _local_minima(S, out, M, d):
    """Grid points that are local minima of S on the periodic grid, away from (and not next to) the keep-out region."""
    import itertools

    A = S.reshape((M,) * d)
    mask = out.reshape((M,) * d)
    near = mask.copy()
    ok = np.ones_like(A, dtype=bool)
    for shift in itertools.product((-1, 0, 1), repeat=d):  # all 3^d - 1 neighbours (valleys may run diagonally)
        if any(shift):
            ok &= A <= np.roll(A, shift, axis=tuple(range(d)))
            near |= np.roll(mask, shift, axis=tuple(range(d)))
    return (ok & ~near).reshape(-1)


def _polish_k(model, gamma, x0, kappa):
    """Local minimum of lambda_min(Lambda(k))/|k|^2 near reduced x0, kept at |k| >= kappa; (value, x, on_edge)."""
    from scipy.optimize import minimize

    import itertools

    st = state(bond_arrays(model), gamma)
    n = model.bonds.n
    b = model.reciprocal_vectors(gamma)
    shifts = np.array(list(itertools.product((-1, 0, 1), repeat=model.dim)), dtype=float)

    def k_norm(x):
        """|k| of the shortest equivalent of x (Lambda is periodic: every reciprocal lattice vector is a k = 0)."""
        y = x - np.round(x)
        return float(np.min(np.linalg.norm((y + shifts) @ b, axis=1)))

    def fun(x):
        kk = k_norm(x)
        if kk < kappa:
            return np.inf
        f = 4 * np.sin(np.pi * (n @ x)) ** 2
        return float(eigvalsh(lam_from_factors(st, f[None, :]))[0, 0]) / kk**2

    res = minimize(fun, x0, method="Nelder-Mead", options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 3000})
    x = res.x
    edge = k_norm(x) < 1.02 * kappa
    return float(res.fun), x, edge


def finite_k_yield(model, M=None) -> Criterion:
    """The finite-k criterion: the first strain where an isolated k away from 0 goes soft, and that k.

    Only local minima of lambda_min(Lambda(k)) / |k|^2 on the zone grid count, away
    from the long-wave region |k| < KEEP_OUT |b|_min and its neighbours: the
    valley that spreads out from k = 0 past the long-wave yield is monotone in |k|
    and has none, so a long-wave instability is never reported here.
    """
    M = M or (32 if model.dim == 2 else 16)
    d = model.dim
    X, out = _zone_grid(model, M)
    bmin = float(np.min(np.linalg.norm(model.reciprocal_vectors(0.0), axis=1)))
    kappa = KEEP_OUT * bmin * 0.999
    s = model.sense
    grid = scan_strains(model)
    first = None
    for j0 in range(0, len(grid), 24):
        S = _normalised(model, s * grid[j0:j0 + 24], X)
        for j, row in enumerate(S):
            row = np.where(out, np.inf, row)
            mins = _local_minima(row, out, M, d)
            if np.any(mins & (row <= 0)):
                first = (j0 + j, X[np.nonzero(mins & (row <= 0))[0][np.argmin(row[mins & (row <= 0)])]])
                break
        if first is not None:
            break
    if first is None:
        return Criterion("finite-k", None, {"grid": M, "keep_out": KEEP_OUT})
    i, x0 = first
    if i == 0:
        val, x, _ = _polish_k(model, 0.0, x0, kappa)
        return Criterion("finite-k", 0.0, {"unstable_at_rest": True, "k": (x @ model.reciprocal_vectors(0.0)).tolist(),
                                           "k_reduced": x.tolist(), "lambda_min_over_k2": val})
    lo, hi = s * grid[i - 1], s * grid[i]
    x_best = x0

    def f(g):
        nonlocal x_best
        val, x, _ = _polish_k(model, g, x_best, kappa)
        x_best = x
        return val

    from scipy.optimize import brentq

    try:
        j = i - 1  # the polished minimum can be below the grid's: step back to a strain where it is positive
        while j > 0 and f(s * grid[j]) <= 0:
            j -= 1
        lo = s * grid[j]
        hi = s * grid[j + 1] if j + 1 < i else hi
        if f(lo) <= 0:
            return Criterion("finite-k", None, {"grid": M, "note": "the soft grid minimum could not be bracketed"})
        g = brentq(f, lo, hi, xtol=1e-300, rtol=1e-13, maxiter=100)
    except ValueError:
        return Criterion("finite-k", None, {"grid": M, "note": "the soft grid minimum could not be bracketed"})
    _, x, edge = _polish_k(model, g, x_best, kappa)
    x = x - np.round(x)
    b = model.reciprocal_vectors(g)
    k = x @ b
    return Criterion("finite-k", float(g), {"k": k.tolist(), "k_reduced": x.tolist(), "grid": M, "on_keep_out_edge": edge,
                                            "k_over_bmin": float(np.linalg.norm(k) / np.min(np.linalg.norm(b, axis=1)))})


def born_yield(model) -> Criterion:
    """Born's criterion: the first strain where the stressed stiffness B loses positive definiteness."""
    s = model.sense
    grid = scan_strains(model)
    vals = []
    for g in grid:
        vals.append(born_min_eigenvalue(model, s * g)[0])
        if vals[-1] <= 0:
            break
    vals = np.array(vals)
    w0, e0 = born_min_eigenvalue(model, 0.0)
    if not w0 > 0:
        return Criterion("born", 0.0, {"unstable_at_rest": True, "min_eigenvalue": w0, "strain_mode": e0.tolist()})
    neg = np.nonzero(vals <= 0)[0]
    if neg.size == 0:
        return Criterion("born", None, {})
    i = int(neg[0])
    from scipy.optimize import brentq

    g = brentq(lambda x: born_min_eigenvalue(model, x)[0], s * grid[i - 1], s * grid[i], xtol=1e-300, rtol=1e-14)
    w, e = born_min_eigenvalue(model, g)
    return Criterion("born", float(g), {"strain_mode": e.tolist()})


@dataclass(frozen=True)
class StabilityReport:
    """The stability of a model along its loading path.

    Attributes
    ----------
    model : Model
    stable_at_rest : bool
    at_rest : dict
        The most unstable long-wave mode at rest (``k_direction``,
        ``polarisation``, ``lambda_min``) and Born's smallest eigenvalue there.
    long_wave, finite_k, born : Criterion
    instability : str or None
        ``"long-wave"`` or ``"finite-k"``: which dynamical instability comes first
        (None: unstable at rest, or none on the path).
    gamma_c : float or None
        The strain of that instability.
    first : str or None
        The first of all three criteria to fail.
    """

    model: object
    stable_at_rest: bool
    at_rest: dict
    long_wave: Criterion
    finite_k: Criterion
    born: Criterion
    instability: str | None
    gamma_c: float | None
    first: str | None
    seconds: float
    simultaneous: tuple = ()

    def summary(self) -> dict:
        """JSON-ready."""
        def crit(c):
            return {"gamma": c.gamma, **c.detail}

        return {"stable_at_rest": self.stable_at_rest, "at_rest": self.at_rest, "instability": self.instability,
                "gamma_c": self.gamma_c, "first": self.first, "simultaneous": list(self.simultaneous),
                "criteria": {"long-wave": crit(self.long_wave), "finite-k": crit(self.finite_k), "born": crit(self.born)}}


def stability(model, M=None) -> StabilityReport:
    """Check the crystal at rest and follow all three criteria along the path.

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> r = stability(Model("square", "hertz", h=0.05))
    >>> r.stable_at_rest, r.gamma_c
    (False, None)
    """
    t0 = time.perf_counter()
    from yieldphonon.numeric.yielding import UnstableAtRest, continuum_yield

    st0 = state(bond_arrays(model), 0.0)
    sd = min_over_sphere(st0.T)
    bw, be = born_min_eigenvalue(model, 0.0)
    at_rest = {"k_direction": sd.u.tolist(), "polarisation": sd.polarisation.tolist(), "lambda_min": sd.value,
               "born_min_eigenvalue": bw}
    fk = finite_k_yield(model, M)
    scale = abs(float(sd.eigenvalues[-1]))
    lw_stable = sd.value > 1e-12 * scale
    stable = lw_stable and not (fk.gamma == 0.0)
    try:
        cy = continuum_yield(model) if lw_stable else None
        lw = Criterion("long-wave", None if cy is None else cy.gamma_c,
                       {} if cy is None else {"soft_direction": cy.u_c.tolist(), "theta_c": cy.theta_c,
                                              "polarisation": cy.polarisation.tolist(), "relative_error": cy.error})
    except UnstableAtRest:
        lw, stable = Criterion("long-wave", 0.0, {"unstable_at_rest": True}), False
    except NoYieldError as exc:
        lw = Criterion("long-wave", None, {"note": str(exc)})
    born = born_yield(model)
    if not stable:
        if fk.gamma == 0.0 and lw_stable:
            at_rest["finite_k_mode"] = fk.detail
        return StabilityReport(model, False, at_rest, lw, fk, born, None, None, None, time.perf_counter() - t0)
    # strains that agree to TIE_RTOL fail together (e.g. fcc at small h, where the opening of one bond softens
    # the long waves and a zone-boundary phonon at once): then the precisely computed one is reported
    order = {"long-wave": 0, "finite-k": 1, "born": 2}
    allc = sorted(((abs(c.gamma), order[c.name], c.name) for c in (lw, fk, born) if c.gamma is not None))
    ties = tuple(n for a, _, n in allc if allc and a <= allc[0][0] * (1 + TIE_RTOL))
    dyn = [(a, o, n) for a, o, n in allc if n != "born"]
    inst, gc = (None, None)
    if dyn:
        dyn_ties = [x for x in dyn if x[0] <= dyn[0][0] * (1 + TIE_RTOL)]
        inst = min(dyn_ties, key=lambda x: x[1])[2]
        gc = (lw if inst == "long-wave" else fk).gamma
    first = min((x for x in allc if x[2] in ties), key=lambda x: x[1])[2] if allc else None
    return StabilityReport(model, True, at_rest, lw, fk, born, inst, gc, first, time.perf_counter() - t0,
                           ties if len(ties) > 1 else ())


def first_instability(model) -> float:
    """The strain of the first dynamical instability (long-wave or finite-k); NoYieldError if none."""
    r = stability(model)
    if not r.stable_at_rest:
        raise NoYieldError("lattice", f"{model.label} is unstable at rest")
    if r.gamma_c is None:
        raise NoYieldError("gamma", f"{model.label} has no instability for |gamma| <= {model.gamma_max:g}")
    return r.gamma_c


def criteria_curves(model, gammas, M=None) -> dict:
    """The three criteria as functions of the strain (for plotting them against gamma).

    Returns
    -------
    dict of ndarray, shape (n_gamma,)
        ``gamma``; ``long_wave``: min_u lambda_min(Lambda_2(u)) (polished);
        ``finite_k``: the lowest grid local minimum of lambda_min(Lambda(k))/|k|^2
        away from the long-wave region (inf where there is none); ``born``: the
        smallest eigenvalue of Born's matrix. Each is > 0 where its criterion holds.
    """
    from yieldphonon.numeric.yielding import ellipticity

    g = np.asarray(gammas, dtype=float)
    for x in g:
        model.check_gamma(x)
    M = M or (32 if model.dim == 2 else 16)
    X, out = _zone_grid(model, M)
    S = _normalised(model, g, X)
    fk = []
    for row in S:
        row = np.where(out, np.inf, row)
        mins = _local_minima(row, out, M, model.dim)
        fk.append(float(row[mins].min()) if np.any(mins) else np.inf)
    return {"gamma": g, "long_wave": ellipticity(model, g, polish=True), "finite_k": np.array(fk),
            "born": np.array([born_min_eigenvalue(model, x)[0] for x in g])}
