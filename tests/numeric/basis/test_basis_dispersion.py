"""Dispersion near yield for crystals with a basis (issue 21, item 6): map, angle, line and collapse of the
relaxed crystal, Delta_gamma below its relaxed long-wave strain, and what is refused.

References: a 1-site BasisModel is the Bravais crystal, so its arrays must be the Bravais Model's; for hcp the
map is checked against the eigenvalues of the relaxed D(k) assembled directly, the line along u_c against
sqrt(A Delta_gamma k^2 + B k^4) (A, B of the relaxed crystal) with an error that shrinks with Delta_gamma, and
the strains against gamma_c - s Delta_gamma with gamma_c the relaxed long-wave criterion's.
"""

import contextlib
import io
import json
import math

import numpy as np
import pytest

pytest.importorskip("scipy")

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.model import BasisModel
from yieldphonon.numeric import dispersion as D
from yieldphonon.numeric.basis.criteria import basis_stability
from yieldphonon.numeric.basis.dynmat import dynamical_matrix
from yieldphonon.numeric.basis.nearyield import basis_near_yield
from yieldphonon.numeric.basis.relax import relaxed_state
from yieldphonon.numeric.eigenmode import eigenmode
from yieldphonon.numeric.strain import resolve_strain

BASAL = "x=[2-1-10],y=[0001]"  # hcp Hertz h = 0.05: the relaxed long-wave criterion fails first (both senses)
H = 0.05


def hcp(sense="positive"):
    return BasisModel("hcp", "hertz", h=H, orientation=BASAL, sense=sense)


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("YIELDPHONON_CACHE", str(tmp_path / "cache"))


def _cli(*argv):
    from yieldphonon.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse's own refusals (exit 2, one line)
            code = exc.code
    return code, out.getvalue(), err.getvalue()


# ---------------------------------------------------------------- (a) a 1-site basis is the Bravais crystal
@pytest.mark.parametrize("lattice, kw", [("triangular", {"potential": "wca"}),
                                         ("fcc", {"potential": "hertz", "h": H, "orientation": "x=[1-10],y=[111]"})])
def test_a_one_site_basis_gives_the_bravais_arrays(lattice, kw):
    m, mb = yp.Model(lattice, **kw), BasisModel(lattice, **kw)
    gc, gb = yp.continuum_yield(m).gamma_c, basis_stability(mb).long_wave.gamma
    assert gb == pytest.approx(gc, rel=1e-14)  # the same long-wave root, to rounding
    a, b = D.dispersion_map(m, gamma=[0.0, 0.05], n=15), D.dispersion_map(mb, gamma=[0.0, 0.05], n=15)
    assert np.allclose(a.plane, b.plane, rtol=0, atol=1e-12)
    assert np.allclose(a.omega_minus, b.omega_minus, rtol=1e-12, atol=1e-14, equal_nan=True)
    assert all(np.allclose(za, zb, rtol=1e-12, atol=1e-12) for za, zb in zip(a.zone, b.zone))
    a, b = D.angular(m, gamma=0.05, k=(0.01, 0.3)), D.angular(mb, gamma=0.05, k=(0.01, 0.3))
    assert np.allclose(a.omega_over_k, b.omega_over_k, rtol=1e-12, atol=1e-14)
    assert (a.theta_c is None and b.theta_c is None) or b.theta_c == pytest.approx(a.theta_c, abs=1e-12)
    k = np.logspace(-3, 0, 9)
    a, b = D.along_soft_direction(m, k=k, gamma=0.05), D.along_soft_direction(mb, k=k, gamma=0.05)
    assert np.allclose(a.direction, b.direction, rtol=0, atol=1e-12)
    assert np.allclose(a.omega_minus, b.omega_minus, rtol=1e-11, atol=0)
    # from Delta_gamma: the strains differ by the ulps of gamma_c, i.e. 1e-16 / Delta_gamma relative
    a, b = D.collapse(m, dgammas=(1e-3, 1e-5), x=np.logspace(-1, 2, 12)), D.collapse(mb, dgammas=(1e-3, 1e-5),
                                                                                      x=np.logspace(-1, 2, 12))
    assert b.powers == a.powers == (0.0, 0.0) and set(b.curves) == set(a.curves) == {"exact"}
    assert np.allclose(a.dgamma, b.dgamma, rtol=1e-12, atol=0)
    assert np.allclose(a.y, b.y, rtol=1e-9, atol=0, equal_nan=True)
    assert np.allclose(a.curves["exact"], b.curves["exact"], rtol=1e-8)  # B exact, A by central differences
    assert np.allclose(a.l_c, b.l_c, rtol=1e-8)


# ---------------------------------------------------------------- (b) hcp against the relaxed D(k) and the law
def test_hcp_map_is_the_lowest_eigenvalue_of_the_relaxed_dynamical_matrix():
    m = hcp()
    r = D.dispersion_map(m, dgamma=1e-4, n=7)
    lw = basis_stability(m).long_wave
    E = r.plane
    assert np.allclose(E.T @ E, np.eye(2), atol=1e-12)
    assert abs(abs(E[:, 0] @ np.array(lw.soft_direction)) - 1) < 1e-12  # e_1 = u_c
    st = relaxed_state(m, r.strains[0].gamma)
    K = r.s1[None, :, None] * E[:, 0] + r.s2[:, None, None] * E[:, 1]
    w2 = np.linalg.eigvalsh(dynamical_matrix(st, K))[..., 0]
    ref = np.sign(w2) * np.sqrt(np.abs(w2))
    ref[3, 3] = np.nan  # k = 0
    assert np.allclose(r.omega_minus[0], ref, rtol=1e-12, atol=1e-13, equal_nan=True)
    assert len(r.zone[0]) >= 4


def test_hcp_line_along_u_c_approaches_the_near_yield_law():
    m = hcp()
    ny = basis_near_yield(m)
    x = np.array([1.0, 2.0, 3.0])
    errs = []
    for dg in (1e-4, 1e-6):
        k = x * math.sqrt(dg)
        r = D.along_soft_direction(m, k=k, dgamma=dg)
        assert np.allclose(r.direction, ny.u_c, atol=1e-14)
        law = np.sqrt(ny.A * dg * k**2 + ny.B * k**4)
        errs.append(float(np.max(np.abs(r.omega_minus[0] / law - 1))))
    assert errs[0] < 0.05 and errs[1] < errs[0] / 20, errs  # ~1.6e-2 and ~1.6e-4: O(Delta_gamma)
    c = D.collapse(m, dgammas=(1e-5, 1e-6))
    assert c.powers == (0.0, 0.0) and list(c.curves) == ["exact"]
    assert np.all(c.deviation["exact"] < 0.02), c.deviation  # k up to k_max = 0.2: the k^6 terms
    assert np.allclose(c.l_c, np.sqrt(ny.B / (ny.A * c.dgamma)))
    with pytest.raises(ParameterError) as e:
        D.along_soft_direction(m, k=[0.1], gamma=0.05, precise=True)
    assert e.value.name == "precise"


def test_omega_below_the_rounding_of_d_of_k_is_nan_and_said():
    """D(k) of a basis rounds omega^2 to about eps omega_max^2 (absolute): a value within 400 eps omega_max^2 is NaN
    with a warning, and every value kept is the direct eigenvalue to 1 %; a Bravais crystal keeps its exact small-k
    form (nothing masked)."""
    m = hcp()
    k = np.logspace(-9, -1, 17)
    r = D.along_soft_direction(m, k=k, gamma=0.05)
    w = r.omega_minus[0]
    lost = np.isnan(w)
    assert lost[0] and not lost[-1] and lost.sum() == int(r.strains[0].warnings[0].split()[0])
    assert "rounding" in r.strains[0].warnings[0]
    slope = w[~lost][-4] ** 2 / k[~lost][-4] ** 2  # omega^2 / k^2 at k ~ 1e-3: the long-wave limit
    assert np.allclose(w[~lost] ** 2 / k[~lost] ** 2, slope, rtol=0.02)
    c = D.collapse(m, dgammas=(1e-10,))
    assert c.warnings and np.isnan(c.y).any() and np.all(c.deviation["exact"] < 0.02), c.deviation
    b = D.along_soft_direction(yp.Model("triangular", "hertz", h=H), k=k, gamma=0.05)
    assert not np.isnan(b.omega_minus).any() and not b.strains[0].warnings


# ---------------------------------------------------------------- (c) Delta_gamma below the relaxed strain
@pytest.mark.parametrize("sense", ["positive", "negative"])
def test_dgamma_is_measured_from_the_relaxed_long_wave_strain(sense):
    m = hcp(sense)
    r = basis_stability(m)
    assert r.first == "long-wave"
    gc, s = r.long_wave.gamma, m.sense
    for dg in (1e-3, 1e-7):
        st = resolve_strain(m, dgamma=dg)
        assert st.gamma == gc - s * dg and st.gamma_c == gc and st.reference == "continuum"
        assert abs(st.dgamma - dg) <= st.abs_error < 1e-13 and not st.warnings
    past = resolve_strain(m, gamma=gc + s * 1e-6)
    assert past.dgamma == pytest.approx(-1e-6, rel=1e-6) and "long-wave" in past.warnings[0]
    assert not resolve_strain(m, gamma=gc - s * 1e-6).warnings
    lat = resolve_strain(m, dgamma=1e-4, reference="lattice", cells=6)
    assert lat.gamma == r.lattice.gamma - s * 1e-4 and lat.reference == "lattice"


def test_past_yield_uses_the_first_instability_of_a_basis():
    sq = BasisModel("square-ab", "hertz", h=H)
    r = basis_stability(sq)
    assert r.first == "optical-gamma" and r.long_wave.gamma is None
    g = 0.5 * (r.lattice.gamma + r.optical.gamma)  # past the 6 x 6 crystal's yield, before the shuffle
    assert not resolve_strain(sq, gamma=g).warnings
    assert "optical-gamma" in resolve_strain(sq, gamma=r.optical.gamma * (1 + 1e-6)).warnings[0]
    assert "past" in resolve_strain(sq, gamma=g, reference="lattice", cells=6).warnings[0]
    st = resolve_strain(sq, dgamma=1e-3, reference="lattice", cells=6)  # the periodic crystal's own yield
    assert st.gamma == r.lattice.gamma - 1e-3


# ---------------------------------------------------------------- (d) refusals
def test_refusals():
    sq = BasisModel("square-ab", "hertz", h=H)
    with pytest.raises(ParameterError) as e:
        D.along_soft_direction(sq, dgamma=1e-4)
    assert e.value.name == "dgamma" and "optical-gamma" in e.value.message and "0.1017528" in e.value.message
    assert "give gamma" in e.value.message
    m = hcp()
    for bad in (0.5, math.nan, -1e-3, math.inf):
        with pytest.raises(ParameterError) as e:
            D.dispersion_map(m, dgamma=bad, n=3)
        assert e.value.name == "dgamma"
    with pytest.raises(ParameterError):
        resolve_strain(m, dgamma=1e-4, reference="lattice", cells=[[2, 0, 0], [0, 2, 0], [0, 0, 2]])
    with pytest.raises(ParameterError) as e:
        eigenmode(m, 2, [0.1, 0, 0], gamma=0.0, branch=6)  # n_sites d = 6 branches: 0..5
    assert e.value.name == "branch"


HCP = ("--lattice", "hcp", "--h", "0.05", "--orientation", BASAL)


@pytest.mark.parametrize("argv, flag, words", [
    (("dispersion", "line", "--lattice", "square-ab", "--h", "0.05", "--dgamma", "1e-4"), "--dgamma",
     "optical-gamma"),
    (("vdos", "--lattice", "square-ab", "--h", "0.05", "--dgamma", "1e-4", "--N", "4"), "--dgamma", "optical-gamma"),
    (("dispersion", "map", *HCP, "--dgamma", "nan"), "--dgamma", "finite"),
    (("dispersion", "line", *HCP, "--dgamma", "0.5"), "--dgamma", "at most"),
    (("dispersion", "map", *HCP, "--gamma", "0", "--n", "100000"), "--n", ""),
    (("dispersion", "mode", *HCP, "--gamma", "0", "--cells", "2", "--k", "0.1,0,0", "--branch", "6"), "--branch",
     "[0, 5]"),
    (("vdos", *HCP, "--dgamma", "0", "--N", "4"), "--dgamma", "adaptive"),
])
def test_cli_refusals_are_one_line_exit_2(argv, flag, words):
    code, _out, err = _cli(*argv)
    assert code == 2 and flag in err and words in err and len(err.strip().splitlines()) == 1, err


def test_cli_line_collapse_and_vdos_of_hcp_from_dgamma():
    m = hcp()
    gc = basis_stability(m).long_wave.gamma
    code, out, err = _cli("dispersion", "line", *HCP, "--dgamma", "1e-4,1e-6", "--k", "0.001,0.01", "--json")
    assert code == 0, err
    d = json.loads(out)
    r = D.along_soft_direction(m, k=[0.001, 0.01], dgamma=[1e-4, 1e-6])
    assert np.array_equal(d["omega_minus"], r.omega_minus) and d["gamma"] == [gc - 1e-4, gc - 1e-6]
    code, out, err = _cli("dispersion", "collapse", *HCP, "--dgammas", "1e-5", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["powers"] == [0.0, 0.0] and list(d["deviation"]) == ["exact"] and d["deviation"]["exact"][0] < 0.02
    code, out, err = _cli("vdos", *HCP, "--dgamma", "1e-4", "--N", "4", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["gamma"] == gc - 1e-4 and d["dgamma"] == pytest.approx(1e-4, rel=1e-12)
    assert d["modes"] == 6 * 4**3 - 3 and d["law"] is not None
