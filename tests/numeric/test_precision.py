"""Error bounds that hold: float64 omega^2 against 50 digits on stiff grids, and the switch to mpmath."""

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.precision import PrecisionWarning, omega2_checked, omega2_precise
from yieldphonon.numeric.spectrum import omega2
from yieldphonon.numeric.yielding import continuum_yield

WORST = {"ratio": 0.0, "points": 0}


def _ratio_check(m, ks, **strain):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PrecisionWarning)
        c = omega2_checked(m, ks, rtol=1e300, on_loss="warn", **strain)
    ref = omega2_precise(m, ks, dps=60, **strain)
    true = np.abs(c.omega2 - np.array(ref, dtype=float)) / np.abs(np.array(ref, dtype=float))
    assert np.all(np.isfinite(c.omega2)) and np.all(c.error_bound > 0)
    r = true / c.error_bound
    WORST["ratio"] = max(WORST["ratio"], float(r.max()))
    WORST["points"] += r.size
    assert np.all(r <= 1.0), f"true error above the bound: worst ratio {r.max():.3g}"


def _ks(m, u, rng):
    b = float(np.min(np.linalg.norm(m.reciprocal_vectors(0.0), axis=1)))
    along = np.logspace(-8, math.log10(0.5 * b), 7)[:, None] * u[None, :]
    return np.concatenate([along, rng.normal(scale=b / 3, size=(3, m.dim))])


STIFF = [(h, dg) for h in (1e-8, 1e-5, 1e-3, 0.05, 0.2, 0.3) for dg in (1e-14, 1e-10, 1e-6, 1e-2, 1e-1)
         if dg <= 0.5 * 2.3 * h * (1 - h) * (0.4 if h > 0.25 else 1)]  # Delta_gamma at most ~ gamma_c / 2


@pytest.mark.parametrize("h,dg", STIFF)
def test_bound_holds_on_the_stiff_grid_hertz(h, dg, rng):
    m = Model("triangular", "hertz", h=h)
    cy = continuum_yield(m)
    assert dg <= 0.5 * cy.gamma_c
    _ratio_check(m, _ks(m, cy.u_c, rng), dgamma=dg)


@pytest.mark.parametrize("spec", [("triangular", "wca", {}), ("triangular", "lj:2.5", {}),
                                  ("fcc", "hertz", {"h": 0.05, "orientation": "x=[1-10],y=[111]"}),
                                  ("fcc", "hertz", {"h": 0.05, "orientation": "x=[11-2],y=[111]", "sense": "negative"})])
@pytest.mark.parametrize("dg", [1e-12, 1e-8, 1e-4])
def test_bound_holds_other_models(spec, dg, rng):
    m = Model(spec[0], spec[1], **spec[2])
    _ratio_check(m, _ks(m, continuum_yield(m).u_c, rng), dgamma=dg)


def test_bound_holds_past_yield_and_at_rest(rng):
    m = Model("triangular", "hertz", h=0.05)
    gc = continuum_yield(m).gamma_c
    for g in (0.0, gc * 1.001, -0.05):
        _ratio_check(m, _ks(m, continuum_yield(m).u_c, rng), gamma=g)


def test_checked_switches_to_mpmath_and_meets_rtol():
    m = Model("triangular", "hertz", h=0.05)
    u = continuum_yield(m).u_c
    ks = np.logspace(-6, -1, 20)[:, None] * u
    c = omega2_checked(m, ks, dgamma=1e-12, rtol=1e-10)
    assert c.precise.any() and np.all(c.ok)
    ref = np.array(omega2_precise(m, ks, dgamma=1e-12, dps=60), dtype=float)
    assert np.all(np.abs(c.omega2 / ref - 1) <= 1e-10)
    with pytest.raises(ParameterError, match="rtol"):
        omega2_checked(m, ks, dgamma=1e-12, rtol=1e-10, on_loss="raise")
    with pytest.warns(PrecisionWarning):
        omega2_checked(m, ks, dgamma=1e-12, rtol=1e-10, on_loss="warn")


@settings(max_examples=30, deadline=None, derandomize=True)
@given(logk=st.floats(-8, 0.5), logdg=st.floats(-13, -2), dt=st.floats(-0.2, 0.2))
def test_property_checked_never_nan_and_meets_rtol(logk, logdg, dt):
    m = Model("triangular", "hertz", h=0.05)
    th = continuum_yield(m).theta_c + dt
    k = 10**logk * np.array([math.cos(th), math.sin(th)])
    c = omega2_checked(m, k, dgamma=10**logdg, rtol=1e-8)
    assert np.all(np.isfinite(c.omega2)) and bool(c.ok)


def test_precise_converges_with_digits():
    m = Model("triangular", "hertz", h=0.05)
    k = [[1e-4, 1e-3]]
    a = omega2_precise(m, k, dgamma=1e-12, dps=40)
    b = omega2_precise(m, k, dgamma=1e-12, dps=80)
    with mp.workdps(80):
        assert abs(a[0, 0] / b[0, 0] - 1) < mp.mpf(10) ** -25


@pytest.mark.parametrize("h", [1e-6, 0.05, 0.3])
def test_invariants_even_periodic_and_sixty_degrees(h, rng):
    m = Model("triangular", "hertz", h=h)
    k = rng.normal(size=(20, 2))
    b = m.reciprocal_vectors(0.0)
    w = omega2(m, k, 0.0)
    assert np.allclose(omega2(m, -k, 0.0), w, rtol=1e-13, atol=1e-300)
    assert np.allclose(omega2(m, k + 3 * b[0] - 2 * b[1], 0.0), w, rtol=1e-9, atol=1e-12 * w.max())
    c, s = math.cos(math.pi / 3), math.sin(math.pi / 3)
    R = np.array([[c, -s], [s, c]])
    assert np.allclose(omega2(m, k @ R.T, 0.0), w, rtol=1e-12, atol=1e-14 * w.max())


def test_zone_corners_and_k0_are_finite():
    m = Model("triangular", "hertz", h=0.05)
    b = m.reciprocal_vectors(0.0)
    K = (b[0] + b[1]) / 3  # K point at gamma = 0: degenerate
    w = omega2(m, np.array([K, 2 * K, [0.0, 0.0]]), 0.0)
    assert np.all(np.isfinite(w)) and np.all(w[-1] == 0)


def test_report_worst_ratio():
    """Not a check: the worst true-error / bound ratio seen above (quoted in the closing note)."""
    print(f"\nworst true error / bound = {WORST['ratio']:.3g} over {WORST['points']} values")
