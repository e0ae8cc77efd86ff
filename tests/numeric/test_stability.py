"""Three criteria side by side, each against a brute-force reference (zone search, direct elastic sums)."""

import math

import numpy as np
import pytest

from reference import crystal as ref
from yieldphonon.model import Model
from yieldphonon.numeric.elastic import born_min_eigenvalue, born_matrix
from yieldphonon.numeric.stability import KEEP_OUT, criteria_curves, stability

ORI = {"x=[1-10],y=[111]": ((1, -1, 0), (1, 1, 1)), "x=[11-2],y=[111]": ((1, 1, -2), (1, 1, 1)), None: None}
FCC = [("x=[1-10],y=[111]", "positive"), ("x=[11-2],y=[111]", "positive"), ("x=[11-2],y=[111]", "negative"),
       (None, "positive")]


def _ref_born(S, pot):
    """Born's stressed matrix B from the reference's direct sums (Mandel, symmetrised)."""
    C = ref.elastic_C(S, pot)
    s = ref.stress(S, pot)
    d = S.shape[0]
    I = np.eye(d)
    B = C + 0.5 * (np.einsum("ik,jl->ijkl", I, s) + np.einsum("jk,il->ijkl", I, s) + np.einsum("il,jk->ijkl", I, s)
                   + np.einsum("jl,ik->ijkl", I, s) - 2 * np.einsum("kl,ij->ijkl", I, s))
    pairs = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)] if d == 3 else [(0, 0), (1, 1), (0, 1)]
    w = [1.0] * d + [np.sqrt(2)] * (len(pairs) - d)
    M = np.array([[w[a] * w[b] * B[i, j, k, l] for b, (k, l) in enumerate(pairs)] for a, (i, j) in enumerate(pairs)])
    return np.linalg.eigvalsh(0.5 * (M + M.T))[0]


@pytest.mark.slow
@pytest.mark.parametrize("ori,sense", FCC)
def test_fcc_criteria_against_references(ori, sense):
    m = Model("fcc", "hertz", h=0.05, orientation=ori, sense=sense)
    r = stability(m)
    assert r.stable_at_rest and r.instability == "long-wave"
    s = m.sense
    Q = ref.rotation(ORI[ori])
    pot = ref.POTS["hertz"]
    # Born: the reference's smallest eigenvalue changes sign at the reported strain
    gb = r.born.gamma
    for g, sign in ((gb * (1 - 1e-6), 1), (gb * (1 + 1e-6), -1)):
        assert sign * _ref_born(ref.primitive_lab("fcc", m.spacing, g, Q), pot) > 0
    assert abs(born_min_eigenvalue(m, 0.03 * s)[0] - _ref_born(ref.primitive_lab("fcc", m.spacing, 0.03 * s, Q), pot)) < 1e-12
    # finite k: just below the long-wave yield, a brute-force zone search away from k = 0 finds nothing soft
    g = r.long_wave.gamma * (1 - 1e-4)
    w, k = ref.zone_min(ref.primitive_lab("fcc", m.spacing, g, Q), pot, M=14, keep_out=KEEP_OUT)
    assert w > 0
    # which fails first is the smallest |strain|
    cands = {c.name: abs(c.gamma) for c in (r.long_wave, r.finite_k, r.born) if c.gamma is not None}
    assert r.first == min(cands, key=cands.get)


def test_cube_axes_fcc_fails_born_first_but_yields_long_wave():
    r = stability(Model("fcc", "hertz", h=0.05))
    assert r.first == "born" and r.instability == "long-wave" and abs(r.born.gamma) < abs(r.long_wave.gamma)


@pytest.mark.parametrize("lattice", ["sc", "bcc", "square"])
def test_unstable_at_rest_by_every_criterion_that_sees_it(lattice):
    m = Model(lattice, "hertz", h=0.05)
    r = stability(m)
    assert not r.stable_at_rest and r.gamma_c is None
    assert r.born.gamma == 0.0 and np.linalg.eigvalsh(born_matrix(m, 0.0))[0] < 0
    S = ref.primitive_lab(lattice, m.spacing, 0.0)
    assert abs(born_min_eigenvalue(m, 0.0)[0] - _ref_born(S, ref.POTS["hertz"])) < 1e-12


def test_criteria_curves_change_sign_where_the_criteria_fail():
    m = Model("triangular", "hertz", h=0.05)
    r = stability(m)
    g = np.array([0.0, 0.5, 0.99, 1.01]) * r.long_wave.gamma
    c = criteria_curves(m, g)
    assert np.all(c["long_wave"][:3] > 0) and c["long_wave"][3] < 0
    assert np.all(c["born"][:3] > 0)


def test_finite_k_instability_is_found_where_it_exists():
    """Triangular Hertz at h = 0.65 (second shell in contact): a zone phonon goes soft before the long waves."""
    m = Model("triangular", "hertz", h=0.65)
    r = stability(m)
    assert r.instability == "finite-k" and abs(r.finite_k.gamma) < abs(r.long_wave.gamma)
    g = r.finite_k.gamma
    k = np.array(r.finite_k.detail["k"])
    pot = ref.POTS["hertz"]
    S = ref.primitive_lab("triangular", m.spacing, g)
    w = np.linalg.eigvalsh(ref.dynmat(S, pot, k))
    assert abs(w[0]) < 1e-9 * w[-1]  # soft at the reported k, by the direct sum
    w_below, _ = ref.zone_min(ref.primitive_lab("triangular", m.spacing, g * (1 - 1e-3)), pot, M=96, keep_out=KEEP_OUT)
    assert w_below > 0  # nothing away from k = 0 is soft before it
    above = np.linalg.eigvalsh(ref.dynmat(ref.primitive_lab("triangular", m.spacing, g * (1 + 1e-3)), pot, k))[0]
    assert above < 0


@pytest.mark.slow
def test_small_h_fcc_zone_boundary_softens_with_the_long_waves():
    """fcc x || [11-2], negative sense, h = 1e-6: the bond that opens softens the long waves and the L point at once.

    The finite-k search must not drift to a reciprocal lattice vector (a k = 0 in disguise), and two criteria
    that fail at the same strain to rounding are reported together, not ranked by noise.
    """
    m = Model("fcc", "hertz", h=1e-6, orientation="x=[11-2],y=[111]", sense="negative")
    r = stability(m)
    lw, fk = r.long_wave.gamma, r.finite_k.gamma
    assert fk is not None and abs(fk / lw - 1) < 1e-11, (lw, fk)
    x = np.array(r.finite_k.detail["k_reduced"])
    assert np.allclose(np.abs(x), 0.5, atol=1e-6) and r.finite_k.detail["k_over_bmin"] > 0.5  # the L point, not Gamma
    assert set(r.simultaneous) >= {"long-wave", "finite-k"} and r.instability == "long-wave" and r.gamma_c == lw


@pytest.mark.parametrize("spec", [("triangular", "hertz", {"h": 0.65}), ("triangular", "hooke", {"h": 0.05}),
                                  ("fcc", "hertz", {"h": 0.05, "orientation": "x=[1-10],y=[111]"}),
                                  ("fcc", "hertz", {"h": 1e-6, "orientation": "x=[11-2],y=[111]", "sense": "negative"}),
                                  ("fcc", "hertz", {"h": 0.05})])
def test_path_first_gives_the_same_first_instability_as_the_full_path(spec):
    """path='first' (maps) stops the finite-k scan at the long-wave yield point: gamma_c, the instability's kind,
    the first criterion and every strain up to gamma_c are the full report's."""
    lat, pot, kw = spec
    m = Model(lat, pot, **kw)
    full, first = stability(m), stability(m, path="first")
    assert (first.gamma_c, first.instability, first.first, first.simultaneous) == \
           (full.gamma_c, full.instability, full.first, full.simultaneous)
    assert first.long_wave.gamma == full.long_wave.gamma and first.born.gamma == full.born.gamma
    if full.finite_k.gamma is not None and abs(full.finite_k.gamma) <= abs(full.long_wave.gamma or math.inf):
        assert first.finite_k.gamma == full.finite_k.gamma


def test_path_first_leaves_out_a_finite_k_failure_past_the_first_instability():
    from yieldphonon.sweep.systems import shear_direction, system_orientation, triangle_normals

    n = triangle_normals(12)[7]
    m = Model("fcc", "lj:2.5", orientation=system_orientation(n, shear_direction(n, 0.0)))
    full, first = stability(m), stability(m, path="first")
    assert full.finite_k.gamma is not None and first.finite_k.gamma is None
    assert first.finite_k.detail["not_after"] >= abs(full.long_wave.gamma) and first.gamma_c == full.gamma_c


@pytest.mark.parametrize("lattice, pot, h, kw", [("triangular", "hertz", 0.05, {}), ("triangular", "hooke", 0.05, {}),
                                                 ("square", "hertz", 0.05, {}), ("triangular", "hertz", 0.5, {}),
                                                 ("fcc", "hertz", 0.05, {"sense": "negative"}),
                                                 ("triangular", "hertz", 0.05, {"gamma_max": 0.05})])
def test_criteria_are_typed_and_their_json_is_their_fields(lattice, pot, h, kw):
    """Issue 19, item 4: every criterion is a frozen, keyword-only dataclass whose fields are the values the
    solvers gave; its JSON (the report's, `crystal --json`) is derived from them and loads back equal."""
    import dataclasses
    import json

    from yieldphonon.numeric.criteria import BornCriterion, FiniteKCriterion, LongWaveCriterion
    from yieldphonon.numeric.stability import StabilityReport
    from yieldphonon.numeric.yielding import continuum_yield

    m = Model(lattice, pot, h=h, **kw)
    r = stability(m)
    assert isinstance(r.long_wave, LongWaveCriterion) and isinstance(r.finite_k, FiniteKCriterion)
    assert isinstance(r.born, BornCriterion)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.long_wave.gamma = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        StabilityReport(m, True, {}, r.long_wave, r.finite_k, r.born, None, None, None, 0.0)  # type: ignore[misc]
    with pytest.raises(TypeError):
        LongWaveCriterion(0.1)  # type: ignore[misc]
    for c in (r.long_wave, r.finite_k, r.born):
        js = c.to_json()
        assert js["gamma"] == c.gamma and c.detail == {k: v for k, v in js.items() if k != "gamma"}
        assert json.loads(json.dumps(js)) == js
    assert json.loads(json.dumps(r.summary()))["criteria"]["long-wave"] == r.long_wave.to_json()
    lw = r.long_wave
    if r.stable_at_rest and lw.gamma is not None:
        cy = continuum_yield(m)
        assert lw.gamma == cy.gamma_c and lw.kind == cy.kind and lw.relative_error == cy.error
        assert lw.soft_direction == tuple(cy.u_c.tolist()) and lw.polarisation == tuple(cy.polarisation.tolist())
        assert (lw.bond is not None) == (cy.kind == "stiffness-jump") and lw.bond == cy.bond
    if r.finite_k.gamma is not None:
        assert r.finite_k.k is not None and len(r.finite_k.k) == m.dim
        assert np.allclose(np.abs(r.finite_k.k_reduced) <= 0.5 + 1e-12, True)
    if r.born.gamma is not None:
        e = np.array(r.born.strain_mode)
        assert e.shape == (m.dim, m.dim) and np.allclose(e, e.T) and abs(np.linalg.norm(e) - 1) < 1e-12
        g = r.born.gamma
        if g == 0.0:
            assert r.born.unstable_at_rest and r.born.min_eigenvalue == born_min_eigenvalue(m, 0.0)[0] < 0
        else:  # a root or, where a bond's stiffness jumps (Hooke), the jump: the sign changes there
            assert born_min_eigenvalue(m, g * (1 - 1e-9))[0] > 0 >= born_min_eigenvalue(m, g * (1 + 1e-9))[0]
    ys = r.yield_summary()
    assert ys["gamma_c"] == r.gamma_c
    if r.instability in ("long-wave", "stiffness-jump"):
        assert ys["soft_direction"] == list(lw.soft_direction) and ys["theta_c"] == lw.theta_c
    else:
        assert ys["soft_direction"] is None
