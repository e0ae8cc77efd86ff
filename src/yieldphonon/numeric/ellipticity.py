r"""E(gamma) = min over directions u of lambda_min(Lambda_2(u)) of one model: the root function of the continuum
yield strain (eqmain:lambda_0), evaluated by a global search at every strain (2D exactly, as a trust-region subproblem on the circle,
:mod:`~yieldphonon.numeric.circle`; 3D on a direction grid polished by Newton's method).

:class:`Ellipticity` holds a model's bond arrays and gives E at one strain (:meth:`Ellipticity.at`, with the
state it was computed from), T on a batch of strains, a screen of many strains, dE/dgamma (Hellmann-Feynman)
and the local expansion for a joint Newton step; :class:`Point` is E at one strain. Used by
:mod:`~yieldphonon.numeric.yielding` (the solver) and :mod:`~yieldphonon.numeric.yield_2d` (its exact 2D scan
and sampled root).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.errors import NoYieldError
from yieldphonon.numeric.dynmat import State, dgamma_omega2, lam2_tensor, lam2_tensor_dgamma, state
from yieldphonon.numeric.eigen import screen_min
from yieldphonon.numeric.geometry import EPS, blocks_from, bond_arrays, cutoff_crossings, geometry, geometry_columns
from yieldphonon.numeric.lambda2_2d import circle_coefficients, circle_local, circle_minima, min_lambda_columns
from yieldphonon.numeric.longwave import SoftDirection, _grid_outer, local_expansion, min_over_sphere, screen

__all__ = ["Point", "Ellipticity", "ellipticity", "rest_direction", "UnstableAtRest", "unstable_at_rest",
           "residual_tol", "SCREEN_GRID_3D"]

SCREEN_GRID_3D = 600
"""Directions of the 3D screening grid of the strain scan (each strain's minimum is polished, so it is exact
wherever a valley has a grid minimum; the decisions use the full 2000-point search)."""


class UnstableAtRest(NoYieldError):
    """The unsheared crystal is already unstable (``.mode`` describes the most unstable long wave)."""

    def __init__(self, name, message, mode=None):
        super().__init__(name, message)
        self.mode = mode


@dataclass(frozen=True, eq=False)
class Point:
    """E at one strain: the global minimum over directions, with what it was computed from (None: a screen value)."""

    gamma: float
    value: float
    sd: SoftDirection | None = None
    st: State | None = None
    u: np.ndarray | None = None
    exact: bool = True  # False: a bound of E with E's sign for certain (the 2D scan), not its value


class Ellipticity:
    """E(gamma) of one model: global at every strain (2D exactly, 3D grid plus batched Newton)."""

    def __init__(self, model):
        self.model = model
        self.ba = bond_arrays(model)
        self.dim = model.dim
        self.last = None

    @property
    def crossings(self) -> list:
        """The cutoff crossings of the loading path, (|gamma|, bond, opens) ascending (computed once per solve)."""
        if not hasattr(self, "_crossings"):
            self._crossings = cutoff_crossings(self.ba, self.model.sense, self.model.gamma_max)
        return self._crossings

    @property
    def scale0(self) -> float:
        """The largest eigenvalue of Lambda_2 at rest over the grid directions (the scale of E)."""
        if not hasattr(self, "_scale0"):
            self.set_rest(self.tensors(np.zeros(1))[0])
        return self._scale0

    def set_rest(self, T0) -> None:
        """Take the scale of E from the rest tensor T(0) (d, d, d, d) that a scan has computed already."""
        d = self.dim
        self._scale0 = float(np.abs(_grid_outer(d, 90 if d == 3 else 36) @ T0.reshape(d * d, d * d)).max())

    def tensors(self, gammas, gaps=False, strains_last=False):
        """T at strains ``gammas`` (n,), shape (n, d, d, d, d); with ``gaps``, (T, the bond gaps xi (n, nb)).

        ``strains_last``: T (d, d, d, d, n), computed in that layout throughout (the 2D scan's).
        """
        if strains_last:
            R, r, xi, _ = geometry_columns(self.ba, gammas)
            dphi, ddphi = self.ba.stiffness(xi)
            T = lam2_tensor(R, blocks_from(R, r, np.asarray(dphi), np.asarray(ddphi), True), True)
            return (T, xi.T) if gaps else T
        R, r, xi, _ = geometry(self.ba, gammas)
        dphi, ddphi = self.ba.stiffness(xi)
        K = blocks_from(R, r, np.asarray(dphi), np.asarray(ddphi))
        T = lam2_tensor(R, K)
        return (T, xi) if gaps else T

    def circle(self, gammas, gaps=False):
        """2D: (A, B, C) of Lambda_2 at strains ``gammas`` (n,), strains last (3, 2, 2, n) (with ``gaps``, and xi
        (n, nb)); :func:`~yieldphonon.numeric.lambda2_2d.circle_coefficients` of :meth:`tensors`."""
        T, xi = self.tensors(gammas, gaps=True, strains_last=True)
        X = circle_coefficients(T, strains_last=True)
        return (X, xi) if gaps else X

    def screen_tensors(self, Tf) -> tuple[np.ndarray, np.ndarray]:
        """(E, u) for a stack of flattened tensors (n, d*d, d*d): exact in 2D, polished on the coarse grid in 3D."""
        d = self.dim
        Ts = Tf.reshape((len(Tf),) + (d,) * 4)
        if d == 2:
            return self.screen_circle(circle_coefficients(Ts).transpose(1, 2, 3, 0))
        return screen(Ts, SCREEN_GRID_3D)

    @staticmethod
    def screen_circle(X) -> tuple[np.ndarray, np.ndarray]:
        """2D: (E (n,), u (n, 2)) exactly for (A, B, C) strains last, X (3, 2, 2, n) (:meth:`circle`)."""
        lam, U, _ = min_lambda_columns(X)
        return lam, U

    def at(self, gamma, force=None) -> Point:
        """E at one strain by the full global search (warm-started from the previous strain's minimiser in 3D)."""
        st = state(self.ba, gamma)
        if force is not None:
            st = st.with_gap(*force)
        if self.dim == 2:
            phi, L = circle_minima(st.T[None])
            w, V = np.linalg.eigh(L[0])
            u = np.array([math.cos(0.5 * phi[0]), math.sin(0.5 * phi[0])])
            sd = SoftDirection(u=u, value=float(w[0]), polarisation=V[:, 0], eigenvalues=w, iterations=0)
        elif gamma == 0 and force is None:
            sd = rest_direction(self.model)
        else:
            warm = None if self.last is None else self.last.sd.u[None, :]
            sd = min_over_sphere(st.T, extra=warm)
        p = Point(float(gamma), sd.value, sd, st, sd.u)
        self.last = p
        return p

    def slope(self, p: Point) -> float:
        """dE/dgamma at the point's minimiser (Hellmann-Feynman)."""
        assert p.st is not None and p.sd is not None, "a screened point has no state"
        return float(dgamma_omega2(p.st, p.sd.u, p.sd.polarisation))

    def local(self, gamma, u) -> tuple[float, np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
        """The local expansion at (gamma, u) for a joint Newton step (2D: det Lambda_2; 3D: lambda_min)."""
        st = state(self.ba, gamma)
        fn = circle_local if self.dim == 2 else local_expansion
        return fn(st.T, lam2_tensor_dgamma(st), u)


def ellipticity(model, gamma, n_grid=None, polish=False) -> np.ndarray:
    """E(gamma) = min_u lambda_min(Lambda_2(u)), shape (n_gamma,) for ``gamma`` (1-D).

    ``polish=False``: the direction grid only (vectorised; an upper bound of E);
    ``polish=True``: the global search, polished by Newton's method (exact E).
    """
    ba = bond_arrays(model)
    g = np.atleast_1d(np.asarray(gamma, dtype=float))
    if polish:
        return np.array([min_over_sphere(state(ba, float(x)).T, n_grid).value for x in g])
    d = model.dim
    Ts = Ellipticity(model).tensors(g).reshape(len(g), d * d, d * d)
    return screen_min(_grid_outer(d, n_grid) @ Ts, d).min(axis=1)


@lru_cache(maxsize=256)
def rest_direction(model) -> SoftDirection:
    """The global minimum of lambda_min(Lambda_2(u)) at rest (cached: the stability report and the yield point
    both start from it)."""
    return min_over_sphere(state(bond_arrays(model), 0.0).T)


def unstable_at_rest(model) -> UnstableAtRest:
    """The error that reports an unstable unsheared crystal, with its most unstable long wave."""
    sd = rest_direction(model)
    mode = {"k_direction": sd.u.tolist(), "polarisation": sd.polarisation.tolist(), "lambda_min": sd.value}
    return UnstableAtRest("lattice", f"{model.label} is unstable at rest: lambda_min(Lambda_2) = {sd.value:.4g} "
                                     f"along u = {np.round(sd.u, 6).tolist()} (polarisation "
                                     f"{np.round(sd.polarisation, 6).tolist()})", mode)



def residual_tol(E, lo, hi, g, rtol):
    """The largest |E| accepted at a root: rounding (64 eps of E's scale), or, for rtol > 1e-10, a residual that
    moves the root by at most rtol / 16 at the bracket's slope."""
    tol = 64 * EPS * E.scale0
    if rtol > 1e-10:
        tol = max(tol, abs(hi.value - lo.value) / abs(hi.gamma - lo.gamma) * abs(g) * rtol / 16)
    return tol
