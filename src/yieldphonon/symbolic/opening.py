r"""The bond that nearly opens at yield, as the small-h series of the 2D and 3D derivations share it.

Near the continuum yield point of a power-law contact (alpha > 1) one bond (or a mirror pair) is about to
open: its overlap xi_o = h^{1 + beta} u^beta (beta = 1 / (alpha - 1)) is of higher order than h, and its
stiffness alpha xi_o^{alpha - 1} = alpha h^alpha u is the unknown u of order one. The strain follows exactly
from that bond's length, |R_o| / a = sqrt(1 + lin_o gamma + quad_o gamma^2) = (1 - xi_o) / a, and every other
bond's length from the strain. Here: the loaded unit bonds, that strain, and a bond's radial and tangential
stiffness (eqmain:Kpq: K = kp n n^T + kq (1 - n n^T), kp = phi'', kq = phi'/r, both / h^{alpha - 1}), as
e-series (h = e^D; d = m = kappa = 1).
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.errors import ParameterError
from yieldphonon.symbolic.symbols import d, kappa, r

__all__ = ["check_power_law", "loaded_unit_bonds", "opening_strain", "bond_stiffness"]


def loaded_unit_bonds(model) -> list:
    """The nearest-neighbour bonds as exact data: list of (e, Ge, lin, quad), in the model's bond order.

    e (dim, 1) the unit bond vector, Ge its loading image times the loading sense (the path runs towards
    gamma > 0), and |R|^2 / a^2 = 1 + lin gamma + quad gamma^2.
    """
    from yieldphonon.symbolic.lattice import exact_matrices, unit_bond_vectors

    _, _, G = exact_matrices(model)
    G = G * model.sense
    out = []
    for e in unit_bond_vectors(model):
        if sp.radsimp(e.dot(e)) != 1:
            continue
        Ge = (G * e).applyfunc(sp.radsimp)
        out.append((e, Ge, sp.radsimp(2 * e.dot(Ge)), sp.radsimp(Ge.dot(Ge))))
    return out


def opening_strain(a, xi_o, lin_o, quad_o):
    """gamma (a series) at which the opening bond's overlap is ``xi_o``: the root of
    1 + lin_o gamma + quad_o gamma^2 = ((1 - xi_o) / a)^2 that vanishes with h (quad_o = 0: the linear one)."""
    ainv = a.inv()
    X = ((1 - xi_o) * ainv) * ((1 - xi_o) * ainv) - 1
    if quad_o != 0:
        return ((lin_o**2 + 4 * quad_o * X).sqrt() - lin_o) / (2 * quad_o)
    return X / lin_o


def bond_stiffness(alpha, D, a, gam, lin, quad, opening, u=None, xi_o=None):
    """(L, kp, kq): a bond's length |R| and its radial and tangential stiffness / h^{alpha - 1} at ``gam``.

    The opening bond: L = 1 - xi_o, kp = alpha u, kq = -xi_o u / L (its overlap given, u its scaled stiffness);
    any other: L = a sqrt(1 + lin gam + quad gam^2), xi = 1 - L, kp = alpha (xi / h)^{alpha - 1},
    kq = -xi (xi / h)^{alpha - 1} / L (phi' / r for the contact phi = (d - r)^{alpha + 1} / (alpha + 1)).
    """
    if opening:
        L = 1 - xi_o
        return L, alpha * u.shift(D), -(xi_o * u.shift(D)) / L
    L = a * (1 + lin * gam + quad * gam * gam).sqrt()
    xi = 1 - L
    spow = xi.shift(-D).pow(alpha - 1)  # (xi / h)^{alpha - 1}
    return L, alpha * spow, -(xi * spow) / L


def check_power_law(potential):
    """alpha of a pure power-law contact phi = kappa (d - r)^(alpha+1) / (alpha+1) with cutoff d (alpha > 1 rational),
    else ParameterError: the perturbation at the opening bond is written for exactly that."""
    a = potential.exponent
    if a is None:
        raise ParameterError(
            "potential", f"h-series need a power-law contact (hertz, powerlaw:ALPHA), got {potential.name!r}"
        )
    if a.is_number and not a > 1:
        raise ParameterError("potential", f"h-series need a contact exponent alpha > 1 (softening at contact), got {a}")
    if not a.is_Rational:
        raise ParameterError("potential", f"h-series need a rational exponent alpha, got {a}")
    # the perturbation is written for phi = kappa xi^(alpha+1)/(alpha+1) exactly (stiffness alpha xi^(alpha-1)):
    # prove the user's energy is that, or refuse (a correction term would change every coefficient)
    pure = kappa * (d - r) ** (a + 1) / (a + 1)
    if sp.simplify(potential.energy - pure) != 0 or sp.simplify(potential.cutoff - d) != 0:
        raise ParameterError("potential", f"h-series are derived for the pure power-law contact phi = kappa (d - r)^"
                                          f"(alpha+1)/(alpha+1) with cutoff d; {potential.name!r} is not that "
                                          "(use `yieldphonon yield` or `crystal`: the 30-digit root at each h)")
    return sp.Rational(a)
