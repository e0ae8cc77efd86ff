r"""Eigenvalues of the d x d blocks Lambda(k) in place, with an error bound in 3D (the VDOS inner loop).

The reference kernels (:func:`yieldphonon.numeric.eigen.eigvalsh`) return
arrays through many temporaries; a VDOS evaluates ~10^7 small matrices, so
this module works on preallocated blocks in place.

How it works (2 x 2)
--------------------
The stable closed form of ``_generated/eig2x2.py`` (eqmain:eigenvalue):
s = sqrt((Lxx - Lyy)^2 + 4 Lxy^2), u = tr + copysign(s, tr) (no
cancellation), the eigenvalues u / 2 and 2 det / u. It is returned as
U = u = 2 lambda_a and W = det / u = lambda_b / 2 to save two products; the
histogram folds the factors 2 into its log offsets. The fast pass assumes
tr >= 0 (u = tr + s); a block where that fails always shows U <= 0 or W < 0
and is redone with the copysign form. U = 0 only for Lambda = 0 (both
eigenvalues 0, W = NaN).

How it works (3 x 3)
--------------------
The trigonometric closed form: q = tr / 3, p^2 = |A - q I|_F^2 / 6,
r = det(A - q I) / (2 p^3), phi = acos(r) / 3 in [0, pi / 3],
lambda_3 = q + 2 p cos phi, lambda_{1,2} = q - p (cos phi +- sqrt(3) sin phi),
ascending. Cheap (one acos, one cos, a dozen products) and accurate to a few
ulps of max(|q|, p) except where two eigenvalues nearly coincide (acos near
+-1 amplifies the rounding of r). The error bound returned with it,

    err = 16 eps |q| + 32 eps p + (4/3) kappa (p + |q|) / sqrt(max(1 - |r|, kappa (1 + |q| / p))),

kappa = 256 eps, covers both regimes (r carries an absolute rounding error
below kappa (1 + |q| / p), and acos has a square-root singularity at +-1).
Callers that need an exact decision (which bin, which sign) recompute the
rare eigenvalues within ``err`` of a threshold with the accurate generated
kernel ``eigvals3`` (1 ulp of the largest).
"""

from __future__ import annotations

import numpy as np

__all__ = ["eig2_inplace", "eig2_fix", "Eig3Work", "eig3_inplace", "signed_sqrt", "signed_omega2", "sum_margin",
           "CUBIC_ROOT", "KAPPA", "EPS"]

EPS = float(np.finfo(float).eps)
KAPPA = 256 * EPS
_SQRT3 = float(np.sqrt(3.0))


CUBIC_ROOT = (
    0.766044443118978, 0.24740906632285342, -0.015509188436486424, 0.0024663528150652356,
    -0.0005041246911250438, 0.00011642545332376988, -2.8919936440265828e-05, 7.541075528639302e-06,
    -2.0358689700992568e-06, 5.641644492145283e-07, -1.5954537531426307e-07, 4.5826101529351644e-08,
    -1.334519367092948e-08, 3.982274037822892e-09, -1.1880162409356414e-09, 3.092253983971399e-10,
    -9.128174258928075e-11, 5.1178745156550326e-11, -1.6089233320740645e-11,
)
"""Monomial coefficients (in x = sqrt(2) u - 1, x in [-1, 1]) of F(u) = cos(acos(u^2 - 1) / 3), u in [0, sqrt 2].

The largest root of the Chebyshev cubic 4 c^3 - 3 c = r is cos(acos(r) / 3) =
F(sqrt(1 + r)), the smallest -F(sqrt(1 - r)), the middle one their
difference, so lambda_3 = q + 2 p F(sqrt(1 + r)), lambda_1 = q - 2 p F(sqrt(1 - r)).
F is analytic on [0, sqrt 2] (u = sqrt(1 + r) resolves the square-root branch
point at r = -1): degree 18 is accurate to 1.2e-16 (Chebyshev interpolation at
50 digits, converted exactly; the tests check it against mpmath). The compiled
backend uses it instead of acos and cos, whose latency dominates a scalar loop.
"""


def eig2_inplace(xx, xy, yy, U, W) -> tuple[np.ndarray, np.ndarray]:
    """U <- tr + s (= 2 lambda_+), W <- det / U (= lambda_- / 2) for tr >= 0; clobbers ``xy`` (-> 4 xy^2).

    All arrays have the same shape. Exact form for tr >= 0; where tr < 0 the
    block necessarily has U <= 0 or W < 0 (a negative eigenvalue), and the
    caller then calls :func:`eig2_fix` on it. Lambda = 0 gives U = 0, W = NaN.
    """
    np.subtract(xx, yy, out=U)
    U *= U
    np.multiply(xy, xy, out=xy)
    np.multiply(xx, yy, out=W)
    W -= xy
    xy *= 4.0
    U += xy
    np.sqrt(U, out=U)
    U += xx
    U += yy
    with np.errstate(invalid="ignore", divide="ignore"):
        W /= U
    return U, W


def eig2_fix(xx, xy4, yy, U, W, tr) -> tuple[np.ndarray, np.ndarray]:
    """Redo :func:`eig2_inplace` in the form stable for any sign of tr: U = tr + copysign(s, tr), W = det / U.

    ``xy4`` is the clobbered 4 xy^2 left by :func:`eig2_inplace`; ``tr`` is scratch.
    {U / 2, 2 W} are then the two eigenvalues (unordered).
    """
    np.subtract(xx, yy, out=U)
    U *= U
    U += xy4
    np.sqrt(U, out=U)
    np.add(xx, yy, out=tr)
    np.copysign(U, tr, out=U)
    U += tr
    np.multiply(xx, yy, out=W)
    xy4 *= 0.25
    W -= xy4
    xy4 *= 4.0
    with np.errstate(invalid="ignore", divide="ignore"):
        W /= U
    return U, W


class Eig3Work:
    """Scratch arrays for :func:`eig3_inplace` on blocks of up to ``n`` matrices."""

    def __init__(self, n):
        self.n = n
        self.q, self.p, self.t1, self.t2, self.t3 = (np.empty(n) for _ in range(5))

    def views(self, n) -> tuple[np.ndarray, ...]:
        return tuple(a[:n] for a in (self.q, self.p, self.t1, self.t2, self.t3))


def sum_margin(Kf, dim) -> tuple[float, float]:
    """(q_coef, const): a bound q_coef |q| + const on how much two summation orders of Lambda move an eigenvalue.

    Lambda's entries are sums of n = (live bonds) products f_b K_b,e; two orders of
    summation differ by at most 2 n eps sum_b f_b |K_b,e| per entry, and an
    eigenvalue by at most d times that (Frobenius norm). If every K_b is
    positive semi-definite, sum_b f_b max_e |K_b,e| <= tr Lambda = d q; otherwise
    f_b <= 4 bounds it by a constant. Adding it to the eigenvalue error makes a
    decision independent of how Lambda was summed (the NumPy and compiled
    backends, the recount): both then agree exactly.
    """
    live = Kf[np.any(Kf != 0, axis=1)]
    n = live.shape[0] + 1
    if live.shape[0] == 0:
        return 0.0, 0.0
    K = np.zeros((live.shape[0], dim, dim))
    idx = {2: ((0, 0), (0, 1), (1, 1)), 3: ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2))}[dim]
    for e, (i, j) in enumerate(idx):
        K[:, i, j] = K[:, j, i] = live[:, e]
    psd = bool(np.all(np.linalg.eigvalsh(K)[:, 0] >= -1e-14 * np.abs(K).max()))
    scale = 2 * n * EPS * dim
    if psd:
        return scale * dim, 0.0
    return 0.0, scale * 4 * float(np.abs(live).max(axis=1).sum())


def eig3_inplace(a, b, c, d, e, f, work: Eig3Work, l1, l2, l3, err,
                 margin=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues l1 <= l2 <= l3 and an absolute error bound ``err`` of symmetric 3 x 3 blocks, in place.

    Parameters
    ----------
    a, b, c, d, e, f : ndarray, shape (n,)
        Entries Axx, Ayy, Azz, Axy, Ayz, Axz (clobbered).
    work : Eig3Work
    l1, l2, l3, err : ndarray, shape (n,)
        Outputs (may not alias the inputs).
    margin : (float, float)
        (q_coef, const) added to ``err`` as q_coef |q| + const (:func:`sum_margin`).
    """
    n = a.shape[0]
    q, p, t1, t2, t3 = work.views(n)
    np.add(a, b, out=q)
    q += c
    q *= 1.0 / 3.0
    a -= q
    b -= q
    c -= q
    np.multiply(d, d, out=t1)  # xy^2
    np.multiply(e, e, out=t2)  # yz^2
    np.multiply(f, f, out=t3)  # xz^2
    # p^2 = (a^2 + b^2 + c^2) / 6 + (t1 + t2 + t3) / 3
    np.multiply(a, a, out=p)
    np.multiply(b, b, out=l1)
    p += l1
    np.multiply(c, c, out=l1)
    p += l1
    np.add(t1, t2, out=l1)
    l1 += t3
    l1 *= 2.0
    p += l1
    p *= 1.0 / 6.0  # p^2
    # det(A - qI) = a (b c - t2) - c t1 - b t3 + 2 d e f
    np.multiply(b, c, out=l2)
    l2 -= t2
    l2 *= a
    np.multiply(c, t1, out=l1)
    l2 -= l1
    np.multiply(b, t3, out=l1)
    l2 -= l1
    np.multiply(d, e, out=l1)
    l1 *= f
    l1 *= 2.0
    l2 += l1  # det
    np.sqrt(p, out=l3)  # p
    np.multiply(l3, p, out=l1)  # p^3
    l1 *= 2.0
    with np.errstate(invalid="ignore", divide="ignore"):
        l2 /= l1  # r (NaN where p = 0)
    np.fmin(l2, 1.0, out=l2)  # NaN -> 1: p = 0 gives l = q for all three
    np.fmax(l2, -1.0, out=l2)
    # error bound (before l2 is overwritten): g = max(1 - |r|, kappa (1 + |q| / p))
    np.abs(q, out=t1)  # |q|
    np.add(l3, 1e-300, out=t2)
    with np.errstate(over="ignore"):
        np.divide(t1, t2, out=t2)
    t2 += 1.0
    t2 *= KAPPA
    np.abs(l2, out=t3)
    np.subtract(1.0, t3, out=t3)
    np.fmax(t3, t2, out=t3)
    np.sqrt(t3, out=t3)
    np.add(l3, t1, out=err)
    err *= (4.0 / 3.0) * KAPPA
    with np.errstate(invalid="ignore", divide="ignore"):
        err /= t3
    t1 *= 16 * EPS + margin[0]
    err += t1
    if margin[1]:
        err += margin[1]
    np.multiply(l3, 32 * EPS, out=t1)
    err += t1
    # angles
    np.arccos(l2, out=l2)
    l2 *= 1.0 / 3.0
    np.cos(l2, out=t1)  # cos phi
    np.multiply(t1, t1, out=t2)
    np.subtract(1.0, t2, out=t2)
    np.sqrt(t2, out=t2)  # sin phi (phi in [0, pi/3])
    t1 *= l3  # p cos phi
    t2 *= l3
    t2 *= _SQRT3  # sqrt(3) p sin phi
    np.multiply(t1, 2.0, out=l3)
    l3 += q
    np.subtract(q, t1, out=l1)
    np.add(l1, t2, out=l2)
    l1 -= t2
    return l1, l2, l3, err


def signed_sqrt(lam) -> np.ndarray:
    """In place: lambda -> sign(lambda) sqrt(|lambda|) (omega, negative for an unstable mode)."""
    sgn = np.signbit(lam)
    np.abs(lam, out=lam)
    np.sqrt(lam, out=lam)
    np.negative(lam, out=lam, where=sgn)
    return lam


def signed_omega2(xx, xy, yy, lo, hi, tr) -> tuple[np.ndarray, np.ndarray]:
    """Signed frequencies of 2 x 2 blocks, ascending (lo <= hi), in place (clobbers ``xy``; ``tr`` scratch).

    Lambda = 0 (k = 0) gives 0 for both.
    """
    U, W = eig2_inplace(xx, xy, yy, hi, lo)
    if not (U.min() > 0 and W.min() > 0):
        np.add(xx, yy, out=tr)
        if tr.min() < 0:
            eig2_fix(xx, xy, yy, U, W, tr)
        z = U == 0
        U[z] = 0.0
        W[z] = 0.0
    U *= 0.5
    W *= 2.0
    np.minimum(U, W, out=tr)
    np.maximum(U, W, out=hi)
    np.copyto(lo, tr)
    signed_sqrt(lo)
    signed_sqrt(hi)
    return lo, hi
