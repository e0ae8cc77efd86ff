r"""Near the relaxed long-wave yield point of a crystal with a basis: u_c, the curvatures, Omega_4 and the VDOS law.

Along the soft direction u_c the soft acoustic branch of the relaxed crystal is (eqmain:lambda_expansion_yielding)

    omega_-^2 = Omega_2(u_c, gamma) k^2 + Omega_4(u_c, gamma) k^4 + O(k^6),   Omega_2(u_c, gamma_c) = 0,

with Omega_2 = lambda_min(Lambda_2) of the relaxed acoustic tensor (:func:`~yieldphonon.numeric.basis.dynmat.lam2_relaxed`),
A = -s d_gamma Omega_2 (s the loading sense), B = Omega_4, the principal curvatures kappa_a of Omega_2 on the
unit sphere at u_c (:func:`~yieldphonon.numeric.longwave._grad_hess` fed the relaxed tensor) and
D(omega) ~ C omega^(d - 3/2) at gamma_c (the generated closed form of :mod:`~yieldphonon.numeric.asymptotics`,
with V the volume per particle, V(gamma_c) / n_sites: D is normalised over the n_sites d branches).

Omega_4 with a basis (the optical-coupling corrections)
-------------------------------------------------------
With M = diag(m_p I) and the force-constant matrix Phi(k) (the unweighted D(k) of
:mod:`~yieldphonon.numeric.basis.dynmat`, full-position gauge), omega^2 solves Phi(k u) x = omega^2 M x. In the
coordinates x_p = a + y_p (y_0 = 0: a the acoustic displacement, y the internal ones), A(k) = T^T Phi T and
B = T^T M T, with the Taylor series A(k) = sum_n k^n A_n (A_n Hermitian; A_0 has only the block H = H_ss,
A_aa = sum_b 4 sin^2(k R_b.u / 2) K_b is even in k). Eliminating y exactly gives the d x d condition
det S(k, omega^2) = 0,

    S(k, w) = A_aa - w B_aa - X (A_yy - w B_yy)^(-1) X^H,   X = A_ay - w B_ay.

With w = lambda k^2, S / k^2 = F_0(lambda) + k F_1(lambda) + k^2 F_2(lambda) + O(k^3), G = H^(-1),
c_n = A_n,ay, h_n = A_n,yy, a_n = A_n,aa, c~_2 = c_2 - lambda B_ay:

    F_0 = a_2 - c_1 G c_1^H - lambda B_aa                                   (the Schur complement: Lambda_2)
    F_1 = c_1 G h_1 G c_1^H - c_1 G c~_2^H - c~_2 G c_1^H
    F_2 = a_4 - c~_2 G c~_2^H - c_1 G c_3^H - c_3 G c_1^H + c_1 G h_1 G c~_2^H + c~_2 G h_1 G c_1^H
          - c_1 (G h_1 G h_1 G - G (h_2 - lambda B_yy) G) c_1^H.

lambda(k) is an eigenvalue of (N + k F_1 + k^2 F_2, B_aa) with N = a_2 - c_1 G c_1^H, so by perturbation theory
from the soft eigenpair (mu_0, v) of (N, B_aa) (v^H B_aa v = 1, the others (mu_n, v_n))

    Omega_4 = v^H F_2(mu_0) v + sum_{n != 0} |v_n^H F_1(mu_0) v|^2 / (mu_0 - mu_n),

(v^H F_1 v = 0: omega^2 is even in k; it is returned as ``odd_term`` for the check). The B_ay, B_yy terms are
the inertia of the optical coordinates, order k^4 because omega^2 ~ k^2. For a 1-site basis this is
Omega_4 = v.(sum_R -(R.u)^4 K_R / 12) v (:func:`~yieldphonon.numeric.dynmat.omega2_omega4`). Units d = m = kappa = 1.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from yieldphonon.errors import NoYieldError
from yieldphonon.model.basis_model import BasisModel, check_basis_model
from yieldphonon.numeric.basis.dynmat import relaxed_tensor
from yieldphonon.numeric.basis.track import path_track
from yieldphonon.numeric.asymptotics import near_yield_variables
from yieldphonon.numeric.longwave import _grad_hess
from yieldphonon.outputs import Described

__all__ = ["BasisNearYield", "basis_near_yield", "omega4_relaxed", "taylor_blocks"]

DGAMMA = 1e-6
"""Relative central-difference step of d_gamma Omega_2 (the relaxed tensor has no closed-form strain derivative)."""


def taylor_blocks(st, u, n_max=4) -> np.ndarray:
    """The Taylor coefficients Phi_n of the force-constant matrix Phi(k u) = sum_n k^n Phi_n (no mass weighting).

    Parameters
    ----------
    st : BasisState
    u : ndarray, shape (d,)
        Unit direction.

    Returns
    -------
    ndarray, complex, shape (n_max + 1, n_sites d, n_sites d)
        Site-major, then axis (the order of :func:`~yieldphonon.numeric.basis.dynmat.dynamical_matrix`).
    """
    arr = st.arrays
    ns, d = arr.n_sites, arr.dim
    x = st.R @ np.asarray(u, dtype=float)  # R_b.u
    P = np.zeros((n_max + 1, ns, d, ns, d), dtype=complex)
    for b in range(len(x)):
        p, q, K = int(arr.p[b]), int(arr.q[b]), st.K[b]
        if p == q:  # 4 sin^2(k x / 2) = (k x)^2 - (k x)^4 / 12 + ...
            for n in range(2, n_max + 1, 2):
                c = 2 * (-1) ** (n // 2 + 1) * x[b] ** n / math.factorial(n)
                P[n, p, :, p, :] += c * K
            continue
        P[0, p, :, p, :] += K
        P[0, q, :, q, :] += K
        for n in range(n_max + 1):
            e = (1j * x[b]) ** n / math.factorial(n)
            P[n, p, :, q, :] -= e * K
            P[n, q, :, p, :] -= np.conj(e) * K
    return P.reshape(n_max + 1, ns * d, ns * d)


def omega4_relaxed(st, u) -> tuple[float, float, float]:
    """(Omega_2, Omega_4, odd_term) of the soft acoustic branch along ``u`` at a relaxed state (see the module).

    Omega_2 is the lowest eigenvalue of the relaxed Lambda_2(u) (units kappa d^(alpha+1) / m), Omega_4 the k^4
    coefficient of omega^2 along u with the optical-coupling corrections (units kappa d^(alpha+3) / m) and
    odd_term the k^3 coefficient (zero up to rounding: a check).
    """
    arr = st.arrays
    ns, d = arr.n_sites, arr.dim
    P = taylor_blocks(st, u)
    Mv = np.repeat(arr.masses, d)
    T = np.zeros((ns * d, ns * d))
    for p in range(ns):
        T[p * d:(p + 1) * d, :d] = np.eye(d)
        if p > 0:
            T[p * d:(p + 1) * d, p * d:(p + 1) * d] = np.eye(d)
    A = np.einsum("ai,nab,bj->nij", T, P, T)
    B = T.T @ (Mv[:, None] * T)
    a, y = slice(0, d), slice(d, ns * d)
    Baa, Bay, Byy = B[a, a], B[a, y], B[y, y]
    if ns == 1:
        N, F1, G = A[2][a, a].real, np.zeros((d, d)), None
    else:
        G = np.linalg.inv(A[0][y, y])
        c1 = A[1][a, y]
        N = (A[2][a, a] - c1 @ G @ c1.conj().T).real
    L = np.linalg.cholesky(Baa)
    Li = np.linalg.inv(L)
    mu, W = np.linalg.eigh(Li @ (0.5 * (N + N.T)) @ Li.T)
    V = Li.T @ W  # B_aa-orthonormal eigenvectors of (N, B_aa)
    lam = float(mu[0])
    if ns == 1:
        F2 = A[4][a, a]
        F1 = np.zeros((d, d))
    else:
        c2t = A[2][a, y] - lam * Bay
        c3 = A[3][a, y]
        h1, h2 = A[1][y, y], A[2][y, y]
        H = lambda Z: Z.conj().T
        F1 = c1 @ G @ h1 @ G @ H(c1) - c1 @ G @ H(c2t) - c2t @ G @ H(c1)
        F2 = (A[4][a, a] - c2t @ G @ H(c2t) - c1 @ G @ H(c3) - c3 @ G @ H(c1) + c1 @ G @ h1 @ G @ H(c2t)
              + c2t @ G @ h1 @ G @ H(c1) - c1 @ (G @ h1 @ G @ h1 @ G - G @ (h2 - lam * Byy) @ G) @ H(c1))
    v = V[:, 0]
    odd = complex(v.conj() @ F1 @ v)
    o4 = complex(v.conj() @ F2 @ v)
    for n in range(1, d):
        o4 += abs(complex(V[:, n].conj() @ F1 @ v)) ** 2 / (lam - float(mu[n]))
    return lam, float(o4.real), float(abs(odd))


@dataclass(frozen=True)
class BasisNearYield(Described):
    """The expansion of the soft branch of the relaxed crystal at its long-wave yield point.

    Attributes
    ----------
    model : BasisModel
    gamma_c : float
        The relaxed long-wave strain (signed).
    u_c : ndarray, shape (d,)
    polarisation : ndarray, shape (d,)
        The soft eigenvector of Lambda_2(u_c) (the acoustic displacement a).
    A, B : float
        omega_-^2 ~ A Delta_gamma k^2 + B k^4 along u_c (B = Omega_4 with the optical-coupling corrections).
    dgamma_Omega2 : float
    curvatures : ndarray, shape (d - 1,)
        Principal curvatures of Omega_2 on the unit sphere at u_c.
    curvature_directions : ndarray, shape (d, d - 1)
    vdos_C, vdos_exponent : float
        D(omega) ~ vdos_C omega^vdos_exponent at gamma_c (normalised over all n_sites d branches).
    odd_term : float
        |k^3 coefficient| of omega^2 along u_c (a check: 0 up to rounding).
    """

    model: BasisModel
    gamma_c: float
    u_c: np.ndarray
    polarisation: np.ndarray
    A: float
    B: float
    dgamma_Omega2: float
    curvatures: np.ndarray
    curvature_directions: np.ndarray
    vdos_C: float
    vdos_exponent: float
    odd_term: float

    def summary(self) -> dict:
        """JSON-ready (every number of the relaxed crystal)."""
        return {"crystal": "relaxed", "gamma_c": self.gamma_c, "soft_direction": self.u_c.tolist(),
                "polarisation": self.polarisation.tolist(), "A": self.A, "B": self.B,
                "dgamma_Omega2": self.dgamma_Omega2, "curvatures": self.curvatures.tolist(),
                "vdos_prefactor": self.vdos_C, "vdos_exponent": self.vdos_exponent, "odd_term": self.odd_term}

    def variables(self) -> dict:
        """A, B, d_gamma Omega_2 and the VDOS law as numbers; u_c along ``dim``; the curvatures along ``tangent``
        (B = Omega_4 with the optical coupling; D normalised over all branches)."""
        return near_yield_variables(self, "relaxed long-wave yield strain (signed)", "relaxed crystal, B with the "
                                    "optical coupling", "all branches")

    def text(self) -> str:
        return (f"near the relaxed long-wave yield point of {self.model.label} (gamma_c = {self.gamma_c:.12g}): "
                f"u_c = {np.round(self.u_c, 6).tolist()}, A = {self.A:.6g}, B = Omega_4 = {self.B:.6g}, curvatures "
                f"{np.round(self.curvatures, 6).tolist()}; D(omega) ~ {self.vdos_C:.6g} omega^{self.vdos_exponent:g} "
                f"(relaxed crystal)")


def basis_near_yield(model, stability=None) -> BasisNearYield:
    """The near-yield analysis of the relaxed crystal where the relaxed long-wave criterion fails first.

    Parameters
    ----------
    model : BasisModel
    stability : BasisStability, optional
        :func:`~yieldphonon.numeric.basis.criteria.basis_stability` of the model (computed if not given).

    Raises
    ------
    NoYieldError
        Another criterion fails first (the expansion at the long-wave point would describe a state past yield),
        or the long-wave criterion does not fail on the relaxed path.
    """
    model = check_basis_model(model)
    if stability is None:
        from yieldphonon.numeric.basis.criteria import basis_stability

        stability = basis_stability(model)
    lw = stability.long_wave
    if lw.gamma is None or lw.gamma == 0.0:
        raise NoYieldError("gamma", f"the relaxed long-wave criterion of {model.label} does not fail on its path")
    if stability.first != "long-wave":
        raise NoYieldError("gamma", f"{stability.first} fails first for {model.label} (at gamma = "
                                    f"{stability.gamma_first:.12g}): no near-yield analysis at the long-wave point")
    return _near(model, float(lw.gamma), tuple(lw.soft_direction or ()))


@lru_cache(maxsize=64)
def _near(model, gc, u0) -> BasisNearYield:
    tr = path_track(model)
    st = tr.state(gc)
    Mt = float(np.sum(model.masses))
    T = relaxed_tensor(st) / Mt
    u = np.asarray(u0, dtype=float)
    _, _, H, E = _grad_hess(T, u)
    w, V = np.linalg.eigh(0.5 * (H + H.T))
    dirs = E @ V
    _, Vl = np.linalg.eigh(np.einsum("j,l,jlik->ik", u, u, T))
    pol = Vl[:, 0]
    dg = DGAMMA * abs(gc)

    def om2(g):
        Tg = relaxed_tensor(tr.state(g)) / Mt
        L = np.einsum("j,l,jlik->ik", u, u, Tg)
        return float(pol @ L @ pol)  # Hellmann-Feynman: the eigenvector's change is second order

    dO2 = (om2(gc + dg) - om2(gc - dg)) / (2 * dg)
    _, B, odd = omega4_relaxed(st, u)
    law = importlib.import_module("yieldphonon.numeric._generated.vdos_law")
    d = model.dim
    vol = model.volume(gc) / model.n_sites  # per particle
    kap = [float(x) for x in w]
    C = (float(np.asarray(getattr(law, f"prefactor_{d}d")(*kap, float(B), vol)[0]))
         if all(x > 0 for x in kap) and B > 0 else math.nan)
    p = law.EXPONENT_2D if d == 2 else law.EXPONENT_3D
    return BasisNearYield(model=model, gamma_c=gc, u_c=u, polarisation=pol, A=-model.sense * dO2, B=float(B),
                          dgamma_Omega2=dO2, curvatures=np.array(kap), curvature_directions=dirs, vdos_C=C,
                          vdos_exponent=float(p), odd_term=odd)
