"""D(k) of crystals with a basis: the Bravais limit, zone folding, hcp at rest, the relaxed long-wave tensor
(Schur complement) against the small-k spectrum, the 2D example's stability, invariants."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import yieldphonon as yp
from yieldphonon.errors import ParameterError
from yieldphonon.model.basis import BasisLattice
from yieldphonon.model.basis_model import BasisModel
from yieldphonon.numeric.basis import (
    basis_state,
    dynamical_matrix,
    lam2_affine,
    lam2_relaxed,
    omega2,
    relaxed_path,
    relaxed_state,
)

BRAVAIS = [("triangular", None), ("triangular", 15), ("square", None), ("sc", None), ("bcc", "x=[1-10],y=[111]"),
           ("fcc", "x=[1-10],y=[111]"), ("fcc", "x=[11-2],y=[111]")]
HCP_ORIENTATIONS = ["x=[2-1-10],y=[0001]", "x=[01-10],y=[0001]", "x=[2-1-10],y=[01-10]", "x=[0001],y=[2-1-10]"]


def zone(model, n, rng, gamma=0.0):
    """n seeded wave vectors in the (sheared) first cell of the reciprocal lattice."""
    B = model.reciprocal_vectors(gamma) if hasattr(model, "reciprocal_vectors") else \
        2 * np.pi * np.linalg.inv(model.primitive_vectors(gamma)).T
    return rng.uniform(-0.5, 0.5, size=(n, model.dim)) @ B


@pytest.mark.parametrize("lat,ori", BRAVAIS)
def test_a_one_site_basis_gives_exactly_the_bravais_spectrum(lat, ori, rng):
    for pot, kw in (("hertz", {"h": 0.05}), ("hooke", {"h": 0.1}), ("lj:5/2", {})):
        m = yp.Model(lat, pot, orientation=ori, **kw)
        mb = BasisModel(lat, pot, orientation=ori, **kw)
        k = zone(m, 200, rng) * 1.7
        for g in (0.0, 0.07, -0.04):
            assert np.array_equal(omega2(mb, k, g), yp.omega2(m, k, g))
            assert np.array_equal(relaxed_path(mb, [g]).stress[0], yp.stress(m, g))


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.lists(st.floats(-20, 20), min_size=3, max_size=3), st.floats(-0.3, 0.3))
def test_one_site_basis_equals_bravais_at_any_k(k, g):
    m = yp.Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]")
    mb = BasisModel("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]")
    assert np.array_equal(omega2(mb, k, g), yp.omega2(m, k, g))


def test_a_doubled_cell_folds_the_bravais_branches(rng):
    """Triangular in its rectangular 2-site cell: the 4 branches at k are the Bravais 2 at k and at k + (2 pi / a, 0)
    (the complex, two-sublattice code against the Bravais code)."""
    lat = BasisLattice.build([[1, 0], [0, "sqrt(3)"]], [[0, 0], ["1/2", "1/2"]], name="triangular-rect")
    mb = BasisModel(lat, "hertz", h=0.05)
    m = yp.Model("triangular", "hertz", h=0.05)
    k = rng.normal(size=(300, 2)) * 4
    for g in (0.0, 0.06):
        Gf = np.linalg.inv(m.loading.F(g)).T @ np.array([2 * np.pi / m.spacing, 0.0])  # carried by F^-T
        both = np.sort(np.concatenate([yp.omega2(m, k, g), yp.omega2(m, k + Gf, g)], axis=-1), axis=-1)
        w = omega2(mb, k, g)
        assert np.max(np.abs(w - both)) < 1e-13 * np.max(np.abs(both))


def test_hcp_at_rest_acoustic_and_optical_branches(rng):
    m = BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[0001]")
    w0 = omega2(m, np.zeros(3), 0.0)
    assert np.all(np.abs(w0[:3]) < 1e-14 * w0[-1])  # three acoustic branches vanish at k = 0
    assert np.all(w0[3:] > 0.1)  # three optical branches at Gamma
    # the two modes with the sublattices moving against each other in the basal plane are degenerate at rest
    assert w0[3] == pytest.approx(w0[4], rel=1e-12)
    u = rng.normal(size=(20, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    lows = [omega2(m, kk * u, 0.0)[:, :3] for kk in (1e-2, 5e-3)]
    assert np.all(lows[0] > 0) and np.allclose(lows[0] / lows[1], 4.0, rtol=1e-3)  # omega^2 ~ k^2
    w = omega2(m, zone(m, 5000, rng), 0.0)
    assert np.all(w > 0)  # stable at rest over the zone
    # the affine (clamped) and relaxed spectra coincide at rest (s(0) = 0 exactly)
    k = zone(m, 50, rng)
    assert np.array_equal(omega2(m, k, 0.0, relaxed=False), omega2(m, k, 0.0))


def _small_k_limit(m, g, u, kk):
    return omega2(m, kk * u, g)[..., : m.dim] / kk**2


@pytest.mark.parametrize("lat,ori,g", [("hcp", o, g) for o in HCP_ORIENTATIONS for g in (0.0, 0.05)]
                         + [("square-ab", None, 0.0), ("square-ab", None, 0.08), ("triangular-ab", None, 0.0),
                            ("triangular-ab", 10, 0.07), ("triangular-ab", None, -0.05)])
def test_relaxed_acoustic_tensor_is_the_small_k_limit(lat, ori, g, rng):
    m = BasisModel(lat, "hertz", h=0.05, orientation=ori)
    st_ = relaxed_state(m, g)
    u = rng.normal(size=(12, m.dim))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    L = np.linalg.eigvalsh(lam2_relaxed(st_, u))
    w1, w2 = _small_k_limit(m, g, u, 2e-2), _small_k_limit(m, g, u, 1e-2)
    assert np.max(np.abs(w2 - L)) < 2e-4 * np.max(L)
    # omega^2 / k^2 = eig Lambda_2 + O(k^2) (even in k): one Richardson step removes the k^2 term, so what is left
    # is O(k^4) -- the Schur complement is the exact limit, not an approximation to it
    assert np.max(np.abs((4 * w2 - w1) / 3 - L)) < 1e-8 * np.max(L)
    assert np.max(np.abs(_small_k_limit(m, g, u, 1e-3) - L)) < 5e-7 * np.max(L)


def test_inner_elasticity_matters_for_hcp_and_not_for_square_ab(rng):
    u = rng.normal(size=(12, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    st_ = relaxed_state(BasisModel("hcp", "hertz", h=0.05), 0.0)
    La, Lr = np.linalg.eigvalsh(lam2_affine(st_, u)), np.linalg.eigvalsh(lam2_relaxed(st_, u))
    assert np.all(Lr <= La + 1e-15) and np.max(La - Lr) > 1e-2 * np.max(La)  # relaxation softens, by percents
    st2 = relaxed_state(BasisModel("square-ab", "hertz", h=0.05), 0.05)
    u2 = u[:, :2] / np.linalg.norm(u[:, :2], axis=1, keepdims=True)
    assert np.allclose(lam2_affine(st2, u2), lam2_relaxed(st2, u2), rtol=0, atol=1e-15)


def test_triangular_ab_relaxes_and_is_stable(rng):
    m = BasisModel("triangular-ab", "hertz", h=0.05)
    w = omega2(m, zone(m, 20000, rng), 0.0)
    assert np.all(w > 0)
    u = np.stack([np.cos(np.linspace(0, np.pi, 361)), np.sin(np.linspace(0, np.pi, 361))], axis=1)
    st_ = relaxed_state(m, 0.0)
    La, Lr = np.linalg.eigvalsh(lam2_affine(st_, u)), np.linalg.eigvalsh(lam2_relaxed(st_, u))
    assert np.all(Lr > 0) and np.all(Lr <= La + 1e-15) and np.max(La - Lr) > 1e-2 * np.max(La)
    # hexagonal symmetry at rest survives the basis: Lambda_2 turned by 60 degrees is the same
    c, s_ = np.cos(np.pi / 3), np.sin(np.pi / 3)
    Rot = np.array([[c, -s_], [s_, c]])
    assert np.allclose(lam2_relaxed(st_, u @ Rot.T), Rot @ lam2_relaxed(st_, u) @ Rot.T, rtol=0, atol=1e-14)


def test_square_ab_is_stable_with_contacts_only(rng):
    m = BasisModel("square-ab", "hertz", h=0.05)
    assert relaxed_path(m, [0.0]).h_min[0] > 0  # zone-centre optical
    k = zone(m, 20000, rng)
    w = omega2(m, k, 0.0)
    assert np.all(w > 0)  # every branch, all over the zone
    assert np.min(w[:, :2] / np.sum(k * k, axis=1)[:, None]) > 1e-2
    th = np.linspace(0, np.pi, 721)
    u = np.stack([np.cos(th), np.sin(th)], axis=1)
    assert np.min(np.linalg.eigvalsh(lam2_relaxed(relaxed_state(m, 0.0), u))) > 1e-2  # long waves
    # the square net alone (no small discs) is not: its shear branch is soft under compression
    assert yp.stability(yp.Model("square", "hertz", h=0.05)).stable_at_rest is False


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.lists(st.floats(-15, 15), min_size=3, max_size=3), st.sampled_from([0.0, 0.04, -0.07]),
       st.sampled_from(HCP_ORIENTATIONS), st.integers(-2, 2), st.integers(-2, 2), st.integers(-2, 2))
def test_hermitian_even_and_periodic_up_to_gauge(k, g, ori, n1, n2, n3):
    m = BasisModel("hcp", "hertz", h=0.05, orientation=ori)
    st_ = relaxed_state(m, g)
    k = np.array(k)
    D = dynamical_matrix(st_, k)
    assert np.allclose(D, D.conj().T, rtol=0, atol=1e-15)
    w = np.linalg.eigvalsh(D)
    scale = max(1.0, np.max(np.abs(w)))
    assert np.allclose(np.linalg.eigvalsh(dynamical_matrix(st_, -k)), w, rtol=0, atol=1e-13 * scale)
    b = np.array([n1, n2, n3]) @ (2 * np.pi * np.linalg.inv(m.primitive_vectors(g)).T)
    assert np.allclose(np.linalg.eigvalsh(dynamical_matrix(st_, k + b)), w, rtol=0, atol=1e-13 * scale)


def test_masses_scale_the_frequencies():
    heavy = BasisLattice.build("square", [[0, 0], ["1/2", "1/2"]], species=[0, 1], radii=["1/2", "sqrt(2)/2 - 1/2"],
                               masses=["4", "4*(sqrt(2) - 1)**2"])
    m4 = BasisModel(heavy, "hertz", h=0.05)
    m1 = BasisModel("square-ab", "hertz", h=0.05)
    k = np.random.default_rng(7).normal(size=(30, 2))
    assert np.allclose(omega2(m4, k, 0.03), omega2(m1, k, 0.03) / 4, rtol=1e-13, atol=1e-16)


def test_affine_spectrum_differs_from_the_relaxed_one_under_load(rng):
    m = BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[01-10]")
    k = zone(m, 40, rng)
    wr, wa = omega2(m, k, 0.08), omega2(m, k, 0.08, relaxed=False)
    assert np.max(np.abs(wr - wa)) > 1e-3
    assert np.array_equal(wa, np.linalg.eigvalsh(dynamical_matrix(basis_state(m, 0.08), k)))


@pytest.mark.parametrize("k", [[0.1, float("nan"), 0], [0.1, 0.2], 0.3])
def test_bad_wave_vectors(k):
    with pytest.raises(ParameterError) as exc:
        omega2(BasisModel("hcp", "hertz", h=0.05), k, 0.0)
    assert exc.value.name == "k"


@pytest.mark.parametrize("pot,kw", [("hooke", {"h": 0.05}), ("wca", {}), ("lj:5/2", {}), ("powerlaw:2", {"h": 0.02})])
def test_other_potentials_through_the_same_kernels(pot, kw, rng):
    m = BasisModel("hcp", pot, orientation="x=[2-1-10],y=[01-10]", **kw)
    st_ = relaxed_state(m, 0.03)
    w0 = omega2(m, np.zeros(3), 0.03)
    assert np.all(np.abs(w0[:3]) < 1e-13 * w0[-1]) and np.all(w0[3:] > 0)
    u = rng.normal(size=(8, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    L = np.linalg.eigvalsh(lam2_relaxed(st_, u))
    w1, w2 = _small_k_limit(m, 0.03, u, 2e-2), _small_k_limit(m, 0.03, u, 1e-2)
    assert np.max(np.abs((4 * w2 - w1) / 3 - L)) < 1e-7 * np.max(L)
    p = relaxed_path(m, [0.03])
    assert p.stress[0, 0, 1] < p.stress_affine[0, 0, 1]
