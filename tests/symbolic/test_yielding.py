"""Rung 1 and 4: the h-series equal the paper's printed values exactly, and
agree with the 30-digit root solve with the right order of the residual."""

import mpmath as mp
import numpy as np
import pytest
import sympy as sp

from yieldphonon.errors import ParameterError
from yieldphonon.symbolic import asymptotics
from yieldphonon.symbolic.cache import cached_yield_series
from yieldphonon.symbolic.root import yield_point
from yieldphonon.symbolic.symbols import d, dgamma, h, k, kappa, m, omega
from yieldphonon.symbolic.yielding import yield_series

s2, s3, s6 = sp.sqrt(2), sp.sqrt(3), sp.sqrt(6)
G14, G34 = sp.gamma(sp.Rational(1, 4)), sp.gamma(sp.Rational(3, 4))

# The paper's printed values (End Matter), typed in only here, as references.
PAPER = {
    "gamma_c": 4 / s3 * h - 2 / s3 * h**2 - 752 * s3 / 243 * h**3 - (11128 * s3 + 65536 * s6) / 2187 * h**4,
    "theta_c": sp.pi / 2 + 16 * s3 / (9 * s2) * h + (128 * s3 - 242 * s6) / 81 * h**2,
    "dgamma_Omega2": -sp.sqrt(sp.Rational(3, 2)) * sp.Rational(243, 4096) * kappa * d ** sp.Rational(5, 2) / (m * h ** sp.Rational(3, 2)),
    "dtheta2_Omega2": sp.Rational(9, 4) * kappa * d ** sp.Rational(5, 2) * sp.sqrt(h) / m,
    "Omega4": kappa * d ** sp.Rational(9, 2) * h ** sp.Rational(5, 2) / m,
    "vdos_prefactor": s3 * G14 / (12 * s2 * sp.pi ** sp.Rational(3, 2) * G34)
    * (m / kappa) ** sp.Rational(3, 4) * d ** sp.Rational(-3, 8) * h ** sp.Rational(-7, 8),
}


@pytest.fixture(scope="module")
def paper_order():
    return yield_series("hertz", order=1)


@pytest.fixture(scope="module")
def default_order():
    return cached_yield_series("hertz", 2)


@pytest.mark.parametrize("name", list(PAPER))
def test_series_equal_paper_exactly(paper_order, name):
    derived = paper_order.expr(name)
    assert sp.simplify(derived - PAPER[name]) == 0


def test_default_order_extends_paper_order(paper_order, default_order):
    for name, terms in paper_order.series.items():
        longer = default_order.series[name]
        assert len(longer) == len(terms) + 1, name
        for a, b in zip(terms, longer):
            assert a.power == b.power and sp.simplify(a.coefficient - b.coefficient) == 0
    assert default_order.series["gamma_c"][-1].power == 5
    assert default_order.series["theta_c"][-1].power == 3


def test_scaled_dispersion_equals_eqmain_scaled_omega(paper_order):
    sc = asymptotics.scaled_dispersion(paper_order)
    x = sc["x_symbol"]
    c = sp.sqrt(sp.Rational(3, 2)) * sp.Rational(243, 4096)
    paper_omega = sp.sqrt(c * kappa * d ** sp.Rational(5, 2) / (m * h ** sp.Rational(3, 2)) * dgamma * k**2 + kappa * d ** sp.Rational(9, 2) * h ** sp.Rational(5, 2) / m * k**4)
    assert sp.simplify(sc["omega"] - paper_omega) == 0
    # eqmain:scaled_omega, last line
    paper_scaled = sp.sqrt(kappa * sp.sqrt(d) / m) * dgamma / h ** sp.Rational(11, 4) * (k * d * h**2 / sp.sqrt(dgamma)) * sp.sqrt(c + (k * d * h**2 / sp.sqrt(dgamma)) ** 2)
    assert sp.simplify(sc["omega"] - paper_scaled) == 0
    assert sp.simplify(sc["x"] - k * d * h**2 / sp.sqrt(dgamma)) == 0
    assert sp.simplify(sc["l_c"] - h**2 * d / sp.sqrt(dgamma)) == 0
    # with m = d = kappa = 1 the collapsed curve is F(x) = x sqrt(c + x^2)
    F = sc["F"].subs({m: 1, d: 1, kappa: 1})
    assert sp.simplify(F - x * sp.sqrt(c + x**2)) == 0


def test_area_and_vdos(paper_order):
    C1, C2, C3 = sp.symbols("C1 C2 C3", positive=True)
    paper_S = 2 * sp.sqrt(sp.pi) * G14 / (3 * G34) * C3 ** sp.Rational(3, 2) / (C1 * C2)
    assert sp.simplify(sp.gammasimp(asymptotics.area_expr(C1, C2, C3) - paper_S)) == 0
    # S(omega) printed in the End Matter, from the leading coefficients
    c1 = sp.sqrt(paper_order.leading("dtheta2_Omega2").coefficient * h ** paper_order.leading("dtheta2_Omega2").power / 2)
    c2 = (paper_order.leading("Omega4").coefficient * h ** paper_order.leading("Omega4").power) ** sp.Rational(1, 4)
    S = asymptotics.area_expr(c1, c2, omega)
    paper = 4 * sp.sqrt(2 * sp.pi) * G14 / (9 * G34) * (m / kappa) ** sp.Rational(3, 4) * d ** sp.Rational(-19, 8) * h ** sp.Rational(-7, 8) * omega ** sp.Rational(3, 2)
    assert sp.simplify(sp.powsimp(S / paper, force=True)) == 1
    assert sp.simplify(asymptotics.vdos_expr(paper_order) - PAPER["vdos_prefactor"] * sp.sqrt(omega)) == 0


def _eval_series(terms, hval, dps=50):
    with mp.workdps(dps):
        return sum(mp.mpf(sp.N(t.coefficient.subs({d: 1, m: 1, kappa: 1}), dps)) * mp.mpf(hval) ** mp.mpf(sp.N(t.power, dps)) for t in terms)


HS = ["1e-4", "2e-4", "5e-4", "1e-3", "2e-3", "5e-3", "1e-2", "2e-2", "5e-2"]


@pytest.fixture(scope="module")
def roots():
    return {hv: yield_point(hv, digits=30) for hv in HS}


def _slope(hs, errs):
    return np.polyfit(np.log([float(x) for x in hs]), np.log(errs), 1)[0]


def test_roots_are_minima_of_det(roots):
    assert all(r.det_min_ok for r in roots.values())


def test_gamma_c_residual_falls_as_h5(paper_order, roots):
    errs = [abs(float(_eval_series(paper_order.series["gamma_c"], hv) - roots[hv].gamma_c)) for hv in HS]
    assert abs(_slope(HS, errs) - 5) < 0.1


def test_gamma_c_residual_of_default_order_falls_as_h6(default_order, roots):
    errs = [abs(float(_eval_series(default_order.series["gamma_c"], hv) - roots[hv].gamma_c)) for hv in HS[:7]]
    assert abs(_slope(HS[:7], errs) - 6) < 0.15


def test_theta_c_residual_falls_as_h3(paper_order, default_order, roots):
    """Over [1e-4, 1e-2]: the next two terms, t_3 h^3 (t_3 ~ 4.0) and t_4 h^4 (t_4 ~ -110),
    cancel near h ~ 0.04, so the residual is not a power law up to 0.05 (see the
    closing note of the series issue); the order-2 residual falls as h^4."""
    hs = HS[:7]
    errs = [abs(float(_eval_series(paper_order.series["theta_c"], hv) - roots[hv].theta_c)) for hv in hs]
    assert abs(_slope(hs, errs) - 3) < 0.1
    errs2 = [abs(float(_eval_series(default_order.series["theta_c"], hv) - roots[hv].theta_c)) for hv in hs]
    assert abs(_slope(hs, errs2) - 4) < 0.15


def test_root_to_30_digits_is_self_consistent():
    a = yield_point("0.05", digits=30)
    b = yield_point("0.05", digits=40)
    with mp.workdps(40):
        assert abs(a.gamma_c - b.gamma_c) < mp.mpf(10) ** -30
        assert abs(a.theta_c - b.theta_c) < mp.mpf(10) ** -30


def test_power_law_alpha_2_series_matches_root():
    ys = yield_series("powerlaw:2", order=1)
    lead = ys.series["gamma_c"]
    assert lead[0].power == 1
    hs = ["1e-3", "2e-3", "5e-3", "1e-2"]
    errs = []
    for hv in hs:
        r = yield_point(hv, potential="powerlaw:2", digits=25)
        errs.append(abs(float(_eval_series(lead, hv) - r.gamma_c)))
    # alpha = 2: xi_2 = h^2 u, gamma_c to h^{1 + beta + 1} = h^3 -> residual h^4
    assert lead[-1].power == 3
    assert abs(_slope(hs, errs) - 4) < 0.2


@pytest.mark.parametrize("bad", [0, -1, 1.5, "x", 0.5])
def test_bad_order(bad):
    with pytest.raises(ParameterError, match="order"):
        yield_series("hertz", order=bad)


@pytest.mark.parametrize("pot", ["wca", "hooke", "nonsense", "powerlaw:0.5"])
def test_series_reject_unsuitable_potentials(pot):
    with pytest.raises(ParameterError, match="potential"):
        yield_series(pot, order=1)


@pytest.mark.parametrize("hv", [0, 1, -0.1, 1.2, float("nan"), float("inf")])
def test_root_rejects_bad_h(hv):
    with pytest.raises(ParameterError, match="h"):
        yield_point(hv)


@pytest.mark.parametrize("alpha,hs,slope", [
    ("3", ["1e-4", "4e-4", "1.6e-3", "6.4e-3"], 2.5),  # D = 2: gamma_c to h^2, next term h^{5/2}
    pytest.param("5/2", ["1e-6", "1e-5", "1e-4", "1e-3"], 7 / 3, marks=pytest.mark.slow),  # D = 3
])
def test_power_law_fractional_series_match_root(alpha, hs, slope):
    """Non-integer beta = 1/(alpha - 1): the series run in h^{1/D}."""
    ys = yield_series(f"powerlaw:{alpha}", order=1)
    errs = []
    for hv in hs:
        r = yield_point(hv, potential=f"powerlaw:{alpha}", digits=25)
        errs.append(abs(float(_eval_series(ys.series["gamma_c"], hv) - r.gamma_c)))
    assert abs(_slope(hs, errs) - slope) < 0.15


def test_root_rejects_a_spacing_without_contact():
    from yieldphonon.symbolic.potential import custom

    far = custom("far", "kappa*(d - r)**2/2", "d", spacing="6*d/5")
    with pytest.raises(ParameterError, match="no contact"):
        yield_point("0.05", potential=far)
