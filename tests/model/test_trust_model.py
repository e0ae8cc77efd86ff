"""Issue 17, the model side: no silent wrong answer from skewed bases, pure-shear volumes or user potentials.

Each class has a property test over generated inputs (Hypothesis, derandomized); the
counts are the ``N_*`` constants. References are independent of the package: brute-force
lattice sums over large boxes, finite-difference energies, closed-form laws.
"""

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, event, given, settings, strategies as st

from reference import crystal as ref
from yieldphonon.errors import ParameterError
from yieldphonon.model import Lattice, Model, custom

N_UNIMODULAR_2D = 60
N_UNIMODULAR_3D = 30
N_PURE_SHEAR = 40
N_SINGULAR = 150
N_REGULAR = 60

# --------------------------------------------------------------------------- 3. skewed bases
BASES = {  # exact entries (the package must read them exactly)
    "triangular": [["1", "0"], ["1/2", "sqrt(3)/2"]],
    "square": [["1", "0"], ["0", "1"]],
    "oblique": [["1", "0"], ["3/10", "11/10"]],
    "fcc": [["0", "1/sqrt(2)", "1/sqrt(2)"], ["1/sqrt(2)", "0", "1/sqrt(2)"], ["1/sqrt(2)", "1/sqrt(2)", "0"]],
    "bcc": [["-1", "1", "1"], ["1", "-1", "1"], ["1", "1", "-1"]],
    "triclinic": [["1", "0", "0"], ["1/3", "9/8", "0"], ["1/5", "2/7", "5/4"]],
}


def _floats(rows):
    from yieldphonon.expressions import evaluate, parse

    return np.array([[evaluate(parse(x)) for x in r] for r in rows])


@st.composite
def unimodular(draw, dim, max_entry):
    U = np.eye(dim, dtype=np.int64)
    for _ in range(draw(st.integers(1, 12))):
        i, j = draw(st.permutations(range(dim)))[:2]
        if draw(st.booleans()):
            U[i] += draw(st.integers(-3, 3)) * U[j]
        else:
            U[[i, j]] = U[[j, i]]
            U[i] *= -1
    assume(np.max(np.abs(U)) <= max_entry)
    assert round(abs(np.linalg.det(U))) == 1
    return U


def _skewed(rows, U):
    """The basis U @ B as exact expression texts."""
    d = len(rows)
    return [[" + ".join(f"({int(U[i, k])})*({rows[k][j]})" for k in range(d)) for j in range(d)] for i in range(d)]


def _brute_shortest(B):
    """Shortest nonzero vector of the lattice with basis rows B: a box that provably holds it (|n_i| <= L sqrt(G^-1_ii))."""
    G = B @ B.T
    L = math.sqrt(min(np.diag(G)))
    box = [int(math.ceil(L * math.sqrt(x))) + 1 for x in np.diag(np.linalg.inv(G))]
    ns = np.array(list(itertools.product(*(range(-b, b + 1) for b in box))))
    ns = ns[np.any(ns != 0, axis=1)]
    return float(np.min(np.linalg.norm(ns @ B, axis=1)))


def _brute_bonds(B, rc, gmax):
    """Every lattice vector of the basis B that comes inside rc somewhere on the simple-shear path (scan).

    Returns (inside, touching): vectors with |F(gamma) R| < rc at some scanned gamma, and those within rc (1 + 1e-6)
    (the scan may miss a bond that only grazes the cutoff between its points). Boxes from |n_i| <= L sqrt(G^-1_ii).
    """
    G = B @ B.T
    L = rc / 0.5  # s_min(F) > 0.5 for |gamma| <= 0.6
    box = [int(math.ceil(L * math.sqrt(x))) + 1 for x in np.diag(np.linalg.inv(G))]
    ns = np.array(list(itertools.product(*(range(-b, b + 1) for b in box))))
    R = ns @ B
    n0 = np.linalg.norm(R, axis=1)
    R = R[(n0 > 0) & (n0 < L)]
    rmin = np.full(len(R), np.inf)
    for g in np.linspace(-gmax, gmax, 481):
        F = np.eye(B.shape[0])
        F[0, 1] = g
        rmin = np.minimum(rmin, np.linalg.norm(R @ F.T, axis=1))
    return R[rmin < rc], R[rmin < rc * (1 + 1e-6)]


def _lam_from_bonds(m, pot, k):
    """Lambda(k) = sum_pairs 4 sin^2(k.R/2) K_R from the model's bond set and the reference potential."""
    R = m.spacing * m.bonds.e
    K = ref.blocks(R, pot)
    ph = np.asarray(k) @ R.T
    return np.einsum("kb,bij->kij", 4 * np.sin(ph / 2) ** 2, K)


def _check_same_crystal(name, U, pot_name):
    rows = BASES[name]
    B = _floats(rows)
    sk = _skewed(rows, U)
    lat = Lattice.custom(sk)
    # the shortest vector and the point set: the lattice is the given one, scaled by its true shortest vector
    s = _brute_shortest(U @ B)
    assert _brute_shortest(lat.primitive) == pytest.approx(1.0, abs=1e-13)
    M = (lat.primitive * s) @ np.linalg.inv(U @ B)
    assert np.allclose(M, np.rint(M), atol=1e-9) and round(abs(np.linalg.det(np.rint(M)))) == 1
    assert lat.gram is not None  # exact entries: exact Gram matrix, |R| - 1 = 0 exactly for nearest neighbours
    pot = ref.POTS[pot_name]
    m = Model(lat, pot_name, **({"h": 0.1} if pot_name == "hertz" else {}))
    # the bond set against brute force over the unreduced basis (the crystal as given), along the whole path
    inside, touching = _brute_bonds(U @ B / s * m.spacing, pot.rc, m.gamma_max)
    got = m.spacing * m.bonds.e
    got = {tuple(x) for x in np.round(np.concatenate([got, -got]), 9)}
    assert {tuple(x) for x in np.round(inside, 9)} <= got <= {tuple(x) for x in np.round(touching, 9)}
    # Lambda(k) at the same lab k as the reference crystal's brute-force sum (lambda_min at rest included)
    rng = np.random.default_rng(int(np.sum(np.abs(U))) + 7)
    k = rng.normal(size=(16, len(rows))) * 3
    L = _lam_from_bonds(m, pot, k)
    S = (B / _brute_shortest(B)) * m.spacing
    Lr = ref.dynmat(S, pot, k)
    assert np.allclose(L, Lr, rtol=1e-11, atol=1e-11 * np.max(np.abs(Lr)))


@settings(derandomize=True, max_examples=N_UNIMODULAR_2D, deadline=None)
@given(name=st.sampled_from(["triangular", "square", "oblique"]), U=unimodular(2, 60))
def test_a_skewed_2d_basis_is_the_same_crystal(name, U):
    _check_same_crystal(name, U, "lj:2.5")


@settings(derandomize=True, max_examples=N_UNIMODULAR_3D, deadline=None)
@given(name=st.sampled_from(["fcc", "bcc", "triclinic"]), U=unimodular(3, 8))
def test_a_skewed_3d_basis_is_the_same_crystal(name, U):
    _check_same_crystal(name, U, "hertz")


def test_the_issue_basis_is_the_square_lattice():
    """[[4,3],[5,4]] once gave a sqrt2-larger cell (26 bond pairs, lambda_min at rest -2029 instead of -20.38)."""
    a, b = Model([[4, 3], [5, 4]], "lj:2.5"), Model("square", "lj:2.5")
    assert len(a.bonds) == len(b.bonds) == 12
    t = np.linspace(0, np.pi, 3601)
    u = np.stack([np.cos(t), np.sin(t)], -1)
    pot = ref.POTS["lj:2.5"]
    R = a.spacing * a.bonds.e
    lam2_a = np.einsum("ub,bij->uij", (u @ R.T) ** 2, ref.blocks(R, pot))
    lam2_ref = ref.lam2(np.eye(2) * b.spacing, pot, u)
    lo_a, lo_ref = np.linalg.eigvalsh(lam2_a).min(), np.linalg.eigvalsh(lam2_ref).min()
    assert lo_a == pytest.approx(lo_ref, rel=1e-12) and lo_ref == pytest.approx(-20.3818, abs=1e-4)


def test_reduction_is_idempotent_and_keeps_handedness():
    lat = Lattice.custom(_skewed(BASES["triclinic"], np.array([[1, 2, 0], [0, 1, 3], [0, 0, 1]])))
    again = Lattice.custom([[x.text for x in r] for r in lat.vectors])
    assert again == lat and again.key == lat.key
    assert np.linalg.det(lat.primitive) > 0  # the given basis is right-handed
    left = Lattice.custom([["0", "1"], ["1", "0"]])
    assert np.linalg.det(left.primitive) < 0


@pytest.mark.parametrize("rows", [[["1", "0"], ["1/2", "sqrt(3)/2"]], [[1, 0], ["0.5", "sqrt(3)/2"]],
                                  [[1.0, 0.0], [np.float64(0.5), "sqrt(3)/2"]], [[np.int64(2), 0], [1, "sqrt(12)"]],
                                  [["(1/2)**(1/2)", 0], [0, "1/sqrt(2)"]]])
def test_exact_and_numpy_entries(rows):
    m = Model(rows, "hertz", h=1e-12)
    assert m.lattice.gram is not None and np.any(m.bonds.norm_minus_one == 0) and m.deficit == 1e-12


def test_float_entries_and_irrational_grams():
    m = Model(np.array([[1.0, 0.0], [0.5, math.sqrt(3) / 2]]), "hertz", h=0.05)  # floats as the decimals they print
    assert len(m.bonds) == 3
    m = Model([["cos(1)", "sin(1)"], ["cos(1 + pi/3)", "sin(1 + pi/3)"]], "hertz", h=0.05)  # no exact Gram
    assert m.lattice.gram is None and len(m.bonds) >= 1
    for bad in ([[1, 0], [2, 0]], [[1, 0]], [["x", 0], [0, 1]], [[True, 0], [0, 1]], [[1e300, 0], [0, 1e-300]]):
        with pytest.raises(ParameterError, match="lattice"):
            Model(bad, "hertz", h=0.05)


# --------------------------------------------------------------------------- 4. pure shear volumes
@settings(derandomize=True, max_examples=N_PURE_SHEAR, deadline=None)
@given(gamma=st.floats(-0.3, 0.3), lattice=st.sampled_from(["triangular", "fcc"]),
       pot=st.sampled_from(["hertz", "lj:2.5"]))
def test_pure_shear_volume_and_stress(gamma, lattice, pot):
    """det F = 1 - gamma^2 for the linear pure shear, and the stress is dE/dgamma per *deformed* volume."""
    from yieldphonon.numeric.elastic import stress

    kw = {"h": 0.1} if pot == "hertz" else {}
    m = Model(lattice, pot, loading="pure-shear", **kw)
    V0 = abs(np.linalg.det(ref.PRIMITIVE[lattice])) * m.spacing**m.dim
    assert m.volume(gamma) == pytest.approx(V0 * (1 - gamma**2), rel=1e-14)
    assert Model(lattice, pot, **kw).volume(gamma) == pytest.approx(V0, rel=1e-14)  # simple shear keeps it
    refpot = ref.POTS[pot]
    F = lambda g: np.diag([1 + g, 1 - g] + [1.0] * (m.dim - 2))
    R0 = m.spacing * m.bonds.e

    def energy(g):  # per particle: one term per bond pair
        return float(np.sum(refpot.phi(np.linalg.norm(R0 @ F(g).T, axis=1))))

    e = 1e-4  # fourth-order stencil: truncation ~ e^4 |E^(5)| (LJ: large), rounding ~ 1e-16 |E| / e
    r_lo, r_hi = (np.linalg.norm(R0 @ F(gamma + s * 2 * e).T, axis=1) for s in (-1, 1))
    assume(np.all((r_lo < refpot.rc) == (r_hi < refpot.rc)))  # no bond crosses the cutoff inside the stencil
    dE = (8 * (energy(gamma + e) - energy(gamma - e)) - (energy(gamma + 2 * e) - energy(gamma - 2 * e))) / (12 * e)
    sig = stress(m, gamma)
    GFinv = np.diag([1 / (1 + gamma), -1 / (1 - gamma)] + [0.0] * (m.dim - 2))  # G F^-1: dR/dgamma = G F^-1 R
    work = m.volume(gamma) * float(np.sum(sig * GFinv))
    assert work == pytest.approx(dE, rel=1e-8, abs=1e-9)


def test_vdos_prefactor_takes_the_deformed_volume():
    """C of D ~ C omega^(1/2) at gamma_c under pure shear: the law with V(gamma_c) = V0 (1 - gamma_c^2)."""
    import mpmath as mp

    from yieldphonon.numeric.asymptotics import near_yield

    m = Model("triangular", "hertz", h=0.05, loading="pure-shear")
    ny = near_yield(m)
    g = ny.gamma_c
    V = math.sqrt(3) / 2 * m.spacing**2 * (1 - g**2)
    I2 = float(mp.quad(lambda t: mp.sqrt(1 - t**4), [0, 1]))
    # D = dVol/domega V / (d (2 pi)^d), Vol = 2 sqrt(2/kappa) 2 I_2 B^(-1/4) omega^(3/2)
    C = 6 * math.sqrt(2 / ny.curvatures[0]) * I2 * ny.B ** -0.25 * V / (2 * (2 * math.pi) ** 2)
    assert ny.vdos_C == pytest.approx(C, rel=1e-10)
    assert abs(g) > 0.05 and ny.vdos_C / C * (1 - g**2) != pytest.approx(1, rel=1e-4)  # not the rest volume


# --------------------------------------------------------------------------- 6 / 12. user potentials
def _path_range(h, lattice="triangular"):
    b = Model(lattice, custom("probe", "kappa*(d - r)**2/2", "d"), h=h)
    from yieldphonon.model.validity import _bond_ranges

    ranges, _ = _bond_ranges(b)
    return min(a for a, _ in ranges), max(c for _, c in ranges)


SINGULAR = ["kappa*{c}/(r - {s})", "kappa*{c}/(r - {s})**2", "{c}*kappa*log(r - {s})", "{c}*kappa*log({s} - r)",
            "{c}*kappa*sqrt(r - {s})", "{c}*kappa*(r - {s})**(1/3)", "kappa*{c}*tan(pi*(r - {s}) + pi/2)",
            "kappa*{c}/sin(pi*(r - {s}))", "kappa*{c}*(r - {s})**(-1/2)", "kappa*{c}*exp(1/(r - {s}))"]
REGULAR = ["kappa*{c}/(r - {s})", "kappa*{c}/(r - {s})**2", "{c}*kappa*log(r - {s})", "{c}*kappa*sqrt(r - {s})",
           "kappa*{c}*exp(-1/(r - {s}))", "kappa*{c}*atan(r - {s})", "kappa*{c}*tanh(10*(r - {s}))"]


@settings(derandomize=True, max_examples=N_SINGULAR, deadline=None)
@given(h=st.sampled_from([0.05, 0.2, 0.4]), lattice=st.sampled_from(["triangular", "square"]),
       term=st.sampled_from(SINGULAR), t=st.integers(1, 999), c=st.integers(1, 9))
def test_a_potential_singular_on_the_path_is_refused(h, lattice, term, t, c):
    lo, hi = _path_range(h, lattice)
    s = lo + (hi - lo) * t / 1000  # strictly inside the distances the bonds visit
    energy = "kappa*(d - r)**2/2 + " + term.format(c=c, s=repr(s))
    with pytest.raises(ParameterError, match="energy"):
        Model(lattice, custom("sing", energy, "d"), h=h)


@settings(derandomize=True, max_examples=N_REGULAR, deadline=None)
@given(h=st.sampled_from([0.05, 0.2]), term=st.sampled_from(REGULAR), t=st.integers(1, 99), c=st.integers(1, 9))
def test_a_potential_regular_on_the_path_is_accepted(h, term, t, c):
    lo, _ = _path_range(h)
    s = lo * (1 - t / 100) - 1e-3  # below every distance the bonds visit
    energy = "kappa*(d - r)**2/2 + " + term.format(c=c, s=repr(s))
    m = Model("triangular", custom("reg", energy, "d"), h=h)
    from yieldphonon.model.validity import jets

    r = m.spacing * m.bonds.norm
    assert all(np.all(np.isfinite(v)) for v in jets(m.potential.energy, r, {"d": 1.0, "kappa": 1.0}))


@pytest.mark.parametrize("energy", ["log(r - d)", "sqrt(r - d)", "kappa/(r - 19/20)", "exp(1000000*(d - r))",
                                    "1e400*kappa*(d - r)**2", "kappa/(d - r)", "log(d - r)", "(d - r)**2*(-1)**r",
                                    "kappa*(d - r)**2*10**(10**2)*1e300"])
def test_the_issue_potentials_are_refused(energy):
    with pytest.raises(ParameterError, match="energy") as exc:
        Model("triangular", custom("bad", energy, "d"), h=0.05)
    assert "\n" not in str(exc.value)


def test_jets_are_exact_derivatives():
    """Taylor arithmetic against central differences at 40 digits (mpmath)."""
    import mpmath as mp

    from yieldphonon.expressions import evaluate_mp, parse
    from yieldphonon.model.validity import jets

    env = {"d": 1.0, "kappa": 1.0}
    r = np.array([0.61, 0.83, 0.97])
    for text in ["4*kappa*((d/r)**12 - (d/r)**6)", "kappa*(d - r)**(5/2)*(2/5 + (d - r)/7)", "sin(r)*cos(3*r)/r",
                 "tan(r)*tanh(r) + atan(r)**2", "sinh(r)*cosh(2*r) + log(r)*exp(-r)", "sqrt(r)**3 + r**r",
                 "2**(1/6)*r**-3 + (r + 1)**pi"]:
        e = parse(text, ("r", "d", "kappa"))
        got = jets(e, r, env)
        with mp.workdps(40):
            for i, x in enumerate(r):
                f = lambda y: evaluate_mp(e, {"r": y, "d": 1, "kappa": 1})
                for k in range(4):
                    want = float(mp.diff(f, mp.mpf(float(x)), k))
                    assert got[k][i] == pytest.approx(want, rel=1e-11, abs=1e-12), (text, k)


@pytest.mark.parametrize("spec", ["hertz", "hooke", "wca", "powerlaw:1", "powerlaw:1.0001", "powerlaw:5/4",
                                  "powerlaw:7/2", "powerlaw:6", "lj:1.0001", "lj:2.5", "lj:5"])
def test_builtin_potentials_are_proved_by_the_suite_over_every_distance_a_model_has(spec):
    """The built-ins are not checked at every model build (they are the package's own): this proof stands in,
    at the ends of the parameters' ranges and inside, from the floor R_FLOOR r_c that no model goes below."""
    from yieldphonon.model import validity
    from yieldphonon.model.potentials import get_potential

    pot = get_potential(spec)
    (lo, hi), = validity.prove_builtin(pot)
    assert lo <= validity.R_FLOOR * pot.cutoff_value * 1.0000001 and hi == pot.cutoff_value
    # the smallest bond distance a model can have is above that floor
    m = Model("square", "wca", loading="pure-shear", gamma_max=0.9)
    from yieldphonon.model.validity import _bond_ranges

    assert min(a for a, _ in _bond_ranges(m)[0]) >= validity.R_FLOOR * m.potential.cutoff_value


@pytest.mark.parametrize("kw,flag", [({"potential": "wca", "h": -5}, "h"), ({"potential": "wca", "h": 0.1}, "h"),
                                     ({"potential": "hertz", "spacing": 1}, "spacing"),
                                     ({"potential": "hertz", "spacing": 1 - 1e-13}, "spacing"),
                                     ({"potential": "hertz", "spacing": 0}, "spacing"),
                                     ({"potential": "wca", "spacing": 1e-300}, "spacing"),
                                     ({"potential": "wca", "spacing": 1e-3}, "spacing"),
                                     ({"potential": "hertz", "h": 1 - 1e-9}, "h")])
def test_spacing_and_h_bounds(kw, flag):
    with pytest.raises(ParameterError) as exc:
        Model("triangular", **kw)
    assert exc.value.name == flag


def test_a_contact_spacing_is_its_h():
    a, b = Model("triangular", "hertz", spacing=0.95), Model("triangular", "hertz", h=0.05)
    assert a.h == pytest.approx(0.05, abs=1e-16) and a.spacing == b.spacing and len(a.bonds) == len(b.bonds)
    p = custom("hs", "kappa*(d - r)**2/2", "d", spacing="(1 - h/2)*d")  # a user spacing in h: h means that
    assert Model("triangular", p, h=0.1).spacing == pytest.approx(0.95, abs=1e-16)
    for sp in ("-d", "0", "d - d"):
        with pytest.raises(ParameterError, match="spacing"):
            custom("neg", "kappa*(d - r)**2/2", "d", spacing=sp)


N_FUZZ = 200

_leaf = st.sampled_from(["r", "d", "kappa", "(d - r)", "(r - d)", "1", "2", "0", "1/2", "19/20", "1e400", "1e-300",
                         "pi", "E", "1000000"])


def _expr_text(children):
    return st.one_of(
        st.tuples(children, st.sampled_from(["+", "-", "*", "/", "**"]), children).map(lambda t: f"({t[0]}{t[1]}{t[2]})"),
        st.tuples(st.sampled_from(["sqrt", "exp", "log", "sin", "cos", "tan", "sinh", "cosh", "tanh", "atan"]),
                  children).map(lambda t: f"{t[0]}({t[1]})"),
        children.map(lambda c: f"-{c}"))


@settings(derandomize=True, max_examples=N_FUZZ, deadline=None)
@given(energy=st.recursive(_leaf, _expr_text, max_leaves=8), h=st.sampled_from([0.05, 1e-12, 0.5]))
def test_any_energy_text_gives_a_model_or_a_one_line_parameter_error(energy, h):
    """Issue 17.12: user energies gave LinAlgError, OverflowError, AxisError, ZeroDivisionError tracebacks."""
    text = f"kappa*(d - r)**2/2 + {energy}"
    try:
        pot = custom("fuzz", text, "d")
        m = Model("triangular", pot, h=h)
    except ParameterError as exc:
        assert "\n" not in str(exc) and exc.name in ("energy", "spacing", "cutoff", "name", "potential", "h")
        event(f"refused ({exc.name})")
        return
    from yieldphonon.model.validity import _bond_ranges, jets

    event("accepted")

    ranges, _ = _bond_ranges(m)
    r = np.concatenate([np.linspace(a, min(b, 1 - 1e-9), 257) for a, b in ranges])
    assert all(np.all(np.isfinite(v)) for v in jets(pot.energy, r, {"d": 1.0, "kappa": 1.0}))


LJ_H = "4*kappa*((d/r)**12-(d/r)**6)"


@settings(max_examples=30, deadline=None, derandomize=True)
@given(how=st.sampled_from(["h", "h-decimal", "spacing", "default", "lj-h", "lj-spacing"]),
       x=st.floats(1e-12, 0.6))
def test_the_spacing_is_one_value_for_float64_and_mpmath(how, x):
    """Issue 19, item 3: the spacing is one value object (model.spacing_source, a Spacing): the float model and the
    30-digit bond arrays take a and r_c - a from the same expression. A potential whose spacing depends on h but
    is not a contact had a = 1 - h on the mpmath path (so precise=True solved another crystal)."""
    import mpmath as mp

    from yieldphonon import Model, custom  # the public Model compiles a user potential's kernels
    from yieldphonon.model.spacing import Spacing
    from yieldphonon.numeric.geometry import bond_arrays_mp

    lj = custom("ljh_prop", LJ_H, "5*d/2", spacing="2**(1/6)*(1 - h)*d")
    spec = {"h": ("triangular", "hertz", {"h": x}), "h-decimal": ("triangular", "hertz", {"h": f"{x:.15f}"}),
            "spacing": ("triangular", "hertz", {"spacing": 1 - x}), "default": ("fcc", "lj:2.5", {}),
            "lj-h": ("fcc", lj, {"h": min(x, 0.3)}), "lj-spacing": ("fcc", "lj:2.5", {"spacing": 1.1 - x / 3})}[how]
    try:
        m = Model(spec[0], spec[1], **spec[2])
    except ParameterError:
        return  # (a decimal of x that rounds outside the range, or no contact at that spacing)
    sp = m.spacing_source
    assert isinstance(sp, Spacing) and (sp.a, sp.deficit) == (m.spacing, m.deficit)
    assert Model(spec[0], spec[1], **m.spacing_source.spec()) == m  # it rebuilds the same crystal
    with mp.workdps(40):
        ba = bond_arrays_mp(m, 40)
        a, deficit = ba.a, ba.deficit
        assert abs(a - m.spacing) <= 4e-16 * m.spacing, (how, a, m.spacing)
        assert abs(deficit - m.deficit) <= 4e-16 * max(abs(m.deficit), 1e-300) + 4e-16 * m.spacing
        if sp.given == "h" and m.potential.is_contact:
            assert deficit == mp.mpf(sp.value)  # a contact's deficit is h itself, every digit of a decimal


def test_precise_yield_of_a_compressed_lennard_jones_is_the_float_one():
    """The regression: fcc with LJ at spacing 2^(1/6) (1 - h) d, h = 0.1: the 32-digit gamma_c was 0.16215 (the
    crystal at spacing 0.9 d), the float one 0.16420."""
    from yieldphonon import Model, custom
    from yieldphonon.numeric.yielding import continuum_yield

    m = Model("fcc", custom("ljh_reg", LJ_H, "5*d/2", spacing="2**(1/6)*(1 - h)*d"), h=0.1)
    a, b = continuum_yield(m), continuum_yield(m, precise=True)
    assert b.method.startswith("mpmath") and abs(a.gamma_c / b.gamma_c - 1) <= max(a.error, 1e-14)
