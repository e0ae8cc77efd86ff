r"""The relaxed path's results: energy, stress, the zone-centre optical stiffness and the internal-strain tensor.

:func:`relaxed_path` follows the relaxed crystal (:mod:`.relax`) to a list of
strains and returns, beside each relaxed quantity, the affine (unrelaxed, s = 0)
one for contrast: a user is always told which is which. The internal-strain
tensor of a relaxed state: ds/dgamma = -H_ss^{-1} H_s,gamma along the loading and,
for any displacement gradient H applied to the relaxed state,
ds/dH = -H_ss^{-1} d2E/ds dH. Units d = m = kappa = 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from yieldphonon.errors import ParameterError, check_finite
from yieldphonon.model.basis_model import check_basis_model
from yieldphonon.numeric.basis.relax import (
    MAX_STEP,
    _branch,
    _lowest,
    relaxed_state,
    tangent,
)
from yieldphonon.numeric.basis.state import BasisState, basis_arrays
from yieldphonon.outputs import Described, Variable, strain_variables

__all__ = ["InternalStrain", "RelaxedPath", "internal_strain", "relaxed_path"]


@dataclass(frozen=True, eq=False)
class RelaxedPath(Described):
    """The relaxed (and affine) crystal at strains gamma (n,).

    Attributes
    ----------
    gamma : ndarray, shape (n,)
    s : ndarray, shape (n, n_sites, d)
        Internal shifts, units d (s[:, 0] = 0).
    energy, energy_affine : ndarray, shape (n,)
        Energy per cell (n_sites particles), units kappa d^(alpha+1).
    energy_density, energy_density_affine : ndarray, shape (n,)
        Energy per volume E / V(gamma), units kappa d^(alpha+1-dim).
    stress, stress_affine : ndarray, shape (n, d, d)
        Cauchy stress (tension > 0; sigma_xy > 0 under positive simple shear), units kappa d^(alpha+1-dim).
    h_min : ndarray, shape (n,)
        Lowest eigenvalue of the zone-centre Hessian H_ss (inf for a 1-site basis), units kappa d^(alpha-1).
    omega2_optical : ndarray, shape (n,)
        The lowest optical omega^2 at k = 0 (eigenvalue d of D(0); inf for a 1-site basis): > 0 exactly where
        H_ss is positive definite. Units kappa d^(alpha-1) / m.
    residual : ndarray, shape (n,)
        max |dE/ds| at the returned shifts, units kappa d^alpha.
    """

    model: Any
    gamma: np.ndarray
    s: np.ndarray
    energy: np.ndarray
    energy_affine: np.ndarray
    energy_density: np.ndarray
    energy_density_affine: np.ndarray
    stress: np.ndarray
    stress_affine: np.ndarray
    h_min: np.ndarray
    omega2_optical: np.ndarray
    residual: np.ndarray

    def variables(self) -> dict:
        """``{name: Variable}`` of the path (the strain axis ``strain``)."""
        out = strain_variables(self.gamma)
        out.update(
            s=Variable(self.s, ("strain", "site", "axis"), "length", "internal shift of each sublattice (site 0 fixed)"),
            energy=Variable(self.energy, ("strain",), "energy", "relaxed energy per cell"),
            energy_affine=Variable(self.energy_affine, ("strain",), "energy", "affine (unrelaxed) energy per cell"),
            energy_density=Variable(self.energy_density, ("strain",), "stress", "relaxed energy per volume"),
            energy_density_affine=Variable(self.energy_density_affine, ("strain",), "stress",
                                           "affine energy per volume"),
            stress=Variable(self.stress, ("strain", "i", "j"), "stress", "relaxed Cauchy stress"),
            stress_affine=Variable(self.stress_affine, ("strain", "i", "j"), "stress", "affine Cauchy stress"),
            omega2_optical=Variable(self.omega2_optical, ("strain",), "frequency^2",
                                    "lowest optical omega^2 at k = 0 (> 0: H_ss positive definite)"))
        return out

    def summary(self) -> dict:
        """JSON-ready: the model, every variable as lists, h_min and the residual."""
        out = {"model": self.model.describe()}
        out.update({k: v.data for k, v in self.variables().items()})
        out.update(h_min=self.h_min, residual=self.residual)
        return out

    def text(self) -> str:
        """A table: gamma, relaxed and affine sigma_xy, energy density, H_ss's lowest eigenvalue."""
        lines = [f"relaxed path of {self.model.label}",
                 f"{'gamma':>12} {'sigma_xy':>14} {'sigma_xy aff':>14} {'E/V':>14} {'E/V aff':>14} {'H_ss min':>12}"]
        for i, g in enumerate(self.gamma):
            lines.append(f"{g:12.6g} {self.stress[i, 0, 1]:14.8g} {self.stress_affine[i, 0, 1]:14.8g} "
                         f"{self.energy_density[i]:14.8g} {self.energy_density_affine[i]:14.8g} {self.h_min[i]:12.5g}")
        return "\n".join(lines)


def _optical_gamma(st) -> float:
    """Eigenvalue d (the lowest optical one) of D(0) = M^-1/2 Phi(0) M^-1/2, Phi(0) the full zone-centre Hessian."""
    if st.n_sites == 1:
        return np.inf
    ns, d = st.n_sites, st.dim
    w = np.repeat(1 / np.sqrt(st.arrays.masses), d)
    D0 = st.hessian().reshape(ns * d, ns * d) * w[:, None] * w[None, :]
    return float(np.linalg.eigvalsh(D0)[d])


def relaxed_path(model, gammas, *, max_step=MAX_STEP) -> RelaxedPath:
    """The relaxed crystal at strains ``gammas`` (1-D, any order, either sign), by continuation from gamma = 0.

    Parameters
    ----------
    model : BasisModel
    gammas : array_like, shape (n,)
    max_step : float
        Largest continuation step in gamma.

    Raises
    ------
    OpticalInstability
        H_ss stops being positive definite on the way to one of the strains (or at rest).
    ConvergenceError
        No relaxed state past some strain for another reason (a relative shift reached the bond set's skin: the
        sublattices slide past their neighbours).

    Examples
    --------
    >>> from yieldphonon.model.basis_model import BasisModel
    >>> p = relaxed_path(BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[0001]"), [0.0, 0.02])
    >>> bool(p.stress[1, 0, 1] < p.stress_affine[1, 0, 1])
    True
    """
    model = check_basis_model(model)
    check_finite("gammas", gammas)
    g = np.atleast_1d(np.asarray(gammas, dtype=float))
    if g.ndim != 1 or g.size == 0 or g.size > 100_000:
        raise ParameterError("gammas", f"must be a non-empty 1-D array of at most 100000 strains, got shape {g.shape}")
    model.check_gamma(g, "gammas")
    step = float(check_finite("max_step", max_step))
    if not 0 < step <= 0.1:
        raise ParameterError("max_step", f"must be in (0, 0.1], got {max_step!r}")
    states: list[Any] = [None] * g.size
    for sign in (1.0, -1.0):
        idx = [i for i in range(g.size) if (g[i] >= 0 if sign > 0 else g[i] < 0)]
        idx.sort(key=lambda i: abs(g[i]))
        for i, st in zip(idx, _branch(model, [float(g[i]) for i in idx], step) if idx else []):
            states[i] = st
    arrays = basis_arrays(model)
    vol = np.atleast_1d(model.volume(g))
    aff = [BasisState(arrays, float(x)) for x in g]
    E = np.array([st.energy for st in states])
    Ea = np.array([st.energy for st in aff])
    return RelaxedPath(
        model=model, gamma=g, s=np.array([st.s for st in states]), energy=E, energy_affine=Ea,
        energy_density=E / vol, energy_density_affine=Ea / vol,
        stress=np.array([st.stress(v) for st, v in zip(states, vol)]),
        stress_affine=np.array([st.stress(v) for st, v in zip(aff, vol)]),
        h_min=np.array([_lowest(st.reduced_hessian())[0] for st in states]),
        omega2_optical=np.array([_optical_gamma(st) for st in states]),
        residual=np.array([float(np.max(np.abs(st.gradient()[1:]), initial=0.0)) for st in states]))


@dataclass(frozen=True, eq=False)
class InternalStrain:
    """The internal-strain tensor of a relaxed state.

    Attributes
    ----------
    gamma : float
    ds_dgamma : ndarray, shape (n_sites, d)
        ds/dgamma along the model's loading = -H_ss^{-1} H_s,gamma (units d; row 0 = 0).
    ds_dH : ndarray, shape (n_sites, d, d, d) [j, x, k, l]
        ds_j,x / dH_kl for a displacement gradient H applied to the relaxed state (units d).
    hessian : ndarray, shape ((n_sites - 1) d, (n_sites - 1) d)
        H_ss.
    gradient_norm : float
        max |dE/ds| at the relaxed state (zero by symmetry for hcp at gamma = 0, to rounding).
    """

    gamma: float
    ds_dgamma: np.ndarray
    ds_dH: np.ndarray
    hessian: np.ndarray
    gradient_norm: float


def internal_strain(model, gamma=0.0) -> InternalStrain:
    """The internal-strain tensor at the relaxed state at ``gamma`` (default 0)."""
    st = relaxed_state(model, gamma)
    ns, d = st.n_sites, st.dim
    H = st.reduced_hessian()
    dH = np.zeros((ns, d, d, d))
    if ns > 1:
        M = st.mixed_strain()[1:].reshape((ns - 1) * d, d * d)
        dH[1:] = -np.linalg.solve(H, M).reshape(ns - 1, d, d, d)
    return InternalStrain(gamma=float(gamma), ds_dgamma=tangent(st), ds_dH=dH, hessian=H,
                          gradient_norm=float(np.max(np.abs(st.gradient()[1:]), initial=0.0)))
