"""The sheared triangular lattice (eqmain:positions).

Spacing ``a``; shear strain ``gamma`` applied as x -> x + gamma y.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.symbols import gamma as gamma_sym


def neighbour_vectors(a, gamma=gamma_sym):
    """R_{0q'} for q' = 1..6 (eqmain:positions).

    Returns
    -------
    list of sympy.Matrix, shape (2, 1) each
        a (cos phi + gamma sin phi, sin phi), phi = (q' - 1) pi / 3.
    """
    out = []
    for q in range(6):
        phi = q * sp.pi / 3
        out.append(sp.Matrix([a * (sp.cos(phi) + gamma * sp.sin(phi)), a * sp.sin(phi)]))
    return out


def primitive_vectors(a, gamma=gamma_sym):
    """s_1 = a (1, 0), s_2 = a (1/2 + gamma sqrt(3)/2, sqrt(3)/2)."""
    R = neighbour_vectors(a, gamma)
    return R[0], R[1]


def reciprocal_vectors(a, gamma=gamma_sym):
    """b_1, b_2 with b_i . s_j = 2 pi delta_ij (k includes 2 pi)."""
    s1, s2 = primitive_vectors(a, gamma)
    S = sp.Matrix.hstack(s1, s2)  # columns s_j
    B = 2 * sp.pi * S.inv().T  # columns b_i
    B = B.applyfunc(sp.simplify)
    return B[:, 0], B[:, 1]


def cell_area(a, gamma=gamma_sym):
    """|s_1 x s_2| = sqrt(3) a^2 / 2 (independent of gamma)."""
    s1, s2 = primitive_vectors(a, gamma)
    return sp.simplify(s1[0] * s2[1] - s1[1] * s2[0])
