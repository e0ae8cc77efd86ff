"""Central pair potentials phi(r) with a cutoff (the model's only input).

A :class:`Potential` is an energy expression in the pair distance ``r`` valid
for ``r < cutoff`` (zero beyond), together with the nearest-neighbour spacing
of the crystal it is used with. Everything else (bond blocks, Lambda(k),
series) is derived from it by differentiation.

Built in:

- ``hertz``: the paper's contact, force kappa (d - r)^{3/2} Theta(d - r).
- ``power_law(alpha)``: force kappa (d - r)^alpha (alpha = 3/2 is Hertz); alpha
  a number or a SymPy symbol.
- ``hooke``: a Hookean spring, force kappa (d - r) (power law alpha = 1).
- ``wca``: Weeks-Chandler-Andersen, 4 eps [(d/r)^12 - (d/r)^6] + eps for
  r < 2^{1/6} d, with eps written ``kappa`` so that one unit set serves all
  potentials ("Generality" paragraph), spacing 2^{1/6} - 1/10 in units of d.
- :func:`custom`: any SymPy expression in ``r`` with a cutoff.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import sympy as sp

from yieldphonon.errors import ParameterError
from yieldphonon.symbolic.symbols import d, h, kappa, r, xi


@dataclass(frozen=True)
class Potential:
    """A central pair potential on a triangular lattice.

    Parameters
    ----------
    name : str
        Registry name; also the name of the generated kernel module.
    energy : sympy.Expr
        phi(r) for r < cutoff, in the symbols ``r``, ``d``, ``kappa``.
    cutoff : sympy.Expr
        Interaction range r_c: phi = 0 for r >= r_c (the contact switch
        Theta(r_c - r) of eqmain:Kpq).
    spacing : sympy.Expr
        Nearest-neighbour spacing of the unsheared lattice, in ``h`` and ``d``;
        ``(1 - h) d`` for contact potentials.
    exponent : sympy.Expr or None
        alpha for a power-law contact force kappa (d - r)^alpha (cutoff d);
        ``None`` for other potentials. The h-series of
        :mod:`~yieldphonon.symbolic.yielding` need it.
    """

    name: str
    energy: sp.Expr
    cutoff: sp.Expr
    spacing: sp.Expr = field(default=(1 - h) * d)
    exponent: sp.Expr | None = None

    @property
    def dphi(self) -> sp.Expr:
        """phi'(r) (the negative of the repulsive force magnitude)."""
        return sp.diff(self.energy, r)

    @property
    def ddphi(self) -> sp.Expr:
        """phi''(r)."""
        return sp.diff(self.energy, r, 2)

    @property
    def is_contact(self) -> bool:
        """True for contact potentials whose spacing is (1 - h) d, so 0 < h < 1."""
        return sp.simplify(self.spacing - (1 - h) * d) == 0

    def in_overlap(self, expr: sp.Expr) -> sp.Expr:
        """Rewrite ``expr`` in the overlap xi = cutoff - r."""
        return sp.powsimp(sp.expand(expr.subs(r, self.cutoff - xi)), force=False)

    def check_contact(self, h_value):
        """Raise ParameterError unless nearest neighbours interact at overlap ``h_value`` (d = 1)."""
        from yieldphonon.symbolic.symbols import UNITS

        a = float(sp.N(self.spacing.subs(UNITS).subs(h, h_value)))
        rc = float(sp.N(self.cutoff.subs(UNITS)))
        if not 0 < a < rc:
            raise ParameterError(
                "h", f"spacing {a:.6g} d has no contact with potential {self.name!r} (needs 0 < spacing < cutoff {rc:.6g} d)"
            )

    def source_hash(self) -> str:
        """sha256 of the potential's definition (keys caches and generated files)."""
        payload = "|".join(
            sp.srepr(x) for x in (sp.Symbol(self.name), self.energy, self.cutoff, self.spacing)
        )
        return hashlib.sha256(payload.encode()).hexdigest()


def power_law(alpha=sp.Rational(3, 2), name=None) -> Potential:
    """Contact force kappa (d - r)^alpha for r < d (alpha > 1 softens at contact).

    Parameters
    ----------
    alpha : number or sympy.Expr
        Exponent; converted with :func:`sympy.nsimplify` so 1.5 becomes 3/2.
    """
    a = alpha if isinstance(alpha, sp.Basic) else sp.nsimplify(alpha, rational=True)
    if a.is_number and not a > 0:
        raise ParameterError("alpha", f"must be > 0, got {alpha!r}")
    energy = kappa * (d - r) ** (a + 1) / (a + 1)
    if name is None:
        if a == sp.Rational(3, 2):
            name = "hertz"
        elif a == 1:
            name = "hooke"
        elif a.is_Rational:
            name = f"powerlaw_{a.p}" + (f"_{a.q}" if a.q != 1 else "")
        else:
            name = f"powerlaw_{a}"
    return Potential(name=name, energy=energy, cutoff=d, exponent=a)


def hertz() -> Potential:
    """The paper's Hertzian contact: force kappa (d - r)^{3/2} Theta(d - r)."""
    return power_law(sp.Rational(3, 2))


def hooke() -> Potential:
    """A Hookean contact spring: force kappa (d - r) Theta(d - r)."""
    return power_law(sp.Integer(1))


def wca() -> Potential:
    """WCA with eps = kappa, sigma = d, cutoff 2^{1/6} d, spacing 2^{1/6} d - d/10."""
    rc = 2 ** sp.Rational(1, 6) * d
    energy = 4 * kappa * ((d / r) ** 12 - (d / r) ** 6) + kappa
    return Potential(name="wca", energy=energy, cutoff=rc, spacing=rc - d / 10)


def custom(name: str, energy, cutoff, spacing=None) -> Potential:
    """A user-defined central potential phi(r) for r < cutoff.

    Parameters
    ----------
    name : str
        Identifier (letters, digits, underscore); names the generated kernels.
    energy : sympy.Expr or str
        phi(r) in the symbols ``r``, ``d``, ``kappa``.
    cutoff : sympy.Expr or str or number
    spacing : sympy.Expr or str or number, optional
        Default ``(1 - h) d``.
    """
    if not name.isidentifier():
        raise ParameterError("name", f"must be a Python identifier, got {name!r}")
    loc = {"r": r, "d": d, "kappa": kappa, "h": h}
    energy = sp.sympify(energy, locals=loc)
    cutoff = sp.sympify(cutoff, locals=loc)
    spacing = (1 - h) * d if spacing is None else sp.sympify(spacing, locals=loc)
    extra = energy.free_symbols - {r, d, kappa}
    if extra:
        raise ParameterError("energy", f"may depend only on r, d, kappa, got {sorted(map(str, extra))}")
    return Potential(name=name, energy=energy, cutoff=cutoff, spacing=spacing)


BUILTIN = {"hertz": hertz, "wca": wca, "hooke": hooke}


def get_potential(name) -> Potential:
    """Look up a potential by name (``hertz``, ``wca``, ``hooke``, ``powerlaw:ALPHA``).

    A :class:`Potential` is returned unchanged.
    """
    if isinstance(name, Potential):
        return name
    if isinstance(name, str) and name in BUILTIN:
        return BUILTIN[name]()
    if isinstance(name, str) and name.startswith(("powerlaw:", "powerlaw_")):
        spec = name[len("powerlaw:"):]
        if name[8] == "_":  # the generated-module form powerlaw_P or powerlaw_P_Q
            spec = spec.replace("_", "/")
        try:
            a = sp.nsimplify(spec, rational=True)
        except (sp.SympifyError, ValueError, TypeError):
            a = None
        if a is None or not a.is_number or not a > 0:
            raise ParameterError("potential", f"powerlaw:ALPHA needs a number ALPHA > 0, got {name!r}")
        return power_law(a)
    valid = ", ".join([*BUILTIN, "powerlaw:ALPHA"])
    raise ParameterError("potential", f"unknown potential {name!r}; valid: {valid}")
