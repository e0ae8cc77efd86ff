r"""The low-frequency density of states by rays and adaptive quadrature over directions: N(< omega) and D(omega)
down to omega -> 0, with error estimates (the regime of eqmain:analytical_vdos that a uniform grid cannot reach).

Normalised as the binned VDOS (:mod:`~yieldphonon.numeric.vdos`: all d modes of every k),

    N(< omega) = (d V_BZ)^{-1} sum_j integral over the zone of Theta(omega - omega_j(k)) d^d k
               = (d V_BZ)^{-1} integral over directions of sum_j k_j(u)^d / d,
    D(omega)   = dN / d omega = (d V_BZ)^{-1} integral over directions of sum_j k_j^(d-1) dk_j / d omega,

V_BZ = (2 pi)^d / V(gamma), k_j(u) the radius at which branch j reaches omega along u
(:func:`~yieldphonon.numeric.vdos.rays.branch_roots`). At low omega all of it comes from around
k = 0, and near yield most from around the soft direction u*, where k_j(u) peaks in a cone of width
~ omega^{1/2}: the directions are integrated around u* (omega(k) = omega(-k), so over the half space
about u* and doubled), by adaptive Gauss-Kronrod (7-15) in the angle from u*, starting from intervals
that shrink geometrically towards it; in 3D the azimuth about u* (periodic and smooth) by the
trapezoidal rule, its points doubled until two levels agree. The error estimate of each value is the
sum of the quadrature's (|K15 - G7| per interval, the trapezoid's level difference) and of the
eigenvalues' rounding carried to k_j. Why not uniform grids: they spend their points where nothing
is soft, and the law's regime lies below their lowest resolved frequency (the histogram and the
tetrahedra stay the reference at every other frequency).

At gamma_c, N approaches the law (2 / (2d - 1)) C omega^(d - 1/2) of
:func:`~yieldphonon.numeric.asymptotics.near_yield` (D ~ C omega^(d - 3/2)); :class:`Cumulative` gives the
ratio and the fit of its approach.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from yieldphonon.errors import ParameterError, check_real
from yieldphonon.model.model import check_model
from yieldphonon.numeric.dynmat import state
from yieldphonon.numeric.geometry import bond_arrays
from yieldphonon.numeric.longwave import min_over_sphere
from yieldphonon.numeric.vdos.rays import branch_roots, inscribed_radius
from yieldphonon.outputs import Described, Variable

__all__ = ["Cumulative", "cumulative", "MAX_OMEGAS"]

MAX_OMEGAS = 200
"""Most frequencies per call."""

_XK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                0.207784955007898467600689403773245, 0.0])
_WK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                0.381830050505118944950369775488975, 0.417959183673469387755102040816327])
NODES = np.concatenate([-_XK[:-1], [0.0], _XK[:-1][::-1]])
"""The 15 Kronrod nodes on [-1, 1]; the 7 Gauss nodes are every second one."""
W15 = np.concatenate([_WK[:-1], [_WK[-1]], _WK[:-1][::-1]])
W7 = np.zeros(15)
W7[1::2] = np.concatenate([_WG[:-1], [_WG[-1]], _WG[:-1][::-1]])


@dataclass(frozen=True)
class Cumulative(Described):
    """N(< omega) and D(omega) at chosen frequencies, from rays and adaptive quadrature.

    Units d = m = kappa = 1; N normalised by all d modes of every k (as :class:`~yieldphonon.numeric.vdos.VDOS`).

    Attributes
    ----------
    omega, N, N_error, D, D_error : ndarray, shape (n,)
        The frequencies and the values with their error estimates (absolute).
    law_C : float or None
        C of D ~ C omega^(d - 3/2) at gamma_c (None where the model has no long-wave law).
    law, ratio : ndarray, shape (n,), or None
        (2 / (2d - 1)) C omega^(d - 1/2) and N / law.
    correction : dict or None
        The fit |ratio - 1| ~ prefactor omega^exponent over the frequencies (at least 3 where ratio - 1 has one
        sign): keys exponent, prefactor.
    gamma : float
    u_star : ndarray, shape (d,)
        The softest long-wave direction at gamma (the quadrature's centre).
    directions : ndarray of int, shape (n,)
        Directions (rays) evaluated per frequency.
    model : str
    seconds : float
    """

    omega: np.ndarray
    N: np.ndarray
    N_error: np.ndarray
    D: np.ndarray
    D_error: np.ndarray
    law_C: float | None
    law: np.ndarray | None
    ratio: np.ndarray | None
    correction: dict | None
    gamma: float
    u_star: np.ndarray
    directions: np.ndarray
    model: str
    seconds: float
    dim: int = 2
    warnings: list = field(default_factory=list)

    def variables(self) -> dict:
        """omega, N, N_error, D, D_error (and law, ratio) along ``omega``."""
        out = {"omega": Variable(self.omega, ("omega",), "frequency", "frequencies asked for"),
               "N": Variable(self.N, ("omega",), "1", "N(< omega), modes below omega per mode"),
               "N_error": Variable(self.N_error, ("omega",), "1", "error estimate of N"),
               "D": Variable(self.D, ("omega",), "inverse_frequency", "D(omega) = dN/d omega"),
               "D_error": Variable(self.D_error, ("omega",), "inverse_frequency", "error estimate of D")}
        if self.ratio is not None:
            out["law"] = Variable(self.law, ("omega",), "1", "(2/(2d-1)) C omega^(d-1/2)")
            out["ratio"] = Variable(self.ratio, ("omega",), "1", "N / law")
        return out

    def summary(self) -> dict:
        """JSON: ``cumulative`` [{omega, N, error, D, D_error, law, ratio}], law_C, correction, gamma, seconds."""
        def num(x):
            return None if x is None or not math.isfinite(float(x)) else float(x)

        rows = [{"omega": num(w), "N": num(n), "error": num(e), "D": num(dd), "D_error": num(de),
                 "law": None if self.law is None else num(self.law[i]),
                 "ratio": None if self.ratio is None else num(self.ratio[i])}
                for i, (w, n, e, dd, de) in enumerate(zip(self.omega, self.N, self.N_error, self.D, self.D_error))]
        return {"model": self.model, "gamma": num(self.gamma), "method": "adaptive", "cumulative": rows,
                "law_C": num(self.law_C), "law_exponent": self.dim - 1.5, "correction": self.correction,
                "u_star": [float(x) for x in self.u_star], "directions": [int(x) for x in self.directions],
                "seconds": num(self.seconds), "warnings": [str(w) for w in self.warnings]}

    def text(self) -> str:
        """A table: omega, N, its relative error, D, and the ratio to the law."""
        d = self.dim
        lines = [f"{self.model} at gamma = {self.gamma:.12g}: N(< omega) by rays and adaptive quadrature "
                 f"({self.seconds:.2f} s)",
                 f"  {'omega':>10} {'N(<omega)':>14} {'rel. error':>10} {'D(omega)':>14} "
                 f"{'N / law':>12}"]
        for i, w in enumerate(self.omega):
            r = "" if self.ratio is None else f"{self.ratio[i]:12.6f}"
            lines.append(f"  {w:10.3e} {self.N[i]:14.6e} {self.N_error[i] / self.N[i]:10.1e} {self.D[i]:14.6e} {r}")
        if self.law_C is not None:
            lines.append(f"  law: N = (2/{2 * d - 1}) C omega^{d - 0.5:g}, C = {self.law_C:.6g} (D = C omega^{d - 1.5:g})")
        if self.correction is not None:
            c = self.correction
            lines.append(f"  approach: |N / law - 1| ~ {c['prefactor']:.3g} omega^{c['exponent']:.3f}")
        lines += [f"  note: {w}" for w in self.warnings]
        return "\n".join(lines)


def _frame(u):
    """Two unit vectors orthogonal to the unit vector u (3D), shape (2, 3)."""
    a = np.eye(3)[int(np.argmin(np.abs(u)))]
    e1 = np.cross(u, a)
    e1 /= np.linalg.norm(e1)
    return np.stack([e1, np.cross(u, e1)])


class _Rays:
    """The direction integrand of one frequency: sum over branches of k_j^d / d and of k_j^(d-1) dk_j/d omega."""

    def __init__(self, st, u_star, omega, k_max, dim):
        self.st, self.u, self.omega, self.k_max, self.d = st, u_star, omega, k_max, dim
        self.rays = 0
        self.rel_round = 0.0
        if dim == 3:
            self.frame = _frame(u_star)

    def values(self, psi, n_phi=None) -> np.ndarray:
        """(N density, D density) at angles ``psi`` from u*, shape (2, n) (2D: signed angle); 3D: polar angle,
        integrated over the azimuth with ``n_phi`` trapezoid points and the sin psi of the measure, and again
        with every second point, shape (4, n)."""
        d = self.d
        if d == 2:
            c, s = np.cos(psi), np.sin(psi)
            perp = np.array([-self.u[1], self.u[0]])
            U = c[:, None] * self.u + s[:, None] * perp
        else:
            phi = 2 * np.pi * np.arange(n_phi) / n_phi
            dirs = np.cos(phi)[:, None] * self.frame[0] + np.sin(phi)[:, None] * self.frame[1]
            U = (np.cos(psi)[:, None, None] * self.u + np.sin(psi)[:, None, None] * dirs[None]).reshape(-1, 3)
        k, dk, unc = branch_roots(self.st, U, self.omega, self.k_max)
        self.rays += len(U)
        self.rel_round = max(self.rel_round, float(unc.max()))  # the roots' relative uncertainty
        fN = np.sum(k ** d, axis=1) / d
        fD = np.sum(k ** (d - 1) * dk, axis=1)
        if d == 2:
            return np.stack([fN, fD])
        w = 2 * np.pi * np.sin(psi)[:, None]
        fN, fD = fN.reshape(len(psi), n_phi), fD.reshape(len(psi), n_phi)
        # the trapezoid on n_phi points and on every second one (its error estimate, at no cost)
        return np.stack([fN.mean(axis=1), fD.mean(axis=1), fN[:, ::2].mean(axis=1), fD[:, ::2].mean(axis=1)]) * w.T


MAX_INTERVALS = 4096
"""Most intervals of one adaptive quadrature (a bound on the work where rounding caps the accuracy)."""


def _gauss_kronrod(f, breaks, rtol, max_rounds=40, noise=lambda: 0.0):
    """(integrals (c,), error estimates (c,)) of the c components of f over the intervals ``breaks`` by adaptive
    G7-K15: every round evaluates the 15 nodes of every interval still too coarse in one batch and bisects
    those (by the first two components: N and D).

    An interval is not bisected where its |K15 - G7| is within the integrand's own rounding (``noise()``: its
    relative uncertainty so far, times 8 |K15|): there halving cannot lower the error, and the rounding enters
    the caller's error estimate. At most :data:`MAX_INTERVALS` intervals; where that stops the bisection the
    error estimate says what was reached (the caller compares it with rtol).
    """
    ivals = [(a, b) for a, b in zip(breaks[:-1], breaks[1:])]
    done_I = done_E = 0.0
    for _ in range(max_rounds):
        a = np.array([x[0] for x in ivals])
        b = np.array([x[1] for x in ivals])
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        x = (mid[:, None] + half[:, None] * NODES[None]).reshape(-1)
        F = f(x)
        F = F.reshape(len(F), len(ivals), 15)
        K = np.einsum("cin,n->ci", F, W15) * half
        G = np.einsum("cin,n->ci", F, W7) * half
        err = np.abs(K - G)
        total = done_I + K.sum(axis=1)
        # bisect the intervals whose share of the error is above the tolerance spread over all intervals
        budget = rtol * np.abs(total[:2]) / max(len(ivals), 1)
        floor = 8 * noise() * np.abs(K[:2])
        split = np.any(err[:2] > np.maximum(budget[:, None], floor), axis=0) & (half > 1e-15 * np.abs(mid) + 1e-300)
        if len(ivals) + int(split.sum()) > MAX_INTERVALS:
            split[:] = False
        if not split.any() or np.all((err.sum(axis=1) + done_E)[:2] <= rtol * np.abs(total[:2])):
            return total, done_E + err.sum(axis=1)
        keep = ~split
        done_I += K[:, keep].sum(axis=1)
        done_E += err[:, keep].sum(axis=1)
        ivals = [p for i, (lo, hi) in enumerate(ivals) if split[i] for p in ((lo, 0.5 * (lo + hi)), (0.5 * (lo + hi), hi))]
    return done_I + K.sum(axis=1), done_E + err.sum(axis=1)


def _breaks(dim):
    """Initial intervals in the angle from u*: geometric towards it (the cone of width ~ omega^{1/2})."""
    g = (np.pi / 2) * np.geomspace(1e-9, 1.0, 19)
    pos = np.concatenate([[0.0], g])
    return np.concatenate([-pos[::-1], pos[1:]]) if dim == 2 else pos


def cumulative(model, gamma, omega, *, rtol=1e-6, law=True) -> Cumulative:
    """N(< omega) and D(omega) at the frequencies ``omega`` by rays and adaptive quadrature (low frequencies).

    Parameters
    ----------
    model : Model
        2D or 3D, stable at ``gamma`` (at or before the long-wave yield point).
    gamma : float
        The signed strain (gamma_c itself included).
    omega : sequence of float
        Frequencies > 0 (units sqrt(kappa / m)), low enough that every branch crosses them once inside
        the zone's inscribed sphere (else ParameterError).
    rtol : float
        Relative accuracy asked of each quadrature (1e-12 .. 1e-2).
    law : bool
        Give the ratio to the near-yield law (2 / (2d - 1)) C omega^(d - 1/2) of the model's gamma_c.

    Returns
    -------
    Cumulative

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> r = cumulative(Model("triangular", "hertz", h=0.05), 0.0, [1e-3])
    >>> round(float(r.N[0]) * 1e7, 4), bool(r.N_error[0] < 1e-9 * r.N[0])
    (3.9859, True)
    """
    t0 = time.perf_counter()
    model = check_model(model)
    gamma = check_real("gamma", gamma)
    model.check_gamma(gamma)
    w = np.atleast_1d(np.asarray(omega, dtype=float)) if not isinstance(omega, str) else None
    if w is None or w.ndim != 1 or not (1 <= len(w) <= MAX_OMEGAS) or not np.all(np.isfinite(w)) or not np.all(w > 0):
        raise ParameterError("omega", f"must be 1 to {MAX_OMEGAS} finite frequencies > 0, got {omega!r}")
    rtol = check_real("rtol", rtol)
    if not 1e-12 <= rtol <= 1e-2:
        raise ParameterError("rtol", f"must be in [1e-12, 1e-2], got {rtol!r}")
    d = model.dim
    st = state(bond_arrays(model), gamma)
    sd = min_over_sphere(st.T)
    scale = float(sd.eigenvalues[-1])
    if sd.value < -1e-12 * scale:
        raise ParameterError("gamma", f"{model.label} is unstable at gamma = {gamma:.12g} (lambda_min(Lambda_2) = "
                                      f"{sd.value:.3g} along u = {np.round(sd.u, 6).tolist()}): modes with omega^2 < 0 "
                                      f"have no place in N(< omega); use method='histogram'")
    k_max = inscribed_radius(model.reciprocal_vectors(gamma))
    V_BZ = (2 * np.pi) ** d / model.volume(gamma)
    norm = 2.0 / (d * V_BZ)  # the half space about u*, doubled
    rows, rays, warnings = [], [], []
    for om in w:
        R = _Rays(st, sd.u, float(om), k_max, d)
        noise = lambda: R.rel_round * d  # noqa: E731 (the relative rounding of k_j^d)
        if d == 2:
            I, E = _gauss_kronrod(R.values, _breaks(2), rtol, noise=noise)
        else:
            n_phi = 32
            while True:  # the azimuth: trapezoid points doubled until n_phi and n_phi / 2 agree to rtol
                I4, E4 = _gauss_kronrod(lambda x: R.values(x, n_phi), _breaks(3), rtol, noise=noise)
                I, E, gap = I4[:2], E4[:2], np.abs(I4[:2] - I4[2:])
                if np.all(gap <= rtol * np.abs(I)) or n_phi >= 1024:
                    E = E + gap
                    break
                n_phi *= 2
        E = E + np.abs(I) * d * R.rel_round
        if E[0] > rtol * abs(I[0]):
            warnings.append(f"omega = {om:g}: N is good to {E[0] / abs(I[0]):.1e} (relative), not the rtol "
                            f"{rtol:g} asked: float64 rounding of the soft branch at this frequency")
        rows.append((norm * I[0], norm * E[0], norm * I[1], norm * E[1]))
        rays.append(R.rays)
    N, Ne, D, De = np.array(rows).T
    law_C, law_N, ratio, corr = None, None, None, None
    if law:
        from yieldphonon.numeric.asymptotics import near_yield

        try:
            C = near_yield(model).vdos_C
        except Exception as exc:  # noqa: BLE001 (no long-wave yield point: no law to compare with)
            warnings.append(f"no near-yield law: {exc}")
            C = math.nan
        if math.isfinite(C):
            law_C = float(C)
            law_N = 2.0 / (2 * d - 1) * C * w ** (d - 0.5)
            ratio = N / law_N
            corr = _fit_correction(w, ratio)
    return Cumulative(omega=w, N=N, N_error=Ne, D=D, D_error=De, law_C=law_C, law=law_N, ratio=ratio,
                      correction=corr, gamma=float(gamma), u_star=sd.u, directions=np.array(rays), model=model.label,
                      seconds=time.perf_counter() - t0, dim=d, warnings=warnings)


def _fit_correction(w, ratio) -> dict | None:
    """Least squares of log |ratio - 1| against log omega where ratio - 1 keeps one sign (at least 3 points)."""
    x = ratio - 1
    ok = np.isfinite(x) & (x != 0)
    if ok.sum() < 3 or not (np.all(x[ok] > 0) or np.all(x[ok] < 0)):
        return None
    b, a = np.polyfit(np.log(w[ok]), np.log(np.abs(x[ok])), 1)
    return {"exponent": float(b), "prefactor": float(math.copysign(math.exp(a), x[ok][0]))}
