"""Stiff and extreme cases, each against the 50-digit mpmath reference with a stated tolerance.

Reference: :func:`yieldphonon.numeric.precision.omega2_precise` (the generated
mpmath kernels at 50 digits), cross-checked once against the SymPy expressions.
Tolerances (eps = float64 machine epsilon):

- well conditioned (condition estimate <= 1e-8): omega_-^2 and omega_+^2 to 1e-8 relative;
- always (backward stable): |omega_-^2 - ref| <= 16 eps omega_+^2, omega_+^2 to 1e-13 relative;
- omega_-^2 / omega_+^2 < 1e-10: the estimate flags it (> 1e-6) and the
  extended path gives 1e-8 relative (in fact ~1e-16);
- never NaN for valid input.

Cases already in tests/codegen/test_kernels.py and tests/numeric/test_spectrum.py
(k -> 0 at one strain, one zone corner, bond blocks at contact, the invariants
for Hertz at h = 0.05) are not repeated; here they are extended over h, strain,
direction and potential.
"""

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from yieldphonon.numeric import (
    frequency,
    gamma_c_continuum,
    omega2,
    reciprocal_vectors,
    relative_error_bound,
)
from yieldphonon.numeric.kernels import load
from yieldphonon.numeric.precision import (
    PrecisionWarning,
    condition_estimate,
    gamma_c_precise,
    omega2_checked,
    omega2_precise,
)

EPS = np.finfo(float).eps
DGAMMAS = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12]


def _rel(a, b):
    with mp.workdps(50):
        return float(abs(mp.mpf(float(a)) / b - 1)) if b != 0 else float(abs(mp.mpf(float(a))))


def _ref(kx, ky, gamma, h, potential="hertz"):
    """50-digit reference at exactly these (float64) inputs."""
    return omega2_precise(kx, ky, gamma=mp.mpf(float(gamma)), h=h, potential=potential, dps=50)


def _zone_edge(h, gamma=0.0):
    """|b_1| / 2: the M point distance."""
    b = reciprocal_vectors(gamma, h)
    return 0.5 * float(np.linalg.norm(b[0]))


def _check_float64(kx, ky, gamma, h, potential="hertz"):
    """The stated float64 tolerances at one point; returns the condition estimate."""
    wm, wp = load(potential).omega2(kx, ky, gamma, h)
    rm, rp = _ref(kx, ky, gamma, h, potential)
    assert np.isfinite(wm) and np.isfinite(wp)
    assert _rel(wp, rp) <= 1e-13
    with mp.workdps(50):
        assert abs(mp.mpf(float(wm)) - rm) <= 16 * EPS * abs(rp) + 1e-300
    cond = float(condition_estimate(wm, wp))
    if cond <= 1e-8:
        assert _rel(wm, rm) <= 1e-8
    return cond


# --- the reference path itself ------------------------------------------------------
def test_reference_path_matches_sympy_at_50_digits():
    """The printed mpmath kernels equal the SymPy expressions (independent check)."""
    sp = pytest.importorskip("sympy")
    from yieldphonon.symbolic import dynmat
    from yieldphonon.symbolic.potential import get_potential
    from yieldphonon.symbolic.symbols import UNITS, gamma, h, kx, ky

    L = dynmat.dynamical_matrix(get_potential("hertz"), m=1)
    wm_e, wp_e = dynmat.omega2_pm(L, stable=False)
    f = sp.lambdify((kx, ky, gamma, h), [wm_e.subs(UNITS), wp_e.subs(UNITS)], modules="mpmath")
    gc, tc = gamma_c_precise(0.05)
    with mp.workdps(50):
        for kk, g in [(1e-3, gc - mp.mpf("1e-6")), (0.7, mp.mpf("0.05")), (2.0, mp.mpf("0.0"))]:
            kxv, kyv = mp.mpf(kk) * mp.cos(tc), mp.mpf(kk) * mp.sin(tc)
            a = omega2_precise(kxv, kyv, gamma=g, h=0.05)
            b = [mp.re(v) for v in f(kxv, kyv, g, mp.mpf(0.05))]
            assert abs(a[1] / b[1] - 1) < mp.mpf(10) ** -40
            # omega_- from the naive form loses ~ log10(wp/wm) digits of the 50
            assert abs(a[0] / b[0] - 1) < mp.mpf(10) ** -30


def test_precise_path_converges_with_digits():
    gc, tc = gamma_c_precise(0.05)
    k = 1e-4
    a = omega2_precise(k * math.cos(float(tc)), k * math.sin(float(tc)), dgamma="1e-12", h=0.05, dps=50)
    b = omega2_precise(k * math.cos(float(tc)), k * math.sin(float(tc)), dgamma="1e-12", h=0.05, dps=80)
    with mp.workdps(80):
        assert abs(a[0] / b[0] - 1) < mp.mpf(10) ** -25
        assert abs(a[1] / b[1] - 1) < mp.mpf(10) ** -45


# --- Delta_gamma from 1e-2 to 1e-12, given directly ------------------------------------
@pytest.mark.parametrize("dg", DGAMMAS)
def test_dgamma_ladder_checked_path_gives_rtol(dg):
    """omega2_checked meets rtol = 1e-8 against the reference at the exact requested dgamma,
    switching to mpmath where float64 cannot (and its error bound is honest)."""
    h = 0.05
    gc, tc = gamma_c_precise(h)
    k = np.array([1e-8, 1e-6, 1e-4, 1e-2, 0.3, _zone_edge(h)])
    t = float(tc)
    kx, ky = k * math.cos(t), k * math.sin(t)
    r = omega2_checked(kx, ky, dgamma=dg, h=h, rtol=1e-8)
    ref_m, ref_p = omega2_precise(kx, ky, dgamma=dg, h=h, dps=50)
    assert np.isfinite(r.omega2_minus).all() and np.isfinite(r.omega2_plus).all()
    assert r.ok.all()
    for i in range(k.size):
        e = _rel(r.omega2_minus[i], ref_m[i])
        assert e <= 1e-8, (k[i], e)
        assert e <= max(r.error_bound[i], 2 * EPS)
        assert _rel(r.omega2_plus[i], ref_p[i]) <= 1e-13
    if dg <= 1e-10:
        assert r.precise.any()  # float64 gamma = gamma_c - dgamma alone costs ~1e-6 relative here


@pytest.mark.parametrize("dg", DGAMMAS)
def test_dgamma_ladder_float64_kernel_is_backward_stable(dg):
    """At float64 gamma near yield: error <= 16 eps omega_+^2, 1e-8 relative where well conditioned."""
    h = 0.05
    gc, tc = gamma_c_precise(h)
    g = float(gc - mp.mpf(dg))
    for kk in (1e-8, 1e-5, 1e-3, 0.1, 1.0):
        _check_float64(kk * math.cos(float(tc)), kk * math.sin(float(tc)), g, h)


def test_ill_conditioned_points_are_flagged_and_extended_path_is_accurate():
    """omega_-^2/omega_+^2 < 1e-10: the estimate exceeds 1e-6 and the extended path gives 1e-8."""
    h = 0.05
    gc, tc = gamma_c_precise(h)
    t = float(tc)
    found = 0
    for dg in (1e-10, 1e-12):
        for kk in (1e-8, 1e-6, 1e-5, 1e-4, 1e-3):
            g = float(gc - mp.mpf(dg))
            kx, ky = kk * math.cos(t), kk * math.sin(t)
            rm, rp = _ref(kx, ky, g, h)
            if not abs(rm / rp) < 1e-10:
                continue
            found += 1
            wm, wp = omega2(kx, ky, gamma=g, h=h)
            assert relative_error_bound(wm, wp) > 1e-6
            assert condition_estimate(wm, wp) > 1e-6
            r = omega2_checked(kx, ky, gamma=g, h=h, rtol=1e-8)
            assert r.flagged and r.precise and r.ok
            assert _rel(r.omega2_minus, rm) <= 1e-8
            with pytest.warns(PrecisionWarning):
                w = omega2_checked(kx, ky, gamma=g, h=h, rtol=1e-8, on_loss="warn")
            assert w.flagged and not w.precise and not w.ok and np.isfinite(w.omega2_minus)
    assert found >= 3


def test_condition_estimate_bounds_the_actual_error():
    """Over the dgamma x k ladder, the actual float64 error never exceeds the estimate."""
    h = 0.05
    gc, tc = gamma_c_precise(h)
    t = float(tc)
    for dg in DGAMMAS:
        g = float(gc - mp.mpf(dg))
        for kk in (1e-7, 1e-4, 1e-2, 1.0):
            kx, ky = kk * math.cos(t), kk * math.sin(t)
            wm, wp = omega2(kx, ky, gamma=g, h=h)
            rm, _ = _ref(kx, ky, g, h)
            assert _rel(wm, rm) <= condition_estimate(wm, wp)


# --- h from 1e-5 to 0.3; |k| from 1e-8 to the zone edge --------------------------------
@pytest.mark.parametrize("h", [1e-5, 1e-3, 0.05, 0.3])
@pytest.mark.parametrize("frac", [0.0, 0.5, 0.999])
def test_h_and_k_ranges(h, frac):
    gc = gamma_c_continuum(h).gamma_c
    g = frac * gc
    edge = _zone_edge(h, g)
    for kk in np.geomspace(1e-8, edge, 7):
        for t in (0.0, 0.4, math.pi / 3, 1.9):
            _check_float64(kk * math.cos(t), kk * math.sin(t), g, h)


@pytest.mark.parametrize("h", [1e-5, 0.3])
def test_near_yield_extreme_h(h):
    """Near yield at the extreme h: checked path gives 1e-8 against the reference."""
    gc, tc = gamma_c_precise(h)
    t = float(tc)
    for dg_rel in (1e-4, 1e-8):
        dg = dg_rel * float(gc)
        k = np.array([1e-6, 1e-3, 0.1])
        r = omega2_checked(k * math.cos(t), k * math.sin(t), dgamma=dg, h=h)
        rm, _ = omega2_precise(k * math.cos(t), k * math.sin(t), dgamma=dg, h=h)
        for i in range(k.size):
            assert rm[i] > 0
            assert _rel(r.omega2_minus[i], rm[i]) <= 1e-8


# --- theta at and near theta_c ------------------------------------------------------------
@pytest.mark.parametrize("dtheta", [0.0, 1e-10, 1e-6, 1e-3, -1e-3, 1e-1])
def test_theta_at_and_near_theta_c(dtheta):
    h = 0.05
    gc, tc = gamma_c_precise(h)
    g = float(gc - mp.mpf("1e-8"))
    t = float(tc) + dtheta
    for kk in (1e-4, 1e-2, 0.5):
        _check_float64(kk * math.cos(t), kk * math.sin(t), g, h)


def test_theta_c_is_the_soft_direction_at_50_digits():
    """omega_-^2 along theta_c is below its neighbours (quadratically in dtheta), at dgamma = 1e-12."""
    gc, tc = gamma_c_precise(0.05)
    k = mp.mpf("1e-3")
    with mp.workdps(50):
        vals = {}
        for d in ("0", "1e-4", "-1e-4", "2e-4"):
            t = tc + mp.mpf(d)
            vals[d] = omega2_precise(k * mp.cos(t), k * mp.sin(t), dgamma="1e-12", h=0.05)[0]
        assert vals["0"] < vals["1e-4"] and vals["0"] < vals["-1e-4"]
        ratio = (vals["2e-4"] - vals["0"]) / (vals["1e-4"] - vals["0"])
        assert abs(ratio - 4) < 0.05


# --- degenerate points: zone corners at gamma = 0 ----------------------------------------
@pytest.mark.parametrize("h", [1e-5, 0.05, 0.3])
def test_all_zone_corners_at_gamma0(h):
    """The six K points: omega_-^2 = omega_+^2 (degenerate up to the float64 rounding of the corner),
    both to 1e-13 relative, eigenvectors finite and orthogonal (degenerate branch)."""
    a = 1 - h
    mod = load("hertz")
    for n in range(6):
        phi = n * math.pi / 3 + math.pi / 6
        kk = 4 * math.pi / (3 * a)
        kx, ky = kk * math.cos(phi - math.pi / 6), kk * math.sin(phi - math.pi / 6)
        wm, wp = mod.omega2(kx, ky, 0.0, h)
        rm, rp = _ref(kx, ky, 0.0, h)
        assert _rel(wm, rm) <= 1e-13 and _rel(wp, rp) <= 1e-13
        with mp.workdps(50):
            assert abs(rm - rp) <= 1e-13 * rp
        u = mod.eigvec(kx, ky, 0.0, h)
        assert np.isfinite(u).all()
        assert abs(u[0] * u[2] + u[1] * u[3]) < 1e-12


# --- beyond gamma_c ------------------------------------------------------------------------
@pytest.mark.parametrize("excess", ["1e-12", "1e-8", "1e-4", "1e-2"])
def test_beyond_gamma_c_negative_and_accurate(excess):
    h = 0.05
    gc, tc = gamma_c_precise(h)
    t = float(tc)
    g = float(gc + mp.mpf(excess))
    # below the crossover k ~ (A |dgamma| / B)^{1/2} (~ 1e2 |dgamma|^{1/2} at h = 0.05), omega_-^2 < 0
    k = math.sqrt(float(excess)) * np.array([1e-2, 1e-1, 1.0])
    kx, ky = k * math.cos(t), k * math.sin(t)
    r = omega2_checked(kx, ky, gamma=g, h=h, rtol=1e-8)
    rm, rp = omega2_precise(kx, ky, gamma=mp.mpf(g), h=h)
    for i in range(k.size):
        assert rm[i] < 0
        assert r.omega2_minus[i] < 0 and _rel(r.omega2_minus[i], rm[i]) <= 1e-8
    f = frequency(r.omega2_minus)
    assert np.all(f < 0) and np.isfinite(f).all()


# --- a bond exactly at contact ---------------------------------------------------------------
def test_omega2_across_bond_opening_against_reference():
    """xi -> 0+ (bond 2 opens at gamma_open): omega_+-^2 continuous and finite on both sides.

    Tolerance: the stiffness (3/2) xi^{1/2} is only Hoelder-1/2 at contact, so an
    absolute float64 error delta ~ 4 eps in xi becomes ~ sqrt(delta) in K_2:
    within ~1e-6 of gamma_open we allow |omega_-^2 - ref| <= 6 sqrt(4 eps) (the
    entries carry f <= 4 times 3/2 sqrt(delta)), elsewhere the backward-stable 1e-12 omega_+^2.
    The mpmath kernel takes xi exactly 0 at gamma_open (K_2 = 0 there).
    """
    h = 0.05
    mm = load("hertz", "mpmath")
    with mp.workdps(50):
        g_open = mp.findroot(lambda g: mm.gaps(g, mp.mpf(h))[1], mp.mpf("0.13"))
        assert abs(mm.gaps(g_open, mp.mpf(h))[1]) < mp.mpf(10) ** -45
        K = mm.bond_blocks(g_open, mp.mpf(h))
        assert all(abs(v) < mp.mpf(10) ** -20 for v in K[3:6])  # ~ xi^{1/2}: 0 at contact
    g0 = float(g_open)
    holder = 6 * math.sqrt(4 * EPS)
    for g in (np.nextafter(g0, 0), g0, np.nextafter(g0, 1), g0 - 1e-10, g0 + 1e-10, g0 - 1e-5, g0 + 1e-5):
        near = abs(g - g0) < 1e-6
        for kx, ky in [(0.3, 0.8), (2.0, -1.1), (1e-6, 1e-6)]:
            wm, wp = load("hertz").omega2(kx, ky, float(g), h)
            rm, rp = _ref(kx, ky, float(g), h)
            assert np.isfinite(wm) and np.isfinite(wp)
            with mp.workdps(50):
                tol = (holder * (kx * kx + ky * ky) + 1e-12 * abs(rp)) if near else 1e-12 * abs(rp)
                assert abs(mp.mpf(float(wm)) - rm) <= tol
                assert abs(mp.mpf(float(wp)) - rp) <= tol


# --- the steep WCA potential ---------------------------------------------------------------
@pytest.mark.parametrize("h", [None, 0.05, 0.2])
def test_wca_float64_against_reference(h):
    mod = load("wca")
    hh = mod.DEFAULT_H if h is None else h
    gc = gamma_c_continuum(hh, "wca").gamma_c
    rng = np.random.default_rng(7)
    for frac in (0.0, 0.6, 0.999):
        for _ in range(6):
            kx, ky = rng.uniform(-6, 6, 2)
            _check_float64(kx, ky, frac * gc, hh, "wca")
        for kk in (1e-8, 1e-3):
            _check_float64(kk * 0.6, kk * 0.8, frac * gc, hh, "wca")


def test_wca_near_yield_checked():
    hh = load("wca").DEFAULT_H
    gc, tc = gamma_c_precise(hh, "wca")
    t = float(tc)
    k = np.array([1e-6, 1e-3, 0.1])
    for dg in (1e-6, 1e-12):
        r = omega2_checked(k * math.cos(t), k * math.sin(t), dgamma=dg, h=hh, potential="wca")
        rm, _ = omega2_precise(k * math.cos(t), k * math.sin(t), dgamma=dg, h=hh, potential="wca")
        for i in range(k.size):
            assert rm[i] > 0 and _rel(r.omega2_minus[i], rm[i]) <= 1e-8


# --- properties not covered by test_spectrum (which checks Hertz at h = 0.05) --------------
@settings(max_examples=40, deadline=None, derandomize=True)
@given(kx=st.floats(-10, 10), ky=st.floats(-10, 10), frac=st.floats(0, 0.99),
       n1=st.integers(-2, 2), n2=st.integers(-2, 2), pot=st.sampled_from(["wca", "hooke"]))
def test_even_and_periodic_other_potentials(kx, ky, frac, n1, n2, pot):
    # k + G rounds k to ~eps |G| absolute: keep |k| >= 1e-3 so that this input rounding stays below 1e-10
    assume(kx * kx + ky * ky >= 1e-6)
    mod = load(pot)
    h = mod.DEFAULT_H if mod.DEFAULT_H is not None else 0.05
    g = frac * 0.1
    wm, wp = omega2(kx, ky, gamma=g, h=h, potential=pot)
    wm2, wp2 = omega2(-kx, -ky, gamma=g, h=h, potential=pot)
    assert abs(wm - wm2) <= 1e-12 * max(wp, 1e-300) and abs(wp - wp2) <= 1e-12 * max(wp, 1e-300)
    b = reciprocal_vectors(g, h)
    G = n1 * b[0] + n2 * b[1]
    wm3, wp3 = omega2(kx + G[0], ky + G[1], gamma=g, h=h, potential=pot)
    assert abs(wm - wm3) <= 1e-10 * max(wp, 1e-12) and abs(wp - wp3) <= 1e-10 * max(wp, 1e-12)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(k=st.floats(1e-6, 8), t=st.floats(0, 2 * np.pi), n=st.integers(1, 5), h=st.sampled_from([1e-5, 0.3]))
def test_sixty_degree_rotation_at_extreme_h(k, t, n, h):
    a = t + n * np.pi / 3
    w1 = omega2(k * np.cos(t), k * np.sin(t), gamma=0.0, h=h)
    w2 = omega2(k * np.cos(a), k * np.sin(a), gamma=0.0, h=h)
    assert abs(w1[0] - w2[0]) <= 1e-10 * w1[1] and abs(w1[1] - w2[1]) <= 1e-10 * w1[1]


@settings(max_examples=25, deadline=None, derandomize=True)
@given(logk=st.floats(-8, 0.5), logdg=st.floats(-12, -2), dt=st.floats(-0.05, 0.05))
def test_checked_never_nan_and_meets_rtol(logk, logdg, dt):
    """Random (k, dgamma, theta near theta_c): finite, and within rtol of the reference."""
    gc, tc = gamma_c_precise(0.05)
    t = float(tc) + dt
    k = 10.0**logk
    kx, ky = k * math.cos(t), k * math.sin(t)
    r = omega2_checked(kx, ky, dgamma=10.0**logdg, h=0.05, rtol=1e-8)
    rm, _ = omega2_precise(kx, ky, dgamma=10.0**logdg, h=0.05)
    assert np.isfinite(r.omega2_minus) and r.ok
    assert _rel(r.omega2_minus, rm) <= 1e-8
