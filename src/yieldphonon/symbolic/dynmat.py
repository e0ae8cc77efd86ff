"""The dynamical matrix Lambda(k) and its eigen-pairs.

eqmain:eigenvalue_equation: with the plane wave eqmain:plane_wave,

    omega^2 U = Lambda U,   Lambda = (2/m) sum_{pairs} [1 - cos(k.R)] K_R,

obtained from the neighbour sum (1/m) sum_{R} [1 - e^{i k.R}] K_R by grouping
the opposite pairs +-R (K_{-R} = K_R); for the paper's crystal the pairs are
(1,4), (2,5), (3,6). Both forms are built here so the tests can prove it. The
bonds are the model's (:mod:`~yieldphonon.symbolic.lattice`); the 2x2 closed
forms below are the paper's eqmain:eigenvalue and eqmain:eigenvector.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.model.model import paper_model
from yieldphonon.symbolic.contact import bond_block
from yieldphonon.symbolic.lattice import bond_vectors
from yieldphonon.symbolic.potential import sym
from yieldphonon.symbolic.symbols import a as a_sym
from yieldphonon.symbolic.symbols import gamma as gamma_sym
from yieldphonon.symbolic.symbols import h as h_sym


def bonds(potential=None, gamma=gamma_sym, h=h_sym, contact_switch=True, six=False, model=None):
    """The bond vectors R and blocks K of a model's bond pairs (the paper's crystal by default).

    Parameters
    ----------
    potential : str or Potential, optional
        Default: the model's.
    model : Model, optional
        Which crystal, orientation and loading (its bond set); default :func:`paper_model`.
    six : bool
        Both members of each +-R pair (for the complex-phase sum of eqmain:eigenvalue_equation).

    Returns
    -------
    list of (sympy.Matrix (d, 1), sympy.Matrix (d, d))
    """
    model = model or paper_model()
    pot = sym(potential if potential is not None else model.potential)
    # Build with a positive spacing symbol so that |R| = a sqrt(...) carries no Abs(1 - h), then substitute
    spacing = pot.spacing.subs(h_sym, h)
    out = []
    for Rq in bond_vectors(model, a_sym, gamma):
        Kq = bond_block(Rq, pot, contact_switch)
        for sign in ((1, -1) if six else (1,)):
            out.append(((sign * Rq).subs(a_sym, spacing), Kq.subs(a_sym, spacing)))
    return out


def trace_det(Lam):
    """(tr Lambda, det Lambda) of a symmetric 2x2 matrix."""
    return Lam[0, 0] + Lam[1, 1], Lam[0, 0] * Lam[1, 1] - Lam[0, 1] * Lam[1, 0]


def discriminant(Lam):
    """disc = (Lxx - Lyy)^2 + 4 Lxy^2 = (tr)^2 - 4 det, a sum of squares."""
    return (Lam[0, 0] - Lam[1, 1]) ** 2 + 4 * Lam[0, 1] ** 2


def omega2_pm(Lam, stable=True):
    """omega_-^2 and omega_+^2 (eqmain:eigenvalue).

    Parameters
    ----------
    stable : bool
        With ``True`` return omega_-^2 = 2 det / (tr + sqrt(disc)) and
        omega_+^2 = (tr + sqrt(disc)) / 2, disc a sum of squares; these equal the
        paper's (tr -+ sqrt(tr^2 - 4 det))/2 but do not cancel. With ``False``
        return the paper's form literally.
    """
    tr, det = trace_det(Lam)
    if stable:
        root = sp.sqrt(discriminant(Lam))
        return 2 * det / (tr + root), (tr + root) / 2
    root = sp.sqrt(tr**2 - 4 * det)
    return (tr - root) / 2, (tr + root) / 2


def eigenvector(Lam, omega2):
    """(U_x, U_y) of eqmain:eigenvector, and the degenerate-case fallback.

    eqmain:eigenvector, (-Lxy, Lxx - omega^2) / norm, is 0/0 when Lxy = 0 and
    Lxx = omega^2 (the eigenvalue belongs to the x axis). The algebraically
    equivalent (Lyy - omega^2, -Lxy) / norm is 0/0 instead when the eigenvalue
    belongs to the y axis. Both are returned; a kernel uses whichever has the
    larger norm (they are parallel whenever both are nonzero).

    Returns
    -------
    (sympy.Matrix (2, 1), sympy.Matrix (2, 1))
        Unnormalised paper form, unnormalised alternative form.
    """
    v1 = sp.Matrix([-Lam[0, 1], Lam[0, 0] - omega2])
    v2 = sp.Matrix([Lam[1, 1] - omega2, -Lam[0, 1]])
    return v1, v2
