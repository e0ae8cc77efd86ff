"""The model's bonds as exact SymPy vectors (eqmain:positions for the paper's crystal).

For the bond pair with integer coordinates n (one of each +-R, from the
model's bond set), the lab-frame vector at strain gamma and spacing a is

    R(gamma) = a F(gamma) Q sum_i n_i a_i,   F = I + gamma G,

with the lattice vectors a_i, the orientation Q and the loading G read
exactly from the model's definitions. For the paper's crystal (triangular,
lab x along a bond, simple shear) these are a (cos phi + gamma sin phi, sin phi),
phi = 0, pi/3, 2 pi/3 up to sign.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.expr import to_sympy
from yieldphonon.symbolic.symbols import gamma as gamma_sym

__all__ = ["exact_matrices", "unit_bond_vectors", "bond_vectors"]


def exact_matrices(model):
    """(A, Q, G): primitive vectors (rows), orientation and loading as exact SymPy matrices."""
    A = sp.Matrix([[to_sympy(x) for x in row] for row in model.lattice.vectors])
    Q = sp.Matrix([[to_sympy(x) for x in row] for row in model.orientation.matrix])
    G = sp.Matrix([[to_sympy(x) for x in row] for row in model.loading.G_exact])
    return A, Q, G


def unit_bond_vectors(model):
    """e_b = Q n_b.a (lab frame, units of the spacing, gamma = 0) for every bond pair: list of (dim, 1) matrices."""
    A, Q, _ = exact_matrices(model)
    out = []
    for n in model.bonds.n:
        e = Q * (sp.Matrix([[int(x) for x in n]]) * A).T
        out.append(e.applyfunc(sp.radsimp))
    return out


def bond_vectors(model, a, gamma=gamma_sym):
    """R_b(gamma) = a (I + gamma G) e_b for every bond pair: list of (dim, 1) SymPy matrices."""
    _, _, G = exact_matrices(model)
    F = sp.eye(model.dim) + gamma * G
    return [a * F * e for e in unit_bond_vectors(model)]
