"""The 2D continuum solver's scan bounds and sampled root (numeric/yield_2d.py) against brute force and the
30-digit root, over lattices, potentials, h and both senses."""

import math

import numpy as np
import pytest

from yieldphonon.model import Model
from yieldphonon.numeric import yield_2d
from yieldphonon.numeric.ellipticity import Ellipticity
from yieldphonon.numeric.geometry import scan_strains
from yieldphonon.numeric.longwave import circle_min_lambda
from yieldphonon.numeric.yielding import continuum_yield

MODELS = [(lat, pot, h, sense) for lat in ("triangular", "square")
          for pot in ("hertz", "powerlaw:5/4", "powerlaw:3", "hooke")
          for h in (1e-6, 1e-3, 0.05, 0.2) for sense in ("positive", "negative")]


def _brute_min_det(T, n=20001):
    """min over 2 theta of det Lambda_2 and tr there, on a fine grid of directions (T (n, 2, 2, 2, 2))."""
    th = np.linspace(0, np.pi, n, endpoint=False)
    U = np.stack([np.cos(th), np.sin(th)], -1)
    L = np.einsum("tj,tl,gjlik->gtik", U, U, T)
    det = L[..., 0, 0] * L[..., 1, 1] - L[..., 0, 1] ** 2
    return det.min(axis=1)


@pytest.mark.parametrize("lattice,pot,h,sense", MODELS)
def test_scan_signs_are_certain_where_the_bounds_say_so(lattice, pot, h, sense):
    """On every scan strain of the model: 'positive' has exact E > 0 and 'negative' exact E < 0 (the exact
    global search of circle_min_lambda); the bounds leave few strains uncertain."""
    m = Model(lattice, pot, h=h, sense=sense)
    E = Ellipticity(m)
    grid = m.sense * scan_strains(m)
    Ts = E.tensors(grid)
    positive, negative, lower, marker, u = yield_2d.sign_bounds(Ts)
    exact, _, _ = circle_min_lambda(Ts)
    assert not np.any(positive & negative)
    assert np.all(exact[positive] > 0), grid[positive & ~(exact > 0)]
    assert np.all(exact[negative] < 0), grid[negative & ~(exact < 0)]
    assert np.all(lower[positive] <= exact[positive] * (1 + 1e-12) + 1e-15)  # a lower bound of E
    assert np.all(marker[negative] < 0) and np.allclose(np.linalg.norm(u[negative], axis=1), 1)
    assert np.count_nonzero(~positive & ~negative) <= 0.2 * len(grid)


def test_sign_bounds_on_random_tensors_near_a_zero_of_det():
    """Random symmetric 2D tensors shifted so that min det is near 0 (either sign): every certain sign agrees
    with det on 20001 directions, and the bounds decide most of them."""
    rng = np.random.default_rng(7)
    T = rng.standard_normal((400, 2, 2, 2, 2))
    T = T + T.transpose(0, 2, 1, 3, 4)
    T = T + T.transpose(0, 1, 2, 4, 3)
    iso = np.einsum("jl,ik->jlik", np.eye(2), np.eye(2))
    # shift along the isotropic tensor until tr > 0 everywhere and min det sits near 0 (bisection per tensor)
    for n in range(len(T)):
        lo, hi = 0.0, 50.0
        for _ in range(60):
            c = 0.5 * (lo + hi)
            lo, hi = (c, hi) if _brute_min_det((T[n] + c * iso)[None], 721)[0] < 0 else (lo, c)
        T[n] = T[n] + (hi + rng.uniform(-0.02, 0.02) * (1 + hi)) * iso
    positive, negative, *_ = yield_2d.sign_bounds(T)
    brute = _brute_min_det(T)
    assert np.all(brute[positive] > 0)
    assert np.all(brute[negative] < 0)
    assert np.count_nonzero(positive | negative) > 0.5 * len(T)


@pytest.mark.parametrize("pot,angle,h,sense", [(pot, a, h, s) for pot, a in (("hertz", None), ("hertz", 13.7),
                                                                            ("powerlaw:5/4", None), ("powerlaw:3", 30))
                                                 for h in (0.0501, 0.0611, 0.12) for s in ("positive", "negative")])
def test_sampled_root_is_within_its_bound_of_the_30_digit_root(pot, angle, h, sense):
    """Near a contact's opening (h 0.05-0.07 for the paper's crystal) and away from it, rotated, other
    exponents, at rtol 1e-8 and the default: |gamma_c - root| <= error * |root| against the mpmath root."""
    m = Model("triangular", pot, h=h, orientation=angle, sense=sense)
    ref = float(continuum_yield(m, precise=True, digits=30).precise[0])
    for rtol in (1e-8, 1e-12):
        c = continuum_yield(m, rtol=rtol)
        assert abs(c.gamma_c - ref) <= max(c.error, 4e-16) * abs(ref), (rtol, c.gamma_c, ref, c.error)
        assert c.error <= rtol


def test_interpolation_in_the_opening_variable_is_what_makes_the_sample_root_exact():
    """h = 0.0501: a Hertz contact opens 2 % past gamma_c, E ~ sqrt(xi) there. The polynomial through the same
    Chebyshev samples gives the root to ~1e-7 in gamma and to rounding in x = sqrt(xi_b)."""
    from yieldphonon.numeric.ellipticity import Point
    from yieldphonon.numeric.yielding import _bracket, _scan

    m = Model("triangular", "hertz", h=0.0501)
    ref = float(continuum_yield(m, precise=True, digits=30).precise[0])
    E = Ellipticity(m)
    grid, screened, i = _scan(E, m)
    lo, hi = _bracket(E, m, grid, screened, i)
    t = 0.5 * (1 - np.cos(np.pi * (2 * np.arange(10) + 1) / 20))
    nodes = lo.gamma + t * (hi.gamma - lo.gamma)
    T, xi = E.tensors(nodes, gaps=True)
    vals, dirs = E.screen_tensors(T.reshape(len(nodes), 4, 4))
    pts = [Point(float(g), float(v), u=u) for g, v, u in zip(nodes, vals, dirs)]
    j = next(k for k, q in enumerate(pts) if not q.value > 0)
    a, b = pts[j - 1], pts[j]
    x = yield_2d._opening_variable(E, lo, hi, xi)
    assert x is not None
    in_gamma = yield_2d._polynomial_root(pts, a, b)
    in_x = yield_2d._polynomial_root(pts, a, b, x)
    assert abs(in_x / ref - 1) < 1e-13
    assert abs(in_gamma / ref - 1) > 1e-9


@pytest.mark.parametrize("h", [1e-4, 1e-3, 0.01, 0.0501, 0.0611, 0.2])
def test_the_2d_solve_evaluates_the_full_search_once_at_the_root(h, monkeypatch):
    """The sampled root is accepted at its first exact evaluation over the range of h (what keeps the 2D
    continuum yield point at a few NumPy batches; a count, not a timing)."""
    calls = []
    at = Ellipticity.at
    monkeypatch.setattr(Ellipticity, "at", lambda self, g, force=None: calls.append(g) or at(self, g, force))
    c = continuum_yield(Model("triangular", "hertz", h=h * (1 + 1e-7)), rtol=1e-8)
    assert len(calls) == 1 and calls[0] == c.gamma_c
    assert math.isfinite(c.error) and c.error <= 1e-8


@pytest.mark.parametrize("n", [2, 5, 8, 10])
def test_barycentric_interpolant_and_its_derivative_reproduce_a_polynomial(n):
    """The barycentric interpolant through n samples of a polynomial of degree n - 1 is that polynomial, and its
    one-pass derivative is its derivative, to rounding (at Chebyshev-like and at uneven abscissae, off the nodes);
    at a node it returns the sample exactly, and without the derivative NaN in its place."""
    rng = np.random.default_rng(11 + n)
    coef = rng.standard_normal(n)
    dcoef = np.polyder(coef)
    for x in (0.3 + 0.01 * 0.5 * (1 - np.cos(np.pi * (2 * np.arange(n) + 1) / (2 * n))),
              np.sort(rng.uniform(-2.0, 3.0, n))):
        xs = x.tolist()
        poly = yield_2d._barycentric(xs)
        f = np.polyval(coef, x).tolist()
        scale = np.abs(coef).sum() * max(1.0, np.abs(x).max()) ** (n - 1)
        for y in np.linspace(x[0], x[-1], 23)[1:-1]:
            if float(y) in xs:  # a node: its sample (checked below)
                continue
            p, dp = poly(f, float(y))
            assert abs(p - np.polyval(coef, y)) <= 1e3 * 2.2e-16 * scale * n
            width = x[-1] - x[0]
            dscale = scale * n / width * (width / np.diff(x).min()) ** 2 if n > 1 else scale
            assert abs(dp - np.polyval(dcoef, y)) <= 1e3 * 2.2e-16 * dscale
            q, nan = poly(f, float(y), False)
            assert q == p and math.isnan(nan)
        assert poly(f, xs[n // 2]) == (f[n // 2], poly(f, xs[n // 2])[1]) and math.isnan(poly(f, xs[n // 2])[1])
