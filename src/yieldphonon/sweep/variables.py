"""The variables of a sweep, written once: dims (beyond the sweep axes), dtype, units, long name, fill value.

Units are parsable strings in the package's units (d = m = kappa = 1): ``"1"`` for a
dimensionless number, ``"rad"``, ``"1/d"`` (per particle diameter d), ``"s"`` for
seconds; categorical (text) and boolean variables carry no units. Every variable of a
quantity is listed in :data:`QUANTITIES`; ``seconds``, ``error`` and ``done`` belong to
every quantity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Var", "VARIABLES", "BASIS_VARIABLES", "QUANTITIES", "BASIS_QUANTITIES", "COMMON", "variables_of",
           "table_of", "empty", "UNITS_SYSTEM", "RELAXED"]

UNITS_SYSTEM = "d = m = kappa = 1 (lengths in d, the particle diameter); k includes 2 pi"


@dataclass(frozen=True)
class Var:
    """One variable: extra dims after the sweep axes, kind (``float``, ``int``, ``bool``, ``str``), units, long name."""

    dims: tuple
    kind: str
    units: str | None
    long_name: str

    @property
    def fill(self):
        """The value of a point not (yet) computed, or without this value."""
        return {"float": np.nan, "int": -1, "bool": False, "str": ""}[self.kind]

    @property
    def dtype(self):
        return {"float": np.float64, "int": np.int64, "bool": np.bool_, "str": object}[self.kind]

    def attrs(self, quantity) -> dict:
        out = {"long_name": LONG_NAMES.get((quantity, self.long_name), self.long_name)}
        if self.units is not None:
            out["units"] = self.units
        return out


VARIABLES = {
    "gamma_c": Var((), "float", "1", "gamma_c"),
    "gamma_long_wave": Var((), "float", "1", "strain where the long-wave criterion (strong ellipticity of Lambda_2) "
                                              "fails, signed; NaN: not on the path"),
    "gamma_finite_k": Var((), "float", "1", "strain where a phonon of the zone away from k = 0 goes soft, signed; "
                                             "NaN: not on the path"),
    "gamma_born": Var((), "float", "1", "strain where Born's criterion (stressed stiffness) fails, signed; NaN: not "
                                         "on the path"),
    "instability": Var((), "str", None, "the first dynamical instability ('' where none, or unstable at rest)"),
    "first": Var((), "str", None, "the first criterion to fail, Born's included ('' where none)"),
    "simultaneous": Var((), "str", None, "criteria failing together with the first to 1e-11 (comma-separated)"),
    "stable_at_rest": Var((), "bool", None, "stable at gamma = 0 (long waves and the zone)"),
    "u_c": Var(("xyz",), "float", "1", "soft direction u_c of the long waves at their yield (unit vector, lab frame)"),
    "k_soft": Var(("xyz",), "float", "1/d", "k_soft"),
    "n_soft": Var((), "int", "1", "number of soft wave vectors of the periodic crystal at its gamma_c"),
    "theta_c": Var((), "float", "rad", "polar angle of u_c (2D; NaN in 3D)"),
    "relative_error": Var((), "float", "1", "bound on the relative error of the long-wave gamma_c"),
    "low_omega_exponent": Var((), "float", "1", "low-omega exponent p of D(omega) ~ omega^p (least squares, log-log)"),
    "gamma": Var((), "float", "1", "strain of the VDOS (gamma_c - s dgamma), signed"),
    "negative_modes": Var((), "int", "1", "modes with omega^2 < 0 at that strain"),
    "seconds": Var((), "float", "s", "wall time of the point on its worker (model and computation)"),
    "error": Var((), "str", None, "why the point failed: exception type and message ('' where it did not)"),
    "done": Var((), "bool", None, "the point is computed (a rerun with the same store skips it)"),
}
"""Every variable a sweep can hold, by name."""

LONG_NAMES = {
    ("stability", "gamma_c"): "yield strain: the first dynamical instability (as `yield` defines it), signed; "
                              "NaN: none on the path or unstable at rest",
    ("continuum", "gamma_c"): "continuum (long-wave) yield strain, signed",
    ("lattice", "gamma_c"): "yield strain of the periodic crystal (its softest allowed k), signed",
    ("stability", "k_soft"): "the soft wave vector of the finite-k criterion (lab frame, 2 pi included)",
    ("lattice", "k_soft"): "a soft wave vector of the periodic crystal at gamma_c (lab frame, 2 pi included)",
}

COMMON = ("seconds", "error", "done")
QUANTITIES = {
    "stability": ("gamma_c", "gamma_long_wave", "gamma_finite_k", "gamma_born", "first", "instability", "simultaneous",
                  "stable_at_rest", "u_c", "k_soft", "relative_error"),
    "continuum": ("gamma_c", "u_c", "theta_c", "relative_error"),
    "lattice": ("gamma_c", "k_soft", "n_soft"),
    "vdos_exponent": ("low_omega_exponent", "gamma", "negative_modes"),
}
"""Quantity -> its variables (besides :data:`COMMON`)."""


RELAXED = ("relaxed: at every strain the internal shifts of the sublattices minimise the energy, and every "
           "criterion but gamma_long_wave_unrelaxed (the affine crystal, sublattices clamped, for contrast) is on "
           "that relaxed crystal")
"""What a sweep of a crystal with a basis is computed on (its ``crystal`` attribute)."""

BASIS_VARIABLES = {
    **VARIABLES,
    "gamma_c": Var((), "float", "1", "yield strain: the first dynamical instability of the relaxed crystal "
                                     "(optical-gamma, long-wave or finite-k), signed; NaN: none on the relaxed path"),
    "gamma_long_wave": Var((), "float", "1", "strain where strong ellipticity of the relaxed acoustic tensor (the "
                                              "Schur complement of the optical block) fails, signed; NaN: not on "
                                              "the path"),
    "gamma_long_wave_unrelaxed": Var((), "float", "1", "strain where strong ellipticity of the affine (unrelaxed) "
                                                        "crystal fails, signed, for contrast (never 'first'); NaN: "
                                                        "not on the path"),
    "gamma_optical": Var((), "float", "1", "strain where the zone-centre Hessian of the internal shifts stops being "
                                            "positive definite (a soft optical mode), signed; NaN: not on the path"),
    "gamma_finite_k": Var((), "float", "1", "strain where a zone phonon of any branch of the relaxed crystal away "
                                             "from k = 0 goes soft, signed; NaN: not on the path"),
    "gamma_born": Var((), "float", "1", "strain where Born's criterion (relaxed elastic constants, stressed) fails, "
                                         "signed; NaN: not on the path"),
    "gamma_lattice": Var((), "float", "1", "yield strain of the periodic N^d crystal (relaxed, every branch at its "
                                            "commensurate k), signed; NaN: none on the path"),
    "first": Var((), "str", None, "the first relaxed criterion to fail, Born's included ('' where none)"),
    "instability": Var((), "str", None, "the first dynamical instability of the relaxed crystal ('' where none)"),
    "stable_at_rest": Var((), "bool", None, "the relaxed crystal is stable at gamma = 0 (all four criteria)"),
    "u_c": Var(("xyz",), "float", "1", "soft direction u_c of the relaxed long waves at their yield (unit vector, "
                                       "lab frame)"),
    "k_soft": Var(("xyz",), "float", "1/d", "the soft wave vector of the finite-k criterion on the relaxed crystal "
                                            "(lab frame, 2 pi included)"),
}
"""The variables of a sweep of a crystal with a basis (:class:`~yieldphonon.model.BasisModel`), by name."""

BASIS_QUANTITIES = {
    "stability": ("gamma_c", "gamma_long_wave", "gamma_long_wave_unrelaxed", "gamma_optical", "gamma_finite_k",
                  "gamma_born", "gamma_lattice", "first", "instability", "simultaneous", "stable_at_rest", "u_c",
                  "k_soft"),
    "lattice": ("gamma_c", "k_soft", "n_soft"),
}
"""Quantity -> its variables (besides :data:`COMMON`) for a crystal with a basis."""

_BASIS_LATTICE = {"gamma_c": LONG_NAMES[("lattice", "gamma_c")] + " (relaxed, every branch)",
                  "k_soft": LONG_NAMES[("lattice", "k_soft")] + " ((0, ..): the zone-centre optical mode)"}


def table_of(basis=False) -> dict:
    """{name: :class:`Var`}: :data:`VARIABLES`, or :data:`BASIS_VARIABLES` for a crystal with a basis."""
    return BASIS_VARIABLES if basis else VARIABLES


def variables_of(quantity, basis=False) -> tuple:
    """The variable names of ``quantity`` (of a crystal with a basis: ``basis``), :data:`COMMON` last."""
    return (BASIS_QUANTITIES if basis else QUANTITIES)[quantity] + COMMON


def attrs_of(name, quantity, basis=False) -> dict:
    """``long_name`` and ``units`` of variable ``name`` in a sweep of ``quantity``."""
    if basis and quantity == "lattice" and name in _BASIS_LATTICE:
        return {"long_name": _BASIS_LATTICE[name], "units": VARIABLES[name].units}
    return table_of(basis)[name].attrs(quantity if not basis else "basis:" + quantity)


def empty(quantity, shape, dim, basis=False) -> dict:
    """{name: array filled with the variable's fill value}, shape ``shape`` (+ ``(dim,)`` for an ``xyz`` variable)."""
    out = {}
    table = table_of(basis)
    for name in variables_of(quantity, basis):
        v = table[name]
        full = tuple(shape) + tuple(dim for _ in v.dims)
        out[name] = np.full(full, v.fill, dtype=v.dtype)
    return out
