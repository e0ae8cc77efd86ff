r"""The 3D yield series as a result: :class:`YieldSeries3D` and its entry point :func:`yield_series_3d`.

The derivation is :mod:`~yieldphonon.symbolic.series3d` (the perturbation at
the opening bond, solved order by order) and
:mod:`~yieldphonon.symbolic.series3d_derived` (u_c, d_gamma Omega_2, the
principal curvatures, Omega_4 and the VDOS prefactor on the solved series).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from yieldphonon._timing import logged
from yieldphonon.errors import ParameterError, check_int
from yieldphonon.outputs import Described
from yieldphonon.symbolic.series import Term
from yieldphonon.symbolic.series3d_derived import SERIES3D_NAMES
from yieldphonon.symbolic.symbols import d, kappa, m

__all__ = ["MAX_ORDER_3D", "YieldSeries3D", "yield_series_3d"]

MAX_ORDER_3D = 3
"""Highest ``order`` accepted in 3D (order 1: ~20 s for Hertz fcc; each order roughly doubles it)."""

_LABELS = {
    "gamma_c": "gamma_c (eqmain:gammac_expansion, 3D)",
    "u_c_x": "u_c, x component (lab frame; unit soft direction)",
    "u_c_y": "u_c, y component",
    "u_c_z": "u_c, z component",
    "dgamma_Omega2": "d_gamma Omega_2 at (u_c, gamma_c) along the loading (eqmain:O2g, 3D; = -A)",
    "kappa_1": "smaller principal curvature of Omega_2 on the sphere at u_c (leading term)",
    "kappa_2": "larger principal curvature of Omega_2 on the sphere at u_c (leading term)",
    "Omega4": "Omega_4 at (u_c, gamma_c) (eqmain:O4, 3D)",
    "vdos_prefactor": "C of D(omega) = C omega^(3/2) at gamma_c (eqmain:analytical_vdos, 3D)",
}


@dataclass
class YieldSeries3D(Described):
    """Exact h-series at the continuum yield point of a 3D crystal.

    Attributes
    ----------
    potential : str
    alpha : sympy.Rational
    order : int
        Orders beyond the leading one (gamma_c to h^{1 + beta + order/D}, u_c to h^{order/D}).
    series : dict of str to list of Term
        :data:`~yieldphonon.symbolic.series3d_derived.SERIES3D_NAMES` (units kappa, d, m kept as symbols).
    u0 : tuple of sympy.Expr
        The limit direction (lab frame, unit).
    """

    potential: str
    alpha: sp.Expr
    order: int
    series: dict = field(default_factory=dict)
    u0: tuple = ()
    dim: int = 3

    def expr(self, name, variable=None, units=True):
        """The truncated series ``name`` as a SymPy expression in h."""
        from yieldphonon.symbolic.symbols import h

        var = h if variable is None else variable
        out = sum((t.coefficient * var**t.power for t in self.series[name]), sp.Integer(0))
        return out if units else out.subs({kappa: 1, d: 1, m: 1})

    def leading(self, name) -> Term:
        """The lowest-power term of ``name``."""
        return self.series[name][0]

    def summary(self) -> dict:
        """The JSON of ``yieldphonon series --json``: each term's power, exact coefficient (m = d = kappa = 1) and value."""
        from yieldphonon.symbolic.report import series_json

        return {**series_json(self, SERIES3D_NAMES), "dim": 3}

    def text(self) -> str:
        """A readable table, one block per series."""
        from yieldphonon.symbolic.report import series_table

        return series_table(self, SERIES3D_NAMES, _LABELS, "h-series at the continuum yield point (3D)")

    def variables(self) -> dict:
        """``{name}_power`` and ``{name}_coefficient`` (m = d = kappa = 1, float64) along ``{name}_term``."""
        from yieldphonon.symbolic.report import series_variables

        return series_variables(self, SERIES3D_NAMES, _LABELS)


@logged
def yield_series_3d(potential, order: int = 1, model=None) -> YieldSeries3D:
    """Derive the h-series at the continuum yield point of a 3D model.

    Parameters
    ----------
    potential : str or Potential
        A pure power-law contact (``"hertz"``, ``"powerlaw:ALPHA"``) with 1/(alpha - 1) an integer.
    order : int
        1 to MAX_ORDER_3D: gamma_c to h^{1 + beta + order/D} (h^4 for Hertz at
        order 1), u_c to h^{order/D}, ``order`` terms of d_gamma Omega_2,
        Omega_4 and C, the leading terms of the curvatures.
    model : Model
        A 3D crystal with one opening bond (or bonds of equal length along the
        path) under its loading and sense.

    Raises
    ------
    ParameterError
        Not a power-law contact, or the structure does not hold (see
        :func:`~yieldphonon.symbolic.series3d.series_bonds_3d`,
        :func:`~yieldphonon.symbolic.series3d.yield_point_3d`).
    """
    from yieldphonon.symbolic.lattice import exact_matrices
    from yieldphonon.symbolic.potential import sym
    from yieldphonon.symbolic.series3d import Setup3D, yield_point_3d
    from yieldphonon.symbolic.series3d_derived import derived_series
    from yieldphonon.symbolic.tidy import tidy
    from yieldphonon.symbolic.opening import check_power_law

    order = check_int("order", order, minimum=1, maximum=MAX_ORDER_3D)
    if model is None or model.dim != 3:
        raise ParameterError("model", "the 3D h-series need a 3D model (e.g. Model('fcc', 'hertz', orientation=...))")
    pot = sym(potential)
    alpha = check_power_law(pot)
    if not (1 / (alpha - 1)).is_integer:
        raise ParameterError("potential", f"the 3D h-series are derived for 1/(alpha - 1) an integer (Hertz, powerlaw:2, "
                                          f"powerlaw:4/3, ...), got alpha = {alpha}: use `yieldphonon yield`")
    setup = Setup3D(model, alpha)
    A, _, _ = exact_matrices(model)
    volume = sp.Abs(sp.radsimp(A.det()))
    for extra in range(4):
        sol = yield_point_3d(setup, order + extra)
        out = derived_series(setup, sol, order, model.sense, volume)
        if out is not None:
            break
    else:
        raise AssertionError("the perturbation did not determine the requested terms")
    out = {k: [Term(t.power, tidy(t.coefficient, units=True)) for t in v] for k, v in out.items()}
    return YieldSeries3D(potential=pot.name, alpha=alpha, order=order, series=out, u0=tuple(sol["u0"]))
