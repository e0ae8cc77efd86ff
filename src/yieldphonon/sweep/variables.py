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

__all__ = ["Var", "VARIABLES", "QUANTITIES", "COMMON", "variables_of", "empty", "UNITS_SYSTEM"]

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


def variables_of(quantity) -> tuple:
    """The variable names of ``quantity``, :data:`COMMON` last."""
    return QUANTITIES[quantity] + COMMON


def empty(quantity, shape, dim) -> dict:
    """{name: array filled with the variable's fill value}, shape ``shape`` (+ ``(dim,)`` for an ``xyz`` variable)."""
    out = {}
    for name in variables_of(quantity):
        v = VARIABLES[name]
        full = tuple(shape) + tuple(dim for _ in v.dims)
        out[name] = np.full(full, v.fill, dtype=v.dtype)
    return out
