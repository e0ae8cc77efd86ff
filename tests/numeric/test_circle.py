"""The global minimum over the circle of a degree-2 trigonometric polynomial (numeric/circle.py, the 2D
long-wave search) against independent references: every stationary point from the roots of the quartic
(NumPy's companion-matrix eigenvalues) and a dense grid polished by Newton's method in mpmath, over random,
structured (hard case, rho = 0, g = 0, ties, extreme scales) and package coefficients."""

import math

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from yieldphonon.model import Model
from yieldphonon.numeric import circle
from yieldphonon.numeric.ellipticity import Ellipticity
from yieldphonon.numeric.geometry import scan_strains
from yieldphonon.numeric.longwave import _det_trig, circle_coefficients

EPS = np.finfo(float).eps


def _f(dc, c, s):
    return dc[:, 0] + dc[:, 1] * c + dc[:, 2] * s + dc[:, 3] * (c * c - s * s) + dc[:, 4] * 2 * c * s


def _scale(dc):
    sc = np.abs(dc[:, 1:]).sum(axis=1)
    return np.where(sc > 0, sc, 1.0)


def _quartic_min(dc):
    """min over phi of f from every stationary point: the unit-modulus roots of the quartic
    c4 z^4 + c3 z^3 + c1 z + c0 (z = e^{i phi}), by the eigenvalues of its companion matrix, and phi = 0."""
    out = np.empty(len(dc))
    for i, (d0, d1, d2, d3, d4) in enumerate(dc.tolist()):
        q1, q2 = complex(d1, -d2), complex(d3, -d4)
        coef = [2j * q2, 1j * q1, 0, -1j * q1.conjugate(), -2j * q2.conjugate()]
        while coef and coef[0] == 0:
            coef = coef[1:]
        try:
            z = np.roots(coef) if len(coef) > 1 else np.array([])
        except np.linalg.LinAlgError:  # the companion matrix overflows (subnormal or huge coefficients)
            out[i] = np.nan
            continue
        zs = np.concatenate([[1.0], z / np.where(z != 0, np.abs(z), 1)])
        out[i] = min(d0 + (q1 * w + q2 * w * w).real for w in zs)
    return out


def _mp_f(row, phi):
    """f(phi) at 40 digits."""
    with mp.workdps(40):
        d, p = [mp.mpf(x) for x in row], mp.mpf(phi)
        return d[0] + d[1] * mp.cos(p) + d[2] * mp.sin(p) + d[3] * mp.cos(2 * p) + d[4] * mp.sin(2 * p)


def _mp_min(row, n=4096):
    """min over phi of f: a grid of n directions, every local minimum polished by Newton's method at 40 digits."""
    with mp.workdps(40):
        d = [mp.mpf(x) for x in row]
        f = lambda p: d[0] + d[1] * mp.cos(p) + d[2] * mp.sin(p) + d[3] * mp.cos(2 * p) + d[4] * mp.sin(2 * p)
        fp = lambda p: -d[1] * mp.sin(p) + d[2] * mp.cos(p) - 2 * d[3] * mp.sin(2 * p) + 2 * d[4] * mp.cos(2 * p)
        fpp = lambda p: -d[1] * mp.cos(p) - d[2] * mp.sin(p) - 4 * d[3] * mp.cos(2 * p) - 4 * d[4] * mp.sin(2 * p)
        ph = np.linspace(0, 2 * np.pi, n, endpoint=False)
        v = row[1] * np.cos(ph) + row[2] * np.sin(ph) + row[3] * np.cos(2 * ph) + row[4] * np.sin(2 * ph)
        best = f(mp.mpf(float(ph[np.argmin(v)])))
        for k in np.nonzero((v <= np.roll(v, 1)) & (v <= np.roll(v, -1)))[0]:
            p = mp.mpf(float(ph[k]))
            for _ in range(60):
                h2 = fpp(p)
                if h2 <= 0:
                    break
                step = fp(p) / h2
                p -= step
                if abs(step) < mp.mpf(10) ** -35:
                    break
            best = min(best, f(p), f(mp.mpf(float(ph[k]))))
        return best  # (an mpf: a float would round a large d0 to its ulp)


def _rows(rng):
    n = 4000
    parts = [rng.normal(size=(n, 5)),
             rng.normal(size=(n, 5)) * 10.0 ** rng.uniform(-300, 300, (n, 1)),
             rng.choice([-1.0, 1.0], (n, 5)) * 10.0 ** rng.uniform(-12, 12, (n, 5)),
             rng.integers(-3, 4, (n, 5)).astype(float)]
    d = rng.normal(size=(n, 5))
    d[:, 3:] *= 10.0 ** rng.uniform(-20, 0, (n, 1))  # rho small
    parts.append(d)
    d = rng.normal(size=(n, 5))
    d[:, 1:3] *= 10.0 ** rng.uniform(-20, 0, (n, 1))  # g small
    parts.append(d)
    return np.concatenate(parts)


def _hard_rows():
    """g along v+ (g1' = 0: two minima symmetric about v-), near it, rho = 0, g = 0, f constant, zero."""
    rows = []
    for sc in (1e-315, 1e-310, 1e-300, 1e-20, 1.0, 1e20, 1e300):  # (the first two: subnormal coefficients)
        for r4 in (0.5, 2, 3.99999999, 4, 4.00000001, 8, 100):  # |g2'| / rho (b / 2 rho = r4 / 4)
            for sg in (1, -1):
                rows += [np.array([0.3, sg * r4, 0, 1, 0]) * sc, np.array([0.3, 0, sg * r4, -1, 0]) * sc]
    for e in (1e-300, 1e-100, 1e-17, 1e-9, 1e-4):
        for r4 in (1, 3.999996, 4, 4.000004, 8):
            for beta in (0.0, math.pi / 4, 0.7, -1.3):
                g2, g1 = r4 * 1.7, e * 1.7
                rows.append([0.1, g2 * math.cos(beta) - g1 * math.sin(beta), g2 * math.sin(beta) + g1 * math.cos(beta),
                             1.7 * math.cos(2 * beta), 1.7 * math.sin(2 * beta)])
    rows += [[0.5, 0, 0, 1, 0], [0.5, 0, 0, -0.3, 0.7], [1, 3, 4, 0, 0], [1, -1e-300, 1e-300, 0, 0],
             [0, 0, 0, 0, 0], [5, 0, 0, 0, 0], [-1e300, 0, 0, 0, 0], [1, 1, 0, 1e-300, 0]]
    return np.array(rows, dtype=float)


def _package_rows():
    rows = []
    for lat, pot, h, sense in (("triangular", "hertz", 0.05, "positive"), ("triangular", "hooke", 0.1, "negative"),
                               ("square", "hertz", 0.05, "positive"), ("triangular", "powerlaw:5/2", 1e-6, "positive")):
        m = Model(lat, pot, h=h, sense=sense)
        E = Ellipticity(m)
        rows.append(_det_trig(circle_coefficients(E.tensors(m.sense * scan_strains(m)))))
    return np.concatenate(rows)


@pytest.fixture(scope="module")
def rows():
    rng = np.random.default_rng(20261221)
    return np.concatenate([_rows(rng), _hard_rows(), _package_rows()])


def test_subnormal_coefficients_give_a_direction_in_both_paths():
    """rho = |d3 + i d4| subnormal (1e-310): a finite unit vector from the float path and the NumPy path (> 16 rows)."""
    rng = np.random.default_rng(11)
    d = rng.normal(size=(40, 5)) * 1e-310
    with np.errstate(divide="raise", invalid="raise", over="raise"):
        c, s = circle.argmin_rows(d)
    one = np.array([circle.argmin_rows(d[i:i + 1]) for i in range(len(d))])[:, :, 0]
    for cc, ss in ((c, s), (one[:, 0], one[:, 1])):
        assert np.all(np.isfinite(cc)) and np.all(np.isfinite(ss))
        assert np.max(np.abs(np.hypot(cc, ss) - 1)) < 1e-6  # the inputs carry ~30 bits at this scale


def test_the_minimum_is_the_lowest_stationary_value(rows):
    """f at the returned direction is no higher than the lowest stationary value of the quartic's roots (to
    8 eps of the scale |d0| + ... + |d4|: both sides are float64 evaluations of f, each a few ulps of |f|; the
    40-digit test below evaluates exactly, to 4 eps), and the direction is a unit vector; no NaN anywhere."""
    with np.errstate(divide="raise", invalid="raise", over="raise"):  # (underflow is harmless)
        c, s = circle.argmin_rows(rows)
    assert np.all(np.isfinite(c)) and np.all(np.isfinite(s))
    assert np.max(np.abs(np.hypot(c, s) - 1)) < 8 * EPS
    ours = _f(rows, c, s)
    with np.errstate(all="ignore"):
        ref = _quartic_min(rows)
    ok = np.isfinite(ref)  # the companion matrix overflows at scales near 1e300
    assert ok.mean() > 0.95
    excess = (ours - ref)[ok] / (_scale(rows) + np.abs(rows[:, 0]))[ok]  # f's own rounding is |d0| eps
    assert excess.max() <= 8 * EPS, rows[ok][np.argmax(excess)]


def test_against_a_40_digit_search(rows):
    """A sample (seeded) against grid + Newton in mpmath at 40 digits: f at the returned angle (at 40 digits)
    is never above the reference by more than 4 eps of the scale (it is below it only where the reference's
    Newton stalls on a flat, quartic-like minimum near the hard case)."""
    rng = np.random.default_rng(7)
    hard = np.arange(len(rows) - len(_package_rows()) - len(_hard_rows()), len(rows) - len(_package_rows()))
    sel = np.concatenate([rng.choice(len(rows), 150, replace=False), hard])
    c, s = circle.argmin_rows(rows[sel])
    phi = np.arctan2(s, c)
    with mp.workdps(40):
        tiny = 8 * mp.mpf(2) ** -1074  # subnormal coefficients carry an absolute rounding of a few 2^-1074
        dev, tol = [], []
        for r, p, sc in zip(rows[sel].tolist(), phi.tolist(), _scale(rows[sel])):
            dev.append((_mp_f(r, p) - _mp_min(r)) / mp.mpf(float(sc)))
            tol.append(4 * EPS + tiny / mp.mpf(float(sc)))
    assert all(d <= t for d, t in zip(dev, tol))
    assert sum(d < -t for d, t in zip(dev, tol)) <= 8  # the stalled references (6 seen, all near the hard case)


def test_the_direction_is_exact_where_the_minimum_is_unique():
    """Away from ties, the minimiser agrees with the Newton-polished root of f' to within eps times its
    conditioning (here the package's own det Lambda_2 along the scan of triangular Hertz h = 0.05)."""
    dc = _package_rows()[:111]
    c, s = circle.argmin_rows(dc)
    phi = np.arctan2(s, c)
    d = dc.T
    for _ in range(3):  # Newton on f' from the returned angle (a fixed point if it is the minimiser)
        fp = -d[1] * np.sin(phi) + d[2] * np.cos(phi) - 2 * d[3] * np.sin(2 * phi) + 2 * d[4] * np.cos(2 * phi)
        fpp = -d[1] * np.cos(phi) - d[2] * np.sin(phi) - 4 * d[3] * np.cos(2 * phi) - 4 * d[4] * np.sin(2 * phi)
        phi = phi - fp / fpp
    dphi = np.abs(np.angle(np.exp(1j * phi) * (c - 1j * s)))
    assert dphi.max() < 1e-12 * np.max(_scale(dc)) / np.min(np.abs(fpp))


def test_one_row_in_floats_equals_the_array_path(rows):
    """The Python-float path of one row gives the same minimum value as the NumPy path of the stack."""
    rng = np.random.default_rng(3)
    sel = rng.choice(len(rows), 2000, replace=False)
    c, s = circle.argmin_rows(rows[sel])
    one = np.array([circle.argmin_rows(rows[i:i + 1]) for i in sel])[:, :, 0]
    d = rows[sel]
    assert np.max(np.abs(_f(d, c, s) - _f(d, one[:, 0], one[:, 1])) / (_scale(d) + np.abs(d[:, 0]))) <= 4 * EPS


@settings(max_examples=300, deadline=None, derandomize=True)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=5, max_size=5), st.integers(-200, 200))
def test_property_never_above_a_dense_grid(row, e):
    """Hypothesis over coefficients and overall scales 10^-200 .. 10^200: never above f's minimum on a grid of
    4096 directions by more than 4 eps of the scale, never NaN."""
    d = np.array([row], dtype=float) * 10.0 ** e
    c, s = circle.argmin_rows(d)
    assert np.isfinite(c[0]) and np.isfinite(s[0])
    ph = np.linspace(0, 2 * np.pi, 4096, endpoint=False)
    grid = _f(np.repeat(d, len(ph), axis=0), np.cos(ph), np.sin(ph)).min()
    assert _f(d, c, s)[0] <= grid + 4 * EPS * _scale(d)[0]


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_nan_and_inf_coefficients_give_nan_not_an_exception(bad):
    c, s = circle.argmin_rows(np.array([[0.0, 1.0, bad, 0.5, 0.2]]))
    assert not (np.isfinite(c[0]) and np.isfinite(s[0]))


@pytest.mark.parametrize("make", [lambda: Model("triangular", "hertz", h=0.05), lambda: Model("triangular", "lj:2.5"),
                                  lambda: Model("square", "hooke", h=0.3), lambda: Model("triangular", "hertz", h=1e-9,
                                                                                          sense="negative")])
def test_det_trig_coefficients_are_det_and_its_polar_form_on_the_circle(make, rng):
    """The trigonometric coefficients of det Lambda_2(phi) (and of its polar form with a second tensor) equal
    det(A + B cos phi + C sin phi) at 64 directions, for package tensors and random symmetric ones, to rounding."""
    m = make()
    T = Ellipticity(m).tensors(m.sense * np.linspace(0.0, 0.1, 40))
    Y = circle_coefficients(T[::-1])
    phi = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    c, s = np.cos(phi), np.sin(phi)
    for X, Z in ((circle_coefficients(T), Y), (rng.standard_normal((30, 3, 2, 2)), rng.standard_normal((30, 3, 2, 2)))):
        X, Z = X + np.swapaxes(X, -1, -2), Z + np.swapaxes(Z, -1, -2)  # symmetric (package ones stay the same x 2)
        L = X[:, None, 0] + X[:, None, 1] * c[None, :, None, None] + X[:, None, 2] * s[None, :, None, None]
        M = Z[:, None, 0] + Z[:, None, 1] * c[None, :, None, None] + Z[:, None, 2] * s[None, :, None, None]
        det = L[..., 0, 0] * L[..., 1, 1] - L[..., 0, 1] ** 2
        polar = 0.5 * (L[..., 0, 0] * M[..., 1, 1] + L[..., 1, 1] * M[..., 0, 0]) - L[..., 0, 1] * M[..., 0, 1]
        Xc, Zc = X.transpose(1, 2, 3, 0).copy(), Z.transpose(1, 2, 3, 0).copy()  # strains last: the sparse terms
        sx, sxz = np.abs(X).max() ** 2, np.abs(X).max() * np.abs(Z).max()
        for coef, ref, sc in ((_det_trig(X), det, sx), (_det_trig(X, Z), polar, sxz),
                              (_det_trig(Xc, strains_last=True).T, det, sx),
                              (_det_trig(Xc, Zc, strains_last=True).T, polar, sxz)):
            f = coef[:, :1] + coef[:, 1:2] * c + coef[:, 2:3] * s + coef[:, 3:4] * np.cos(2 * phi) + coef[:, 4:5] * np.sin(2 * phi)
            assert np.max(np.abs(f - ref)) <= 64 * EPS * sc
