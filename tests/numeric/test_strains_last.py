"""The strains-last layout of the batch pipeline (geometry -> K -> T -> (A, B, C) -> det's coefficients, the
2D scan's) against the default layout it replaces there, and against brute-force references: the same values
bit for bit where the arithmetic is the same, within a few eps of the scale where only the order of a sum
differs, over every 2D lattice and potential, both senses and h from 1e-12 to 0.3."""

import itertools

import mpmath as mp
import numpy as np
import pytest

from yieldphonon.model import Model
from yieldphonon.numeric import yield_2d
from yieldphonon.numeric.dynmat import lam2_tensor
from yieldphonon.numeric.ellipticity import Ellipticity
from yieldphonon.numeric.geometry import (blocks_from, bond_arrays, bond_arrays_mp, cutoff_crossings, gap_error_and_slope,
                                          geometry, geometry_columns, scan_strains)
from yieldphonon.numeric.lambda2_2d import circle_coefficients, circle_min_lambda, det_trig, min_lambda_columns

EPS = np.finfo(float).eps

MODELS_2D = [Model(lat, pot, h=h, sense=sense)
             for lat, pot, h, sense in itertools.product(["triangular", "square"], ["hertz", "hooke", "powerlaw:7/4"],
                                                         [1e-12, 1e-3, 0.05, 0.3], ["positive", "negative"])]
MODELS_2D += [Model(lat, pot, spacing=sp) for lat, pot, sp in itertools.product(["triangular", "square"],
                                                                                ["wca", "lj:2.5"], [0.9, 1.05])]
MODELS_2D += [Model("triangular", "hertz", h=0.05, orientation=0.3, sense="negative")]


def _ids(m):
    return m.label


def _strains(m):
    return m.sense * scan_strains(m)


@pytest.mark.parametrize("m", MODELS_2D + [Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]"),
                                           Model("bcc", "lj:2.5")], ids=_ids)
def test_geometry_and_blocks_strains_last_are_the_default_layout_transposed_bit_for_bit(m):
    ba = bond_arrays(m)
    g = _strains(m)
    R, r, xi, w = geometry(ba, g)
    Rc, rc, xic, wc = geometry_columns(ba, g)
    assert Rc.shape == (len(ba.e), m.dim, len(g)) and Rc.flags.c_contiguous and xic.flags.c_contiguous
    for a, b in ((R, Rc.transpose(2, 0, 1)), (r, rc.T), (xi, xic.T), (w, wc.T)):
        assert np.array_equal(a, b)
    dphi, ddphi = ba.stiffness(xi)
    K = blocks_from(R, r, dphi, ddphi)
    Kc = blocks_from(Rc, rc, *ba.stiffness(xic), strains_last=True)
    assert Kc.shape == (len(ba.e), m.dim, m.dim, len(g))
    assert np.array_equal(K, Kc.transpose(3, 0, 1, 2))
    # T: the same sum over bonds in another order (within a few eps of its scale), and a brute-force sum
    T = lam2_tensor(R, K)
    Tc = lam2_tensor(Rc, Kc, strains_last=True)
    scale = np.abs(T).max()
    assert np.abs(T - np.moveaxis(Tc, -1, 0)).max() <= 8 * len(ba.e) * EPS * scale
    j = len(g) // 2
    brute = sum(np.einsum("j,l,ik->jlik", R[j, b], R[j, b], K[j, b]) for b in range(len(ba.e)))
    assert np.abs(Tc[..., j] - brute).max() <= 8 * len(ba.e) * EPS * scale


def test_blocks_strains_last_on_mpmath_objects_equal_the_default_layout():
    """The 50-digit path runs the same code: object arrays in both layouts give the same mpf entries."""
    m = Model("triangular", "hertz", h=0.05)
    with mp.workdps(50):
        ba = bond_arrays_mp(m, 50)
        g = np.array([mp.mpf("0.05"), mp.mpf("0.1")], dtype=object)
        R, r, xi, _ = geometry(ba, g)
        Rc, rc, xic, _ = geometry_columns(ba, g)
        _, dphi, ddphi, _ = ba.pair(xi)
        K = blocks_from(R, r, dphi, ddphi)
        _, dphic, ddphic, _ = ba.pair(xic)
        Kc = blocks_from(Rc, rc, dphic, ddphic, strains_last=True)
        assert all(x == y for x, y in zip(K.ravel(), Kc.transpose(3, 0, 1, 2).ravel()))
        Tc = lam2_tensor(Rc, Kc, strains_last=True)
        T = lam2_tensor(R, K)
        assert max(abs(x - y) for x, y in zip(T.ravel(), np.moveaxis(Tc, -1, 0).ravel())) < mp.mpf(10) ** -45


@pytest.mark.parametrize("m", MODELS_2D, ids=_ids)
def test_circle_coefficients_and_det_strains_last_equal_the_default_layout(m):
    E = Ellipticity(m)
    g = _strains(m)
    T = E.tensors(g)
    X = circle_coefficients(T)
    Xc, xi = E.circle(g, gaps=True)
    assert Xc.shape == (3, 2, 2, len(g)) and xi.shape == (len(g), len(E.ba.e))
    scale = np.abs(X).max()
    assert np.abs(X - Xc.transpose(3, 0, 1, 2)).max() <= 16 * len(E.ba.e) * EPS * scale
    # the coefficients of one triple in both layouts: the same quadratic form (a product's rounding apart)
    dc, dcc = det_trig(X), det_trig(X.transpose(1, 2, 3, 0), strains_last=True)
    assert np.abs(dc - dcc.T).max() <= 64 * EPS * scale ** 2
    # det Lambda_2 at 16 directions from the coefficients equals the determinant of A + B cos phi + C sin phi
    phi = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    basis = np.stack([np.ones_like(phi), np.cos(phi), np.sin(phi), np.cos(2 * phi), np.sin(2 * phi)])
    L = Xc[0][..., None] + Xc[1][..., None] * np.cos(phi) + Xc[2][..., None] * np.sin(phi)  # (2, 2, n, 16)
    det = L[0, 0] * L[1, 1] - L[0, 1] * L[1, 0]
    assert np.abs(dcc.T @ basis - det).max() <= 64 * EPS * scale ** 2


@pytest.mark.parametrize("m", MODELS_2D, ids=_ids)
def test_exact_screen_and_sign_bounds_agree_between_layouts(m):
    E = Ellipticity(m)
    g = _strains(m)
    T = E.tensors(g)
    Xc = E.circle(g)
    lam, U, w = circle_min_lambda(T)
    lam_c, U_c, w_c = min_lambda_columns(Xc)
    scale = np.abs(w).max()
    assert np.abs(lam - lam_c).max() <= 64 * EPS * scale
    v, u = E.screen_circle(Xc)
    assert np.array_equal(v, lam_c) and np.array_equal(u, U_c)
    # both directions minimise det over the circle (where every direction does, at rest, either is right)
    dc = det_trig(Xc, strains_last=True)
    scale_det = np.abs(dc).sum(axis=0)

    def det_at(u):
        ph = 2 * np.arctan2(u[:, 1], u[:, 0])
        return dc[0] + dc[1] * np.cos(ph) + dc[2] * np.sin(ph) + dc[3] * np.cos(2 * ph) + dc[4] * np.sin(2 * ph)

    assert np.all(np.abs(det_at(U) - det_at(U_c)) <= 64 * EPS * scale_det)
    pos, neg, *_ = yield_2d.sign_bounds(T)
    pos_c, neg_c, *_ = yield_2d.sign_bounds(Xc)
    # the certificates may differ only where a bound is within rounding of zero; never contradict
    assert not np.any(pos & neg_c) and not np.any(neg & pos_c)
    assert np.count_nonzero(pos != pos_c) + np.count_nonzero(neg != neg_c) <= 1
    # and never contradict the exact search
    assert np.all(lam_c[pos_c] > 0) and np.all(lam_c[neg_c] < 0)


@pytest.mark.parametrize("m", [Model("triangular", "hertz", h=0.05), Model("square", "wca", spacing=0.95),
                               Model("fcc", "lj:2.5"), Model("bcc", "hertz", h=0.1, sense="negative")], ids=_ids)
def test_cutoff_crossings_close_the_gap_and_are_python_numbers(m):
    """Each crossing puts its bond's gap at zero (to rounding of the gap's scale), float64 and 50 digits alike."""
    ba = bond_arrays(m)
    for sense in (1, -1):
        cr = cutoff_crossings(ba, sense, None)
        assert cr, "every one of these models has a crossing in each sense"
        for x, b, _ in cr:
            assert type(x) is float and x > 0
            _, _, xi, _ = geometry(ba, sense * x)
            assert abs(xi[b]) <= 64 * EPS * (1 + abs(ba.gap0[b]) + ba.an[b] * x)
    with mp.workdps(50):
        bm = bond_arrays_mp(m, 50)
        for (x, b, o), (y, c, p) in zip(cutoff_crossings(bm, m.sense, m.gamma_max),
                                        cutoff_crossings(ba, m.sense, m.gamma_max)):
            # the float64 root within what the gap's rounding allows (its error over |d xi / d gamma|)
            dxi, slope = gap_error_and_slope(ba, m.sense * y)
            assert isinstance(x, mp.mpf) and (b, o) == (c, p)
            assert abs(float(x) - y) <= 4 * dxi[b] / abs(slope[b]) + 4 * EPS * y
            _, _, xi, _ = geometry(bm, m.sense * x)
            assert abs(xi[b]) < mp.mpf(10) ** -40
