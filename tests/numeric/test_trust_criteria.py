"""Issue 17, items 2 and 7, as properties over generated models, each against the slow references of tests/reference.

Item 2: a stiffness that jumps where a bond crosses its cutoff is an instability of its own kind. Whenever
the long-wave criterion says ``stiffness-jump``, the strain is a crossing of the reported bond (an
independent quadratic at 50 digits), the reference's lambda_min(Lambda_2) is a finite amount above zero
just below it and below zero just above it; when it says ``long-wave``, the reference's is positive just
below and not above; and no model that yields is ever reported as not yielding.

Item 7: a finite-k result is an isolated soft wave vector: at the reported strain the reference dynamical
matrix is soft there, that k is a local minimum of lambda_min, outside the keep-out radius (not on its
edge), and the mode is still stable just before.
"""

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from reference import crystal as ref
from yieldphonon.errors import NoYieldError
from yieldphonon.model import Model
from yieldphonon.numeric.finite_k import KEEP_OUT, finite_k_yield
from yieldphonon.numeric.stability import stability
from yieldphonon.numeric.yielding import continuum_yield
from yieldphonon.sweep.systems import shear_direction, system_orientation, triangle_normals

NORMALS = triangle_normals(12)


def _lab(m, gamma):
    """The reference's deformed primitive vectors of a model under simple shear (lab frame)."""
    return ref.primitive_lab(m.lattice.name, m.spacing, gamma, m.orientation.Q)


def _ref_E(m, gamma, pot, n=4000):
    """min over a dense direction set of the reference's lambda_min(Lambda_2(u)) (an upper bound of E)."""
    w, _ = ref.min_lam2(_lab(m, gamma), pot, n=n)
    return w


def _crossing(m, bond, sense):
    """|gamma| where bond n reaches r = r_c under x -> x + s gamma y, at 50 digits (its own quadratic)."""
    with mp.workdps(50):
        A = [[mp.mpf(float(x)) for x in row] for row in m.lattice.primitive]
        Q = [[mp.mpf(float(x)) for x in row] for row in m.orientation.Q]
        e = [sum(bond[i] * A[i][j] for i in range(m.dim)) for j in range(m.dim)]
        R = [m.spacing * sum(Q[i][j] * e[j] for j in range(m.dim)) for i in range(m.dim)]
        rc = mp.mpf(m.potential.cutoff_value)
        a, b, c = R[1] ** 2, 2 * sense * R[0] * R[1], sum(x * x for x in R) - rc**2
        disc = mp.sqrt(b * b - 4 * a * c)
        return sorted(x for x in ((-b + disc) / (2 * a), (-b - disc) / (2 * a)) if x > 0)


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(pot=st.sampled_from(["hooke", "powerlaw:1", "powerlaw:1001/1000", "powerlaw:21/20", "hertz"]),
       h=st.floats(0.005, 0.3), angle=st.sampled_from([0, 15, 30, 45]),
       sense=st.sampled_from(["positive", "negative"]))
def test_property_jumps_and_softenings_are_told_apart_2d(pot, h, angle, sense):
    m = Model("triangular", pot, h=h, orientation=angle, sense=sense)
    pref = ref.powerlaw(float(m.potential.exponent))
    try:
        c = continuum_yield(m)
    except NoYieldError as exc:
        assert "unstable at rest" in str(exc) or "no long-wave" in str(exc), str(exc)
        return
    s = m.sense
    assert math.copysign(1, c.gamma_c) == s
    below, above = (_ref_E(m, c.gamma_c * f, pref) for f in (1 - 1e-7, 1 + 1e-7))
    assert below > 0 and above <= 1e-12, (c.kind, below, above)
    if c.kind == "stiffness-jump":
        assert c.bond is not None and c.jump > 0
        roots = _crossing(m, c.bond, s)
        assert any(abs(float(r) / abs(c.gamma_c) - 1) < 1e-13 for r in roots), (roots, c.gamma_c)
        nearer = _ref_E(m, c.gamma_c * (1 - 1e-10), pref)
        assert nearer > 0.5 * below  # E stays away from 0 up to the crossing: a jump, not a softening to zero
        r = stability(m)
        if r.instability is not None and r.gamma_c == c.gamma_c:
            assert r.instability == "stiffness-jump" and r.long_wave.detail["bond"] == list(c.bond)
    else:  # (alpha <= 1 can soften continuously too: the pre-stress's tangential stiffness, at large h)
        assert c.kind == "long-wave"


@settings(max_examples=12, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(normal=st.integers(0, len(NORMALS) - 1), psi=st.floats(0, 359.9), h=st.sampled_from([0.02, 0.05, 0.1]))
def test_property_hooke_fcc_shear_systems_yield_and_say_how(normal, psi, h):
    """fcc Hooke in generated shear systems: it yields, by a jump at a crossing of the reported bond, or by a
    softening of the pre-stressed crystal; the reference agrees on the strain either way."""
    n = NORMALS[normal]
    m = Model("fcc", "hooke", h=h, orientation=system_orientation(n, shear_direction(n, psi)))
    c = continuum_yield(m)
    pot = ref.POTS["hooke"]
    assert _ref_E(m, c.gamma_c * (1 - 1e-7), pot, 3000) > 0 >= _ref_E(m, c.gamma_c * (1 + 1e-7), pot, 3000)
    if c.kind == "stiffness-jump":
        assert any(abs(float(r) / abs(c.gamma_c) - 1) < 1e-13 for r in _crossing(m, c.bond, 1))


def test_a_mirror_pair_that_opens_together_is_a_jump_3d():
    """fcc Hooke sheared on (001) along [1-10]: two bonds related by the mirror of the shear system open at one
    strain (to the ulp). Forcing one of them alone past its cutoff left the other to rounding, and the jump of
    the pair read as a long-wave softening at a point where E is 0.19 (found by the property test above)."""
    m = Model("fcc", "hooke", h=0.02, orientation="n=[0,0,1],d=[1,-1,0]")
    c = continuum_yield(m)
    assert c.kind == "stiffness-jump" and c.jump > 0.1
    def crosses_there(n):
        try:
            return any(abs(float(r) / c.gamma_c - 1) < 1e-13 for r in _crossing(m, n, 1))
        except ZeroDivisionError:  # R_y = 0: the shear does not change the bond's length
            return False

    together = [n for n in m.bonds.n if crosses_there(n)]
    assert len(together) >= 2 and list(c.bond) in [list(n) for n in together]
    pot = ref.POTS["hooke"]
    assert _ref_E(m, c.gamma_c * (1 - 1e-10), pot, 3000) > 0.5 * c.jump  # a finite E up to the crossing
    assert _ref_E(m, c.gamma_c * (1 + 1e-7), pot, 3000) <= 0


def _check_finite_k(m, pot):
    r = finite_k_yield(m)
    if r.gamma is None or r.gamma == 0.0:
        return r
    g, k = r.gamma, np.asarray(r.k)
    S = _lab(m, g)
    w = np.linalg.eigvalsh(ref.dynmat(S, pot, k))
    assert abs(w[0]) <= 1e-8 * w[-1], (g, k, w)  # soft there, by the direct sum
    bmin = float(np.min(np.linalg.norm(2 * np.pi * np.linalg.inv(S).T, axis=1)))
    assert np.linalg.norm(k) > 1.02 * KEEP_OUT * bmin  # not on the keep-out edge
    rng = np.random.default_rng(7)
    d = rng.standard_normal((16, m.dim))
    d *= 1e-3 * bmin / np.linalg.norm(d, axis=1, keepdims=True)
    near = np.linalg.eigvalsh(ref.dynmat(S, pot, k + d))[:, 0]
    assert np.all(near >= w[0] - 1e-10 * w[-1]), "not a local minimum of lambda_min"
    before = np.linalg.eigvalsh(ref.dynmat(_lab(m, g * (1 - 1e-6)), pot, k))[0]
    assert before > 0  # the mode is stable just before: this is its onset
    return r


@settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(h=st.floats(0.3, 0.7), sense=st.sampled_from(["positive", "negative"]), angle=st.sampled_from([0, 20, 45]))
def test_property_finite_k_is_an_isolated_soft_wave_vector_2d(h, sense, angle):
    """Triangular Hertz at large h, where the second shell is in contact and zone phonons can go first."""
    m = Model("triangular", "hertz", h=h, orientation=angle, sense=sense)
    if not stability(m).stable_at_rest:
        return
    _check_finite_k(m, ref.POTS["hertz"])


@pytest.mark.slow
@settings(max_examples=24, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(normal=st.integers(0, len(NORMALS) - 1), psi=st.floats(0, 359.9))
def test_property_finite_k_in_fcc_shear_systems(normal, psi):
    """fcc lj:2.5 (its second and third shells make zone phonons soften in some systems; Hertz at any h has none)."""
    n = NORMALS[normal]
    m = Model("fcc", "lj:2.5", orientation=system_orientation(n, shear_direction(n, psi)))
    _check_finite_k(m, ref.POTS["lj:2.5"])


@pytest.mark.slow
@pytest.mark.parametrize("index", [7, 11])
def test_finite_k_in_fcc_lj_shear_systems_where_it_occurs(index):
    """Two systems of the map's grid (triangle_normals(12)[7] and [11], psi = 0) where lj:2.5 fcc has a finite-k
    failure past the long-wave yield point (an L point): every check of the property test applies."""
    n = NORMALS[index]
    m = Model("fcc", "lj:2.5", orientation=system_orientation(n, shear_direction(n, 0.0)))
    r = _check_finite_k(m, ref.POTS["lj:2.5"])
    assert r.gamma is not None and r.gamma > abs(stability(m).long_wave.gamma)


def test_cube_axes_fcc_has_no_finite_k_failure_and_the_old_one_was_the_long_wave_valley():
    """Issue 17.7: the old report (0.101587834, |k| = the keep-out radius) sat in the long-wave valley: along that
    direction lambda_min(Lambda(k)) is negative from k -> 0 out to the keep-out radius and beyond."""
    m = Model("fcc", "hertz", h=0.05)
    assert finite_k_yield(m).gamma is None and stability(m).instability == "long-wave"
    S = _lab(m, 0.101587834)
    b = 2 * np.pi * np.linalg.inv(S).T
    x = np.array([-0.15602239101939275, -0.15707903386046107, -0.15044427404139227])  # the old k, reduced
    k = x @ b
    ts = np.linspace(0.05, 1.0, 20)
    w = np.array([np.linalg.eigvalsh(ref.dynmat(S, ref.POTS["hertz"], t * k))[0] for t in ts])
    assert np.all(w < 0)
