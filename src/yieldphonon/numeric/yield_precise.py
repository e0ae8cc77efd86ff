r"""The continuum yield point refined with mpmath to any number of digits (eqmain:lambda_0).

The float64 root of :mod:`~yieldphonon.numeric.yielding` is refined here when
its error bound exceeds the tolerance asked for (small h, where the bond that
nearly opens has an h^3-small gap) or when ``precise=True``: the same geometry
code runs on the model's exact definition, with the generated mpmath pair
kernels, and the root is that of min_v lambda_min(Lambda_2(v)) in the strain.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from yieldphonon.errors import ConvergenceError, NoYieldError, check_int
from yieldphonon.numeric.dynmat import State, lam2, lam2_tensor, state
from yieldphonon.numeric.geometry import EPS, bond_arrays, bond_arrays_mp
from yieldphonon.numeric.longwave import min_over_sphere, soft_direction, tangent_basis


def refine_precise(cy, digits: int = 30, bracket=None) -> Any:  # a ContinuumYield (yielding imports this module)
    """Refine a float64 yield point with mpmath to ``digits`` digits.

    ``cy`` is a :class:`~yieldphonon.numeric.yielding.ContinuumYield`; the
    result is a copy with gamma_c, u_c, theta_c, error, method and ``precise``
    (the mpmath values) replaced.

    How it works: with v = u_c + E s (E the tangent basis at the float64 u_c),
    the inner solve finds s with d lambda_min(Lambda_2(v)) / d s = 0 by Newton steps with
    the analytic gradient (Hellmann-Feynman) and a Hessian taken once by finite
    differences (it minimises lambda_min(Lambda_2(v)) / |v|^2 at this strain),
    and the outer one the strain where that minimum crosses 0, inside
    ``bracket`` (default: the float64 root widened by 100 times its error
    bound, else the scan's bracket), by the Anderson-Bjoerck method or, where
    that stalls (a square-root kink when a contact is about to open), bisection.
    Geometry and
    pair kernels are the model's exact definition at ``digits + 15`` digits.
    """
    import mpmath as mp

    model = cy.model
    digits = check_int("digits", digits, minimum=16, maximum=400)
    work = digits + 15
    ba = bond_arrays_mp(model, work)
    dim = model.dim
    with mp.workdps(work):
        # the branch that crosses: the soft direction at the far end of the bracket, where E < 0 (with several
        # soft directions, e.g. where two bonds open together, the float64 root's u_c may be another one's)
        if bracket is None:
            w = max(100 * cy.error, 1e-10) * abs(cy.gamma_c)
            bracket = (cy.gamma_c - model.sense * w, cy.gamma_c + model.sense * w)
        T_far = state(bond_arrays(model), float(bracket[1])).T
        far = min(min_over_sphere(T_far), soft_direction(T_far, cy.u_c), key=lambda sd: sd.value)
        u_start = far.u if far.value < 0 else cy.u_c
        u0 = [mp.mpf(float(x)) for x in u_start]
        E = tangent_basis(u_start)
        Em = [np.array([mp.mpf(float(E[i, a])) for i in range(dim)], dtype=object) for a in range(dim - 1)]
        scale: list[Any] = [None]  # the scale of lambda_min (mpf), from the first evaluation
        memo: dict[mp.mpf, tuple[State, np.ndarray]] = {}  # strain -> its state and T

        def soft_and_grad(g, s) -> tuple[mp.mpf, list[mp.mpf], Any, State]:  # v: an object ndarray of mpf
            """lambda_min(Lambda_2(v)) / |v|^2 (scaled) and its gradient in s (Hellmann-Feynman), v = u0 + E s.

            lambda_min itself, not det: where two eigenvalues are small (two soft branches, as where two
            bonds open together in fcc) det can keep its sign while lambda_min crosses 0.
            """
            if g not in memo:
                memo.clear()
                st_ = state(ba, g)
                memo[g] = (st_, lam2_tensor(st_.R, st_.K))
            st, T = memo[g]
            v = np.array(u0, dtype=object) + sum(s[a] * Em[a] for a in range(dim - 1))
            n = sum(x * x for x in v)
            L = lam2(T, v)
            evals, evecs = mp.eigsy(mp.matrix([[L[i, j] for j in range(dim)] for i in range(dim)]))
            k = min(range(dim), key=lambda i: evals[i])
            mu, p = evals[k], [evecs[i, k] for i in range(dim)]
            if scale[0] is None:
                scale[0] = abs(sum(L[i, i] for i in range(dim))) or mp.mpf(1)
            grad = []
            for a in range(dim - 1):
                dL = 2 * np.einsum("j,l,jlik->ik", Em[a], v, T)
                dmu = sum(p[i] * dL[i, j] * p[j] for i in range(dim) for j in range(dim))
                grad.append((dmu * n - 2 * mu * s[a]) / (n * n) / scale[0])
            return mu / n / scale[0], grad, v, st

        s_last = [[mp.mpf(0)] * (dim - 1)]
        hess = [None]

        def hessian(g, s) -> mp.matrix:
            """d^2 lambda / ds_a ds_b by central differences of the analytic gradient (once: it barely changes)."""
            eps = mp.mpf(10) ** (-(work // 3))
            H = mp.matrix(dim - 1, dim - 1)
            for b in range(dim - 1):
                sp_, sm = list(s), list(s)
                sp_[b] += eps
                sm[b] -= eps
                gp, gm = soft_and_grad(g, sp_)[1], soft_and_grad(g, sm)[1]
                for a in range(dim - 1):
                    H[a, b] = (gp[a] - gm[a]) / (2 * eps)
            return H

        def inner(g) -> list[mp.mpf]:
            """The direction minimising lambda_min at strain g: Newton steps with a fixed Hessian (contracts fast)."""
            s = list(s_last[0])
            if hess[0] is None:
                hess[0] = mp.inverse(hessian(g, s))
            for _ in range(8):
                grad = soft_and_grad(g, s)[1]
                step = hess[0] * mp.matrix(grad)
                s = [s[a] - step[a] for a in range(dim - 1)]
                if max(abs(x) for x in step) <= mp.mpf(10) ** (-work + 5) * (1 + max(abs(x) for x in s)):
                    break
            s_last[0] = s
            return s

        def F(g) -> mp.mpf:
            return soft_and_grad(g, inner(g))[0]

        lo, hi = (mp.mpf(float(x)) for x in bracket)
        flo, fhi = F(lo), F(hi)
        if flo > 0 and not fhi <= 0:
            # the window of the instability can lie just before a bond opens, narrower than float64 resolves
            # (~h^(1 + 1/(alpha - 1)) of the strain; the crystal restabilises once it has opened): look for it
            # below every opening in the bracket, at 10^-k of the opening strain for k up to the digits
            from yieldphonon.numeric.geometry import cutoff_crossings

            a, b = min(abs(lo), abs(hi)), max(abs(lo), abs(hi))
            for gb, _, opens in cutoff_crossings(ba, model.sense):
                # (the float64 bracket's end may lie a rounding short of an opening that float64 put before it)
                if not (opens and a < gb <= b * (1 + mp.mpf(10) ** -12)):
                    continue
                for x in [gb * (1 + mp.mpf(10) ** -(work - 5))] + [gb * (1 - mp.mpf(10) ** -k) for k in range(1, work - 5)]:
                    if not a < x:
                        continue
                    fx = F(model.sense * x)
                    if fx <= 0:
                        hi, fhi = model.sense * x, fx
                        break
                if fhi <= 0:
                    break
        if not (flo > 0 and fhi <= 0):
            raise ConvergenceError("continuum yield (mpmath)", f"no sign change of min lambda_min(Lambda_2) on "
                                                               f"[{mp.nstr(lo, 17)}, {mp.nstr(hi, 17)}]")
        tol = mp.mpf(10) ** (-digits - 5) * abs(lo)
        g = None
        try:  # Anderson-Bjoerck: fast where F is smooth
            g = mp.findroot(F, (lo, hi), solver="anderson", tol=tol, maxsteps=60, verify=False)
            if not (min(lo, hi) <= g <= max(lo, hi)) or abs(F(g)) > abs(flo - fhi) * mp.mpf(10) ** (-digits):
                g = None
        except (ZeroDivisionError, ValueError):
            g = None
        if g is None:  # bisection: F has a square-root kink where a contact is about to open (small h)
            try:
                g = mp.findroot(F, (lo, hi), solver="bisect", tol=tol, maxsteps=4 * work + 100, verify=False)
            except (ZeroDivisionError, ValueError) as exc:
                raise ConvergenceError("continuum yield (mpmath bisection)",
                                       f"on [{mp.nstr(lo, 17)}, {mp.nstr(hi, 17)}]: {exc}") from None
        if not (min(lo, hi) <= g <= max(lo, hi)):
            raise ConvergenceError("continuum yield (mpmath Illinois)", f"left the bracket ({mp.nstr(g, 17)})")
        s = inner(g)
        _, _, v, st = soft_and_grad(g, s)
        nv = mp.sqrt(sum(x * x for x in v))
        v = [x / nv for x in v]
        uc = np.array([float(x) for x in v])
        if dim == 2 and (uc[1] < 0 or (uc[1] == 0 and uc[0] < 0)):
            uc, v = -uc, [-x for x in v]
        theta = (mp.atan2(v[1], v[0]) % mp.pi) if dim == 2 else None
        # a bond crossing its cutoff at the root: a jump, not a softening
        xi = st.xi
        dxi = np.abs(np.array([float(x) for x in (ba.a * ba.norm * (ba.lin + 2 * ba.quad * g) / 2)]))
        tol = float(mp.mpf(10) ** (-digits)) * abs(float(g))
        crossing = [b for b in range(len(xi)) if abs(float(xi[b])) <= 8 * dxi[b] * tol + 1e-300]
        if crossing:
            n = model.bonds.n[crossing[0]].tolist()
            raise NoYieldError("potential", f"{model.potential.name} has no smooth long-wave yield point on "
                                            f"{model.label}: the stiffness jumps at gamma = {mp.nstr(g, 10)}, where "
                                            f"the bond n = {n} crosses the cutoff (the contact does not soften)")
        err = float(mp.mpf(10) ** (-digits))
        pol = soft_direction(state(bond_arrays(model), float(g)).T, uc).polarisation
        return dataclasses.replace(cy, gamma_c=float(g), u_c=uc, theta_c=None if theta is None else float(theta),
                                   polarisation=pol, error=max(err, 0.5 * EPS), method=f"mpmath ({digits} digits)",
                                   precise=(+g, (+theta) if theta is not None else [+x for x in v]))
