"""Orientations: identity from the exact matrix (never the label), labels that parse back, a strict grammar."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.model.orientation import parse_orientation

N_MILLER = 150
N_FLOAT = 150


def _perpendicular(a, b):
    """An integer vector c != 0 perpendicular to a (b a seed direction): c = a x b reduced."""
    c = np.cross(a, b)
    g = math.gcd(*[abs(int(x)) for x in c]) or 1
    return tuple(int(x) // g for x in c)


miller_vec = st.tuples(*[st.integers(-14, 14)] * 3).filter(any)


@st.composite
def miller_pairs(draw):
    a = draw(miller_vec)
    b = draw(miller_vec)
    c = _perpendicular(a, b)
    if not any(c):
        c = _perpendicular(a, (1, 0, 0)) if any(_perpendicular(a, (1, 0, 0))) else _perpendicular(a, (0, 1, 0))
    axes = draw(st.sampled_from([("x", "y"), ("y", "z"), ("x", "z"), ("y", "x")]))
    sep = draw(st.sampled_from([",", " ", ", "]))
    text = f"{axes[0]}=[{sep.join(map(str, a))}],{axes[1]}=[{sep.join(map(str, c))}]"
    return text


@settings(derandomize=True, max_examples=N_MILLER, deadline=None)
@given(text=miller_pairs())
def test_miller_label_round_trips_and_identity_is_the_matrix(text):
    o = parse_orientation(text, 3)
    back = parse_orientation(o.label, 3)
    assert back == o and hash(back) == hash(o) and back.label == o.label
    assert np.array_equal(back.Q, o.Q)
    Q = o.Q
    assert np.allclose(Q @ Q.T, np.eye(3), atol=1e-14) and abs(np.linalg.det(Q) - 1) < 1e-13


@settings(derandomize=True, max_examples=N_MILLER, deadline=None)
@given(t1=miller_pairs(), t2=miller_pairs())
def test_distinct_miller_matrices_give_distinct_keys(t1, t2):
    """Injective: equal keys exactly when the rotation matrices are equal (the labels may collide only then)."""
    o1, o2 = parse_orientation(t1, 3), parse_orientation(t2, 3)
    same_matrix = np.array_equal(np.rint(o1.Q * 1e12), np.rint(o2.Q * 1e12))
    assert (o1 == o2) == same_matrix
    assert (o1.label == o2.label) <= (o1 == o2)
    # and distinct results: two fcc crystals turned differently have different lab-frame bonds (and models)
    m1, m2 = (Model("fcc", "hertz", h=0.05, orientation=o) for o in (t1, t2))
    bonds = [{tuple(x) for x in np.round(np.concatenate([m.bonds.e, -m.bonds.e]), 9)} for m in (m1, m2)]
    assert (m1 == m2) == (o1 == o2)
    if o1 == o2:
        assert bonds[0] == bonds[1]
    else:  # another crystal, unless the two rotations differ by a symmetry of the cube
        assert (bonds[0] != bonds[1]) or _cubic_symmetric(o1.Q, o2.Q)


def _cubic_symmetric(Q1, Q2):
    """Q2 = Q1 S for a symmetry S of the cube (the same fcc crystal in the lab, though another rotation)."""
    S = Q1.T @ Q2
    return np.allclose(S, np.rint(S), atol=1e-12)


def test_the_issue_pair_are_two_crystals_with_their_own_yield_points():
    """x=[1 10 1] and x=[11 0 1] once shared the label x=[1101] (and a cached yield strain)."""
    from yieldphonon.numeric.yielding import continuum_yield

    a = Model("fcc", "hertz", h=0.05, orientation="x=[1 10 1],y=[1 1 -11]")
    b = Model("fcc", "hertz", h=0.05, orientation="x=[11 0 1],y=[1 1 -11]")
    assert a != b and a.key != b.key and a.orientation.label != b.orientation.label
    ga, gb = continuum_yield(a).gamma_c, continuum_yield(b).gamma_c
    # each against a fresh model built from its own label (no cache shared with the other)
    assert ga == pytest.approx(0.1035848, abs=1e-6) and gb == pytest.approx(0.1023678, abs=1e-6)
    assert Model("fcc", "hertz", h=0.05, orientation=b.orientation.label) == b


def test_compact_labels_stay_for_single_digits():
    assert parse_orientation("x=[1,-1,0],y=[1,1,1]", 3).label == "x=[1-10],y=[111]"
    assert parse_orientation("x=[2-20],y=[333]", 3).label == "x=[1-10],y=[111]"
    assert parse_orientation("x=[1 10 1],y=[1 1 -11]", 3).label == "x=[1,10,1],y=[1,1,-11]"


@pytest.mark.parametrize("bad", ["x=[1-10]],y=[111]", "x=[1-10],y=[111]]", "x=[[1-10],y=[111]",
                                 "x=[\u0661-\u0661\u0660],y=[111]", "x=[1-10],y=[\uff11\uff11\uff11]",
                                 "x=[1101],y=[11-11]", "x=[1-1 0],y=[111]", "x=[1,-1,0,],y=[111]",
                                 "x=[1-10];y=[111]", "x=[1-10],,y=[111]", "x=[+1-10],y=[111]", "x = [1-10]"])
def test_miller_grammar_is_strict_ascii(bad):
    with pytest.raises(ParameterError, match="orientation"):
        parse_orientation(bad, 3)


def test_2d_angles_one_matrix_per_rotation():
    assert parse_orientation(390, 2) == parse_orientation(30, 2) == parse_orientation("-330", 2)
    assert parse_orientation(360, 2) == parse_orientation(None, 2)
    o = parse_orientation(7.5, 2)
    assert o.label == "15/2" and parse_orientation(o.label, 2) == o == parse_orientation(np.float64(7.5), 2)
    assert parse_orientation(30, 2) != parse_orientation(30.000000001, 2)


# --------------------------------------------------------------------------- float forms
unit = st.floats(-1, 1, allow_nan=False, allow_infinity=False)


@st.composite
def shear_systems(draw):
    n = np.array([draw(st.floats(-5, 5)) for _ in range(3)])
    if np.linalg.norm(n) < 1e-3:
        n = np.array([1.0, 1.0, 1.0])
    t = np.array([draw(st.floats(-5, 5)) for _ in range(3)])
    s = np.cross(n, t)
    if np.linalg.norm(s) < 1e-3:
        s = np.cross(n, [1.0, 0.3, -0.2])
    return n, s


@settings(derandomize=True, max_examples=N_FLOAT, deadline=None)
@given(sys=shear_systems())
def test_shear_system_orientation(sys):
    n, s = sys
    o = parse_orientation({"normal": n, "direction": s}, 3)
    Q = o.Q
    assert np.allclose(Q @ Q.T, np.eye(3), atol=1e-14) and abs(np.linalg.det(Q) - 1) < 1e-14
    # simple shear x -> x + gamma y shears along lab x = s on the planes with normal lab y = n
    assert np.allclose(Q[0], s / np.linalg.norm(s), atol=1e-12) and np.allclose(Q[1], n / np.linalg.norm(n), atol=1e-15)
    back = parse_orientation(o.label, 3)
    assert back == o and np.array_equal(back.Q, Q)  # bit for bit
    m = parse_orientation(Q, 3)
    assert m == o and np.array_equal(parse_orientation(m.label, 3).Q, Q)
    # identity: the exact binary entries; the last bit matters
    Q2 = Q.copy()
    Q2[2, 2] = np.nextafter(Q2[2, 2], 2.0)
    assert parse_orientation(Q2, 3) != o


def test_shear_system_in_the_model_and_its_mirror():
    o = {"normal": [1, 1, 1], "direction": [1, -1, 0]}
    m = Model("fcc", "hertz", h=0.05, orientation=o)
    mi = Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]")
    assert np.allclose(m.orientation.Q, mi.orientation.Q, atol=1e-15) and m != mi  # exact vs float data
    assert Model("fcc", "hertz", h=0.05, orientation=m.orientation.label) == m
    assert np.allclose(np.sort(m.bonds.e, axis=0), np.sort(mi.bonds.e, axis=0), atol=1e-14)


@pytest.mark.parametrize("bad", [{"normal": [1, 1, 1], "direction": [1, 0, 0]}, {"normal": [1, 1, 1]},
                                 {"normal": [0, 0, 0], "direction": [1, 0, 0]},
                                 {"normal": [1, 1, 1], "direction": [1, -1, 1e-11]},
                                 {"normal": [1, 1, float("nan")], "direction": [1, -1, 0]},
                                 {"normal": ["1", 1, 1], "direction": [1, -1, 0]},
                                 {"normal": [1, 1], "direction": [1, -1]},
                                 [[1, 0, 0], [0, 1, 0], [0, 0, -1]], [[1, 1e-11, 0], [0, 1, 0], [0, 0, 1]],
                                 [[1, 0], [0, 1]], "Q=[[1,0,0],[0,1,0]]", "n=[1,1,1],d=[1,-1,0x]",
                                 "n=[1,1,1],d=[1,-1,\u0661]", "n=[1,1,1],d=[1,-1,0],q=[1]", True, 1.5])
def test_bad_float_orientations(bad):
    with pytest.raises(ParameterError, match="orientation"):
        parse_orientation(bad, 3)


def test_2d_shear_system_and_matrix():
    # lab x along the crystal's [1 1]: the crystal is turned by -45 degrees against the lab (rows of Q = lab axes)
    o = parse_orientation({"normal": [-1, 1], "direction": [1, 1]}, 2)
    assert np.allclose(o.Q, parse_orientation(-45, 2).Q, atol=1e-15) and parse_orientation(o.label, 2) == o
    with pytest.raises(ParameterError, match="turned by \\+90"):
        parse_orientation({"normal": [1, -1], "direction": [1, 1]}, 2)
    q = parse_orientation(parse_orientation(45, 2).Q, 2)
    assert parse_orientation(q.label, 2) == q


def test_models_round_trip_through_the_dem_job_spec():
    """The LAMMPS worker rebuilds the model from model_spec: the same model, for every orientation form."""
    from yieldphonon.dem.md import model_from_spec, model_spec
    import json

    for kw in ({"orientation": "x=[1 10 1],y=[1 1 -11]"}, {"orientation": {"normal": [1, 2, 3], "direction": [3, 0, -1]}},
               {"orientation": "x=[11-2],y=[111]", "sense": "negative"}, {}):
        for h in (0.05, "0.05", 1e-7):
            m = Model("fcc", "hertz", h=h, **kw)
            assert model_from_spec(json.loads(json.dumps(model_spec(m)))) == m
    for lat in ([[4, 3], [5, 4]], [["1", "0"], ["0.5", "sqrt(3)/2"]], [[0, 2, 2], [2, 0, 2], [2, 2, 1]]):
        m = Model(lat, "hertz", h=0.1)  # custom lattices: reduced once, the same lattice when rebuilt
        assert model_from_spec(json.loads(json.dumps(model_spec(m)))) == m
