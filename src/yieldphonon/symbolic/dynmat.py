"""The dynamical matrix Lambda(k) and its eigen-pairs.

eqmain:eigenvalue_equation: with the plane wave eqmain:plane_wave,

    omega^2 U = Lambda U,   Lambda = (2/m) sum_{q'=1}^{3} [1 - cos(k.R_{0q'})] K_{0q'},

obtained from the six-neighbour sum (1/m) sum_{q'=1}^{6} [1 - e^{i k.R_{0q'}}] K_{0q'}
by grouping the opposite pairs (1,4), (2,5), (3,6) (K_{0,q'+3} = K_{0q'} because
R_{0,q'+3} = -R_{0q'}). Both forms are built here so the tests can prove it.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.contact import bond_block
from yieldphonon.symbolic.lattice import neighbour_vectors
from yieldphonon.symbolic.potential import Potential, hertz
from yieldphonon.symbolic.symbols import a as a_sym
from yieldphonon.symbolic.symbols import gamma as gamma_sym
from yieldphonon.symbolic.symbols import h as h_sym
from yieldphonon.symbolic.symbols import kx as kx_sym
from yieldphonon.symbolic.symbols import ky as ky_sym
from yieldphonon.symbolic.symbols import m as m_sym


def bonds(potential: Potential | None = None, gamma=gamma_sym, h=h_sym, contact_switch=True, six=False):
    """The bond vectors R_{0q'} and blocks K_{0q'}.

    Returns
    -------
    list of (sympy.Matrix (2, 1), sympy.Matrix (2, 2))
        q' = 1..3, or 1..6 with ``six=True``.
    """
    potential = potential or hertz()
    # Build with a positive spacing symbol so that |R| = a sqrt(...) carries no
    # Abs(1 - h), then substitute the potential's spacing.
    spacing = potential.spacing.subs(h_sym, h)
    out = []
    for Rq in neighbour_vectors(a_sym, gamma)[: 6 if six else 3]:
        Kq = bond_block(Rq, potential, contact_switch)
        out.append((Rq.subs(a_sym, spacing), Kq.subs(a_sym, spacing)))
    return out


def dynamical_matrix(
    potential: Potential | None = None,
    kx=kx_sym,
    ky=ky_sym,
    gamma=gamma_sym,
    h=h_sym,
    m=m_sym,
    contact_switch=True,
    six=False,
):
    """Lambda_ab(k) (eqmain:eigenvalue_equation).

    Parameters
    ----------
    six : bool
        Sum the six neighbours with complex phases instead of the three-bond
        cosine form (the result is the same; see the module docstring).

    Returns
    -------
    sympy.Matrix, shape (2, 2), symmetric; units kappa d^{alpha-1} / m.
    """
    Lam = sp.zeros(2, 2)
    if six:
        for Rq, Kq in bonds(potential, gamma, h, contact_switch, six=True):
            phase = kx * Rq[0] + ky * Rq[1]
            Lam += (1 - sp.exp(sp.I * phase)) * Kq / m
    else:
        for Rq, Kq in bonds(potential, gamma, h, contact_switch):
            phase = kx * Rq[0] + ky * Rq[1]
            Lam += 2 * (1 - sp.cos(phase)) * Kq / m
    return Lam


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
