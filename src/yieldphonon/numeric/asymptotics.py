r"""Near yield, exactly at the model's h: the coefficients of omega_-^2 ~ A Delta_gamma k^2 + B k^4 and the VDOS law.

Along the soft direction u_c (eqmain:lambda_expansion_yielding),

    A = -s d_gamma Omega_2(u_c, gamma_c)   (> 0; s = +-1 the loading sense, Delta_gamma = s (gamma_c - gamma)),
    B = Omega_4(u_c, gamma_c),

(eqmain:O2g and eqmain:O4 for the paper's crystal, there as h-series) and at
gamma_c Omega_2 has a minimum 0 at u_c with principal curvatures kappa_a on the
unit sphere (a = 1..d-1; d_theta^2 Omega_2 in 2D). From these:

* the crossover length l_c = sqrt(B / (A Delta_gamma)) (the paper's
  h^2 Delta_gamma^{-1/2} up to its constant), below which omega_- ~ k^2;
* the scaled dispersion y = omega_- / Delta_gamma against x = k / Delta_gamma^{1/2},
  y = x sqrt(A + B x^2) (eqmain:scaled_omega without the h scaling);
* D(omega) ~ C omega^{d - 3/2} at gamma_c (eqmain:analytical_vdos in 2D), with C
  from the generated closed form (:mod:`yieldphonon.symbolic.vdos_law`).

All are evaluated at the model's own h from the generated kernels (no series),
so they hold for any potential and crystal; the paper's h-scalings follow from
the series where those exist (:mod:`yieldphonon.numeric.series`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.model.model import Model, check_model
from yieldphonon.numeric.dynmat import dgamma_omega2, omega2_omega4, state
from yieldphonon.numeric.geometry import bond_arrays
from yieldphonon.numeric.longwave import _grad_hess
from yieldphonon.outputs import Described, Variable

__all__ = ["NearYield", "near_yield", "near_yield_variables"]


@dataclass(frozen=True)
class NearYield(Described):
    """The expansion of the soft branch at the continuum yield point of a model.

    Attributes
    ----------
    model : Model
    gamma_c : float
    u_c : ndarray, shape (dim,)
    theta_c : float or None
    A, B : float
        omega_-^2 ~ A Delta_gamma k^2 + B k^4 along u_c (units kappa d^{alpha+1}/m and kappa d^{alpha+3}/m).
    dgamma_Omega2 : float
        d_gamma Omega_2 at (u_c, gamma_c) (signed as the paper's eqmain:O2g).
    curvatures : ndarray, shape (dim - 1,)
        Principal curvatures kappa_a of Omega_2 on the unit sphere at u_c (2D: d_theta^2 Omega_2).
    curvature_directions : ndarray, shape (dim, dim - 1)
        The corresponding unit tangent vectors.
    vdos_C, vdos_exponent : float
        D(omega) ~ vdos_C omega^vdos_exponent at gamma_c.
    """

    model: Model
    gamma_c: float
    u_c: np.ndarray
    theta_c: float | None
    A: float
    B: float
    dgamma_Omega2: float
    curvatures: np.ndarray
    curvature_directions: np.ndarray
    vdos_C: float
    vdos_exponent: float

    def l_c(self, dgamma) -> np.ndarray:
        """Crossover length sqrt(B / (A Delta_gamma)) (units d)."""
        return np.sqrt(self.B / (self.A * np.asarray(dgamma, dtype=float)))

    def omega_minus(self, k, dgamma) -> np.ndarray:
        """omega_- ~ sqrt(A Delta_gamma k^2 + B k^4) along u_c."""
        k = np.asarray(k, dtype=float)
        return np.sqrt(self.A * np.asarray(dgamma, dtype=float) * k**2 + self.B * k**4)

    def scaled(self, x) -> np.ndarray:
        """y = x sqrt(A + B x^2), x = k Delta_gamma^{-1/2}, y = omega_- Delta_gamma^{-1}."""
        x = np.asarray(x, dtype=float)
        return x * np.sqrt(self.A + self.B * x**2)

    def vdos(self, omega) -> np.ndarray:
        """The law C omega^p."""
        return self.vdos_C * np.asarray(omega, dtype=float) ** self.vdos_exponent

    def summary(self) -> dict:
        return {"gamma_c": self.gamma_c, "soft_direction": self.u_c.tolist(), "theta_c": self.theta_c, "A": self.A,
                "B": self.B, "dgamma_Omega2": self.dgamma_Omega2, "curvatures": self.curvatures.tolist(),
                "vdos_prefactor": self.vdos_C, "vdos_exponent": self.vdos_exponent}

    def variables(self) -> dict:
        """A, B, d_gamma Omega_2, the VDOS law as numbers; u_c along ``dim``; the curvatures along ``tangent``."""
        return near_yield_variables(self, "continuum yield strain (signed)")

    def text(self) -> str:
        """One line: A, B, the curvatures and the VDOS law."""
        return (f"near yield: A = {self.A:.6g}, B = {self.B:.6g}, curvatures {np.round(self.curvatures, 6).tolist()}; "
                f"D(omega) ~ {self.vdos_C:.6g} omega^{self.vdos_exponent:g} (Debye: omega^{self.model.dim - 1})")


def near_yield_variables(r, gamma_name, crystal=None, vdos_note="reduced units") -> dict:
    """The near-yield numbers of ``r`` (a :class:`NearYield` or a crystal with a basis' ``BasisNearYield``) as
    output variables: gamma_c (long name ``gamma_name``), u_c along ``dim``, A, B, d_gamma Omega_2, the curvatures
    along ``tangent`` and the VDOS law; ``crystal`` (e.g. "relaxed crystal") is added to the long names of A and B."""
    law = "omega_-^2 ~ A Delta_gamma k^2 + B k^4 along u_c" + (f" ({crystal})" if crystal else "")
    return {"gamma_c": Variable(r.gamma_c, (), "1", gamma_name),
            "u_c": Variable(r.u_c, ("dim",), "1", "soft direction (lab frame)"),
            "A": Variable(r.A, (), "Omega2", f"A: {law}"),
            "B": Variable(r.B, (), "Omega4", f"B: {law}"),
            "dgamma_Omega2": Variable(r.dgamma_Omega2, (), "Omega2", "d_gamma Omega_2 at (u_c, gamma_c)"),
            "curvatures": Variable(r.curvatures, ("tangent",), "Omega2",
                                   "principal curvatures of Omega_2 on the unit sphere at u_c"),
            "vdos_C": Variable(r.vdos_C, (), "1", f"C of D(omega) ~ C omega^p at gamma_c ({vdos_note})"),
            "vdos_exponent": Variable(r.vdos_exponent, (), "1", "p of D(omega) ~ C omega^p")}


@logged
def near_yield(model) -> NearYield:
    """A, B, the curvatures and the VDOS law at the continuum yield point of ``model`` (cached per model).

    Parameters
    ----------
    model : Model

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> ny = near_yield(Model("triangular", "hertz", h=0.05))
    >>> round(ny.A, 6), round(ny.B, 9), round(float(ny.curvatures[0]) / 2, 6)
    (4.715691, 0.000393160, 0.255639)
    """
    return _near_yield(check_model(model))


@lru_cache(maxsize=64)
def _near_yield(model) -> NearYield:
    import importlib

    from yieldphonon.numeric.yielding import continuum_yield

    cy = continuum_yield(model)
    st = state(bond_arrays(model), cy.gamma_c)
    u = cy.u_c
    dO2 = float(dgamma_omega2(st, u))
    _, B = omega2_omega4(st, u)
    _, _, H, E = _grad_hess(st.T, u)
    w, V = np.linalg.eigh(0.5 * (H + H.T))
    dirs = E @ V
    law = importlib.import_module("yieldphonon.numeric._generated.vdos_law")
    d = model.dim
    vol = model.volume(cy.gamma_c)  # the deformed cell: (2 pi)^d / V(gamma_c) is the zone's volume
    kap = [float(x) for x in w]
    if all(x > 0 for x in kap) and B > 0:
        C = float(np.asarray(getattr(law, f"prefactor_{d}d")(*kap, float(B), vol)[0]))
    else:
        C = math.nan
    p = law.EXPONENT_2D if d == 2 else law.EXPONENT_3D
    return NearYield(model=model, gamma_c=cy.gamma_c, u_c=u, theta_c=cy.theta_c, A=-model.sense * dO2, B=float(B),
                     dgamma_Omega2=dO2, curvatures=np.array(kap), curvature_directions=dirs, vdos_C=C,
                     vdos_exponent=float(p))

