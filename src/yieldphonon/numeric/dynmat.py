r"""The dynamical matrix Lambda(k) and its small-k expansion, for any model (eqmain:eigenvalue_equation).

Over the model's bond pairs (one of each +-R),

    Lambda(k) = (1/m) sum_R 4 sin^2(k.R / 2) K_R                 (1 - cos x = 2 sin^2(x/2): no cancellation)
    Lambda ~ Lambda_2(u) k^2 - Lambda_4(u) k^4,   k = k u,        (eqmain:lambda_expansion)
    Lambda_2(u) = sum_R (R.u)^2 K_R = u_j u_l T_jl,   Lambda_4(u) = (1/12) sum_R (R.u)^4 K_R,

with T_jl = sum_R R_j R_l K_R (shape (d, d, d, d): [j, l, i, k]); per unit volume
T / V is the acoustic tensor A_ijkl of elasticity. The soft branch near k = 0 is
omega_-^2 ~ Omega_2 k^2 + Omega_4 k^4 (eqmain:expansion_k) with

    Omega_2(u) = lambda_min(Lambda_2(u)),   Omega_4(u) = -v.Lambda_4(u) v,

v the soft eigenvector of Lambda_2(u): the exact expansion coefficients of the
lowest eigenvalue (at the yield point they equal eqmain:Omega2 and
eqmain:Omega4, whose det/tr form approximates omega_-^2 near yield). m = 1.

Every function takes the model's :class:`~yieldphonon.numeric.geometry.BondArrays`
(float64 or mpmath) and works in d = 2 and 3.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.numeric.eigen import eigh
from yieldphonon.numeric.geometry import blocks_from, geometry

__all__ = ["State", "state", "lam", "lam_from_factors", "lam2_tensor", "lam2_tensor_dgamma", "lam2", "lam2_dgamma", "lam4",
           "omega2_omega4", "dgamma_omega2"]


class State:
    """Bond vectors R (nb, d) and blocks K (nb, d, d) of a model at one strain.

    Attributes
    ----------
    gamma : float or mpf
    R : ndarray, shape (nb, d)
    K : ndarray, shape (nb, d, d)
    ba : BondArrays
    """

    def __init__(self, ba, gamma, xi=None):
        self.ba = ba
        self.gamma = gamma
        R, r, xi0, _ = geometry(ba, gamma)
        self.R, self.r = R, r
        self.xi = xi0 if xi is None else xi
        self.pair = tuple(np.asarray(x) for x in ba.pair(self.xi))
        self.K = blocks_from(R, r, self.pair[1], self.pair[2])

    def with_gap(self, bond, xi_b) -> "State":
        """The same state with the gap of a bond (an index, or an index array: bonds that cross together) set to ``xi_b``
        (a cutoff crossing approached from one side)."""
        xi = self.xi.copy()
        xi[bond] = xi_b
        return State(self.ba, self.gamma, xi)

    @property
    def dim(self) -> int:
        return self.R.shape[-1]

    @property
    def T(self) -> np.ndarray:
        """T_jl = sum_R R_j R_l K_R, shape (d, d, d, d) [j, l, i, k]."""
        if not hasattr(self, "_T"):
            self._T = lam2_tensor(self.R, self.K)
        return self._T


def state(ba, gamma) -> State:
    """The :class:`State` of the bond arrays ``ba`` at strain ``gamma`` (a scalar)."""
    return State(ba, gamma)


def _sin2(x):
    if isinstance(x, np.ndarray) and x.dtype == object:
        import mpmath as mp

        return np.frompyfunc(lambda v: mp.sin(v / 2) ** 2, 1, 1)(x)
    return np.sin(x / 2) ** 2


def lam(st: State, k) -> np.ndarray:
    """Lambda(k), shape (..., d, d), for wave vectors ``k`` (..., d) (1/d, 2 pi included)."""
    k = np.asarray(k)
    phase = k @ st.R.T  # (..., nb)
    f = 4 * _sin2(phase)
    return lam_from_factors(st, f)


def lam_from_factors(st: State, f) -> np.ndarray:
    """sum_R f_R K_R for phase factors f (..., nb) = 4 sin^2(k.R/2), shape (..., d, d)."""
    d = st.dim
    if f.dtype == object or st.K.dtype == object:
        return np.einsum("...b,bij->...ij", f, st.K)
    return (f.reshape(-1, f.shape[-1]) @ st.K.reshape(st.K.shape[0], d * d)).reshape(f.shape[:-1] + (d, d))


def _bond_sum(P, K, strains_last=False):
    """sum_b P_b (x) K_b for P (..., nb, d, d) and K (..., nb, d, d): shape (..., d, d, d, d) [j, l, i, k].

    A stack of states by one batched matrix product of the flattened blocks (3-6x einsum); one state and
    mpmath objects by einsum (faster for a single small bond set). ``strains_last``: P, K (nb, d, d, n) give
    (d, d, d, d, n), by one broadcast product summed over the bonds (every operation along the strains).
    """
    if strains_last:
        return (P[:, :, :, None, None] * K[:, None, None]).sum(axis=0)
    if P.ndim == 3 or P.dtype == object or K.dtype == object:
        return np.einsum("...bjl,...bik->...jlik", P, K)
    nb, d = P.shape[-3], P.shape[-1]
    lead = P.shape[:-3]
    out = np.swapaxes(P.reshape(lead + (nb, d * d)), -1, -2) @ K.reshape(lead + (nb, d * d))
    return out.reshape(lead + (d,) * 4)


def lam2_tensor(R, K, strains_last=False) -> np.ndarray:
    """T_jl (i, k) = sum_R R_j R_l K_R,ik, shape (..., d, d, d, d) for R (..., nb, d) and K (..., nb, d, d).

    ``strains_last``: R (nb, d, n) and K (nb, d, d, n) (:func:`~yieldphonon.numeric.geometry.geometry_columns`),
    T (d, d, d, d, n).
    """
    if strains_last:
        return _bond_sum(R[:, :, None] * R[:, None, :], K, True)
    return _bond_sum(R[..., :, None] * R[..., None, :], K)


def lam2(T, u) -> np.ndarray:
    """Lambda_2(u) = u_j u_l T_jl, shape (..., d, d) for directions ``u`` (..., d) (not normalised)."""
    return np.einsum("...j,...l,jlik->...ik", u, u, T)


def lam4(st: State, u) -> np.ndarray:
    """Lambda_4(u) = (1/12) sum_R (R.u)^4 K_R, shape (..., d, d)."""
    mu = np.asarray(u) @ st.R.T
    return np.einsum("...b,bik->...ik", mu**4, st.K) / 12


def _dgamma_parts(st: State):
    """The strain derivatives of the bond geometry and of K's two coefficients (analytic, from phi'''(r)).

    Returns (dR, nu, dnu, a, da, t, dt): dR/dgamma (nb, d), nu = R/r and dnu/dgamma (nb, d), and
    a = phi'' - phi'/r, t = phi'/r with their derivatives (nb,), so that K = a nu nu^T + t 1 and
    dK/dgamma = da nu nu^T + a (dnu nu^T + nu dnu^T) + dt 1.
    """
    ba = st.ba
    R, r = st.R, st.r
    dR = ba.a * ba.Ge
    dr = (R * dR).sum(axis=1) / r
    _, dphi, ddphi, dddphi = st.pair
    nu = R / r[:, None]
    dnu = (dR - nu * dr[:, None]) / r[:, None]
    t = dphi / r
    dt = (ddphi * dr) / r - dphi * dr / r**2
    a = ddphi - t
    da = dddphi * dr - dt
    return dR, nu, dnu, a, da, t, dt


def _dgamma_blocks(st: State):
    """dR/dgamma (nb, d) and dK/dgamma (nb, d, d) (:func:`_dgamma_parts`)."""
    dR, nu, dnu, a, da, _, dt = _dgamma_parts(st)
    nn = nu[:, :, None] * nu[:, None, :]
    dnn = dnu[:, :, None] * nu[:, None, :] + nu[:, :, None] * dnu[:, None, :]
    dK = da[:, None, None] * nn + a[:, None, None] * dnn + dt[:, None, None] * np.eye(st.R.shape[1])
    return dR, dK


def lam2_tensor_dgamma(st: State) -> np.ndarray:
    """dT/dgamma = sum_R (dR_j R_l + R_j dR_l) K_R + R_j R_l dK_R/dgamma, shape (d, d, d, d) (analytic)."""
    dR, dK = _dgamma_blocks(st)
    RdR = dR[:, :, None] * st.R[:, None, :]
    return _bond_sum(RdR + np.swapaxes(RdR, 1, 2), st.K) + lam2_tensor(st.R, dK)


def lam2_dgamma(st: State, u) -> np.ndarray:
    """d Lambda_2(u) / d gamma at fixed u, shape (..., d, d) (analytic)."""
    return lam2(lam2_tensor_dgamma(st), u)


def omega2_omega4(st: State, u) -> tuple[np.ndarray, np.ndarray]:
    """(Omega_2, Omega_4) along unit directions ``u`` (..., d): the soft branch's k^2, k^4 coefficients."""
    u = np.asarray(u, dtype=float)
    L2 = lam2(st.T, u)
    w, V = eigh(L2)
    v = V[..., :, 0]
    L4 = lam4(st, u)
    return w[..., 0], -np.einsum("...i,...ij,...j->...", v, L4, v)


def dgamma_omega2(st: State, u, v=None) -> np.ndarray:
    """d Omega_2 / d gamma at fixed unit u (Hellmann-Feynman: v.(dLambda_2/dgamma) v), shape (...).

    ``v`` (..., d): the soft eigenvector of Lambda_2(u), if the caller has it (else it is computed).
    The contraction of :func:`lam2_tensor_dgamma` with u u v v, bond by bond (:func:`_dgamma_parts`): with
    mu = R.u, sum_R 2 mu (dR.u) (a (nu.v)^2 + t) + mu^2 (da (nu.v)^2 + 2 a (nu.v)(dnu.v) + dt), |v| = 1.
    """
    u = np.asarray(u, dtype=float)
    if v is None:
        _, V = eigh(lam2(st.T, u))
        v = V[..., :, 0]
    v = np.asarray(v, dtype=float)
    dR, nu, dnu, a, da, t, dt = _dgamma_parts(st)
    mu, dmu = u @ st.R.T, u @ dR.T  # (..., nb)
    nv, dnv = v @ nu.T, v @ dnu.T
    terms = 2 * mu * dmu * (a * nv * nv + t) + mu * mu * (da * nv * nv + 2 * a * nv * dnv + dt)
    return terms.sum(axis=-1)
