"""The virial shear stress of the perfect sheared crystal (eqmain:stress).

Sign convention of this package: sigma_ab = -P_ab, P the virial pressure
tensor (P_ab = (1/(A d)) sum_pairs r_{pq,a} f_{pq,b}, r_pq = r_p - r_q, f_pq the
force on p from q; A the area, d the out-of-plane depth), so sigma_xy > 0
under positive shear, as LAMMPS's -pxy. Per particle (three bonds, area
sqrt(3) a^2 / 2),

    sigma_ab = -(2 / (sqrt(3) a^2 d)) sum_{q'=1}^{3} R_{0q',a} F_{q',b},

where F_{q'} = -phi'(R) R_{0q'}/R is the force exerted by particle 0 on q'
(R_{0q'} = r_{q'} - r_0, so R_{0q'} F_{q'} is the virial of the pair). The
paper's eqmain:stress has the same prefactor but f_{0q'} = -F_{q'}, the force
on 0, so taken literally it gives +P = -sigma; see the README's errata.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.lattice import neighbour_vectors
from yieldphonon.symbolic.potential import Potential, hertz
from yieldphonon.symbolic.symbols import d as d_sym
from yieldphonon.symbolic.symbols import gamma as gamma_sym
from yieldphonon.symbolic.symbols import h as h_sym
from yieldphonon.symbolic.symbols import r


def stress_tensor(potential: Potential | None = None, gamma=gamma_sym, h=h_sym, depth=d_sym, contact_switch=True):
    """sigma_ab of eqmain:stress in this package's sign convention.

    Returns
    -------
    sympy.Matrix, shape (2, 2), symmetric; units kappa d^{alpha} / d^2 for a
    power-law contact (kappa / d^{1/2} for Hertz with depth d).
    """
    potential = potential or hertz()
    a = potential.spacing.subs(h_sym, h)
    sigma = sp.zeros(2, 2)
    for Rq in neighbour_vectors(a, gamma)[:3]:
        length = sp.sqrt(Rq[0] ** 2 + Rq[1] ** 2)
        F = -potential.dphi.subs(r, length) * Rq / length
        if contact_switch:
            F = F * sp.Heaviside(potential.cutoff - length, 0)
        sigma -= Rq * F.T
    area = sp.sqrt(3) * a**2 / 2
    return sigma / (area * depth)


def stress_tensor_paper(potential: Potential | None = None, gamma=gamma_sym, h=h_sym, contact_switch=True):
    """eqmain:stress exactly as printed (with f_{0q'} the force on particle 0)."""
    return -stress_tensor(potential, gamma, h, contact_switch=contact_switch)


def stress_from_bonds(bond_list, area, depth=1):
    """sigma_ab from given bond pieces (used by the generator with stable forms).

    Parameters
    ----------
    bond_list : sequence of (sympy.Matrix (2, 1), sympy.Expr, sympy.Expr)
        (R_{0q'}, phi'(R), Theta) for q' = 1..3; the force on q' is -phi'(R) nu.
    area : sympy.Expr
        Area per particle, sqrt(3) a^2 / 2.
    """
    sigma = sp.zeros(2, 2)
    for Rq, dphi, switch in bond_list:
        length = sp.sqrt(Rq[0] ** 2 + Rq[1] ** 2)
        F = -dphi * switch * Rq / length
        sigma -= Rq * F.T
    return sigma / (area * depth)
