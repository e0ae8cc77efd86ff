"""The virial stress of the perfect deformed crystal (eqmain:stress), for any model.

Sign convention of this package: sigma_ab = -P_ab, P the virial pressure
tensor, so sigma_xy > 0 under positive shear, as LAMMPS's -pxy. Per particle
(volume V: the cell area times the depth d in 2D),

    sigma_ab = (1/V) sum_{pairs} phi'(R) R_a R_b / R,

which for the paper's crystal is -(2 / (sqrt(3) a^2 d)) sum_{q'=1}^{3} R_{0q',a} F_{q',b}
with F_{q'} = -phi'(R) R_{0q'}/R the force exerted by particle 0 on q'. The
paper's eqmain:stress has the same prefactor but f_{0q'} = -F_{q'}, the force
on 0, so taken literally it gives +P = -sigma; see the README's errata.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.dynmat import bonds, paper_model
from yieldphonon.symbolic.lattice import exact_matrices
from yieldphonon.symbolic.potential import sym
from yieldphonon.symbolic.symbols import d as d_sym
from yieldphonon.symbolic.symbols import gamma as gamma_sym
from yieldphonon.symbolic.symbols import h as h_sym
from yieldphonon.symbolic.symbols import r


def stress_tensor(potential=None, gamma=gamma_sym, h=h_sym, depth=d_sym, contact_switch=True, model=None):
    """sigma_ab of eqmain:stress in this package's sign convention.

    Returns
    -------
    sympy.Matrix, shape (d, d), symmetric; units kappa d^{alpha} / d^2 for a
    power-law contact in 2D (kappa / d^{1/2} for Hertz with depth d).
    """
    model = model or paper_model()
    pot = sym(potential if potential is not None else model.potential)
    a = pot.spacing.subs(h_sym, h)
    A, _, G = exact_matrices(model)
    dim = model.dim
    sigma = sp.zeros(dim, dim)
    for Rq, _ in bonds(pot.model, gamma, h, contact_switch=False, model=model):
        length = sp.sqrt(sum(x**2 for x in Rq))
        w = pot.dphi.subs(r, length) / length
        if contact_switch:
            w = w * sp.Heaviside(pot.cutoff - length, 0)
        sigma += w * Rq * Rq.T
    vol = sp.Abs(A.det()) * a**dim * (sp.eye(dim) + gamma * G).det()
    if dim == 2:
        vol = vol * depth
    return sigma / sp.simplify(vol)
