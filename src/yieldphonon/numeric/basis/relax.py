r"""The relaxed path of a crystal with a basis: internal shifts s(gamma) minimising the energy per cell.

At each strain gamma of the loading F(gamma) = I + gamma G the sublattices of
a basis do not follow the affine deformation: the shifts s (n_sites, d; s_0 = 0
removes the translation) minimise the energy per cell E(gamma, s) of the bond
set (:mod:`.state`). The relaxed energy, stress and acoustic tensor are those at
s(gamma) (the inner-elasticity correction); the unrelaxed (affine) ones are at
s = 0 and are returned beside them for contrast.

How it works
------------
Newton's method on the reduced gradient g = dE/ds (sites 1..n_sites-1) with the
exact Hessian H_ss = d2E/ds2 (both from the bond forces phi'(r) and the blocks K
of the generated pair kernel), solved by Cholesky. Continuation in gamma from
gamma = 0 (where the relaxation starts from s = 0; for hcp the gradient there
is zero by the site symmetry, so s(0) = 0 to rounding), in steps of at most
``max_step``, each predicted by the tangent ds/dgamma = -H_ss^{-1} H_s,gamma.
Converged when |g| reaches its rounding floor (8 eps sum_b |phi'_b|) or the
Newton step is below 4 eps a. A step that does not converge is halved. When the
converged Hessian is not positive definite (its lowest eigenvalue <= 0: the
zone-centre optical instability, a shuffle), the strain where it happens is
bracketed by bisection and :class:`OpticalInstability` is raised; the path is
never continued past it silently. A step whose Newton solution leaves the branch
(the change of s departs from the trapezoid rule of the tangents at its ends by
more than 5 % of itself: past a symmetric branch point, a supercritical
pitchfork where H_ss's lowest eigenvalue passes through 0 and Newton lands on a
broken-symmetry branch) is halved too. Where the halving reaches its floor, or
a converged state has H_ss singular to 1e-9 of its value at rest, the branch is
probed just past it (1e-9, 1e-8, 1e-7 relative) by Newton restricted to the
complement of the soft mode (the symmetric subspace at a symmetric branch point):
if that continuation is a saddle (H_ss not positive definite), the branch point
is bisected to 1e-12 and :class:`OpticalInstability` is raised; otherwise the
step is a kink (a bond crossing its cutoff) and is taken. A Hertz contact at
zero overlap (its stiffness ~ sqrt(overlap)) makes H_ss singular at one strain
only, positive on both sides: not an instability, and not probed.

The path's results (energy, stress, internal strain) are in :mod:`.path`. Units d = m = kappa = 1.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from yieldphonon.errors import ConvergenceError, YieldphononError
from yieldphonon.model.basis_model import check_basis_model
from yieldphonon.numeric.basis.state import BasisState, basis_arrays

__all__ = ["MAX_STEP", "OpticalInstability", "relax", "relaxed_state", "tangent"]

EPS = np.finfo(float).eps
MAX_STEP = 0.01
"""Largest continuation step in gamma."""
MAX_NEWTON = 60


class OpticalInstability(YieldphononError, ArithmeticError):
    """The zone-centre Hessian H_ss of the internal shifts stops being positive definite on the relaxed path.

    Attributes
    ----------
    gamma_stable : float
        The last strain with a relaxed state of positive-definite H_ss.
    gamma_unstable : float
        The first strain seen without one (|gamma_unstable - gamma_stable| is the bracket's width).
    eigenvalue : float
        The lowest eigenvalue of H_ss at ``gamma_stable`` (units kappa d^(alpha-1)).
    mode : ndarray, shape (n_sites, d)
        Its eigenvector (the shuffle; row 0, the fixed site, is 0).
    """

    def __init__(self, gamma_stable, gamma_unstable, eigenvalue, mode, detail=""):
        self.gamma_stable = float(gamma_stable)
        self.gamma_unstable = float(gamma_unstable)
        self.eigenvalue = float(eigenvalue)
        self.mode = mode
        self.gamma = 0.5 * (self.gamma_stable + self.gamma_unstable)
        super().__init__(f"zone-centre optical instability: the Hessian of the energy in the internal shifts stops "
                         f"being positive definite between gamma = {self.gamma_stable:.16g} and "
                         f"{self.gamma_unstable:.16g} (lowest eigenvalue {self.eigenvalue:.3g} at the stable end)"
                         + (f"; {detail}" if detail else "") + "; the relaxed path is not continued past it")


class _NotConverged(Exception):
    pass


def _lowest(H):
    if H.size == 0:
        return np.inf, np.zeros(0)
    w, V = np.linalg.eigh(H)
    return float(w[0]), V[:, 0]


def _mode(vec, ns, d):
    out = np.zeros((ns, d))
    out[1:] = vec.reshape(ns - 1, d)
    return out


def relax(model, gamma, s0=None, *, max_iter=MAX_NEWTON) -> tuple[BasisState, int]:
    """The relaxed state at ``gamma`` by Newton from ``s0`` (default 0), and the number of Newton steps.

    Parameters
    ----------
    model : BasisModel
    gamma : float
    s0 : ndarray, shape (n_sites, d), optional

    Returns
    -------
    (BasisState, int)
        The converged state (its Hessian is not checked here: see :func:`relaxed_path`) and the iterations.

    Raises
    ------
    ConvergenceError
        Newton did not converge in ``max_iter`` steps or met a Hessian that is not positive definite, or a relative
        shift reached the bond set's skin.
    """
    model = check_basis_model(model)
    g = float(model.check_gamma(gamma))
    try:
        return _newton(basis_arrays(model), g, s0, max_iter, model.bonds.skin, model.spacing)
    except _NotConverged as exc:
        raise ConvergenceError("basis relaxation (Newton on the internal shifts)", str(exc)) from None


def _newton(arrays, gamma, s0, max_iter, skin, a):
    st = BasisState(arrays, gamma, s0)
    ns, d = arrays.n_sites, arrays.dim
    if ns == 1:
        return st, 0
    if np.max(np.linalg.norm(st.s[arrays.q] - st.s[arrays.p], axis=1), initial=0.0) >= skin:
        raise _NotConverged(f"the starting relative internal shift is beyond the bond set's skin ({skin:g} d)")
    for it in range(max_iter + 1):
        g = st.reduced_gradient()
        floor = 8 * EPS * float(np.sum(np.abs(st.bond_forces))) + 1e-300
        if np.max(np.abs(g)) <= floor:
            return st, it
        if it == max_iter:
            break
        H = st.reduced_hessian()
        try:
            L = np.linalg.cholesky(H)
        except np.linalg.LinAlgError:
            raise _NotConverged(f"the Hessian in the internal shifts is not positive definite at gamma = {gamma:.12g} "
                                f"(step {it})") from None
        step = np.linalg.solve(L.T, np.linalg.solve(L, g))
        s = st.s.copy()
        s[1:] -= step.reshape(ns - 1, d)
        ds = s[arrays.q] - s[arrays.p]
        if np.max(np.linalg.norm(ds, axis=1), initial=0.0) >= skin:
            raise _NotConverged(f"a relative internal shift reached the bond set's skin ({skin:g} d) at gamma = "
                                f"{gamma:.12g}")
        st = BasisState(arrays, gamma, s)
        if np.max(np.abs(step)) <= 4 * EPS * a:
            return st, it + 1
    raise _NotConverged(f"Newton did not converge in {max_iter} steps at gamma = {gamma:.12g} (|g| = "
                        f"{np.max(np.abs(st.reduced_gradient())):.3g})")


def tangent(st) -> np.ndarray:
    """ds/dgamma = -H_ss^{-1} H_s,gamma at a relaxed state, shape (n_sites, d) (row 0 = 0)."""
    ns, d = st.n_sites, st.dim
    out = np.zeros((ns, d))
    if ns > 1:
        out[1:] = -st.shift_solve(st.mixed_gamma()[1:].reshape(-1)).reshape(ns - 1, d)
    return out


def _good(arrays, gamma, s0, skin, a):
    """((state, H_min, mode), None) if Newton converges from s0 to a state with positive-definite H_ss, else
    (None, reason) with reason "skin", "indefinite" (H_ss not positive definite) or "newton" (no convergence)."""
    try:
        st, _ = _newton(arrays, gamma, s0, MAX_NEWTON, skin, a)
    except _NotConverged as exc:
        msg = str(exc)
        return None, ("skin" if "skin" in msg else "indefinite" if "positive definite" in msg else "newton"), msg
    w, v = _lowest(st.reduced_hessian())
    return ((st, w, v), None, "") if w > 0 else (None, "indefinite", f"lowest eigenvalue {w:.3g} at gamma = {gamma:.12g}")


def _jumped(cur, new, dg) -> bool:
    """Whether the state ``new`` (at cur.gamma + dg) is not on ``cur``'s branch: the change of the shifts departs
    from the trapezoid rule of the tangents at both ends by more than 5 % of itself. On a smooth branch the
    departure is O(dg^3) (exact for s quadratic in gamma); where Newton lands on another branch (past a symmetric
    branch point, the new branch's amplitude grows like sqrt(gamma - gamma_b)) it is of the order of the change."""
    if cur.n_sites == 1:
        return False
    ds = new.s - cur.s
    err = ds - 0.5 * (tangent(cur) + tangent(new)) * dg
    size = float(np.max(np.abs(ds)))
    return bool(float(np.max(np.abs(err))) > 0.05 * size + 1e3 * EPS * (1.0 + size))


def _saddle_past(arrays, cur, gn, skin):
    """(gamma_stable, gamma_unstable, soft mode) if cur's branch continued a little past ``gn`` is a saddle (H_ss not
    positive definite), the branch point bisected to 1e-12; else None.

    Newton from the tangent predictor restricted to the complement of cur's soft mode v (the symmetric subspace
    at a symmetric branch point, where the gradient has no v component), so that it cannot slide onto a
    broken-symmetry branch; the result counts only if the whole gradient vanishes there (to 1e-10 of the bond
    forces) and the step was smooth.
    """
    sg, scale = np.sign(gn - cur.gamma), max(1.0, abs(gn))
    lo = gn
    for rel in (1e-9, 1e-8, 1e-7):  # just past gn, then further
        gp = gn + sg * rel * scale
        out = _saddle_at(arrays, cur, gp, skin)
        if out is not None:
            for _ in range(30):  # bisect the branch point between the last strain without a saddle and gp
                if abs(out[0] - lo) <= 1e-12 * scale:
                    break
                mid = 0.5 * (lo + out[0])
                m_out = _saddle_at(arrays, cur, mid, skin)
                if m_out is None:
                    lo = mid
                else:
                    out = m_out
            return lo, out[0], out[1]
        lo = gp
    return None


def _saddle_at(arrays, cur, gp, skin):
    ns, d = arrays.n_sites, arrays.dim
    _, v = _lowest(cur.reduced_hessian())
    Pv = np.eye(len(v)) - np.outer(v, v)
    t = tangent(cur)
    t[1:] = (Pv @ t[1:].reshape(-1)).reshape(ns - 1, d)
    st = BasisState(arrays, gp, cur.s + t * (gp - cur.gamma))
    for _ in range(MAX_NEWTON):
        g = Pv @ st.reduced_gradient()
        if np.max(np.abs(g)) <= 8 * EPS * float(np.sum(np.abs(st.bond_forces))) + 1e-300:
            break
        try:
            step = np.linalg.solve(Pv @ st.reduced_hessian() @ Pv + np.outer(v, v), g)
        except np.linalg.LinAlgError:
            return None
        s = st.s.copy()
        s[1:] -= step.reshape(ns - 1, d)
        if np.max(np.linalg.norm(s[arrays.q] - s[arrays.p], axis=1), initial=0.0) >= skin:
            return None
        st = BasisState(arrays, gp, s)
        if np.max(np.abs(step)) <= 4 * EPS * arrays.ba.a:
            break
    else:
        return None
    if np.max(np.abs(st.reduced_gradient())) > 1e-10 * float(np.sum(np.abs(st.bond_forces))):
        return None
    w, vv = _lowest(st.reduced_hessian())
    return (gp, vv) if w < 0 else None


def _branch(model, targets, max_step):
    """Relaxed states at the strains ``targets`` (all of one sign, ascending in |gamma|), by continuation from 0."""
    arrays = basis_arrays(model)
    skin, a = model.bonds.skin, model.spacing
    ns, d = arrays.n_sites, arrays.dim
    start, why, msg = _good(arrays, 0.0, None, skin, a)
    if start is None:
        if why == "skin":
            raise ConvergenceError("basis relaxation at rest", msg)
        w, v = _lowest(BasisState(arrays, 0.0).reduced_hessian())
        raise OpticalInstability(0.0, 0.0, w, _mode(v, ns, d), f"unstable at rest ({msg})")
    cur, cur_g, h_rest = start[0], 0.0, start[1]
    out = []
    for gt in targets:
        while cur_g != gt:
            step = np.sign(gt - cur_g) * min(max_step, abs(gt - cur_g))
            while True:
                gn = gt if abs(gt - cur_g) <= abs(step) else cur_g + step
                pred = cur.s + tangent(cur) * (gn - cur_g)
                res, why, msg = _good(arrays, gn, pred, skin, a)
                tiny_step = abs(step) <= 1e-13 * max(1.0, abs(cur_g))
                if res is not None and ns > 1:
                    jump = _jumped(cur, res[0], gn - cur_g)
                    if jump and not tiny_step:
                        res, why, msg = None, "jump", (f"the relaxed shifts leave the branch between gamma = "
                                                       f"{cur_g:.12g} and {gn:.12g}")
                    elif jump or res[1] <= 1e-9 * h_rest:
                        # a kink (a bond crossing its cutoff), a touch (a Hertz contact at zero overlap: H_ss
                        # singular at one strain only) or a branch point: only at the last does the continuation
                        # of cur's branch past it become a saddle
                        touch = float(np.min(np.abs(cur.xi))) <= 1e-6 * float(np.max(np.abs(cur.xi)))
                        probe = None if touch else _saddle_past(arrays, cur, gn, skin)
                        if probe is not None:
                            raise OpticalInstability(probe[0], probe[1], _lowest(cur.reduced_hessian())[0],
                                                     _mode(probe[2], ns, d), "a branch point of the relaxed path "
                                                     "(its continuation is a saddle)")
                if res is not None:
                    cur, cur_g = res[0], gn
                    break
                if abs(step) <= 1e-13 * max(1.0, abs(cur_g)):
                    w, v = _lowest(cur.reduced_hessian())
                    if why == "indefinite" or (why == "newton" and w <= 1e-6 * h_rest):
                        raise OpticalInstability(cur_g, gn, w, _mode(v, ns, d), msg)
                    raise ConvergenceError("basis relaxation (continuation in gamma)",
                                           f"no relaxed state past gamma = {cur_g:.12g} ({msg}); the lowest "
                                           f"eigenvalue of H_ss there is {w:.3g}, not an optical instability")
                step = step / 2
        out.append(cur)
    return out


def relaxed_state(model, gamma, *, max_step=MAX_STEP) -> BasisState:
    """The relaxed :class:`BasisState` at ``gamma``, by continuation from gamma = 0 (cached per model and strain)."""
    model = check_basis_model(model)
    g = float(model.check_gamma(gamma))
    return _relaxed_cached(model, g, float(max_step))


@lru_cache(maxsize=256)
def _relaxed_cached(model, gamma, max_step):
    return _branch(model, [gamma], max_step)[0]
