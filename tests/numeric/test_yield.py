"""Yield strains of any model against brute-force references, invariants, and the whole parameter range."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from reference import crystal as ref
from yieldphonon.errors import NoYieldError, ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.lattice import lattice_yield
from yieldphonon.numeric.stability import stability
from yieldphonon.numeric.yielding import UnstableAtRest, continuum_yield, ellipticity

ORI = {"x=[1-10],y=[111]": ((1, -1, 0), (1, 1, 1)), "x=[11-2],y=[111]": ((1, 1, -2), (1, 1, 1)), None: None}


def _ref(lattice, pot, m, ori, sense):
    return ref.continuum_gamma_c(lattice, ref.POTS[pot], m.spacing, ref.rotation(ORI[ori]), sense=sense,
                                 n_dir=4000 if m.dim == 2 else 20000)


@pytest.mark.parametrize("lattice,pot,h,ori,sense", [
    ("triangular", "hertz", 0.05, None, 1), ("triangular", "hertz", 0.05, None, -1),
    ("triangular", "hertz", 0.27, None, 1), ("triangular", "lj:2.5", None, None, 1), ("triangular", "wca", None, None, 1),
    pytest.param("fcc", "hertz", 0.05, "x=[1-10],y=[111]", 1, marks=pytest.mark.slow),
    pytest.param("fcc", "hertz", 0.05, "x=[11-2],y=[111]", 1, marks=pytest.mark.slow),
    pytest.param("fcc", "hertz", 0.05, "x=[11-2],y=[111]", -1, marks=pytest.mark.slow),
    pytest.param("fcc", "hertz", 0.05, None, 1, marks=pytest.mark.slow),
])
def test_continuum_yield_equals_brute_force(lattice, pot, h, ori, sense):
    m = Model(lattice, pot, h=h, orientation=ori, sense="positive" if sense > 0 else "negative") if h else \
        Model(lattice, pot, orientation=ori)
    c = continuum_yield(m)
    g_ref, u_ref = _ref(lattice, pot, m, ori, sense)
    assert math.copysign(1, c.gamma_c) == sense
    assert abs(c.gamma_c / g_ref - 1) < 1e-8
    # u_c is a soft direction of the reference at gamma_c (several may be equivalent by symmetry, e.g. fcc cube axes)
    S = ref.primitive_lab(lattice, m.spacing, c.gamma_c, ref.rotation(ORI[ori]))
    w = np.linalg.eigvalsh(ref.lam2(S, ref.POTS[pot], c.u_c))
    assert abs(w[0]) < 1e-10 * w[-1]
    w_ref = np.linalg.eigvalsh(ref.lam2(S, ref.POTS[pot], u_ref))
    assert abs(w_ref[0]) < 1e-6 * w_ref[-1]


def test_lj_extra_shells_change_gamma_c_against_wca():
    lj, wca = (continuum_yield(Model("triangular", p)).gamma_c for p in ("lj:2.5", "wca"))
    assert abs(lj / wca - 1) > 0.01  # the 2nd and 3rd shells (1.77 d, 2.04 d) are in: not the WCA value


def test_shear_senses_of_fcc_11_2_are_not_equivalent():
    a = continuum_yield(Model("fcc", "hertz", h=0.05, orientation="x=[11-2],y=[111]"))
    b = continuum_yield(Model("fcc", "hertz", h=0.05, orientation="x=[11-2],y=[111]", sense="negative"))
    assert a.gamma_c > 0 > b.gamma_c and abs(abs(b.gamma_c) / a.gamma_c - 1) > 0.1


@pytest.mark.parametrize("h", [0.05, 0.2])
def test_rotating_the_triangular_crystal_by_60_degrees_changes_nothing(h):
    a = continuum_yield(Model("triangular", "hertz", h=h))
    b = continuum_yield(Model("triangular", "hertz", h=h, orientation=60))
    assert abs(a.gamma_c - b.gamma_c) < 1e-14 and abs(a.theta_c - b.theta_c) < 1e-12


@pytest.mark.parametrize("angle", [17, 30, 45])
def test_shearing_a_rotated_crystal_equals_shearing_along_the_rotated_direction(angle):
    """Crystal turned by phi under G equals the original crystal under R^T G R (same gamma_c, u_c turned)."""
    phi = np.radians(angle)
    R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
    G = np.array([[0.0, 1.0], [0.0, 0.0]])
    a = continuum_yield(Model("triangular", "hertz", h=0.05, orientation=angle))
    b = continuum_yield(Model("triangular", "hertz", h=0.05, loading=(R.T @ G @ R).tolist()))
    assert abs(a.gamma_c / b.gamma_c - 1) < 1e-12
    assert abs(abs(float(a.u_c @ (R @ b.u_c))) - 1) < 1e-12


@pytest.mark.parametrize("lattice", ["square", "sc", "bcc"])
def test_unstable_at_rest_with_its_mode(lattice):
    m = Model(lattice, "hertz", h=0.05)
    with pytest.raises(UnstableAtRest) as exc:
        continuum_yield(m)
    mode = exc.value.mode
    assert mode["lambda_min"] < 0
    r = stability(m)
    assert not r.stable_at_rest and r.gamma_c is None and r.instability is None
    # the reference agrees: some direction has a negative long-wave eigenvalue at rest
    w, _ = ref.min_lam2(ref.primitive_lab(lattice, m.spacing, 0.0), ref.POTS["hertz"], 4000)
    assert w < 0 and abs(w / mode["lambda_min"] - 1) < 1e-6


def test_square_hertz_mode_is_transverse_along_an_axis():
    m = Model("square", "hertz", h=0.05)
    mode = stability(m).at_rest
    u, p = np.array(mode["k_direction"]), np.array(mode["polarisation"])
    assert abs(abs(u @ [1, 0]) - 1) < 1e-9 or abs(abs(u @ [0, 1]) - 1) < 1e-9
    assert abs(u @ p) < 1e-9  # shear wave: its stiffness is the (negative) pre-stress alone


def _opening_2d(h, sense):
    """|gamma| at which the triangular bond a_2 = (1/2, sqrt3/2) (1 - h) reaches r = d, at 50 digits (its quadratic)."""
    import mpmath as mp

    with mp.workdps(50):
        a = 1 - mp.mpf(h)
        ex, ey = mp.mpf(1) / 2, mp.sqrt(3) / 2
        A, B, C = ey**2, 2 * sense * ex * ey, 1 - 1 / a**2  # |F e|^2 = 1/a^2 with x -> x + s gamma y
        return (-B + mp.sqrt(B * B - 4 * A * C)) / (2 * A)


@pytest.mark.parametrize("pot", ["hooke", "powerlaw:1"])
@pytest.mark.parametrize("sense", [1, -1])
def test_hooke_yields_by_a_stiffness_jump_where_the_contact_opens(pot, sense):
    """alpha = 1: E does not soften, it jumps below 0 where the bond opens; that is the yield point (a periodic
    crystal and the quasistatic engine yield there too), reported with its kind and bond, in either sense."""
    m = Model("triangular", pot, h=0.05, sense="positive" if sense > 0 else "negative")
    c = continuum_yield(m)
    gb = _opening_2d(0.05, sense) if sense > 0 else None
    assert c.kind == "stiffness-jump" and c.jump > 0 and math.copysign(1, c.gamma_c) == sense
    if gb is not None:
        assert c.bond == (0, 1) and abs(c.gamma_c / float(gb) - 1) < 1e-14
    below = ellipticity(m, [c.gamma_c * (1 - 1e-9)], polish=True)[0]
    above = ellipticity(m, [c.gamma_c * (1 + 1e-9)], polish=True)[0]
    assert below > 0.1 * c.jump and above < 0  # a jump of a finite size, not a softening
    y6 = lattice_yield(m, 6)  # the finite crystal yields at the same strain (its k-set sees the same jump)
    assert abs(y6.gamma_c / c.gamma_c - 1) < 1e-12
    p = continuum_yield(m, precise=True, digits=40)
    if gb is not None:
        assert abs(p.precise[0] / gb - 1) < 1e-38


def test_lattice_yield_paper_value_and_convergence():
    m = Model("triangular", "hertz", h=0.05)
    y6 = lattice_yield(m, 6)
    assert abs(y6.gamma_c - 0.111837508581) < 1e-11
    assert np.allclose(np.abs(y6.k_soft[:, 0]), 0, atol=1e-12)  # all along b_2: theta = pi/2
    c = continuum_yield(m).gamma_c
    gs = [lattice_yield(m, n).gamma_c for n in (6, 12, 24, 48)]
    assert all(g >= c for g in gs) and gs[-1] - c < gs[0] - c


def test_lattice_yield_equals_realspace_hessian_root():
    m = Model("triangular", "hertz", h=0.05)

    def lowest(g):
        H = ref.realspace_hessian(ref.primitive_lab("triangular", m.spacing, g), (6, 6), ref.POTS["hertz"])
        w = np.linalg.eigvalsh(H)
        return np.sort(np.delete(w, np.argsort(np.abs(w))[:2]))[0]

    lo, hi = 0.10, 0.12
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if lowest(mid) > 0 else (lo, mid)
    assert abs(lattice_yield(m, 6).gamma_c - 0.5 * (lo + hi)) < 1e-10


@settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(logh=st.floats(-12, math.log10(0.3)), alpha=st.sampled_from(["hertz", "powerlaw:2", "powerlaw:3",
                                                                       "powerlaw:5/4", "powerlaw:6"]),
       sense=st.sampled_from(["positive", "negative"]))
def test_property_right_root_over_the_whole_range(logh, alpha, sense):
    """gamma_c has the sense's sign, E crosses zero there, E > 0 on the direction grid just below."""
    h = 10**logh
    m = Model("triangular", alpha, h=h, sense=sense)
    try:
        c = continuum_yield(m)
    except UnstableAtRest:
        return  # large h: some potentials are unstable unsheared; reported, not a root
    s = m.sense
    assert s * c.gamma_c > 0
    below = ellipticity(m, [c.gamma_c * (1 - 1e-6)], polish=True)[0]
    assert below > 0
    if c.method == "float64":
        above = ellipticity(m, [c.gamma_c * (1 + 1e-6)], polish=True)[0]
        assert above < 0 or h < 1e-4
    if h < 1e-3 and alpha == "hertz":  # the series is accurate there: 4/sqrt3 h (1 - h/2 - ...), to the stated error
        assert abs(c.gamma_c / (s * 4 / math.sqrt(3) * h * (1 - h / 2)) - 1) < 10 * h**2 + c.error + 4e-16


@pytest.mark.parametrize("h", [1e-12, 1e-9, 1e-6])
def test_small_h_uses_mpmath_where_float64_cannot(h):
    c = continuum_yield(Model("triangular", "hertz", h=h))
    s3, s6 = math.sqrt(3), math.sqrt(6)
    series = 4 / s3 * h - 2 / s3 * h**2 - 752 * s3 / 243 * h**3 - (11128 * s3 + 65536 * s6) / 2187 * h**4
    assert abs(c.gamma_c / series - 1) < 1e-14 and c.error < 1e-12


def test_precise_root_to_30_digits_matches_float():
    m = Model("triangular", "hertz", h=0.05)
    a, b = continuum_yield(m), continuum_yield(m, precise=True)
    assert abs(float(b.precise[0]) - a.gamma_c) <= a.error * a.gamma_c


@pytest.mark.parametrize("bad", [0, 1.5, -1, np.nan, "x"])
def test_bad_rtol(bad):
    with pytest.raises(ParameterError):
        continuum_yield(Model("triangular", "hertz", h=0.05), rtol=bad)


def _opening_strain(h, ori, sense):
    """|gamma| at which the first nearest-neighbour bond of fcc reaches r = d, at 50 digits (an independent quadratic).

    A bond R = (1 - h) Q n/sqrt2 (n a permutation of (+-1, +-1, 0)) has |F R|^2 = |R|^2 + 2 s gamma R_x R_y +
    gamma^2 R_y^2 under x -> x + s gamma y; it opens where that equals 1.
    """
    import itertools

    import mpmath as mp

    with mp.workdps(50):
        if ORI[ori] is None:
            Q = mp.eye(3)
        else:
            x, y = (mp.matrix(v) / mp.norm(mp.matrix(v)) for v in ORI[ori])
            z = mp.matrix([x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]])
            Q = mp.matrix([[x[j] for j in range(3)], [y[j] for j in range(3)], [z[j] for j in range(3)]])
        a = 1 - mp.mpf(h)
        best = None
        for n in set(itertools.permutations((1, 1, 0))) | set(itertools.permutations((1, -1, 0))):
            for sgn in (1, -1):
                R = Q * mp.matrix([sgn * c for c in n]) * a / mp.sqrt(2)
                A, B, C = R[1] ** 2, 2 * sense * R[0] * R[1], a * a - 1
                if A == 0:
                    continue
                g = (-B + mp.sqrt(B * B - 4 * A * C)) / (2 * A)  # the positive root (C < 0)
                best = g if best is None or g < best else best
        return best


@pytest.mark.slow
@pytest.mark.parametrize("ori,sense", [("x=[1-10],y=[111]", 1), ("x=[11-2],y=[111]", 1), ("x=[11-2],y=[111]", -1),
                                       (None, 1)])
def test_fcc_small_h_yields_in_the_narrow_window_before_a_bond_opens(ori, sense):
    """fcc at small h: the first instability lies in a window ~h^2 wide just before a bond opens.

    After the bond opens the rest of the crystal can be stable again, so no regular strain grid
    sees the window, and two branches soften side by side there (x || [11-2], negative sense: a
    narrow valley goes first at 1 - 48 h^2, a broad one at 1 - 9 h^2). The reference (direct
    sums, a 100 000-point sphere with zoom) must be stable just below gamma_c and unstable just
    above, and the window must scale as h^2 down to h = 1e-6 (mpmath there).
    """
    sname = "positive" if sense > 0 else "negative"
    fracs = {}
    for h in (1e-4, 1e-6):
        m = Model("fcc", "hertz", h=h, orientation=ori, sense=sname)
        c = continuum_yield(m)
        gb = _opening_strain(h, ori, sense)
        g_c = c.precise[0] if c.precise else c.gamma_c
        assert math.copysign(1, c.gamma_c) == sense and abs(g_c) < gb
        fracs[h] = float((1 - abs(g_c) / gb) / h**2)
        if h == 1e-4:
            window = float(gb) - abs(c.gamma_c)
            for g, stable in ((abs(c.gamma_c) - 0.2 * window, True), (abs(c.gamma_c) + 0.2 * window, False)):
                S = ref.primitive_lab("fcc", m.spacing, sense * g, ref.rotation(ORI[ori]))
                w, _ = ref.min_lam2(S, ref.POTS["hertz"], n=100_000)
                assert (w > 0) == stable, (g, w)
    assert 1 < fracs[1e-4] < 100 and abs(fracs[1e-6] / fracs[1e-4] - 1) < 1e-3, fracs


@settings(max_examples=30, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(logh=st.floats(-10, math.log10(0.3)), pot=st.sampled_from(["hertz", "powerlaw:2", "powerlaw:5/4", "powerlaw:3"]),
       case=st.sampled_from([("triangular", None), ("triangular", 30), ("fcc", "x=[1-10],y=[111]"),
                             ("fcc", "x=[11-2],y=[111]"), ("fcc", None)]),
       sense=st.sampled_from(["positive", "negative"]))
def test_property_float64_error_bound_bounds_the_error(logh, pot, case, sense):
    """The float64 root's stated bound holds against the 30-digit root, over h, potentials, lattices and senses."""
    lattice, ori = case
    m = Model(lattice, pot, h=10**logh, orientation=ori, sense=sense)
    try:
        c = continuum_yield(m, precise=False)
    except NoYieldError:
        return  # unstable at rest, or no yield on the path (tested elsewhere)
    p = continuum_yield(m, precise=True, digits=30)
    g = float(p.precise[0])
    assert abs(c.gamma_c - g) <= c.error * abs(g) + 1e-300, (c.gamma_c, g, c.error)


def test_precise_root_in_a_window_narrower_than_float64_before_an_opening():
    """alpha = 5/4 at h = 3.8e-6: the instability starts ~h^5 of the strain before a bond opens. float64 puts the
    root at the opening (its bound says 8e-15, right) and its bracket's upper end a rounding short of it; the mpmath
    refinement looks below and just past the opening for the soft side instead of giving up."""
    m = Model("triangular", "powerlaw:5/4", h=3.831509392531155e-06, orientation=30)
    c = continuum_yield(m, precise=False)
    p = continuum_yield(m, precise=True, digits=30)
    g = float(p.precise[0])
    assert abs(c.gamma_c - g) <= c.error * g and p.method.startswith("mpmath")
    assert ellipticity(m, [g * (1 - 1e-12)], polish=True)[0] > 0
