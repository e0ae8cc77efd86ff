"""Rung 3/4: yield strains, stress and the soft mode against independent references."""

import mpmath as mp
import numpy as np
import pytest
from reference import kspace, realspace
from scipy.optimize import brentq

from yieldphonon.errors import ParameterError
from yieldphonon.numeric import (
    gamma_c_continuum,
    gamma_c_lattice,
    inset_scaling,
    min_omega2,
    sigma,
    sigma_xy,
    soft_mode_at_yield,
)

HERTZ = kspace.pot_hertz()


def _ref_min_eig(gamma, N=6, h=0.05):
    ev = np.linalg.eigvalsh(realspace.hessian(N, N, gamma, h, HERTZ))
    return np.sort(ev)[2]  # skip the two translations


def test_lattice_gamma_c_matches_real_space_hessian():
    y = gamma_c_lattice(0.05, 6)
    ref = brentq(_ref_min_eig, 0.10, 0.112, xtol=1e-14)
    assert abs(y.gamma_c - ref) < 1e-11
    assert abs(min_omega2(6, 6, y.gamma_c, 0.05)) < 1e-14
    assert min_omega2(6, 6, y.gamma_c - 1e-6, 0.05) > 0 > min_omega2(6, 6, y.gamma_c + 1e-6, 0.05)


def test_soft_wave_vectors_are_the_zero_modes():
    y = gamma_c_lattice(0.05, 6)
    wm, wp = kspace.omega2(y.k_soft[:, 0], y.k_soft[:, 1], y.gamma_c, 0.05, HERTZ)
    assert np.all(np.abs(wm) < 1e-12 * wp)
    np.testing.assert_allclose(y.theta_soft, np.pi / 2, atol=1e-12)  # multimode softening along b_2


def test_inset_exponent_is_one():
    out = inset_scaling(0.05, 6)
    assert abs(out["exponent"] - 1) < 0.01
    assert np.all(np.diff(out["min_omega2"]) > 0)


@pytest.mark.parametrize("hv", ["1e-4", "1e-3", "0.01", "0.05", "0.2"])
def test_continuum_float64_against_30_digit_root(hv):
    from yieldphonon.symbolic.root import yield_point

    r = yield_point(hv, digits=30)
    c = gamma_c_continuum(float(hv))
    assert abs(c.gamma_c - float(r.gamma_c)) <= 2e-13 * abs(float(r.gamma_c)) + 1e-17
    assert abs(c.theta_c - float(r.theta_c)) <= 1e-11


def test_continuum_precise_path_uses_mpmath_kernels_to_30_digits():
    from yieldphonon.symbolic.root import yield_point

    c = gamma_c_continuum(0.05, precise=True, digits=30)
    r = yield_point(mp.mpf(0.05), digits=30)  # the same (binary) h as the float 0.05
    with mp.workdps(40):
        assert abs(c.precise[0] - mp.mpf(r.gamma_c)) < mp.mpf(10) ** -28
        assert abs(c.precise[1] - mp.mpf(r.theta_c)) < mp.mpf(10) ** -28


def test_lattice_yield_is_above_continuum():
    assert gamma_c_lattice(0.05, 6).gamma_c > gamma_c_continuum(0.05).gamma_c


def test_wca_yields_in_both_limits():
    c = gamma_c_continuum(potential="wca")
    y = gamma_c_lattice(None, 6, potential="wca")
    assert 0 < c.gamma_c < y.gamma_c < 0.3


def test_hooke_has_no_smooth_continuum_yield():
    with pytest.raises(ParameterError):
        gamma_c_continuum(0.05, potential="hooke")


@pytest.mark.parametrize("g", [0.0, 0.01, 0.05, 0.1])
def test_stress_against_reference(g):
    ref = kspace.sigma(g, 0.05, HERTZ)
    np.testing.assert_allclose(sigma(g, 0.05), ref, rtol=1e-13, atol=1e-17)
    rs = realspace.virial_stress(6, 6, g, 0.05, HERTZ)
    assert abs(sigma_xy(g, 0.05) - rs[0, 1]) < 1e-14
    if g > 0:
        assert sigma_xy(g, 0.05) > 0


def test_stress_broadcasts():
    s = sigma_xy(np.array([0.0, 0.01, 0.02]), 0.05)
    assert s.shape == (3,) and s[0] == pytest.approx(0, abs=1e-18) and s[1] < s[2]


def test_soft_mode_is_a_plane_wave_eigenmode_of_the_full_hessian():
    mode = soft_mode_at_yield(0.05, 6)
    H = realspace.hessian(6, 6, mode.gamma, 0.05, HERTZ)
    pos = realspace.positions(6, 6, mode.gamma, 0.05)
    np.testing.assert_allclose(pos, mode.positions, atol=1e-12)
    u = mode.displacement.ravel()
    assert np.linalg.norm(H @ u - mode.omega2 * u) < 1e-10 * np.linalg.norm(u)
    assert abs(mode.omega2) < 1e-12
    # plane-wave character: every particle moves along the same polarisation,
    # with amplitude cos(k . R_p)
    U = mode.polarisation
    np.testing.assert_allclose(mode.displacement, np.outer(np.cos(pos @ mode.k), U), atol=1e-14)


@pytest.mark.parametrize("kw,match", [({"Nx": 0}, "Nx"), ({"Nx": 2.5}, "Nx"), ({"h": 1.2}, "h"), ({"Ny": -1}, "Ny")])
def test_lattice_bad_input(kw, match):
    args = {"h": 0.05, "Nx": 6, **kw}
    with pytest.raises(ParameterError, match=match):
        gamma_c_lattice(**args)


def test_wca_eigenmode_uses_the_wca_spacing():
    from yieldphonon.numeric import lattice_positions
    from yieldphonon.numeric.kernels import load

    mode = soft_mode_at_yield(None, 6, potential="wca")
    h = load("wca").DEFAULT_H
    np.testing.assert_allclose(mode.positions, lattice_positions(6, 6, mode.gamma, h), atol=1e-14)
    assert abs(mode.positions[1, 0] - (1 - h)) < 1e-14  # spacing 2^(1/6) - 0.1, not d


def test_large_lattice_yield_in_bounded_memory():
    """Beyond SMALL_LATTICE k-points the blocked path is used; it agrees with the scan."""
    from yieldphonon.numeric import yielding

    y = gamma_c_lattice(0.05, 250)  # 62500 k-points: blocked path
    assert 250 * 250 > yielding.SMALL_LATTICE
    assert abs(min_omega2(250, 250, y.gamma_c, 0.05)) < 1e-12
    assert min_omega2(250, 250, y.gamma_c - 1e-7, 0.05) > 0 > min_omega2(250, 250, y.gamma_c + 1e-7, 0.05)
    c = gamma_c_continuum(0.05).gamma_c
    assert c < y.gamma_c < gamma_c_lattice(0.05, 6).gamma_c
