r"""The dynamical matrix of a crystal with a basis, all branches, and the relaxed long-wave acoustic tensor.

Phase convention (the "full position" gauge): the Bloch wave of site p is
u_p(n) = epsilon_p exp(i k.x_p(n)) / sqrt(m_p), with x_p(n) the particle's
current (relaxed) position, so over the bonds b = (p, 0) -> (q, n) with current
vectors R_b and blocks K_b (eqmain:Kpq)

    D_pq(k) = (1 / sqrt(m_p m_q)) [ delta_pq sum_{b at p, p != q_b} K_b - sum_{b: p -> q} K_b exp(i k.R_b)
                                     - sum_{b: q -> p} K_b exp(-i k.R_b) ] + delta_pq (1/m_p) sum_{b: p -> p} 4 sin^2(k.R_b/2) K_b,

an (n_sites d) x (n_sites d) Hermitian matrix (rows and columns ordered site-major, then axis).
In this gauge D(k) is not periodic in the reciprocal lattice (it is, up to the
unitary diag(exp(i G.x_p))), and its small-k expansion gives the elastic
acoustic tensor directly. A 1-site basis gives exactly the Bravais
Lambda(k) = sum_R 4 sin^2(k.R/2) K_R / m (eqmain:eigenvalue_equation).

Long waves (inner elasticity): with the zone-centre Hessian H_ss (sites
1..n_sites-1) and, for a direction u,

    A(u) = sum_b (R_b.u)^2 K_b,       X_j(u) = sum_b B_bj (R_b.u) K_b     (B_bj = delta_{j q_b} - delta_{j p_b}),

the d acoustic branches are omega^2 = k^2 eig(Lambda_2(u)) + O(k^3) with

    Lambda_2(u) = (A(u) - X(u)^T H_ss^{-1} X(u)) / M,   M = sum_p m_p,

the Schur complement of the optical block at order k^2 (the relaxed acoustic
tensor; T_rel / V is the relaxed A_ijkl of elasticity). Without the second term
it is the clamped (affine) one. Units d = m = kappa = 1; k includes 2 pi.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.model.basis_model import check_basis_model
from yieldphonon.numeric.basis.relax import relaxed_state
from yieldphonon.numeric.basis.state import BasisState, basis_state
from yieldphonon.numeric.dynmat import lam2, lam2_tensor
from yieldphonon.numeric.eigen import eigvalsh as _eig_small
from yieldphonon.numeric.spectrum import wave_vectors

__all__ = ["affine_tensor", "dynamical_matrix", "lam2_affine", "lam2_relaxed", "omega2", "relaxed_tensor"]


def dynamical_matrix(st: BasisState, k) -> np.ndarray:
    """D(k) of a state, shape (..., n_sites d, n_sites d): real for a 1-site basis, complex Hermitian otherwise.

    Parameters
    ----------
    st : BasisState
    k : ndarray, shape (..., d)
        Cartesian wave vectors, units 1/d, 2 pi included.

    Notes
    -----
    Bonds within one sublattice use 4 sin^2(k.R/2) (no cancellation); between sublattices the constant diagonal
    and the phases cancel at small k, so an acoustic eigenvalue carries an absolute rounding error of a few
    eps |D|: for |k| << 1 take the long-wave limit from :func:`lam2_relaxed` (exact, no cancellation).
    """
    k = np.asarray(k, dtype=float)
    arr = st.arrays
    ns, d = arr.n_sites, arr.dim
    lead = k.shape[:-1]
    phase = k @ st.R.T  # (..., nb)
    own = arr.self_bond
    if ns == 1:  # the Bravais form 4 sin^2(k.R/2) K and the Bravais code's product: the same numbers
        f = 4 * np.sin(phase / 2) ** 2
        Ks = st.K
        D = (f.reshape(-1, f.shape[-1]) @ Ks.reshape(Ks.shape[0], d * d)).reshape(lead + (d, d))
        return D / arr.masses[0]
    D = np.zeros(lead + (ns, d, ns, d), dtype=complex)
    for p in range(ns):
        sel = own & (arr.p == p)
        if np.any(sel):
            fp = 4 * np.sin(phase[..., sel] / 2) ** 2
            D[..., p, :, p, :] += np.einsum("...b,bxy->...xy", fp, st.K[sel])
    other = ~own
    if np.any(other):
        Ko = st.K[other]
        po, qo = arr.p[other], arr.q[other]
        for j in range(ns):  # constant diagonal of the bonds between different sublattices
            at = (po == j) | (qo == j)
            if np.any(at):
                D[..., j, :, j, :] += Ko[at].sum(axis=0)
        E = np.exp(1j * phase[..., other])  # (..., nbo)
        for pp in range(ns):
            for qq in range(ns):
                sel = (po == pp) & (qo == qq)
                if np.any(sel):
                    blk = np.einsum("...b,bxy->...xy", E[..., sel], Ko[sel])
                    D[..., pp, :, qq, :] -= blk
                    D[..., qq, :, pp, :] -= np.conj(np.swapaxes(blk, -1, -2))
    w = 1 / np.sqrt(arr.masses)
    D = D * w[:, None, None, None] * w[None, None, :, None]
    return D.reshape(lead + (ns * d, ns * d))


def _state(model, gamma, relaxed):
    model = check_basis_model(model)
    return relaxed_state(model, gamma) if relaxed else basis_state(model, gamma)


def omega2(model, k, gamma, *, relaxed=True) -> np.ndarray:
    """omega^2 of all n_sites d branches at wave vectors ``k``, ascending.

    Parameters
    ----------
    model : BasisModel
    k : array_like, shape (..., dim)
        Units 1/d, 2 pi included.
    gamma : float
    relaxed : bool
        At the relaxed internal shifts s(gamma) (default), or at s = 0 (affine).

    Returns
    -------
    ndarray, shape (..., n_sites dim)
        Units kappa d^(alpha-1) / m. For a 1-site basis the same numbers as :func:`yieldphonon.omega2`.
    """
    st = _state(model, gamma, relaxed)
    D = dynamical_matrix(st, wave_vectors(model, k))
    if st.n_sites == 1 and st.dim in (2, 3):
        return _eig_small(D)
    return np.linalg.eigvalsh(D)


def affine_tensor(st: BasisState) -> np.ndarray:
    """T_jl (i, k) = sum_b R_b,j R_b,l K_b,ik of the clamped sublattices, shape (d, d, d, d) [j, l, i, k], per cell."""
    return lam2_tensor(st.R, st.K)


def relaxed_tensor(st: BasisState, symmetric=True) -> np.ndarray:
    """The relaxed T_jl (i, k) = affine T minus the inner-elasticity term sum Y_j^T H_ss^{-1} Y_l, symmetrised in
    (j, l) (unless ``symmetric=False``: then T[j, l, i, k] / V is the relaxed A_ijkl = d2(E/V)/dH_ij dH_kl, as
    Born's criterion needs it), shape (d, d, d, d) [j, l, i, k], per cell (Lambda_2(u) = u_j u_l T_jl / M)."""
    T = affine_tensor(st)
    ns, d = st.n_sites, st.dim
    if ns == 1:
        return T
    # Y[s, x, k, l] = sum_b B_bs K_b,xk R_b,l  (X_s(u) = u_l Y[s, :, :, l])
    Y = st.mixed_strain()[1:]  # (ns-1, d, d, d) [s, x, k, l]
    m = (ns - 1) * d
    Yf = Y.reshape(m, d, d)  # [(s x), k, l]
    Z = st.shift_solve(Yf.reshape(m, d * d)).reshape(m, d, d)
    C = np.einsum("aij,akl->jlik", Yf, Z)  # sum over (s x): Y[(sx), i, j] Hinv Y[(sx), k, l] -> [j, l, i, k]
    if symmetric:
        C = 0.5 * (C + np.swapaxes(C, 0, 1))
    return T - C


def lam2_relaxed(st: BasisState, u) -> np.ndarray:
    """Lambda_2(u) of the relaxed crystal (Schur complement of the optical block), shape (..., d, d), per unit mass."""
    return lam2(relaxed_tensor(st), np.asarray(u, dtype=float)) / float(np.sum(st.arrays.masses))


def lam2_affine(st: BasisState, u) -> np.ndarray:
    """Lambda_2(u) with the sublattices clamped (no inner relaxation), shape (..., d, d), per unit mass."""
    return lam2(affine_tensor(st), np.asarray(u, dtype=float)) / float(np.sum(st.arrays.masses))
