r"""Lambda_2 in 2D on the circle of directions: Lambda_2(phi) = A + B cos phi + C sin phi (phi = 2 theta), the
trigonometric coefficients of det Lambda_2 and its global minimum over directions, for one tensor or a stack of
strains (eqmain:lambda_0, eqmain:lambda_theta_0).

det Lambda_2(phi) = d0 + d1 cos phi + d2 sin phi + d3 cos 2phi + d4 sin 2phi is a trigonometric polynomial of
degree 2; its global minimiser is that of a trust-region subproblem on the circle
(:func:`~yieldphonon.numeric.circle.argmin`): no grid, no root finder. (A, B, C) are the End Matter's, times two
(see the README's errata).

Layouts: T (..., 2, 2, 2, 2) gives X = (A, B, C) (..., 3, 2, 2) and coefficients (..., 5); with
``strains_last``, T (2, 2, 2, 2, n) (:func:`~yieldphonon.numeric.dynmat.lam2_tensor` of the same name) gives
X (3, 2, 2, n) and coefficients (5, n), where every operation is one call along the strains (the 2D scan and
its samples). The minimum itself is computed strains last for both.
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.numeric.circle import argmin_rows
from yieldphonon.numeric.eigen import eigvalsh2

__all__ = ["circle_coefficients", "det_trig", "circle_minima", "circle_min_lambda", "min_lambda_columns",
           "circle_local"]

_ABC = np.array([[0.5, 0.0, 0.0, 0.5], [0.5, 0.0, 0.0, -0.5], [0.0, 0.5, 0.5, 0.0]])
"""Rows (A, B, C) of Lambda_2(phi) from the flattened blocks (T_xx, T_xy, T_yx, T_yy)."""
_FORM = np.array([[0.0, 0.0, 0.0, 0.5], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.5, 0.0, 0.0, 0.0]])
"""p^T W q = (p_00 q_11 + p_11 q_00) / 2 - p_01 q_01: the polar form of det on flattened symmetric 2 x 2 matrices."""
_TRIG = np.zeros((9, 5))
_TRIG[[0, 4, 8], 0] = 1.0, 0.5, 0.5  # S_ij = form(x_i, y_j) over the basis (1, cos phi, sin phi), to
_TRIG[[1, 3], 1] = 1.0  # (1, cos phi, sin phi, cos 2phi, sin 2phi) by cos^2 = (1 + cos 2phi) / 2, ...
_TRIG[[2, 6], 2] = 1.0
_TRIG[[4, 8], 3] = 0.5, -0.5
_TRIG[[5, 7], 4] = 0.5
_ENTRIES = np.array([0, 4, 8, 1, 5, 9, 3, 7, 11])
"""The entries (xx of A, B, C; xy of A, B, C; yy of A, B, C) of the flattened (A, B, C) (..., 12)."""
_FORM_TRIG = np.einsum("kl,ijt->kiljt", _FORM[np.ix_([0, 1, 3], [0, 1, 3])], _TRIG.reshape(3, 3, 5)).reshape(81, 5)
"""The trigonometric coefficients as one quadratic form: d_t = sum_pq x_p y_q _FORM_TRIG[9 p + q, t] over the
:data:`_ENTRIES` x, y of two triples (the polar form :data:`_FORM` on entries (xx, xy, yy), then :data:`_TRIG`)."""


def _sparse_form(symmetric):
    """:data:`_FORM_TRIG` on its nonzero terms only, as :func:`det_trig` evaluates it: (entries p, entries q of the
    flattened (A, B, C) (12), weights (5, m)), d_t = sum_m weights[t, m] x_p[m] y_q[m]; ``symmetric`` (x = y, det
    itself): the terms pq and qp as one."""
    F = _FORM_TRIG.reshape(9, 9, 5)
    if symmetric:
        S = F + F.transpose(1, 0, 2)
        terms = [(p, q, F[p, q] if p == q else S[p, q]) for p in range(9) for q in range(p, 9) if S[p, q].any()]
    else:
        terms = [(p, q, F[p, q]) for p in range(9) for q in range(9) if F[p, q].any()]
    return (_ENTRIES[[t[0] for t in terms]], _ENTRIES[[t[1] for t in terms]],
            np.ascontiguousarray(np.array([t[2] for t in terms]).T))


_DET_TERMS = _sparse_form(True)
"""det's 15 terms (6 squares, 9 cross terms) for :func:`det_trig`."""
_FORM_TERMS = _sparse_form(False)
"""The bilinear form's 27 terms for :func:`det_trig` with a second triple."""


def circle_coefficients(T, strains_last=False) -> np.ndarray:
    """Lambda_2(phi) = A + B cos phi + C sin phi (phi = 2 theta) for 2D tensors T (..., 2, 2, 2, 2).

    Returns X (..., 3, 2, 2) = (A, B, C): A = (T_xx + T_yy)/2, B = (T_xx - T_yy)/2, C = (T_xy + T_yx)/2,
    with T_jl the 2 x 2 block T[..., j, l, :, :]. ``strains_last``: T (2, 2, 2, 2, ...), X (3, 2, 2, ...).
    """
    if strains_last:
        rest = T.shape[4:]
        return (_ABC @ T.reshape(4, -1)).reshape((3, 2, 2) + rest)
    lead = T.shape[:-4]
    return (_ABC @ T.reshape(lead + (4, 4))).reshape(lead + (3, 2, 2))


def det_trig(X, Y=None, strains_last=False):
    """Trigonometric coefficients (..., 5) of det Lambda_2(phi) = d0 + d1 cos phi + d2 sin phi + d3 cos 2phi + d4 sin 2phi.

    ``X`` (..., 3, 2, 2) are the (A, B, C) of :func:`circle_coefficients`. With a second triple ``Y``, those of
    the symmetric bilinear form (X_00 Y_11 + X_11 Y_00 - 2 X_01 Y_01) / 2 of X(phi) and Y(phi) (det is the form
    of X with itself; its derivative along Y is twice it). ``strains_last``: X, Y (3, 2, 2, n), result (5, n).
    """
    P, Q, W = _DET_TERMS if Y is None else _FORM_TERMS  # over the nonzero terms of the form only
    if strains_last:
        n = X.shape[-1]
        x = X.reshape(12, n)
        return W @ (x[P] * (x if Y is None else Y.reshape(12, n))[Q])
    lead = X.shape[:-3]
    x = X.reshape(lead + (12,))
    return (x[..., P] * (x if Y is None else Y.reshape(lead + (12,)))[..., Q]) @ W.T


_det_trig = det_trig  # its name before it moved here (re-exported by longwave; the tests import it)


def _minima(X) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(cos phi*, sin phi*, Lambda_2(phi*)) for strains-last X (3, 2, 2, n): each (n,), L (2, 2, n)."""
    c, s_ = argmin_rows(det_trig(X, strains_last=True).T)
    return c, s_, X[0] + X[1] * c + X[2] * s_


def circle_minima(T) -> tuple[np.ndarray, np.ndarray]:
    """The global minimum over directions of det Lambda_2 in 2D, for a stack of tensors, without a grid.

    det(phi) = d0 + d1 cos phi + d2 sin phi + d3 cos 2phi + d4 sin 2phi (phi = 2 theta, :func:`det_trig`); its
    global minimiser is that of a trust-region subproblem on the circle (:func:`~yieldphonon.numeric.circle.argmin`).

    Parameters
    ----------
    T : ndarray, shape (n, 2, 2, 2, 2)

    Returns
    -------
    phi : ndarray, shape (n,)
        The minimising 2 theta.
    L : ndarray, shape (n, 2, 2)
        Lambda_2 there.
    """
    c, s_, L = _minima(circle_coefficients(T).transpose(1, 2, 3, 0))
    return np.mod(np.arctan2(s_, c), 2 * np.pi), L.transpose(2, 0, 1)


def min_lambda_columns(X) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lambda_min at the minimiser of det, u (n, 2), eigenvalues (n, 2)) for strains-last X (3, 2, 2, n).

    lambda_min there has the sign of min over u of lambda_min wherever lambda_max > 0 and vanishes with it:
    the root function of the 2D continuum yield point.
    """
    c, s_, L = _minima(X)
    lo, hi = eigvalsh2(L[0, 0], L[0, 1], L[1, 1])  # the rows of L (2, 2, n): contiguous along the strains
    th = 0.5 * np.mod(np.arctan2(s_, c), 2 * np.pi)
    n = len(th)
    u = np.empty((n, 2))
    np.cos(th, out=u[:, 0])
    np.sin(th, out=u[:, 1])
    w = np.empty((n, 2))
    w[:, 0], w[:, 1] = lo, hi
    return lo, u, w


def circle_min_lambda(T) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`min_lambda_columns` of 2D tensors T (n, 2, 2, 2, 2)."""
    return min_lambda_columns(circle_coefficients(T).transpose(1, 2, 3, 0))


def circle_local(T, Tp, u) -> tuple[float, np.ndarray, np.ndarray, float, np.ndarray, np.ndarray]:
    """The 2D analogue of :func:`~yieldphonon.numeric.longwave.local_expansion` for det Lambda_2 (trigonometric
    coefficients, exact).

    det(theta) and its theta-derivatives at u = (cos theta, sin theta), and their strain derivatives
    from dT/dgamma: (f, g (1,), H (1, 1), f_gamma, g_gamma (1,), basis (2, 1)), s = the change of theta.
    """
    X = circle_coefficients(T)
    dc = det_trig(X).tolist()
    ec = (2 * det_trig(X, circle_coefficients(Tp))).tolist()
    th = math.atan2(u[1], u[0])
    ph = 2 * th
    c, s_, c2, s2 = math.cos(ph), math.sin(ph), math.cos(2 * ph), math.sin(2 * ph)
    b0 = (1.0, c, s_, c2, s2)
    b1 = (0.0, -2 * s_, 2 * c, -4 * s2, 4 * c2)  # d/dtheta = 2 d/dphi
    b2 = (0.0, -4 * c, -4 * s_, -16 * c2, -16 * s2)

    def dot(x, y) -> float:
        return x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4]

    basis = np.array([[-math.sin(th)], [math.cos(th)]])
    return dot(dc, b0), np.array([dot(dc, b1)]), np.array([[dot(dc, b2)]]), dot(ec, b0), np.array([dot(ec, b1)]), basis
