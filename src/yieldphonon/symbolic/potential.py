"""Pair potentials as SymPy expressions, from the one registry (:mod:`yieldphonon.model.potentials`).

:func:`sym` turns a model :class:`~yieldphonon.model.potentials.Potential`
(safe expression text) into a :class:`SymbolicPotential`: phi(r), phi'(r),
phi''(r), the cutoff and the spacing as SymPy expressions in the package's
symbols (:mod:`~yieldphonon.symbolic.symbols`), built node by node.
:func:`get_potential` and :func:`custom` are the registry's own.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from yieldphonon.errors import ParameterError
from yieldphonon.model.potentials import Potential, custom, get_potential  # noqa: F401  (one registry)
from yieldphonon.symbolic.expr import to_sympy
from yieldphonon.symbolic.symbols import UNITS, h, r, xi

__all__ = ["SymbolicPotential", "sym", "hertz", "get_potential", "custom"]


@dataclass(frozen=True)
class SymbolicPotential:
    """A potential as SymPy expressions.

    Attributes
    ----------
    name : str
    energy : sympy.Expr
        phi(r) in ``r``, ``d``, ``kappa``, valid for r < cutoff.
    cutoff : sympy.Expr
    spacing : sympy.Expr
        In ``h`` and ``d``.
    exponent : sympy.Rational or None
        alpha of a power-law contact.
    model : Potential
        The registry entry it came from.
    """

    name: str
    energy: sp.Expr
    cutoff: sp.Expr
    spacing: sp.Expr
    exponent: sp.Expr | None
    model: Potential

    @property
    def dphi(self) -> sp.Expr:
        """phi'(r)."""
        return sp.diff(self.energy, r)

    @property
    def ddphi(self) -> sp.Expr:
        """phi''(r)."""
        return sp.diff(self.energy, r, 2)

    @property
    def is_contact(self) -> bool:
        return self.model.is_contact

    def in_overlap(self, expr: sp.Expr) -> sp.Expr:
        """Rewrite ``expr`` in the gap xi = cutoff - r."""
        return sp.powsimp(sp.expand(expr.subs(r, self.cutoff - xi)), force=False)

    def check_contact(self, h_value):
        """Raise ParameterError unless nearest neighbours interact at overlap ``h_value`` (d = 1)."""
        a = float(sp.N(self.spacing.subs(UNITS).subs(h, h_value)))
        rc = float(sp.N(self.cutoff.subs(UNITS)))
        if not 0 < a < rc:
            raise ParameterError(
                "h", f"spacing {a:.6g} d has no contact with potential {self.name!r} (needs 0 < spacing < cutoff {rc:.6g} d)"
            )


@lru_cache(maxsize=None)
def _sym(pot: Potential) -> SymbolicPotential:
    ex = None if pot.exponent is None else sp.Rational(pot.exponent.numerator, pot.exponent.denominator)
    return SymbolicPotential(name=pot.name, energy=to_sympy(pot.energy), cutoff=to_sympy(pot.cutoff),
                             spacing=to_sympy(pot.spacing), exponent=ex, model=pot)


def sym(potential) -> SymbolicPotential:
    """The :class:`SymbolicPotential` of a name, a model Potential or itself."""
    if isinstance(potential, SymbolicPotential):
        return potential
    return _sym(get_potential(potential))


def hertz() -> SymbolicPotential:
    """The paper's Hertzian contact: force kappa (d - r)^{3/2} Theta(d - r)."""
    return sym("hertz")

