"""Rung 3: the numeric spectra against slow references and physics invariants."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference import kspace, realspace

from yieldphonon.errors import ParameterError
from yieldphonon.numeric import (
    eigenvectors,
    frequency,
    gamma_c_continuum,
    lattice_k,
    lattice_spectrum,
    omega2,
    reciprocal_vectors,
    relative_error_bound,
)
from yieldphonon.numeric.kernels import load

REF = {"hertz": kspace.pot_hertz(), "wca": kspace.pot_wca(), "hooke": kspace.pot_powerlaw(1.0)}
H = {"hertz": 0.05, "hooke": 0.05, "wca": None}


def _h(pot):
    return load(pot).DEFAULT_H if H[pot] is None else H[pot]


@pytest.mark.parametrize("pot", list(REF))
def test_omega2_equals_six_neighbour_eigvalsh(pot, rng):
    hh = _h(pot)
    k = rng.uniform(-7, 7, size=(200, 2))
    for g in (0.0, 0.04, 0.09):
        wm, wp = omega2(k[:, 0], k[:, 1], gamma=g, h=hh, potential=pot)
        rm, rp = kspace.omega2(k[:, 0], k[:, 1], g, hh, REF[pot])
        np.testing.assert_allclose(wp, rp, rtol=1e-12)
        np.testing.assert_allclose(wm, rm, rtol=0, atol=1e-12 * np.max(rp))


@pytest.mark.parametrize("gamma", [0.0, 0.05, 0.1])
@pytest.mark.parametrize("shape", [(6, 6), (6, 4)])
def test_lattice_spectrum_equals_real_space_hessian(gamma, shape):
    """The issue's independent check: the full 72 x 72 real-space Hessian."""
    Nx, Ny = shape
    H_rs = realspace.hessian(Nx, Ny, gamma, 0.05, REF["hertz"])
    ev = np.sort(np.linalg.eigvalsh(H_rs))
    wm, wp = lattice_spectrum(Nx, Ny, gamma=gamma, h=0.05)
    ours = np.sort(np.concatenate([[0.0, 0.0], wm, wp]))  # k = 0 gives the two zeros
    np.testing.assert_allclose(ours, ev, rtol=0, atol=1e-10)


def test_lattice_k_are_reciprocal_combinations():
    k = lattice_k(6, 4, 0.07, 0.05)
    assert k.shape == (23, 2)
    b = reciprocal_vectors(0.07, 0.05)
    from yieldphonon.numeric.lattice import primitive_vectors

    s = primitive_vectors(0.07, 0.05)
    np.testing.assert_allclose(b @ s.T, 2 * np.pi * np.eye(2), atol=1e-13)
    assert not np.any(np.all(k == 0, axis=1))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    kx=st.floats(-10, 10), ky=st.floats(-10, 10), g=st.floats(0.0, 0.11),
    n1=st.integers(-2, 2), n2=st.integers(-2, 2),
)
def test_invariants_even_and_periodic(kx, ky, g, n1, n2):
    wm, wp = omega2(kx, ky, gamma=g, h=0.05)
    wm2, wp2 = omega2(-kx, -ky, gamma=g, h=0.05)
    assert abs(wm - wm2) <= 1e-12 * wp and abs(wp - wp2) <= 1e-12 * wp
    G = n1 * reciprocal_vectors(g, 0.05)[0] + n2 * reciprocal_vectors(g, 0.05)[1]
    wm3, wp3 = omega2(kx + G[0], ky + G[1], gamma=g, h=0.05)
    assert abs(wm - wm3) <= 1e-10 * max(wp, 1e-12) and abs(wp - wp3) <= 1e-10 * max(wp, 1e-12)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(k=st.floats(1e-6, 8), t=st.floats(0, 2 * np.pi), n=st.integers(1, 5))
def test_sixty_degree_rotation_symmetry_at_gamma0(k, t, n):
    a = t + n * np.pi / 3
    w1 = omega2(k * np.cos(t), k * np.sin(t), gamma=0.0, h=0.05)
    w2 = omega2(k * np.cos(a), k * np.sin(a), gamma=0.0, h=0.05)
    assert abs(w1[0] - w2[0]) <= 1e-10 * w1[1] and abs(w1[1] - w2[1]) <= 1e-10 * w1[1]


@settings(max_examples=60, deadline=None, derandomize=True)
@given(kx=st.floats(-8, 8), ky=st.floats(-8, 8), frac=st.floats(0, 0.999))
def test_lambda_positive_semidefinite_below_gamma_c(kx, ky, frac):
    gc = gamma_c_continuum(0.05).gamma_c
    wm, wp = omega2(kx, ky, gamma=frac * gc, h=0.05)
    assert wm >= -1e-13 * max(wp, 1e-300) and wp >= 0


def test_spectrum_independent_of_lattice_basis():
    """Choosing s_2' = s_2 - s_1 as primitive vector leaves the lattice, hence the
    spectrum on it, unchanged: k on the basis {s1, s2 - s1} grid = k on {s1, s2}."""
    g, h = 0.06, 0.05
    from yieldphonon.numeric.lattice import primitive_vectors

    s = primitive_vectors(g, h)
    s_alt = np.array([s[0], s[1] - s[0]])
    b_alt = 2 * np.pi * np.linalg.inv(s_alt).T
    N = 8
    m1, m2 = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
    k_alt = np.outer(m1.ravel() / N, b_alt[0]) + np.outer(m2.ravel() / N, b_alt[1])
    k_alt = k_alt[1:]
    wa = np.sort(np.concatenate(omega2(k_alt[:, 0], k_alt[:, 1], gamma=g, h=h)))
    k = lattice_k(N, N, g, h)
    wb = np.sort(np.concatenate(omega2(k[:, 0], k[:, 1], gamma=g, h=h)))
    np.testing.assert_allclose(wa, wb, rtol=1e-11, atol=1e-13)


def test_eigenvectors_against_eigh(rng):
    k = rng.uniform(-5, 5, size=(100, 2))
    um, up = eigenvectors(k[:, 0], k[:, 1], gamma=0.05, h=0.05)
    L = kspace.dynamical_matrix(k[:, 0], k[:, 1], 0.05, 0.05, REF["hertz"])
    wm, wp = omega2(k[:, 0], k[:, 1], gamma=0.05, h=0.05)
    np.testing.assert_allclose(np.einsum("nab,nb->na", L, um), wm[:, None] * um, atol=1e-12)
    np.testing.assert_allclose(np.einsum("nab,nb->na", L, up), wp[:, None] * up, atol=1e-12)
    np.testing.assert_allclose(np.einsum("na,na->n", um, up), 0, atol=1e-12)


def test_past_yield_negative_and_signed_frequency():
    c = gamma_c_continuum(0.05)
    k = 1e-2
    wm, wp = omega2(k * np.cos(c.theta_c), k * np.sin(c.theta_c), gamma=c.gamma_c + 1e-3, h=0.05)
    assert wm < 0 < wp
    f = frequency([wm, 4.0])
    assert f[0] == -np.sqrt(-wm) and f[1] == 2.0
    assert np.isfinite(relative_error_bound(wm, wp))


def test_condition_estimate_grows_near_yield():
    c = gamma_c_continuum(0.05)
    bounds = []
    for dg in (1e-2, 1e-6, 1e-10):
        wm, wp = omega2(1e-3 * np.cos(c.theta_c), 1e-3 * np.sin(c.theta_c), gamma=c.gamma_c - dg, h=0.05)
        bounds.append(relative_error_bound(wm, wp))
    assert bounds[0] < bounds[1] < bounds[2]


def test_no_nan_at_k0_and_zone_corner():
    wm, wp = omega2(np.array([0.0, 4 * np.pi / (3 * 0.95)]), 0.0, gamma=0.0, h=0.05)
    assert np.isfinite(wm).all() and np.isfinite(wp).all()
    assert wm[0] == 0 and wp[0] == 0


@pytest.mark.parametrize("kw,match", [
    ({"h": 0.0}, "h"), ({"h": 1.0}, "h"), ({"h": float("nan")}, "h"), ({"gamma": float("inf")}, "gamma"),
    ({"potential": "nope"}, "potential"),
])
def test_bad_input(kw, match):
    args = {"gamma": 0.0, "h": 0.05, **kw}
    with pytest.raises(ParameterError, match=match):
        omega2(0.1, 0.2, **args)


def test_wca_spacing_beyond_cutoff_is_rejected():
    with pytest.raises(ParameterError, match="cutoff"):
        omega2(0.1, 0.2, gamma=0.0, h=-0.2, potential="wca")


def test_total_contact_loss_raises():
    """Bond 1 never stretches under shear, so valid input keeps a contact; the
    guard itself is tested on a spacing beyond contact (h < 0 for Hertz)."""
    from yieldphonon.numeric._checks import check_contacts

    with pytest.raises(ParameterError, match="contact"):
        check_contacts(load("hertz"), 0.0, -0.01)
    check_contacts(load("hertz"), 0.5, 0.05)  # bonds 2 and 3 open, bond 1 holds
