"""A strain given as Delta_gamma below gamma_c is known to gamma_c's error: the dispersion table prints the digits
that supports (and no more), and a Delta_gamma within 10 times that error carries a warning."""

import re

import mpmath as mp
import numpy as np
import pytest

import yieldphonon as yp
from yieldphonon.numeric.precision import omega2_precise
from yieldphonon.numeric.strain import resolve_strain

M = yp.Model("triangular", "hertz", h=0.05)


def _printed(text):
    """The omega_- columns of the table: (mantissa digits, value) per printed number, row by row."""
    rows = [r.split() for r in text.splitlines()[2:]]
    return [[(len(re.sub(r"[-.]|e.*", "", x)), float(x)) for x in r[1:]] for r in rows]


def test_table_digits_follow_the_strain_error_and_are_right_to_them():
    k = [1e-3, 1e-2, 0.1]
    line = yp.along_soft_direction(M, k=k, dgamma=[1e-8, 1e-4, 1e-13])
    table = _printed(line.text())
    rel = [s.abs_error / s.dgamma for s in line.strains]
    want = [int(min(11, max(1, np.floor(-np.log10(r))))) for r in rel]
    assert want[0] == 7 and want[1] == 11 and want[2] == 2  # 9e-16 against 1e-8, 1e-4 and 1e-13
    # the reference: omega_- at the exact strain gamma_c - Delta_gamma, 50 digits (gamma_c and the subtraction
    # in mpmath): every printed digit of the float64 column is right to within one unit of the last
    K = np.asarray(k)[:, None] * line.direction[None, :]
    for j, (dg, digits) in enumerate(zip((1e-8, 1e-4, 1e-13), want)):
        with mp.workdps(50):
            exact = np.array([float(mp.sqrt(x)) for x in omega2_precise(M, K, dgamma=dg, dps=50)[:, 0]])
        for i, row in enumerate(table):
            n, value = row[j]
            assert n == digits
            assert abs(value - exact[i]) <= 10.0 ** (1 - digits) * abs(exact[i]) + 0.5 * 10.0 ** (1 - digits) * abs(value)


def test_a_strain_given_as_gamma_prints_every_digit():
    line = yp.along_soft_direction(M, k=[1e-3, 1e-2], gamma=0.1)
    assert all(n == 11 for row in _printed(line.text()) for n, _ in row)


@pytest.mark.parametrize("dgamma, warned", [(1e-8, False), (1e-13, False), (5e-15, True), (1e-16, True)])
def test_a_dgamma_within_ten_times_the_strain_error_is_flagged(dgamma, warned):
    st = resolve_strain(M, dgamma=dgamma)
    flagged = [w for w in st.warnings if "within 10 times the error" in w]
    assert bool(flagged) == warned
    assert warned == (st.abs_error >= 0.1 * st.dgamma)
