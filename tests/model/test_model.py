"""The model object: specs are data, parsed strictly; the bond set is complete."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from reference import crystal as ref
from yieldphonon.errors import ParameterError
from yieldphonon.expressions import evaluate, parse, parse_number
from yieldphonon.model import LATTICES, Model, custom, get_potential
from yieldphonon.model.orientation import parse_orientation

INJECTIONS = [
    '__import__("os").system("echo PWNED")', "exec('1')", "lambda: 1", "().__class__", "open('/etc/passwd')",
    "r.__class__", "1 if 1 else 2", "[1, 2]", "{'a': 1}", "a; b", "9**9**9", "-(" * 200 + "1" + ")" * 200,
    "x" * 5000, "", "   ", "1e309", "sqrt(-1)**0.5", "f'{1}'", "import os",
]


@pytest.mark.parametrize("text", INJECTIONS)
def test_expressions_refuse_code(text):
    with pytest.raises(ParameterError):
        e = parse(text, ("r", "d", "kappa"), name="energy")
        evaluate(e, {"r": 0.5, "d": 1, "kappa": 1}, name="energy")


@pytest.mark.parametrize("text", INJECTIONS + ["1.5.2", "3/0", "-", "1/2/3", "0x10", "1_000"])
def test_powerlaw_alpha_is_a_strict_number(text):
    with pytest.raises(ParameterError, match="potential"):
        get_potential("powerlaw:" + text)


@pytest.mark.parametrize("spec,value", [("5/2", 2.5), ("2.5", 2.5), ("3", 3.0), ("1.25", 1.25), ("6", 6.0)])
def test_powerlaw_alpha_exact(spec, value):
    p = get_potential("powerlaw:" + spec)
    assert float(p.exponent) == value or p.name == "hertz"


@pytest.mark.parametrize("alpha", ["0.5", "0", "-1", "7", "1e9"])
def test_powerlaw_alpha_range(alpha):
    with pytest.raises(ParameterError, match="potential"):
        get_potential("powerlaw:" + alpha)


def test_parse_number_grammar():
    assert parse_number("5/2") == parse_number("2.5") == parse_number("25e-1")
    assert parse_number("-3/4") < 0
    for bad in ("1+1", "2**3", "pi", "1/2/3", "nan", "inf"):
        with pytest.raises(ParameterError):
            parse_number(bad)


def test_potentials_with_one_name_stay_distinct_keys():
    """Potential hashes by (name, kernel) only: equal potentials hash equal, and two different potentials that share
    a name collide in the hash but not in equality, so the kernel cache and the models keep them apart."""
    a = custom("a", "2*kappa*(d - r)**(5/2)/5", "d", exponent="3/2")
    a2 = custom("a", "2*kappa*(d - r)**(5/2)/5", "d", exponent="3/2")
    b = custom("a", "2*kappa*(d - r)**(7/2)/7", "d", exponent="5/2")
    assert a == a2 and hash(a) == hash(a2) and a != b and hash(a) == hash(b)
    assert {a: 1, b: 2}[a] == 1 and {a: 1, b: 2}[b] == 2 and len({a, a2, b}) == 2
    ma, mb = Model("triangular", a, h=0.05), Model("triangular", b, h=0.05)
    assert ma != mb and ma.kernel is not mb.kernel
    xi = np.array([0.01, 0.04])
    assert np.allclose(ma.kernel.pair(xi)[1], -xi**1.5) and np.allclose(mb.kernel.pair(xi)[1], -xi**2.5)
    assert get_potential("hertz") == get_potential("hertz") and hash(get_potential("hertz")) == hash(get_potential("hertz"))


def test_custom_potential_from_text_is_parsed_not_executed(tmp_path):
    p = custom("lj25", "4*kappa*((d/r)**12-(d/r)**6)", "5*d/2", spacing="2**(1/6)*d - d/10")
    assert p.cutoff_value == 2.5 and abs(p.spacing_value() - (2 ** (1 / 6) - 0.1)) < 1e-15
    for bad in INJECTIONS[:6]:
        with pytest.raises(ParameterError):
            custom("bad", bad, "d")
    f = tmp_path / "soft.toml"
    f.write_text('name = "soft"\nenergy = "2*kappa*(d - r)**(5/2)/5"\ncutoff = "d"\nexponent = "3/2"\n')
    assert get_potential(str(f)).exponent == 1.5
    assert get_potential(str(f)).power_law
    # the exponent is checked against the energy; a correction term keeps it but is no pure power law
    with pytest.raises(ParameterError, match="does not match the energy"):
        custom("wrong", "kappa*(d - r)**3/3", "d", exponent="3/2")
    with pytest.raises(ParameterError, match="does not match the energy"):
        custom("shifted", "2*kappa*(d - r)**(5/2)/5 + kappa/100", "d", exponent="3/2")
    plus = custom("plus", "kappa*(d - r)**(5/2)*(2/5 + (d - r)/7)", "d", exponent="3/2")
    assert plus.exponent == 1.5 and not plus.power_law
    assert not Model("triangular", plus, h=0.05).is_paper_family and Model("triangular", "hertz", h=0.05).is_paper_family
    from yieldphonon.symbolic.yielding import yield_series

    with pytest.raises(ParameterError, match="pure power-law"):
        yield_series(plus, 1)
    f.write_text('name = "x"\nenergy = "__import__(\'os\')"\ncutoff = "d"\n')
    with pytest.raises(ParameterError, match="only numbers"):
        get_potential(str(f))
    f.write_text('name = "x"\nenergy = "r"\ncutoff = "d"\nsurprise = 1\n')
    with pytest.raises(ParameterError, match="unknown keys"):
        get_potential(str(f))


@pytest.mark.parametrize("spec,row2", [("x=[1-10],y=[111]", [-1, -1, 2]), ("x=[11-2],y=[111]", [1, -1, 0]),
                                       ("y=[111],z=[1-10]", [1, 1, -2]), ("x=[1,-1,0],y=[1,1,1]", [-1, -1, 2])])
def test_miller_orientation_right_handed(spec, row2):
    o = parse_orientation(spec, 3)
    Q = o.Q
    assert np.allclose(Q @ Q.T, np.eye(3), atol=1e-15) and abs(np.linalg.det(Q) - 1) < 1e-14
    z = Q[2] if "z" not in spec else Q[0]
    want = np.array(row2, float) / np.linalg.norm(row2)
    assert np.allclose(z, want, atol=1e-15)


@pytest.mark.parametrize("bad", ["x=[100],y=[110]", "x=[1-10]", "x=[111],x=[1-10]", "x=[000],y=[111]",
                                 "x=[1a0],y=[001]", "[100],[010]", "x=[1-10],y=[111],z=[11-2]"])
def test_bad_miller(bad):
    with pytest.raises(ParameterError):
        parse_orientation(bad, 3)


def test_miller_text_on_a_2d_lattice_says_what_a_2d_orientation_is():
    with pytest.raises(ParameterError, match="angle in degrees.*3D lattices"):
        parse_orientation("x=[1-10],y=[111]", 2)
    assert parse_orientation("30deg", 2).angle == 30


def _brute_bonds(lattice, spacing, rc, gmax, Q=None):
    """All lattice vectors that come inside rc for some |gamma| <= gmax (fine scan), one per +-pair."""
    found = set()
    for g in np.linspace(-gmax, gmax, 241):
        S = ref.primitive_lab(lattice, spacing, g, Q)
        inv = np.linalg.inv(S)
        for R in ref.neighbours(S, rc * (1 - 1e-9), nmax=6):
            n = np.rint(R @ inv).astype(int)
            n = tuple(n if n[np.nonzero(n)[0][0]] > 0 else -n)
            found.add(n)
    return found


@pytest.mark.parametrize("lattice,pot,kw", [("triangular", "hertz", {"h": 0.05}), ("triangular", "lj:2.5", {}),
                                            ("square", "wca", {}), ("fcc", "hertz", {"h": 0.2}),
                                            ("bcc", "lj:2.5", {}), ("sc", "hertz", {"h": 0.3})])
def test_bond_set_is_complete(lattice, pot, kw):
    m = Model(lattice, pot, **kw)
    got = {tuple(int(x) for x in n) for n in m.bonds.n}
    want = _brute_bonds(lattice, m.spacing, m.potential.cutoff_value, m.gamma_max)
    assert want <= got  # the model may keep bonds that only touch the cutoff at the path's end
    assert all(min(np.linalg.norm(np.array(n) @ ref.primitive_lab(lattice, m.spacing, g)) for g in
                   np.linspace(-0.6, 0.6, 1201)) < m.potential.cutoff_value * (1 + 1e-6) for n in got)


def test_lj_has_more_shells_than_wca():
    assert len(Model("triangular", "lj:2.5").bonds) == 13 and len(Model("triangular", "wca").bonds) == 3


@settings(max_examples=10, deadline=None, derandomize=True)
@given(h=st.floats(1e-12, 0.6), lattice=st.sampled_from(["triangular", "square", "sc"]))
def test_bond_set_along_a_sweep_over_h_is_complete_and_shared_read_only(h, lattice):
    """The bond set of each h is a cached prefix of its box (sweeps share it): complete against brute force at
    every h, the same object for models on the same side of every shell, and read-only."""
    m = Model(lattice, "hooke", h=h)
    got = {tuple(int(x) for x in n) for n in m.bonds.n}
    assert _brute_bonds(lattice, m.spacing, 1.0, m.gamma_max) <= got
    assert Model(lattice, "hooke", h=h).bonds is m.bonds
    with pytest.raises(ValueError, match="read-only"):
        m.bonds.lin[0] = 0.0


@pytest.mark.parametrize("kw", [{"h": float("nan")}, {"h": 1.0}, {"h": 0.0}, {"h": -0.1}, {"h": 1e-13}, {"h": "abc"},
                                {"h": 0.05, "spacing": 0.9}, {"h": 0.05, "sense": "sideways"},
                                {"h": 0.05, "gamma_max": 3}, {"h": 0.05, "loading": "twist"},
                                {"h": 0.05, "orientation": "x=[1-10],y=[111]"}, {"h": 1j}, {"h": 10**400},
                                {"spacing": -10**400}, {"h": float("inf")}, {"h": True}])
def test_model_refuses_bad_specs(kw):
    with pytest.raises(ParameterError):
        Model("triangular", "hertz", **kw)


def test_contact_needs_h():
    with pytest.raises(ParameterError, match="h"):
        Model("triangular", "hertz")
    with pytest.raises(ParameterError, match="no contact"):
        Model("triangular", custom("far", "kappa*(d - r)**2/2", "d", spacing="6*d/5"))


@settings(max_examples=10, deadline=None, derandomize=True)
@given(h=st.floats(1e-12, 0.6), lattice=st.sampled_from(sorted(LATTICES)))
def test_gap_of_nearest_neighbours_is_h_exactly(h, lattice):
    m = Model(lattice, "hertz", h=h)
    nn = m.bonds.norm_minus_one == 0
    assert np.any(nn) and m.deficit == h


def test_custom_lattice_is_rescaled_to_unit_nearest_neighbour():
    m = Model([[2, 0], [1, 2]], "hertz", h=0.05)
    assert min(m.bonds.norm) == 1.0 and m.lattice.gram is not None
    with pytest.raises(ParameterError):
        Model([[1, 0], [2, 0]], "hertz", h=0.05)


def test_h_as_float_and_as_decimal_are_different_models_for_the_caches():
    """h = 0.05 (binary) and h = "0.05" (exact decimal) differ at 20 digits: a cache must not mix them."""
    import mpmath as mp

    from yieldphonon.numeric.geometry import bond_arrays_mp

    a, b = Model("triangular", "hertz", h=0.05), Model("triangular", "hertz", h="0.05")
    assert a != b and a == Model("triangular", "hertz", h=0.05)
    with mp.workdps(35):
        assert bond_arrays_mp(b, 35).deficit == mp.mpf("0.05") != bond_arrays_mp(a, 35).deficit
        assert bond_arrays_mp(a, 35).deficit == mp.mpf(0.05)


@pytest.mark.parametrize("lattice,kw", [("triangular", {"h": 0.05}), ("fcc", {"h": 0.05, "orientation": "x=[1-10],y=[111]"})])
def test_model_is_immutable_and_with_keeps_the_public_class(lattice, kw):
    """A model is a value (its hash keys every cache): assignment, deletion and in-place changes of its arrays are
    refused, and with_() builds another of the same class (yieldphonon.Model compiles a user potential)."""
    import yieldphonon as yp

    m = yp.Model(lattice, "hertz", **kw)
    key, h = m.key, hash(m)
    for name in ("h", "spacing", "bonds", "potential", "gamma_max", "new_attribute"):
        with pytest.raises(AttributeError, match="immutable"):
            setattr(m, name, 0.1)
    with pytest.raises(AttributeError, match="immutable"):
        del m.h
    for arr in (m.bonds.e, m.bonds.lin, m.bonds.n, m.orientation.Q, m.loading.G, m.lattice.primitive):
        with pytest.raises(ValueError, match="read-only"):
            arr[(0,) * arr.ndim] = 7.0
    assert (m.key, hash(m)) == (key, h)
    m2 = m.with_(h=0.06)
    assert type(m2) is yp.Model and m2.h == 0.06 and m.h == 0.05 and m2 != m
    assert type(Model(lattice, "hertz", **kw).with_(sense="negative")) is Model
