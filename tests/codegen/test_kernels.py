"""Rung 2: every generated kernel against the SymPy expression it came from,
evaluated with mpmath at 30 digits, at seeded random and at stiff points."""

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

from yieldphonon.numeric.kernels import load
from yieldphonon.symbolic import dynmat, small_k, stress
from yieldphonon.symbolic.potential import get_potential
from yieldphonon.symbolic.symbols import UNITS, gamma, h, kx, ky, theta

DPS = 30
POTS = ["hertz", "wca", "hooke"]
H0 = {"hertz": 0.05, "hooke": 0.05, "wca": None}


def _h(pot):
    return load(pot).DEFAULT_H if H0[pot] is None else H0[pot]


def _mpf_fn(args, exprs):
    f = sp.lambdify(args, [e.subs(UNITS) for e in exprs], modules="mpmath")

    def call(*vals):
        with mp.workdps(DPS):
            return [mp.re(x) for x in f(*(mp.mpf(v) for v in vals))]

    return call


def _reference_points(pot, rng, n=12):
    hh = _h(pot)
    pts = []
    for _ in range(n):
        pts.append((rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-0.05, 0.1), hh * rng.uniform(0.5, 1.5) if H0[pot] else hh))
    return pts


@pytest.fixture(scope="module")
def symbolic_lambda():
    out = {}
    for pot in POTS:
        P = get_potential(pot)
        L = dynmat.dynamical_matrix(P, m=1)
        wm, wp = dynmat.omega2_pm(L, stable=False)
        out[pot] = _mpf_fn((kx, ky, gamma, h), [L[0, 0], L[0, 1], L[1, 1], wm, wp])
    return out


def _close(a, b, rtol, atol=0.0):
    a = np.asarray(a, dtype=float)
    b = np.asarray([float(x) for x in np.atleast_1d(b)], dtype=float).reshape(a.shape)
    np.testing.assert_allclose(a, b, rtol=rtol, atol=atol)


@pytest.mark.parametrize("pot", POTS)
def test_lambda_and_omega2_at_random_points(pot, rng, symbolic_lambda):
    mod = load(pot)
    for p in _reference_points(pot, rng):
        ref = symbolic_lambda[pot](*p)
        L = mod.lam(*p)
        scale = max(abs(float(x)) for x in ref[:3])
        _close(L, ref[:3], rtol=0, atol=1e-13 * scale)
        wm, wp = mod.omega2(*p)
        _close([wp], [ref[4]], rtol=1e-13)
        _close([wm], [ref[3]], rtol=0, atol=1e-13 * float(ref[4]))


@pytest.mark.parametrize("pot", POTS)
def test_bond_blocks_stress_gaps(pot, rng):
    P = get_potential(pot)
    bl = dynmat.bonds(P)
    K_exprs = [K[i, j] for _, K in bl for (i, j) in ((0, 0), (0, 1), (1, 1))]
    S = stress.stress_tensor(P, depth=1)
    fK = _mpf_fn((gamma, h), K_exprs)
    fS = _mpf_fn((gamma, h), [S[0, 0], S[0, 1], S[1, 1]])
    mod = load(pot)
    for _, _, g, hh in _reference_points(pot, rng, 8):
        refK = fK(g, hh)
        scale = max(abs(float(x)) for x in refK)
        _close(mod.bond_blocks(g, hh), refK, rtol=0, atol=1e-13 * scale)
        refS = fS(g, hh)
        _close(mod.stress(g, hh), refS, rtol=0, atol=1e-13 * max(abs(float(x)) for x in refS))


@pytest.mark.parametrize("pot", ["hertz", "wca"])
def test_small_k_kernels(pot, rng):
    P = get_potential(pot)
    L2, L4 = small_k.lam2_lam4(P, m=1)
    O2, O4 = small_k.omega2_omega4(L2, L4)
    f = _mpf_fn((theta, gamma, h), [L2[0, 0], L2[0, 1], L2[1, 1], L4[0, 0], L4[0, 1], L4[1, 1], O2, O4])
    A, B, C = small_k.abc_matrices(P, m=1)
    al = small_k.alphas_from_abc(A, B, C)
    names = ("a0", "a2c", "a2s", "a4c", "a4s")
    al_e = [getattr(al, n) for n in names]
    fa0 = _mpf_fn((gamma, h), al_e)

    def fa(g, hh):  # values and 30-digit numerical gamma-derivatives of the symbolic alphas
        with mp.workdps(DPS):
            vals = fa0(g, hh)
            ders = [mp.diff(lambda x, i=i: fa0(x, hh)[i], mp.mpf(g), h=mp.mpf("1e-10")) for i in range(5)]
        return vals + ders

    n1, n2 = small_k.chi_numerators(al)
    fq = _mpf_fn((gamma, h), n1 + n2)
    mod = load(pot)
    hh = _h(pot)
    for _ in range(6):
        t, g = rng.uniform(0, np.pi), rng.uniform(0.0, 0.1)
        ref = f(t, g, hh)
        got = list(mod.lam2_lam4(t, g, hh)) + list(mod.omega2_omega4(t, g, hh))
        for a, b in zip(got, ref):
            scale = max(abs(float(x)) for x in ref[:6])
            assert abs(a - float(b)) <= 1e-12 * scale
        refa = fa(g, hh)
        gota = mod.alphas(g, hh)
        sa = max(abs(float(x)) for x in refa[:5])
        sd = max(abs(float(x)) for x in refa[5:])
        for i, (a, b) in enumerate(zip(gota, refa)):
            assert abs(a - float(b)) <= 1e-11 * (sa if i < 5 else sd), names[i % 5]
        refq = fq(g, hh)
        gotq = mod.quartic(g, hh)[:10]
        sq = max(abs(float(x)) for x in refq)
        for a, b in zip(gotq, refq):
            assert abs(a - float(b)) <= 1e-12 * sq


# --- stiff points ---------------------------------------------------------------
def test_small_k_is_accurate_to_full_relative_precision(symbolic_lambda):
    """|k| down to 1e-8: 1 - cos(kR) would lose all digits; 2 sin^2 keeps them."""
    mod = load("hertz")
    for kk in (1e-8, 1e-6, 1e-4):
        for th in (0.3, 1.6):
            p = (kk * np.cos(th), kk * np.sin(th), 0.05, 0.05)
            ref = symbolic_lambda["hertz"](*p)
            wm, wp = mod.omega2(*p)
            assert abs(wp / float(ref[4]) - 1) < 1e-13
            assert abs(wm / float(ref[3]) - 1) < 1e-11


def test_near_yield_dgamma_down_to_1e_11(symbolic_lambda):
    """omega_-^2 near gamma_c: backward stable, error a few ulps of omega_+^2."""
    from yieldphonon.numeric.yielding import gamma_c_continuum

    mod = load("hertz")
    c = gamma_c_continuum(0.05)
    for dg in (1e-3, 1e-6, 1e-9, 1e-11):
        g = c.gamma_c - dg
        for kk in (1e-3, 0.1):
            p = (kk * np.cos(c.theta_c), kk * np.sin(c.theta_c), g, 0.05)
            ref = symbolic_lambda["hertz"](*p)
            wm, wp = mod.omega2(*p)
            assert abs(wm - float(ref[3])) <= 8 * np.finfo(float).eps * float(ref[4])
            assert abs(wp / float(ref[4]) - 1) < 1e-13


def test_zone_corner_at_gamma0_is_not_nan():
    """At the K point the two branches are degenerate: tr^2 - 4 det rounds below 0."""
    mod = load("hertz")
    a = 0.95
    K = np.array([4 * np.pi / (3 * a), 0.0])
    wm, wp = mod.omega2(K[0], K[1], 0.0, 0.05)
    assert np.isfinite(wm) and np.isfinite(wp)
    assert abs(wm - wp) <= 1e-12 * wp
    umx, umy, upx, upy = mod.eigvec(K[0], K[1], 0.0, 0.05)
    assert np.isfinite([umx, umy, upx, upy]).all()
    assert abs(umx * upx + umy * upy) < 1e-12 and abs(umx**2 + umy**2 - 1) < 1e-12


def test_open_contact_gives_zero_not_nan(symbolic_lambda):
    """Past the opening of bond 2 (gamma ~ 0.13 at h = 0.05) its block is exactly 0."""
    mod = load("hertz")
    g = 0.2
    gaps = mod.gaps(g, 0.05)
    assert gaps[1] < 0 < gaps[0] and gaps[2] > 0
    K = mod.bond_blocks(g, 0.05)
    assert K[3:6] == (0.0, 0.0, 0.0)
    p = (0.7, -1.3, g, 0.05)
    ref = symbolic_lambda["hertz"](*p)
    wm, wp = mod.omega2(*p)
    assert np.isfinite(wm) and abs(wp / float(ref[4]) - 1) < 1e-13


def test_bond_exactly_at_contact():
    """xi -> 0+: the Hertz stiffness xi^{1/2} has an infinite derivative; the kernel is continuous."""
    from scipy.optimize import brentq

    mod = load("hertz")
    g_open = brentq(lambda g: mod.gaps(g, 0.05)[1], 0.1, 0.3, xtol=1e-16)
    prev = None
    for dg in (1e-4, 1e-6, 1e-8, 1e-10, 0.0):
        K = mod.bond_blocks(g_open - dg, 0.05)
        assert np.isfinite(K).all()
        # K2xx ~ (3/2) xi^{1/2} with xi ~ 0.4 dgamma: falls like sqrt(dgamma), never NaN
        assert abs(K[3]) <= 1.5 * max(dg, 1e-16) ** 0.5 + 1e-8
        if prev is not None and dg > 0:
            assert 5 < prev / K[3] < 20  # ratio sqrt(100) = 10
        prev = K[3]
    assert mod.bond_blocks(g_open + 1e-10, 0.05)[3:6] == (0.0, 0.0, 0.0)


def test_generated_matrix_kernels_broadcast_constant_outputs():
    mod = load("hertz")
    kx_ = np.linspace(0.1, 1, 5)
    out = mod.omega2(kx_, 0.0, 0.0, 0.05)
    assert out[0].shape == (5,)
    outs = mod.bond_blocks(np.zeros(4), 0.05)
    assert all(np.shape(o) == (4,) for o in outs)  # K1xy is identically 0 yet has the array's shape
