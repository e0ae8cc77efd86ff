"""Crystals with a basis in the model: exact hcp geometry, Miller-Bravais orientations, bond sets, hostile input."""

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.model.basis import BASIS_LATTICES, BasisLattice, get_basis_lattice
from yieldphonon.model.basis_model import BasisModel
from yieldphonon.model.miller_bravais import parse_hex_orientation

HCP = BASIS_LATTICES["hcp"]
S3 = math.sqrt(3)


def test_hcp_cell_is_exact_and_ideal():
    lat = HCP.lattice
    assert lat.gram == ((1, Fraction(-1, 2), 0), (Fraction(-1, 2), 1, 0), (0, 0, Fraction(8, 3)))
    assert np.allclose(lat.primitive, [[1, 0, 0], [-0.5, S3 / 2, 0], [0, 0, math.sqrt(8 / 3)]], atol=1e-16)
    assert HCP.positions == ((0, 0, 0), (Fraction(1, 3), Fraction(2, 3), Fraction(1, 2)))
    # the second site: (0, 1/sqrt3, sqrt(2/3)), at distance 1 from the origin (ideal c/a)
    assert np.allclose(HCP.cartesian[1], [0, 1 / S3, math.sqrt(2 / 3)], atol=1e-15)


def test_hcp_has_twelve_exact_nearest_neighbours_per_site():
    m = BasisModel("hcp", "hertz", h=0.05)
    b = m.bonds
    touching = b.norm_minus_ell == 0  # exactly: |e|^2 = 1 on the rational Gram matrix
    assert np.count_nonzero(touching) == 12
    for site in (0, 1):
        # a bond within one sublattice counts twice for its site (both ends), one between sublattices once
        count = 2 * np.sum(touching & (b.p == site) & (b.q == site)) + np.sum(touching & (b.p != b.q) & ((b.p == site) | (b.q == site)))
        assert count == 12
    assert np.count_nonzero(touching & (b.p == b.q)) == 6  # 3 in-plane pairs per sublattice
    # every other bond of the set is beyond contact at rest (the skin and the path's bonds)
    assert np.all(b.norm[~touching] > 1.0)


def test_rest_gap_of_a_contact_is_h_exactly():
    from yieldphonon.numeric.basis.state import basis_state

    for h in (0.05, 1e-12):
        st = basis_state(BasisModel("hcp", "hertz", h=h), 0.0)
        touching = BasisModel("hcp", "hertz", h=h).bonds.norm_minus_ell == 0
        assert np.all(st.xi[touching] == h)
    st = basis_state(BasisModel("square-ab", "hertz", h=0.05), 0.0)
    b = BasisModel("square-ab", "hertz", h=0.05).bonds
    t = b.norm_minus_ell == 0
    assert np.count_nonzero(t) == 6
    assert np.allclose(st.xi[t], 0.05 * b.ell[t], rtol=1e-15, atol=0)  # overlap h d_pq for every contact


@pytest.mark.parametrize("lat,ori", [("triangular", None), ("triangular", 30), ("square", None), ("sc", None),
                                     ("bcc", "x=[1-10],y=[111]"), ("fcc", "x=[1-10],y=[111]"), ("fcc", "x=[100],y=[011]")])
def test_a_bravais_lattice_is_a_one_site_basis_with_the_same_bonds(lat, ori):
    for pot, kw in (("hertz", {"h": 0.05}), ("lj:5/2", {})):
        m = yp.Model(lat, pot, orientation=ori, **kw)
        mb = BasisModel(lat, pot, orientation=ori, **kw)
        assert mb.n_sites == 1 and mb.bonds.skin == 0
        assert np.array_equal(m.bonds.n, mb.bonds.n)
        for a, b in (("e", "e"), ("norm", "norm"), ("norm_minus_one", "norm_minus_ell"), ("Ge", "Ge"), ("lin", "lin"),
                     ("quad", "quad")):
            assert np.array_equal(getattr(m.bonds, a), getattr(mb.bonds, b))


# ------------------------------------------------------------------ Miller-Bravais
def test_miller_bravais_frame():
    Q = parse_hex_orientation("x=[2-1-10],y=[0001]", HCP.lattice).Q
    assert np.allclose(Q, [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-16)
    Q = parse_hex_orientation("x=[01-10],y=[0001]", HCP.lattice).Q  # [01-10] = a1 + 2 a2 = (0, sqrt3, 0)
    assert np.allclose(Q, [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=1e-16)
    o = parse_hex_orientation("y=[0001],z=[2-1-10]", HCP.lattice)
    assert o.label == "y=[0001],z=[2-1-10]" and np.allclose(o.Q @ o.Q.T, np.eye(3), atol=1e-15)
    assert parse_hex_orientation("x=[2,-1,-1,0],y=[0,0,0,1]", HCP.lattice) == parse_hex_orientation(
        "x=[2-1-10],y=[0001]", HCP.lattice)


@st.composite
def basal_and_c(draw):
    u = draw(st.integers(-12, 12))
    v = draw(st.integers(-12, 12))
    if u == 0 and v == 0:
        u = 1
    w = draw(st.integers(1, 9))
    return (u, v, -u - v, 0), (0, 0, 0, w)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(basal_and_c())
def test_miller_bravais_rows_are_the_lattice_directions(dirs):
    a, c = dirs
    text = "x=[" + ",".join(map(str, a)) + "],y=[" + ",".join(map(str, c)) + "]"
    Q = parse_hex_orientation(text, HCP.lattice).Q
    A = HCP.lattice.primitive
    va = (a[0] - a[2]) * A[0] + (a[1] - a[2]) * A[1] + a[3] * A[2]
    assert np.allclose(Q[0], va / np.linalg.norm(va), atol=1e-14)
    assert np.allclose(Q[1], [0, 0, 1], atol=1e-15)
    assert np.allclose(Q @ Q.T, np.eye(3), atol=1e-14) and np.linalg.det(Q) == pytest.approx(1.0, abs=1e-14)


@pytest.mark.parametrize("text,match", [
    ("x=[2-1-11],y=[0001]", "not perpendicular"),
    ("x=[2-1-20],y=[0001]", "u \\+ v \\+ t = 0"),
    ("x=[1000],y=[0001]", "u \\+ v \\+ t = 0"),
    ("x=[100],y=[001]", "four-index"),
    ("x=[0000],y=[0001]", "not all zero"),
    ("x=[2-1-10],x=[0001]", "twice"),
    ("x=[2-1-10]", "exactly two"),
])
def test_miller_bravais_refusals(text, match):
    with pytest.raises(ParameterError, match=match):
        BasisModel("hcp", "hertz", h=0.05, orientation=text)


def test_other_orientation_forms_pass_through_for_hcp():
    m = BasisModel("hcp", "hertz", h=0.05, orientation={"normal": [0, 0, 1], "direction": [1, 0, 0]})
    assert np.allclose(m.orientation.Q, [[1, 0, 0], [0, 0, 1], [0, -1, 0]], atol=1e-15)


# ------------------------------------------------------------------ hostile input
@pytest.mark.parametrize("kwargs,name", [
    (dict(positions=[[0, 0], [0.5]]), "positions"),
    (dict(positions=[[0, 0, 0]]), "positions"),
    (dict(positions=[[0, 0], [1, 0]]), "positions"),  # the same site modulo the cell
    (dict(positions=[[0, 0], ["1/2", "1/2"], [0.5, 0.5]]), "positions"),
    (dict(positions=[[0, 0], [float("nan"), 0]]), "positions"),
    (dict(positions=[[0, 0], [1e-9, 0.999999999]]), "positions"),  # overlapping through a periodic image
    (dict(positions=[[0, 0], [1e300, 0]]), "positions"),
    (dict(positions=[]), "positions"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 2], radii=[0.5, 0.3]), "radii"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, -1]), "species"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0]), "species"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], radii=[0.5, -0.1]), "radii"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], radii=[0.5, float("nan")]), "radii"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], radii=[0.5, 1e9]), "radii"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], radii=[0.5, "__import__('os')"]), "radii"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], masses=[1, 0]), "masses"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], masses=[1, float("inf")]), "masses"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], contacts=[(0, 3)]), "contacts"),
    (dict(positions=[[0, 0], [0.5, 0.5]], species=[0, 1], contacts=[]), "contacts"),
])
def test_bad_basis_is_refused_by_name(kwargs, name):
    with pytest.raises(ParameterError) as exc:
        BasisLattice.build("square", **kwargs)
    assert exc.value.name == name


@pytest.mark.parametrize("vectors", [[[1, 0], [2, 0]], [[float("nan"), 0], [0, 1]], [[1e300, 0], [0, 1]],
                                     [[0, 1], [1, 0]], [[1, 0, 0], [0, 1]], "hexagonal"])
def test_bad_cell_is_refused(vectors):
    with pytest.raises(ParameterError) as exc:
        BasisLattice.build(vectors, [[0, 0]])
    assert exc.value.name == "lattice"


@pytest.mark.parametrize("kw,name", [(dict(h=float("nan")), "h"), (dict(h=-0.1), "h"), (dict(h=1.5), "h"),
                                     (dict(h=1e300), "h"), (dict(spacing=1e-9), "spacing"),
                                     (dict(h=0.05, gamma_max=float("inf")), "gamma_max"),
                                     (dict(h=0.05, sense="sideways"), "sense")])
def test_bad_model_parameters(kw, name):
    with pytest.raises(ParameterError) as exc:
        BasisModel("hcp", "hertz", **kw)
    assert exc.value.name == name


def test_unknown_and_non_interacting():
    with pytest.raises(ParameterError, match="unknown lattice"):
        get_basis_lattice("wurtzite")
    lat = BasisLattice.build("square", [[0, 0], ["1/2", "1/2"]], species=[0, 1], radii=["1/2", "1/10"],
                             contacts=[(1, 1)])
    with pytest.raises(ParameterError, match="no contact"):
        BasisModel(lat, "hertz", h=0.05)


def test_identity_is_the_exact_data():
    a = BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[0001]")
    b = BasisModel("hcp", "hertz", h=0.05, orientation="x=[2,-1,-1,0],y=[0,0,0,1]")
    assert a == b and hash(a) == hash(b)
    assert a != a.with_(h="0.05") and a != a.with_(sense="negative")
    with pytest.raises(AttributeError):
        a.h = 0.1
    assert a.describe()["sites"] == 2 and a.describe()["positions"][1] == ["1/3", "2/3", "1/2"]


def test_the_bravais_model_points_a_basis_crystal_to_basis_model():
    with pytest.raises(ParameterError, match="BasisModel"):
        yp.Model("hcp", "hertz", h=0.05)
    assert yp.model.BasisModel is BasisModel and "hcp" in yp.model.BASIS_LATTICES


@st.composite
def random_2d_basis(draw):
    """A seeded random 2D cell (not reduced), 1-3 sites of 1-2 species, radii around 1/2."""
    a1 = (1.0, 0.0)
    a2 = (draw(st.floats(-0.6, 0.6)), draw(st.floats(0.7, 1.4)))
    n = draw(st.integers(1, 3))
    pos = [[0, 0]] + [[draw(st.floats(0.05, 0.95)), draw(st.floats(0.05, 0.95))] for _ in range(n - 1)]
    species = [draw(st.integers(0, 1)) for _ in range(n)]
    radii = [draw(st.floats(0.25, 0.6)), draw(st.floats(0.25, 0.6))][: max(species) + 1]
    g = draw(st.floats(-0.5, 0.5))
    return [a1, a2], pos, species, radii, g


@settings(max_examples=60, deadline=None, derandomize=True)
@given(random_2d_basis())
def test_the_bond_set_holds_every_pair_inside_its_cutoff(case):
    """Brute force: every (p, q, n) with |a F e| < d_pq at a strain of the path is in the bond set."""
    from hypothesis import assume

    vecs, pos, species, radii, g = case
    try:
        lat = BasisLattice.build(vecs, pos, species=species, radii=radii)
    except ParameterError:
        assume(False)
        return
    try:
        m = BasisModel(lat, "hertz", spacing=0.9, gamma_max=0.5)
        have = {(int(p), int(q), tuple(int(x) for x in n)) for p, q, n in zip(m.bonds.p, m.bonds.q, m.bonds.n)}
    except ParameterError as exc:  # refused as having no contact: then brute force must find none either
        assert "no contact" in str(exc)
        have = set()
    A = lat.primitive * 0.9
    F = np.eye(2) + g * np.array([[0.0, 1.0], [0.0, 0.0]])
    x = lat.fractional @ A
    for p in range(lat.n_sites):
        for q in range(lat.n_sites):
            dpq = lat.diameter(species[p], species[q])
            for n in np.ndindex(21, 21):
                nn = np.array(n) - 10
                if p == q and not nn.any():
                    continue
                R = F @ (nn @ A + x[q] - x[p])
                if np.linalg.norm(R) < dpq * (1 - 1e-9):
                    if p < q or (p == q and nn[np.nonzero(nn)[0][0]] > 0):
                        key = (p, q, tuple(int(v) for v in nn))
                    else:  # the same bond seen from the other end
                        key = (q, p, tuple(int(v) for v in -nn))
                    assert key in have, key
