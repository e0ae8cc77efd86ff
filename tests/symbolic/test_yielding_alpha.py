"""Symbolic contact exponent: the leading terms for any alpha > 1, checked
against the paper (alpha = 3/2) and against the numeric-alpha series."""

import pytest
import sympy as sp

from yieldphonon.symbolic.symbols import alpha, d, kappa, m
from yieldphonon.symbolic.yielding import yield_series
from yieldphonon.symbolic.yielding_alpha import leading_terms


@pytest.fixture(scope="module")
def symbolic():
    return leading_terms()


def _at(terms, a):
    return [(sp.nsimplify(t.power.subs(alpha, a)), t.coefficient.subs(alpha, a)) for t in terms]


def test_closed_forms(symbolic):
    assert sp.simplify(symbolic["u0"] - 2 ** (alpha + 2) / (3 * alpha)) == 0
    t1 = symbolic["theta_c"][1].coefficient
    assert sp.simplify(t1 - 2 ** (alpha + 1) * sp.sqrt(3) / (3 * alpha)) == 0
    assert sp.simplify(symbolic["dtheta2_Omega2"][0].coefficient - sp.Rational(3, 2) * alpha * kappa * d ** (alpha + 1) / m) == 0
    assert sp.simplify(symbolic["dgamma_Omega2"][0].power - (alpha - 1 - 1 / (alpha - 1))) == 0


def test_alpha_three_halves_is_the_paper(symbolic):
    a = sp.Rational(3, 2)
    (p, c), = _at(symbolic["dgamma_Omega2"], a)
    assert p == sp.Rational(-3, 2)
    paper = -sp.sqrt(sp.Rational(3, 2)) * sp.Rational(243, 4096) * kappa * d ** sp.Rational(5, 2) / m
    assert sp.simplify(c - paper) == 0
    (p, c), = _at(symbolic["dtheta2_Omega2"], a)
    assert p == sp.Rational(1, 2) and sp.simplify(c - sp.Rational(9, 4) * kappa * d ** sp.Rational(5, 2) / m) == 0
    assert sp.simplify(symbolic["theta_c"][1].coefficient.subs(alpha, a) - 16 * sp.sqrt(3) / (9 * sp.sqrt(2))) == 0


@pytest.mark.parametrize("a", [sp.Integer(2), sp.Integer(3)])
def test_matches_numeric_alpha_series(symbolic, a):
    ys = yield_series(f"powerlaw:{a}", order=1)
    for name in ("gamma_c", "dgamma_Omega2", "dtheta2_Omega2"):
        (p, c) = _at(symbolic[name], a)[0]
        t = ys.series[name][0]
        assert p == t.power, name
        assert sp.simplify(c - t.coefficient) == 0, name
    t1 = [t for t in ys.series["theta_c"] if t.power == 1][0]
    assert sp.simplify(symbolic["theta_c"][1].coefficient.subs(alpha, a) - t1.coefficient) == 0



def test_text_is_refused_not_evaluated(tmp_path):
    from yieldphonon.errors import ParameterError

    marker = tmp_path / "PWNED"
    with pytest.raises(ParameterError, match="alpha"):
        leading_terms(f"__import__('pathlib').Path({str(marker)!r}).touch()")
    assert not marker.exists()
