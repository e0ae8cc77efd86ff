r"""The bonds of a crystal with a basis at a strain and internal shifts: gaps, blocks, energy and its derivatives.

Site p of cell n sits at x_p(n) = a F(gamma) Q (n + f_p)_i a_i + s_p (lab
frame, units d); the internal shifts s (n_sites, d) are those of the
sublattices, s_0 = 0 (the translation removed). A bond (p, 0) -> (q, n) of the
model's :class:`~yieldphonon.model.basis_bonds.BasisBondSet` has

    R = R_aff + ds,   R_aff = a (e + gamma G e),   ds = s_q - s_p,

and its gap follows from the affine one of
:func:`~yieldphonon.numeric.geometry.geometry` without cancellation,

    r^2 = r_aff^2 + delta,   delta = 2 R_aff.ds + |ds|^2,   xi = xi_aff - delta / (r + r_aff),

so at s = 0 every number is the Bravais code's own. Bond forces phi'(r), the
blocks K (eqmain:Kpq, :func:`~yieldphonon.numeric.geometry.blocks_from`) and
the energy come from the potential's generated pair kernel at xi (a pair
(p, q) uses the cutoff r_c + d_pq - d: its deficit is shifted per bond).

Energy per cell E = sum_b phi_b, and with B_b,j = delta_{j q_b} - delta_{j p_b}
(the bond's incidence on site j):

    dE/ds_j          = sum_b B_bj phi'_b R_b / r_b                    (the force on sublattice j, negated)
    d2E/ds_j ds_l    = sum_b B_bj B_bl K_b                            (the zone-centre Hessian H_ss)
    d2E/ds_j dgamma  = sum_b B_bj K_b (a G e_b)                      (H_s,gamma)
    d2E/ds_j dH_kl   = sum_b B_bj K_b[:, k] R_b,l                    (displacement gradient H = dF, at the state)
    sigma            = (1/V) sum_b phi'_b R_b R_b^T / r_b            (Cauchy stress, tension > 0; eqmain:stress with sigma = -P)

Shapes: gradients (n_sites, d), Hessians (n_sites, d, n_sites, d); the
reduced forms drop site 0 ((n_sites - 1) d vectors and matrices). Units d = m = kappa = 1.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.model.basis_model import check_basis_model
from yieldphonon.numeric.geometry import BondArrays, blocks_from, geometry

__all__ = ["BasisArrays", "BasisState", "basis_arrays", "basis_state"]


@dataclass(frozen=True, eq=False)
class BasisArrays:
    """A basis model's bonds as arrays, and how they join the sites.

    Attributes
    ----------
    ba : BondArrays
        The bonds (float64) in the Bravais layout: ``nm1`` is |e| - d_pq and ``deficit``
        the per-bond r_c,pq - a d_pq, shape (nb,).
    p, q : ndarray of int, shape (nb,)
    incidence : ndarray, shape (nb, n_sites)
        B_bj = delta_{j q_b} - delta_{j p_b} (zero rows for bonds within one sublattice).
    self_bond : ndarray of bool, shape (nb,)
        p = q.
    masses : ndarray, shape (n_sites,)
    n_sites, dim : int
    """

    ba: BondArrays
    p: np.ndarray
    q: np.ndarray
    incidence: np.ndarray
    self_bond: np.ndarray
    masses: np.ndarray
    n_sites: int
    dim: int


@lru_cache(maxsize=64)
def basis_arrays(model) -> BasisArrays:
    """The float64 :class:`BasisArrays` of a :class:`~yieldphonon.model.basis_model.BasisModel` (cached)."""
    model = check_basis_model(model)
    b = model.bonds
    deficit = model.deficit + (b.ell - 1.0) * model.one_minus_a  # bitwise the Bravais deficit where d_pq = d
    ba = BondArrays(e=b.e, Ge=b.Ge, lin=b.lin, quad=b.quad, norm=b.norm, nm1=b.norm_minus_ell, a=model.spacing,
                    deficit=deficit, kernel=model.kernel)
    ns = model.n_sites
    B = np.zeros((len(b), ns))
    np.add.at(B, (np.arange(len(b)), b.q), 1.0)
    np.add.at(B, (np.arange(len(b)), b.p), -1.0)
    return BasisArrays(ba=ba, p=b.p, q=b.q, incidence=B, self_bond=b.p == b.q, masses=model.masses, n_sites=ns,
                       dim=model.dim)


class BasisState:
    """The bonds of a basis model at one strain ``gamma`` and internal shifts ``s``.

    Parameters
    ----------
    arrays : BasisArrays
    gamma : float
    s : ndarray, shape (n_sites, d), optional
        Internal shifts (units d); s[0] is ignored (taken as 0). Default 0 (the affine state).

    Attributes
    ----------
    R : ndarray, shape (nb, d)
    r, xi : ndarray, shape (nb,)
    phi, dphi, ddphi : ndarray, shape (nb,)
    K : ndarray, shape (nb, d, d)
    s : ndarray, shape (n_sites, d)
    """

    def __init__(self, arrays: BasisArrays, gamma, s=None):
        self.arrays = arrays
        self.gamma = float(gamma)
        ns, d = arrays.n_sites, arrays.dim
        s = np.zeros((ns, d)) if s is None else np.array(s, dtype=float).reshape(ns, d)
        s[0] = 0.0
        self.s = s
        R0, r0, xi0, _ = geometry(arrays.ba, self.gamma)  # fresh arrays (not views of the bond set)
        if np.any(s):
            ds = s[arrays.q] - s[arrays.p]
            delta = 2 * np.einsum("bi,bi->b", R0, ds) + np.einsum("bi,bi->b", ds, ds)
            R = R0 + ds
            r = np.sqrt(r0 * r0 + delta)
            xi = xi0 - delta / (r + r0)
        else:
            R, r, xi = R0, r0, xi0
        self.R, self.r, self.xi = R, r, xi
        phi, dphi, ddphi, _ = (np.asarray(x, dtype=float) for x in arrays.ba.pair(xi))
        self.phi, self.dphi, self.ddphi = phi, dphi, ddphi
        self.K = blocks_from(R, r, dphi, ddphi)
        for v in (self.s, self.R, self.r, self.xi, self.phi, self.dphi, self.ddphi, self.K):
            v.flags.writeable = False  # relaxed states are cached: a value, not a workspace

    @property
    def dim(self) -> int:
        return self.arrays.dim

    @property
    def n_sites(self) -> int:
        return self.arrays.n_sites

    @property
    def energy(self) -> float:
        """E per cell (n_sites particles), units kappa d^(alpha+1)."""
        return float(np.sum(self.phi))

    @property
    def bond_forces(self) -> np.ndarray:
        """dE/dR_b = phi'_b R_b / r_b, shape (nb, d)."""
        return (self.dphi / self.r)[:, None] * self.R

    def gradient(self) -> np.ndarray:
        """dE/ds_j, shape (n_sites, d) (row 0: the force the fixed site would feel)."""
        return self.arrays.incidence.T @ self.bond_forces

    def hessian(self) -> np.ndarray:
        """d2E/ds_j ds_l = Phi(k = 0), shape (n_sites, d, n_sites, d) (singular: translations)."""
        B = self.arrays.incidence
        return np.einsum("bj,bl,bxy->jxly", B, B, self.K)

    def reduced_gradient(self) -> np.ndarray:
        """dE/ds over sites 1..n_sites-1, shape ((n_sites - 1) d,)."""
        return self.gradient()[1:].reshape(-1)

    def reduced_hessian(self) -> np.ndarray:
        """H_ss over sites 1..n_sites-1, shape ((n_sites - 1) d, (n_sites - 1) d)."""
        m = (self.n_sites - 1) * self.dim
        return self.hessian()[1:, :, 1:, :].reshape(m, m)

    def shift_solve(self, rhs) -> np.ndarray:
        """H_ss^{-1} rhs over sites 1..n_sites-1 (rhs of shape ((n_sites - 1) d, ...)).

        Raises
        ------
        ConvergenceError
            H_ss is exactly singular in float64 (a contact stiffness vanishing at tiny h, or a particle without
            contacts: a rattler): the relaxed state, and every relaxed quantity, is not determined there.
        """
        from yieldphonon.errors import ConvergenceError

        try:
            return np.linalg.solve(self.reduced_hessian(), rhs)
        except np.linalg.LinAlgError:
            raise ConvergenceError("gamma", f"the Hessian of the internal shifts is singular in float64 at gamma = "
                                            f"{self.gamma:.12g}: the relaxed path cannot be continued there (at very "
                                            "small h use a larger overlap)") from None

    def mixed_gamma(self) -> np.ndarray:
        """H_s,gamma = d2E/ds_j dgamma at fixed s, shape (n_sites, d)."""
        dR = self.arrays.ba.a * self.arrays.ba.Ge  # dR/dgamma at fixed s
        return self.arrays.incidence.T @ np.einsum("bxy,by->bx", self.K, dR)

    def mixed_strain(self) -> np.ndarray:
        """d2E/ds_j dH_kl for a displacement gradient H applied to the current state (R -> (1 + H) R), shape
        (n_sites, d, d, d) [j, x, k, l]."""
        return np.einsum("bj,bxk,bl->jxkl", self.arrays.incidence, self.K, self.R)

    def denergy_dgamma(self) -> float:
        """dE/dgamma at fixed s, units kappa d^(alpha+1) (equal to V sigma_xy at a relaxed simple-shear state)."""
        dR = self.arrays.ba.a * self.arrays.ba.Ge
        return float(np.einsum("bi,bi->", self.bond_forces, dR))

    def stress(self, volume) -> np.ndarray:
        """sigma_ij = (1/V) sum_b phi'_b R_b,i R_b,j / r_b, shape (d, d) (``volume``: the deformed cell's)."""
        return np.einsum("bi,bj->ij", self.bond_forces, self.R) / volume


def basis_state(model, gamma, s=None) -> BasisState:
    """The :class:`BasisState` of ``model`` at strain ``gamma`` (checked) and shifts ``s`` (default 0: affine)."""
    g = model.check_gamma(gamma)
    return BasisState(basis_arrays(model), float(g), s)
