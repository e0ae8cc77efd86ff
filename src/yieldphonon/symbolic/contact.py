"""The bond block K_pq of the Hessian (eqmain:Kpq), for any central potential, in 2D or 3D.

For a pair at separation R (length R, unit vector nu),

    K = [phi''(R) P_par + phi'(R)/R P_perp] Theta(r_c - R),

P_par = nu nu^T, P_perp = 1 - nu nu^T. For Hertz, phi'' = (3/2) kappa xi^{1/2}
and phi'/R = -kappa xi^{3/2}/R with xi = d - R, which is eqmain:Kpq.
"""

from __future__ import annotations

import sympy as sp

from yieldphonon.symbolic.symbols import r


def projectors(R):
    """(P_par, P_perp) for the separation ``R`` (SymPy column matrix)."""
    length = sp.sqrt(sum(x**2 for x in R))
    nu = R / length
    P_par = nu * nu.T
    return P_par, sp.eye(R.shape[0]) - P_par


def bond_block(R, potential, contact_switch: bool = True):
    """K_pq (eqmain:Kpq) for the separation ``R``.

    Parameters
    ----------
    R : sympy.Matrix, shape (d, 1)
        R_q - R_p.
    potential : SymbolicPotential
    contact_switch : bool
        Keep Theta(r_c - R) as a Heaviside factor. With ``False`` the bond is
        assumed to interact (what the series derivation needs).

    Returns
    -------
    sympy.Matrix, shape (d, d), symmetric
    """
    length = sp.sqrt(sum(x**2 for x in R))
    P_par, P_perp = projectors(R)
    K = potential.ddphi.subs(r, length) * P_par + (potential.dphi.subs(r, length) / length) * P_perp
    if contact_switch:
        K = K * sp.Heaviside(potential.cutoff - length, 0)
    return K
