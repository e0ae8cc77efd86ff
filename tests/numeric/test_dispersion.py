"""Dispersion near yield (Figs. 3a-c, 4): references, Delta_gamma, the collapse three ways."""

import numpy as np
import pytest

from reference import kspace
from yieldphonon.numeric import dispersion as D
from yieldphonon.numeric.yielding import gamma_c_continuum

H = 0.05


def test_lattice_matches_continuum_on_lattice_k():
    r = D.lattice_dispersion(12, 9, H, dgamma=1e-3)
    k = r["k"]
    wm, wp = kspace.omega2(k[:, 0], k[:, 1], r["gamma"], H, kspace.pot_hertz())
    np.testing.assert_allclose(r["omega_minus"], np.sign(wm) * np.sqrt(np.abs(wm)), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r["omega_plus"], np.sqrt(wp), rtol=1e-12)
    line = D.along_theta_c(H, k=np.hypot(k[:5, 0], k[:5, 1]), gamma=[r["gamma"]], theta=0.3)
    assert line["omega_minus"].shape == (1, 5)


def test_map_and_angle_against_reference(rng):
    m = D.dispersion_map(H, gamma=[0.0], dgamma=None, n=9, kmax=3.0)
    KX, KY = np.meshgrid(m.kx, m.ky, indexing="xy")
    wm, _ = kspace.omega2(KX, KY, 0.0, H, kspace.pot_hertz())
    ok = ~((KX == 0) & (KY == 0))
    np.testing.assert_allclose(m.omega_minus[0][ok], np.sqrt(wm[ok]), rtol=1e-10)
    a = D.angular(H, dgamma=[1e-8], k=[0.05])
    th = a["theta"][np.argmin(a["omega_over_k"][0, 0])]
    assert th == pytest.approx(a["theta_c"], abs=0.02)


def test_dgamma_realised_and_precise():
    gc = gamma_c_continuum(H).gamma_c
    r = D.along_theta_c(H, k=[1e-3, 1e-2], dgamma=[1e-12])
    assert r["dgamma"][0] == gc - r["gamma"][0]
    assert abs(r["dgamma"][0] / 1e-12 - 1) < 1e-4
    p = D.along_theta_c(H, k=[1e-3, 1e-2], dgamma=[1e-12], precise=True)
    est = D.dgamma_error_estimate(H, 1e-12)
    rel = np.abs(r["omega_minus"] / p["omega_minus"] - 1)
    assert np.all(rel < est["rounding"] + est["gamma_c"] + est["kernel"])


def test_collapse_three_ways():
    c = D.collapse(hs=(0.05, 0.1), dgammas=(1e-6, 1e-7, 1e-8), x=np.logspace(-1.5, 0.5, 30))
    for h in (0.05, 0.1):
        sel = c.h == h
        ex = c.deviation["exact"][sel]
        assert ex[2] < ex[1] < ex[0]  # falls as Delta_gamma -> 0
        for i in range(3):
            assert c.deviation["exact"][sel][i] <= c.deviation["next"][sel][i] <= c.deviation["leading"][sel][i]
    assert c.deviation["exact"][(c.h == 0.1)][-1] < 1e-3
    np.testing.assert_allclose(c.l_c, c.h**2 / np.sqrt(c.dgamma))
    assert D.scaled_omega(1.0) == pytest.approx(np.sqrt(D.C_SCALED + 1))


def test_exact_coefficients_approach_series():
    # A h^{3/2} -> sqrt(3/2) 243/4096 and B h^{-5/2} -> 1 as h -> 0, faster with two terms
    for h in (0.005, 0.01):
        A, B = D.coefficients(h, "exact")
        An, Bn = D.coefficients(h, "next")
        Al, Bl = D.coefficients(h, "leading")
        assert abs(An / A - 1) < abs(Al / A - 1) < 0.1
        assert abs(Bn / B - 1) < abs(Bl / B - 1) < 0.1


def test_cli_dispersion(tmp_path):
    from yieldphonon import cli
    from yieldphonon.errors import ParameterError

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    if "dispersion" not in sub.choices:
        from yieldphonon.numeric.cli_spectra import add_parsers

        add_parsers(sub, cli._finite_float, cli._int)
    out = tmp_path / "c.npz"
    args = parser.parse_args(["dispersion", "collapse", "--hs", "0.05", "--dgammas", "1e-8", "--out", str(out), "--json"])
    assert args.func(args) == 0
    assert "deviation_exact" in np.load(out).files
    args = parser.parse_args(["dispersion", "line", "--h", "0.05"])
    with pytest.raises(ParameterError, match="--gamma"):
        args.func(args)


def test_dgamma_from_the_lattice_reference():
    """reference="lattice" measures Delta_gamma from the Nx x Ny lattice's own gamma_c."""
    from yieldphonon.numeric import gamma_c_lattice
    from yieldphonon.numeric.dispersion import along_theta_c

    gl = gamma_c_lattice(0.05, 6).gamma_c
    out = along_theta_c(0.05, dgamma=1e-4, k=[0.01, 0.1], reference="lattice", Nx=6, Ny=6)
    g = np.atleast_1d(out["gamma"])[0]
    assert abs((gl - g) - 1e-4) < 1e-15
