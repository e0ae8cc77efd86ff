"""The adaptive low-frequency count N(< omega) (numeric/vdos/adaptive.py, rays.py) against an independent
brute-force ray count, the Debye limit, its own derivative, and hostile input."""

import math

import numpy as np
import pytest

from reference import crystal as ref
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.vdos import vdos
from yieldphonon.numeric.vdos.adaptive import cumulative
from yieldphonon.numeric.yielding import continuum_yield

FCC_A = "x=[1-10],y=[111]"


def _ref_crystal(m, gamma, ori=None):
    """(neighbours R (both signs), blocks K, zone volume, inscribed radius) of the reference crystal."""
    Q = ref.rotation(ori)
    S = ref.primitive_lab(m.lattice.name, m.spacing, gamma, Q)
    pot = ref.POTS["hertz"]
    R = ref.neighbours(S, pot.rc)
    B = 2 * np.pi * np.linalg.inv(S).T
    n = np.stack(np.meshgrid(*[np.arange(-2, 3)] * len(S), indexing="ij"), -1).reshape(-1, len(S))
    k_in = 0.5 * np.min(np.linalg.norm(n[np.any(n != 0, 1)] @ B, axis=1))
    return S, pot, R, ref.blocks(R, pot), (2 * np.pi) ** len(S) / abs(np.linalg.det(S)), k_in


def _ref_roots(R, K, U, omega, k_in, iters=64):
    """k_j(u) by bisection on numpy.linalg.eigvalsh of Lambda(k) = sum_R 2 sin^2(k.R/2) K_R (every neighbour)."""
    m, d = U.shape
    lo, hi = np.zeros((m, d)), np.full((m, d), k_in)
    Ru = U @ R.T  # (m, nb)

    def lam_j(k):  # (m, d): the j-th eigenvalue at k[:, j] u
        f = 2 * np.sin(0.5 * k[:, :, None] * Ru[:, None, :]) ** 2  # (m, d, nb)
        L = np.einsum("mjb,bik->mjik", f, K)
        return np.linalg.eigvalsh(L)[:, np.arange(d), np.arange(d)]

    assert np.all(lam_j(hi) > omega**2)
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        below = lam_j(mid) < omega**2
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def _gl_panels(breaks, n):
    """Composite Gauss-Legendre nodes and weights on the panels between ``breaks``."""
    x, w = np.polynomial.legendre.leggauss(n)
    a, b = breaks[:-1, None], breaks[1:, None]
    return (0.5 * (a + b) + 0.5 * (b - a) * x).reshape(-1), (0.5 * (b - a) * w).reshape(-1)


def _ref_count_2d(m, gamma, omega):
    S, pot, R, K, V_BZ, k_in = _ref_crystal(m, gamma)
    _, u = ref.min_lam2(S, pot)
    t0 = math.atan2(u[1], u[0])
    g = (np.pi / 2) * np.geomspace(1e-10, 1, 70)
    x, w = _gl_panels(np.concatenate([-g[::-1], [0.0], g]), 16)
    U = np.stack([np.cos(t0 + x), np.sin(t0 + x)], -1)
    k = _ref_roots(R, K, U, omega, k_in)
    return 2 * np.sum(w * np.sum(k**2, axis=1) / 2) / (2 * V_BZ)


def _ref_count_3d(m, gamma, omega, ori):
    S, pot, R, K, V_BZ, k_in = _ref_crystal(m, gamma, ori)
    _, u = ref.min_lam2(S, pot)
    u = u / np.linalg.norm(u)
    a = np.eye(3)[np.argmin(np.abs(u))]
    e1 = np.cross(u, a) / np.linalg.norm(np.cross(u, a))
    e2 = np.cross(u, e1)
    x, w = _gl_panels(np.concatenate([[0.0], (np.pi / 2) * np.geomspace(1e-9, 1, 40)]), 12)
    phi = 2 * np.pi * np.arange(96) / 96
    P, F = np.meshgrid(x, phi, indexing="ij")
    U = (np.cos(P)[..., None] * u + np.sin(P)[..., None] * (np.cos(F)[..., None] * e1 + np.sin(F)[..., None] * e2))
    k = _ref_roots(R, K, U.reshape(-1, 3), omega, k_in).reshape(len(x), len(phi), 3)
    dens = np.sum(k**3, axis=2).mean(axis=1) / 3 * 2 * np.pi * np.sin(x)
    return 2 * np.sum(w * dens) / (3 * V_BZ)


@pytest.mark.parametrize("omega", [1e-6, 1e-5, 1e-4, 1e-3])
def test_2d_count_at_gamma_c_equals_an_independent_ray_count(omega):
    """The paper's crystal (Hertz, h = 0.05) at gamma_c itself: N(< omega) with a stated error below 1e-3
    relative, within it of a brute-force ray count (reference neighbours and blocks, LAPACK eigenvalues,
    bisection, composite Gauss-Legendre on a graded mesh about the reference's own soft direction)."""
    m = Model("triangular", "hertz", h=0.05)
    g = continuum_yield(m).gamma_c
    r = cumulative(m, g, [omega])
    n_ref = _ref_count_2d(m, g, omega)
    assert r.N_error[0] < 1e-3 * r.N[0]
    assert abs(r.N[0] - n_ref) <= r.N_error[0] + 1e-7 * n_ref, (r.N[0], n_ref, r.N_error[0])


@pytest.mark.slow
@pytest.mark.parametrize("omega", [1e-6, 1e-5, 1e-4, 1e-3])
def test_3d_count_at_gamma_c_equals_an_independent_ray_count(omega):
    """fcc Hertz h = 0.05, x || [1-10], y || [111] at gamma_c: the same against the brute-force ray count
    in 3D (graded Gauss-Legendre in the angle from the soft direction, 96-point trapezoid in the azimuth)."""
    m = Model("fcc", "hertz", h=0.05, orientation=FCC_A)
    g = continuum_yield(m).gamma_c
    r = cumulative(m, g, [omega], rtol=1e-5)
    n_ref = _ref_count_3d(m, g, omega, ((1, -1, 0), (1, 1, 1)))
    assert r.N_error[0] < 1e-3 * r.N[0]
    assert abs(r.N[0] - n_ref) <= r.N_error[0] + 1e-6 * n_ref, (r.N[0], n_ref, r.N_error[0])


def test_ratio_to_the_law_approaches_one_as_sqrt_omega_at_gamma_c():
    """N / ((2/3) C omega^(3/2)) -> 1 at gamma_c, the correction ~ omega^(1/2) (fitted from the values)."""
    m = Model("triangular", "hertz", h=0.05)
    r = cumulative(m, continuum_yield(m).gamma_c, [1e-7, 1e-6, 1e-5, 1e-4])
    assert np.all(np.abs(r.ratio - 1) < 0.02) and abs(r.ratio[0] - 1) < 1e-3
    assert np.all(np.diff(np.abs(r.ratio - 1)) > 0)
    assert abs(r.correction["exponent"] - 0.5) < 0.05


@pytest.mark.parametrize("case", [("triangular", None), ("triangular", 17.0), ("fcc", FCC_A), ("fcc", None)])
def test_debye_limit_at_rest(case):
    """At gamma = 0, omega -> 0: N = (d V_BZ)^-1 integral over directions of sum_j (omega / c_j(u))^d / d with
    c_j^2 the eigenvalues of the reference Lambda_2(u) on a fine direction grid."""
    lattice, ori = case
    m = Model(lattice, "hertz", h=0.05, orientation=ori)
    om = 1e-6
    r = cumulative(m, 0.0, [om], law=False)
    d = m.dim
    Q = ref.rotation({FCC_A: ((1, -1, 0), (1, 1, 1))}.get(ori)) if d == 3 else None
    if d == 2 and ori is not None:
        c, s = math.cos(math.radians(ori)), math.sin(math.radians(ori))
        Q = np.array([[c, -s], [s, c]])
    S = ref.primitive_lab(lattice, m.spacing, 0.0, Q)
    V_BZ = (2 * np.pi) ** d / abs(np.linalg.det(S))
    if d == 2:
        t = 2 * np.pi * np.arange(20000) / 20000
        U = np.stack([np.cos(t), np.sin(t)], -1)
        mu = np.linalg.eigvalsh(ref.lam2(S, ref.POTS["hertz"], U))
        n_ref = np.mean(np.sum((om**2 / mu) ** (d / 2), axis=1) / d) * 2 * np.pi / (d * V_BZ)
    else:
        U = ref.sphere(3, 200000)  # points on the half sphere z > 0: +-u give the same omega
        mu = np.linalg.eigvalsh(ref.lam2(S, ref.POTS["hertz"], U))
        n_ref = np.mean(np.sum((om**2 / mu) ** (d / 2), axis=1) / d) * 4 * np.pi / (d * V_BZ)
    assert abs(r.N[0] / n_ref - 1) < (1e-9 if d == 2 else 2e-4), (r.N[0], n_ref)
    assert r.N_error[0] < 1e-6 * r.N[0]


def test_density_is_the_derivative_of_the_count():
    """D(omega) against a central difference of N (both from the method), below yield and at it."""
    m = Model("triangular", "hertz", h=0.05)
    for g in (0.05, continuum_yield(m).gamma_c):
        om = np.array([1e-4 * (1 - 1e-4), 1e-4, 1e-4 * (1 + 1e-4)])
        r = cumulative(m, g, om, rtol=1e-10)
        fd = (r.N[2] - r.N[0]) / (om[2] - om[0])
        assert abs(r.D[1] / fd - 1) < 1e-6, (g, r.D[1], fd)


def test_vdos_adaptive_is_the_same_call_and_refuses_what_does_not_apply():
    m = Model("triangular", "hertz", h=0.05)
    a = vdos(m, 0.05, method="adaptive", omega=[1e-4])
    b = cumulative(m, 0.05, [1e-4])
    assert a.N[0] == b.N[0]
    with pytest.raises(ParameterError, match="cells"):
        vdos(m, 0.05, method="adaptive", omega=[1e-4], cells=64)
    with pytest.raises(ParameterError, match="omega"):
        vdos(m, 0.05, method="adaptive")
    with pytest.raises(ParameterError, match="omega"):
        vdos(m, 0.05, omega=[1e-4])


@pytest.mark.parametrize("bad", [[math.nan], [-1e-3], [0.0], "1e-3", [[1e-3]], list(np.geomspace(1e-6, 1e-3, 201)),
                                 ["__import__('os')"]])
def test_hostile_frequencies_are_refused(bad):
    m = Model("triangular", "hertz", h=0.05)
    with pytest.raises((ParameterError, ValueError)):
        cumulative(m, 0.0, bad)


def test_frequencies_too_high_for_rays_and_strains_past_yield_are_refused():
    m = Model("triangular", "hertz", h=0.05)
    with pytest.raises(ParameterError, match="omega"):
        cumulative(m, 0.0, [5.0])
    g = continuum_yield(m).gamma_c
    with pytest.raises(ParameterError, match="unstable"):
        cumulative(m, g * 1.01, [1e-4])
    for rtol in (0.0, 1.0, math.nan):
        with pytest.raises(ParameterError):
            cumulative(m, 0.0, [1e-4], rtol=rtol)


def test_frequencies_below_the_float64_floor_are_refused_and_near_it_say_their_error():
    # At gamma_c the soft branch's eigenvalue omega^2 ~ k^4 sits under the hard branches' k^2: below about
    # 6e-11 (this crystal) float64 does not resolve it. Such a frequency is refused at once (it used to run
    # the quadrature's bisection for minutes), one near the floor states the error it reached.
    m = Model("triangular", "hertz", h=0.05)
    g = continuum_yield(m).gamma_c
    for w in (1e-12, 1e-16, 1e-200):
        with pytest.raises(ParameterError, match="float64 resolves") as exc:
            cumulative(m, g, [w])
        assert exc.value.name == "omega"
    r = cumulative(m, g, [1e-10])
    rel = float(r.N_error[0] / r.N[0])
    assert 1e-6 < rel < 1e-2 and any("rtol" in w for w in r.warnings)
    # within that error the count still follows the law's approach, ratio - 1 ~ 1.04 omega^0.505 (fitted above 1e-6)
    assert abs(float(r.ratio[0]) - 1 - 1.04e-10 ** 0.505) <= rel
    near = cumulative(m, g, [1e-8])  # rounding there is within the error it states
    assert abs(float(near.ratio[0]) - 1 - 1.04e-8 ** 0.505) <= 3 * float(near.N_error[0] / near.N[0]) + 2e-6
