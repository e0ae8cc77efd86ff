r"""The continuum (long-wave) yield strain of any model, with its error bound (eqmain:lambda_0).

gamma_c is the first strain on the loading path (gamma > 0 for the positive
sense, < 0 for the negative) at which E(gamma) = min_u lambda_min(Lambda_2(u))
reaches 0 (:mod:`~yieldphonon.numeric.longwave`); u_c is the minimiser (theta_c
in 2D, eqmain:lambda_theta_0). E reaches 0 in one of two ways (``kind``):

``long-wave``
    a softening: E falls continuously through 0;
``stiffness-jump``
    E jumps from > 0 to < 0 where a bond crosses its cutoff and its stiffness
    jumps (Hooke and power laws with alpha <= 1 when a contact opens; truncated
    potentials whose force or stiffness is not 0 at the cutoff): an instability
    too (a periodic crystal and the quasistatic engine yield there), reported
    with the bond and its exact crossing strain.

How it works
------------
1. *Scan.* E on the strain scan of :func:`~yieldphonon.numeric.geometry.scan_strains`
   (geometric from 1e-14 gamma_max, linear to gamma_max, dense just below every
   contact opening), a global search at every strain, many strains per batch
   (:func:`~yieldphonon.numeric.longwave.screen`; in 2D exactly,
   :func:`~yieldphonon.numeric.lambda2_2d.circle_minima`, and at most strains from bounds alone), stopping
   at the first strain where E <= 0. E(0) <= 0: unstable at rest (:class:`UnstableAtRest`);
   none: no long-wave yield on the path (:class:`~yieldphonon.errors.NoYieldError`).
2. *Bracket.* The last strain with E > 0 and the first with E <= 0, both
   checked by the full global search (step back while E <= 0). A bond crossing
   its cutoff inside splits it: E is evaluated on both sides of the crossing
   (the bond's gap at 0+ and at 0); a jump from > 0 to <= 0 there is the
   ``stiffness-jump``, else the side that keeps the sign change is kept.
3. *Root.* Newton's method in gamma with dE/dgamma = v.(dLambda_2/dgamma) v at
   u_c (Hellmann-Feynman; the envelope theorem), safeguarded by the bracket
   (secant, then bisection, where a step leaves it), with the global search at
   every strain it decides on: the soft valley can change before yield.
4. *Error bound* (:func:`error_bound`) and mpmath refinement where it exceeds
   ``rtol`` (:func:`~yieldphonon.numeric.yield_precise.refine_precise`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.model.model import Model, check_model
from yieldphonon.errors import ConvergenceError, NoYieldError, ParameterError, check_int, check_positive
from yieldphonon.numeric.eigen import KERNEL_ULPS
from yieldphonon.numeric.ellipticity import (Ellipticity, Point, UnstableAtRest, ellipticity, residual_tol,
                                             rest_direction, unstable_at_rest)
from yieldphonon.numeric.geometry import (CROSSING_GAP, EPS, cutoff_crossings, gap_error_and_slope, scan_strains,
                                          simultaneous_crossings)
from yieldphonon.numeric.roots import bordered_newton_step, bracketed_root
from yieldphonon.numeric.yield_2d import sampled_root, scan_2d
from yieldphonon.outputs import Described, Variable

__all__ = ["ContinuumYield", "continuum_yield", "ellipticity", "UnstableAtRest", "error_bound", "rest_direction",
           "KINDS"]

KINDS = ("long-wave", "stiffness-jump")
"""How E reaches 0: a softening, or a jump where a bond crosses its cutoff."""
JUMP_RTOL = 1e-9
"""A crossing is a stiffness jump if E falls across it by more than this times the largest eigenvalue."""
CHUNK = 24
"""Strains screened per batch (the scan stops at the first batch with a sign change)."""


@dataclass(frozen=True)
class ContinuumYield(Described):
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
        Soft eigenvector of Lambda_2(u_c) at gamma_c (just past it for a stiffness jump).
    error : float
        Bound on the relative error of gamma_c.
    method : str
        ``"float64"`` or ``"mpmath (N digits)"``.
    precise : tuple or None
        (gamma_c, u_c) as mpmath numbers when refined.
    dgamma_E : float
        dE/dgamma at gamma_c (d_gamma Omega_2 along u_c), for error propagation (0 for a jump).
    seconds : float
    kind : str
        ``"long-wave"`` (a softening) or ``"stiffness-jump"`` (see the module).
    bond : tuple of int or None
        For a stiffness jump, the coordinates n of the bond that crosses its cutoff.
    jump : float or None
        For a stiffness jump, E just before minus E just after (units of lambda).
    """

    model: Model
    gamma_c: float
    u_c: np.ndarray
    theta_c: float | None
    polarisation: np.ndarray
    error: float
    method: str
    precise: tuple | None
    dgamma_E: float
    seconds: float
    kind: str = "long-wave"
    bond: tuple | None = None
    jump: float | None = None

    @property
    def h(self) -> float:
        return self.model.h

    def summary(self) -> dict:
        """JSON-ready summary."""
        return {"gamma_c": self.gamma_c, "kind": self.kind, "theta_c": self.theta_c,
                "soft_direction": self.u_c.tolist(), "polarisation": self.polarisation.tolist(),
                "relative_error": self.error, "method": self.method,
                "bond": None if self.bond is None else list(self.bond), "jump": self.jump}

    def variables(self) -> dict:
        """gamma_c, relative_error, theta_c (NaN in 3D) as numbers; u_c and the polarisation along ``dim``."""
        th = math.nan if self.theta_c is None else self.theta_c
        return {"gamma_c": Variable(self.gamma_c, (), "1", "continuum yield strain (signed)"),
                "relative_error": Variable(self.error, (), "1", "bound on the relative error of gamma_c"),
                "theta_c": Variable(th, (), "rad", "polar angle of u_c (2D)"),
                "u_c": Variable(self.u_c, ("dim",), "1", "soft direction of k (lab frame)"),
                "polarisation": Variable(self.polarisation, ("dim",), "1", "soft eigenvector of Lambda_2(u_c)")}

    def text(self) -> str:
        """One line: gamma_c, how E reaches 0, the error bound and the soft direction."""
        from yieldphonon.numeric.criteria import LongWaveCriterion

        return LongWaveCriterion.from_yield(self).line(self.model.label)


# ------------------------------------------------------------------------------------------ error bound
def error_bound(ba, st, sd, dE) -> float:
    """Relative error bound of a float64 root gamma_c of E from the float64 errors there.

    How it works: the rounding error delta xi_b of the gap of bond b (:func:`~yieldphonon.numeric.geometry.gap_error`)
    changes E by |dE/d xi_b| delta xi_b to first order, with dE/d xi_b = -(R_b.u)^2 v.(dK_b/dr) v
    (Hellmann-Feynman); with the rounding of the eigenvalue and of the bond sums, the error of E divided
    by |dE/dgamma| bounds that of the root. A bond whose gap is within its own rounding (the one that
    nearly opens at small h) pins the root by its geometry: it adds delta xi_b / |d xi_b/d gamma|.
    """
    u, v = sd.u, sd.polarisation
    R, r, g = st.R, st.r, float(st.gamma)
    lam_max = abs(float(sd.eigenvalues[-1]))
    dxi, dxi_dg = gap_error_and_slope(ba, g)
    _, dphi, ddphi, dddphi = st.pair
    nu_v = (R @ v) / r
    t_r = (ddphi - dphi / r) / r
    a_r = dddphi - t_r  # dK/dr at fixed direction, projected on the soft polarisation
    mu2 = (R @ u) ** 2
    err_E = KERNEL_ULPS * EPS * lam_max + (len(r) + 4) * EPS * float((mu2 * np.abs(st.K).max(axis=(1, 2))).sum())
    unresolved = (np.abs(st.xi) <= 16 * dxi) & (np.abs(dxi_dg) > 16 * EPS * ba.a * ba.norm)
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = mu2 * np.abs(a_r * nu_v**2 + t_r) * dxi  # |dE/d xi_b| delta xi_b
        total = float(terms.sum())
        if total != total:  # NaN (0 inf of a bond at its cutoff) left out, as by nansum
            total = float(terms[terms == terms].sum())
        err_E += total
        pinned = float((dxi[unresolved] / np.abs(dxi_dg[unresolved])).sum()) if unresolved.any() else 0.0
    dg = err_E / max(abs(dE), 1e-300) + pinned + 4 * EPS * abs(g)
    return dg / abs(g) if g != 0 else math.inf


# ------------------------------------------------------------------------------------------ the solver
@logged
def continuum_yield(model, *, rtol=1e-12, precise=None, digits=None) -> ContinuumYield:
    """The continuum yield strain (cached per model and options; see :func:`_continuum_yield`)."""
    model = check_model(model)
    return _continuum_yield_cached(model, float(rtol) if isinstance(rtol, (int, float)) else rtol, precise, digits)


@lru_cache(maxsize=256)
def _continuum_yield_cached(model, rtol, precise, digits):
    return _continuum_yield(model, rtol=rtol, precise=precise, digits=digits)


def _scan(E, model):
    """(strains, values, i): the scan's signed strains, E on them up to the first E <= 0, and its index.

    How it works: T(gamma) of every scan strain in one batch; E(0) by the full search (E(0) <= 0, to
    1e-12 of the stiffness: UnstableAtRest). Strains certified stable need no search: in 3D by Weyl's
    inequality, which bounds |E(gamma) - E(0)| by the norm of T(gamma) - T(0) as a d^2 x d^2 matrix
    (lambda_min(Lambda_2(u)) changes by at most ||Delta Lambda_2(u)|| <= ||Delta T||_F for unit u); in 2D by
    the trigonometric bounds of det Lambda_2 and tr Lambda_2 over all directions, and certified unstable by
    det < 0 along one of 128 directions (:func:`~yieldphonon.numeric.yield_2d.scan_2d`). The rest is screened in batches
    (:meth:`~yieldphonon.numeric.ellipticity.Ellipticity.screen_tensors`) up to the first E <= 0.
    """
    s = model.sense
    grid = s * scan_strains(model)
    d = E.dim
    if d == 2:
        return scan_2d(E, model, grid)
    Ts = E.tensors(grid)
    E.set_rest(Ts[0])  # grid[0] = 0
    Tf = Ts.reshape(len(grid), d * d, d * d)
    vals = np.full(len(grid), np.nan)
    dirs = np.zeros((len(grid), d))
    rest = E.at(0.0)
    vals[0], dirs[0] = rest.value, rest.u
    if not vals[0] > 1e-12 * E.scale0:
        raise unstable_at_rest(model)
    dT = np.sqrt(np.einsum("gij,gij->g", Tf - Tf[0], Tf - Tf[0]))
    certified = dT < vals[0] * (1 - 1e-9)
    certified[0] = True
    vals[certified] = vals[0] - dT[certified]  # lower bounds (> 0); the strain before the first screened one is
    todo = np.nonzero(~certified)[0]  # screened too, so that the bracket's lower end has its exact value
    if todo.size and todo[0] > 1:
        todo = np.concatenate([[todo[0] - 1], todo])
    j0, size = 0, 4
    while j0 < len(todo):  # batches growing from 4 strains: the crossing is usually among the first few screened
        idx = todo[j0:j0 + size]
        vals[idx], dirs[idx] = E.screen_tensors(Tf[idx])
        neg = np.nonzero(vals[idx] <= 0)[0]
        if neg.size:
            return grid, (vals, dirs), int(idx[neg[0]])
        j0, size = j0 + size, min(2 * size, CHUNK)
    raise NoYieldError("gamma", f"no long-wave softening of {model.label} for |gamma| <= {model.gamma_max:g} "
                                f"(min over directions of lambda_min(Lambda_2) stays > 0)")


def _bracket(E, model, grid, screened, i):
    """The final bracket (lo point, hi point): E(lo) > 0 >= E(hi) by the full global search.

    In 2D the screen is that search already (exact). In 3D the screen's value at the upper end is that of a
    polished direction, so E <= it <= 0 there for certain; the lower end is searched again with the full grid
    (a valley the coarse screen missed would put the first crossing earlier: then step back).
    """
    vals, dirs = screened[:2]
    hi = Point(float(grid[i]), float(vals[i]), u=dirs[i])
    if E.dim == 2:  # E's sign for certain at both ends; its value where the scan screened exactly
        exact = screened[2]
        return (Point(float(grid[i - 1]), float(vals[i - 1]), u=dirs[i - 1], exact=bool(exact[i - 1])),
                Point(float(grid[i]), float(vals[i]), u=dirs[i], exact=bool(exact[i])))
    j = i - 1
    lo = E.at(grid[j])
    while j > 0 and not lo.value > 0:  # the screen can miss a valley that the full search sees
        j -= 1
        hi, lo = lo, E.at(grid[j])
    if not lo.value > 0:
        raise unstable_at_rest(model)
    return lo, hi


def _crossing(E, model, lo, hi):
    """Split the bracket at bond crossings: ('jump', crossing, before, after) or ('smooth', lo, hi)."""
    a, b = sorted((abs(lo.gamma), abs(hi.gamma)))
    inside = [c for c in E.crossings if a < c[0] <= b]
    s = model.sense
    for gb, bonds, opens in simultaneous_crossings(inside):
        g = s * gb
        before = E.at(g, force=(bonds, CROSSING_GAP if opens else 0.0))
        after = E.at(g, force=(bonds, 0.0 if opens else CROSSING_GAP))
        if not before.value > 0:
            return "smooth", lo, before
        if not after.value > 0:
            if before.value - after.value > JUMP_RTOL * E.scale0:
                return "jump", (g, bonds[0], opens), before, after
            return "smooth", before, after  # E vanishes at the crossing itself (to rounding)
        lo = after
    return "smooth", lo, hi



def _root(E, lo, hi):
    """Safeguarded Newton on E in the bracket (E(lo) > 0 >= E(hi)); the point at the root.

    :func:`~yieldphonon.numeric.roots.bracketed_root` with dE/dgamma (Hellmann-Feynman), the global search at
    every strain it evaluates.
    """
    def f(g) -> tuple[float, Point]:
        p = E.at(g)
        return p.value, p

    g, _, p = bracketed_root(f, lo.gamma, hi.gamma, (lo.value, lo), (hi.value, hi),
                             derivative=lambda x, pt: E.slope(pt),
                             method="continuum yield (safeguarded Newton on min_u lambda_min)")
    return p if p is not None and p.sd is not None else E.at(g)


def _joint_newton(E, lo, hi, u0, step_tol=1e-9, max_iter=30):
    """Newton's method on (gamma, u) jointly for E's valley through ``u0``: f = 0 and grad_u f = 0.

    f is lambda_min(Lambda_2(u)) (3D) or det Lambda_2(u) (2D); the Jacobian [[f_gamma, g^T], [g_gamma, H]]
    comes from :func:`~yieldphonon.numeric.longwave.local_expansion` / ``circle_local``. Returns
    (gamma, u), or None if a step leaves the bracket or it does not converge (the caller falls back
    to :func:`_root`); the caller checks the result with the global search. It stops after a step
    below ``step_tol`` (relative in gamma, radians in u): with quadratic convergence the error left is of the
    order of its square, and the caller adds the residual of E at the result to the error bound.
    """
    a, b = sorted((lo.gamma, hi.gamma))
    w = lo.value / (lo.value - hi.value)  # the secant's weight of hi: the start of gamma and of u
    g = lo.gamma + w * (hi.gamma - lo.gamma)
    u = np.asarray(u0, dtype=float)
    if lo.u is not None and hi.u is not None:  # u between the ends' minimisers (+-u is one direction)
        ul = np.asarray(lo.u, dtype=float)
        ul = ul if float(ul @ u) >= 0 else -ul
        if float(ul @ u) > 0.9:  # the same valley at both ends
            u = (1 - w) * ul + w * u
            u = u / np.linalg.norm(u)
    for _ in range(max_iter):
        f, grad, H, f_g, g_g, B = E.local(g, u)
        step = bordered_newton_step(f, grad, H, f_g, g_g)
        if step is None:
            return None
        ds = step[1:]
        nrm = float(np.linalg.norm(ds))
        if nrm > 0.2:
            return None
        g_new = g + step[0]
        if not a < g_new < b:
            return None
        u = u + B @ ds
        u = u / np.linalg.norm(u)
        # quadratic convergence: a step below 1e-9 leaves an error of its square, below rounding
        done = abs(step[0]) <= step_tol * abs(g_new) and nrm <= step_tol
        g = g_new
        if done:
            return g, u
    return None


def _step_tol(rtol):
    """The joint Newton's last step for a caller's ``rtol``: 1e-9 (to rounding) unless rtol > 1e-10, then
    1e-2 sqrt(rtol) (at most 1e-5), whose square, times the iteration's constant (~10 measured), is far below rtol."""
    return 1e-9 if rtol <= 1e-10 else min(1e-5, 1e-2 * math.sqrt(rtol))


def _solve(E, model, lo, hi, rtol=1e-12):
    """The root point in the bracket: in 2D from E sampled inside it (:func:`~yieldphonon.numeric.yield_2d.sampled_root`); else (or if that
    leaves a residual) joint Newton from the softer end's valley, checked globally; else :func:`_root`."""
    if E.dim == 2:
        p, (lo, hi) = sampled_root(E, lo, hi, rtol)
        if p is not None:
            return p
    out = _joint_newton(E, lo, hi, hi.u, step_tol=_step_tol(rtol))
    if out is not None:
        p = E.at(out[0])
        tol = residual_tol(E, lo, hi, p.gamma, rtol)
        if abs(p.value) <= tol and abs(float(p.sd.u @ out[1])) > 1 - 1e-6:
            return p
        if p.value < -tol:  # another valley is lower there: the first crossing lies before it
            return _root(E, lo, p)
    return _root(E, lo, hi)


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
    >>> round(c.gamma_c, 10), round(c.theta_c / 3.141592653589793, 6), c.kind
    (0.1114067326, 0.531003, 'long-wave')
    >>> j = continuum_yield(Model("triangular", "hooke", h=0.05))
    >>> j.kind, j.bond, round(j.gamma_c, 9)
    ('stiffness-jump', (0, 1), 0.113574947)
    """
    t0 = time.perf_counter()
    check_positive("rtol", rtol)
    if not rtol < 1:
        raise ParameterError("rtol", f"must be in (0, 1), got {rtol!r}")
    if digits is not None:
        digits = check_int("digits", digits, minimum=16, maximum=400)
    E = Ellipticity(model)
    grid, screened, i = _scan(E, model)
    lo, hi = _bracket(E, model, grid, screened, i)
    split = _crossing(E, model, lo, hi)
    if split[0] == "jump":
        return _jump_result(model, split, t0, precise, digits)
    _, lo, hi = split
    p = hi if hi.sd is not None and hi.value == 0 else _solve(E, model, lo, hi, rtol)
    dE = E.slope(p)
    # the bound of the float64 evaluation, plus the residual of E at the root to first order
    err = error_bound(E.ba, p.st, p.sd, dE) + abs(p.value) / max(abs(dE), 1e-300) / max(abs(p.gamma), 1e-300)
    u = p.sd.u
    res = ContinuumYield(model=model, gamma_c=float(p.gamma), u_c=u, theta_c=_theta(model, u),
                         polarisation=p.sd.polarisation, error=float(err), method="float64", precise=None, dgamma_E=dE,
                         seconds=time.perf_counter() - t0)
    if precise or (precise is None and err > rtol):
        need = digits or max(30, int(math.ceil(math.log10(max(err, 1e-300) / (EPS * rtol)))) + 16)
        need = max(need, _contact_digits(model))
        if need > 400:
            a = float(model.potential.exponent)
            raise NoYieldError("h", f"the long-wave yield point of {model.label} lies within h^(1 + 1/(alpha - 1)) = "
                                    f"1e{-_contact_digits(model) + 20} of the opening of a contact (alpha = {a:g}): "
                                    "beyond 400 digits; use a larger h or the h-series (yieldphonon series)")
        w = max(100 * err, 1e-10) * abs(p.gamma)
        near = (max(min(abs(lo.gamma), abs(hi.gamma)), abs(p.gamma) - w), min(max(abs(lo.gamma), abs(hi.gamma)),
                                                                             abs(p.gamma) + w))
        s = model.sense
        try:
            res = _refine(res, need, bracket=(s * near[0], s * near[1]))
        except ConvergenceError:
            res = _refine(res, need, bracket=(lo.gamma, hi.gamma))
        return ContinuumYield(**{**res.__dict__, "seconds": time.perf_counter() - t0})
    return res


def _theta(model, u):
    """theta_c in [0, pi) of the soft direction u (2D; None in 3D)."""
    return math.atan2(u[1], u[0]) % math.pi if model.dim == 2 else None


def _jump_result(model, split, t0, precise, digits):
    """The ContinuumYield of a stiffness jump at a bond crossing (exact crossing strain, mpmath if asked)."""
    _, (g, bond, opens), before, after = split
    gc, err, method, prec = g, 8 * EPS, "float64", None
    if precise:
        import mpmath as mp

        from yieldphonon.numeric.geometry import bond_arrays_mp

        dps = (digits or 30) + 10
        ba = bond_arrays_mp(model, dps)
        with mp.workdps(dps):
            xs = [c for c in cutoff_crossings(ba, model.sense) if c[1] == bond]
            gm = model.sense * min(xs, key=lambda c: abs(float(c[0]) - abs(g)))[0]
        gc, err, method, prec = float(gm), 10.0 ** -(digits or 30), f"mpmath ({digits or 30} digits)", (gm, None)
    u = after.sd.u
    return ContinuumYield(model=model, gamma_c=float(gc), u_c=u, theta_c=_theta(model, u),
                          polarisation=after.sd.polarisation,
                          error=float(max(err, 0.5 * EPS)), method=method, precise=prec, dgamma_E=0.0,
                          seconds=time.perf_counter() - t0, kind="stiffness-jump",
                          bond=tuple(int(x) for x in model.bonds.n[bond]), jump=float(before.value - after.value))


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
