"""Rung 3: the generic numeric core against slow independent references (tests/reference/crystal.py)."""

import mpmath as mp
import numpy as np
import pytest

from reference import crystal as ref
from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric import eigen
from yieldphonon.numeric.elastic import born_matrix, elastic_constants, stress
from yieldphonon.numeric.lattice import lattice_spectrum
from yieldphonon.numeric.spectrum import omega2

X110 = "x=[1-10],y=[111]"
CASES = [  # (lattice, potential, kwargs, reference orientation)
    ("triangular", "hertz", {"h": 0.05}, None),
    ("triangular", "lj:2.5", {}, None),
    ("square", "wca", {}, None),
    ("fcc", "hertz", {"h": 0.05, "orientation": X110}, ((1, -1, 0), (1, 1, 1))),
    ("fcc", "hertz", {"h": 0.05}, None),
    ("bcc", "hertz", {"h": 0.05}, None),
    ("sc", "lj:2.5", {}, None),
]


def _model_and_ref(lattice, pot, kw, ori, gamma):
    m = Model(lattice, pot, **kw)
    S = ref.primitive_lab(lattice, m.spacing, gamma, ref.rotation(ori))
    return m, S, ref.POTS[pot]


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
@pytest.mark.parametrize("gamma", [0.0, 0.07, -0.05])
def test_spectrum_equals_direct_sum(case, gamma, rng):
    m, S, pot = _model_and_ref(*case, gamma)
    k = rng.normal(scale=3.0, size=(50, m.dim))
    want = np.linalg.eigvalsh(ref.dynmat(S, pot, k))
    got = omega2(m, k, gamma)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


@pytest.mark.parametrize("lattice,cells,kw", [("triangular", (6, 4), {"h": 0.05}), ("square", (4, 4), {"h": 0.1}),
                                              ("fcc", (2, 2, 3), {"h": 0.1}), ("triangular", (5, 5), {})])
def test_lattice_spectrum_equals_realspace_hessian(lattice, cells, kw):
    pot = "hertz" if kw else "lj:2.5"
    m = Model(lattice, pot, **kw)
    g = 0.04
    S = ref.primitive_lab(lattice, m.spacing, g)
    H = ref.realspace_hessian(S, cells, ref.POTS[pot])
    w = np.linalg.eigvalsh(H)
    want = np.sort(np.delete(w, np.argsort(np.abs(w))[:m.dim]))  # drop the d zero modes (translations)
    got = np.sort(lattice_spectrum(m, cells, g).ravel())
    assert np.allclose(got, want, rtol=1e-10, atol=1e-10 * want.max())


@pytest.mark.parametrize("case", CASES, ids=lambda c: f"{c[0]}-{c[1]}")
def test_stress_and_elastic_constants_equal_direct_sums(case):
    g = 0.03
    m, S, pot = _model_and_ref(*case, g)
    assert np.allclose(stress(m, g), ref.stress(S, pot), rtol=1e-12, atol=1e-15)
    assert np.allclose(elastic_constants(m, g), ref.elastic_C(S, pot), rtol=1e-11, atol=1e-14)


def test_stress_is_the_strain_derivative_of_the_energy():
    """sigma_xy = (1/V) dE/dgamma per particle (simple shear keeps the volume)."""
    m = Model("triangular", "hertz", h=0.05)
    pot = ref.POTS["hertz"]

    def energy(g):
        S = ref.primitive_lab("triangular", m.spacing, g)
        R = ref.neighbours(S, 1.0)
        return 0.5 * np.sum(pot.phi(np.linalg.norm(R, axis=1)))

    for g in (0.0, 0.05, 0.1):
        e = 1e-6
        dE = (energy(g + e) - energy(g - e)) / (2 * e)
        assert abs(stress(m, g)[0, 1] - dE / m.cell_volume) < 1e-9
    assert stress(m, 0.1)[0, 1] > 0  # sigma = -P: positive under positive shear


def test_nearest_neighbour_central_forces_give_bcc_c11_c12_and_sc_c44():
    """With nearest-neighbour central forces bcc has C11 = C12 and sc has C44 = 0 (at rest)."""
    C = elastic_constants(Model("bcc", "hertz", h=0.05), 0.0)
    assert abs(C[0, 0, 0, 0] - C[0, 0, 1, 1]) < 1e-14 * C[0, 0, 0, 0]
    C = elastic_constants(Model("sc", "hertz", h=0.05), 0.0)
    assert abs(C[0, 1, 0, 1]) < 1e-16 and C[0, 0, 0, 0] > 0
    # under the compressive pre-stress Born's criterion fails at rest for both
    for lat in ("sc", "bcc"):
        assert np.linalg.eigvalsh(born_matrix(Model(lat, "hertz", h=0.05), 0.0))[0] < 0


def _mp_eig(M, dps=50):
    with mp.workdps(dps):
        return [float(x) for x in sorted(mp.eigsy(mp.matrix(M.tolist()))[0])]


@pytest.mark.parametrize("spectrum", [(1e-10, 1.0, 2.0), (1e-10, 1e-3, 2.0), (1e-6, 1.0, 1 + 1e-7), (-1e-9, 1e-9, 1.0),
                                      (1.0, 1.0, 1.0 + 1e-12), (-3.0, -1.0, -1e-8), (0.0, 0.0, 0.0), (1e-300, 1.0, 1e10)])
def test_eig3x3_within_a_few_ulps_of_the_largest(spectrum, rng):
    Q = np.linalg.qr(rng.normal(size=(100, 3, 3)))[0]
    B = np.einsum("nij,j,nkj->nik", Q, np.array(spectrum), Q)
    w = eigen.eigvalsh(B)
    scale = max(np.abs(spectrum)) or 1.0
    for i in range(0, 100, 7):
        assert np.max(np.abs(w[i] - _mp_eig(B[i]))) <= eigen.KERNEL_ULPS * eigen.EPS * scale
    w, V = eigen.eigh(B)
    assert np.abs(B @ V - V * w[:, None, :]).max() <= 16 * eigen.EPS * scale
    assert np.abs(np.einsum("nji,njk->nik", V, V) - np.eye(3)).max() < 1e-13


@pytest.mark.parametrize("spectrum", [(1e-12, 1.0), (1.0, 1.0 + 1e-13), (-1.0, 1e-9), (-2.0, -1.0), (0.0, 0.0)])
def test_eig2x2_within_a_few_ulps_of_the_largest(spectrum, rng):
    t = rng.uniform(0, np.pi, 50)
    Q = np.stack([np.stack([np.cos(t), -np.sin(t)], -1), np.stack([np.sin(t), np.cos(t)], -1)], -2)
    B = np.einsum("nij,j,nkj->nik", Q, np.array(spectrum), Q)
    w = eigen.eigvalsh(B)
    scale = max(np.abs(spectrum)) or 1.0
    for i in range(0, 50, 5):
        assert np.max(np.abs(w[i] - _mp_eig(B[i]))) <= eigen.KERNEL_ULPS * eigen.EPS * scale
    # the same kernel on entries stored as rows (strains last): the same numbers
    lo, hi = eigen.eigvalsh2(*(np.ascontiguousarray(B[:, i, j]) for i, j in ((0, 0), (0, 1), (1, 1))))
    assert np.array_equal(lo, w[:, 0]) and np.array_equal(hi, w[:, 1])


def test_mpmath_twins_agree_with_float_kernels(rng):
    from yieldphonon.numeric.geometry import bond_arrays, bond_arrays_mp, bond_blocks

    m = Model("fcc", "hertz", h=0.05, orientation=X110)
    K = bond_blocks(bond_arrays(m), 0.08)
    with mp.workdps(40):
        Km = bond_blocks(bond_arrays_mp(m, 40), mp.mpf(0.08))
        assert np.allclose(np.array(Km, dtype=float), K, rtol=1e-13, atol=1e-16)


@pytest.mark.parametrize("bad", [np.nan, 1j, "0.1", [0.1], 0.7, -0.61])
def test_bad_strain(bad):
    m = Model("triangular", "hertz", h=0.05)
    with pytest.raises(ParameterError, match="gamma"):
        omega2(m, [0.1, 0.1], bad)


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [1j, 0.0], [0.1, 0.2, 0.3], "k", 5.0])
def test_bad_wave_vectors(bad):
    with pytest.raises(ParameterError, match="k"):
        omega2(Model("triangular", "hertz", h=0.05), bad, 0.0)


# ------------------------------------------------------------------ the exact 2D direction search
def _random_T(rng, kind):
    """A 2D tensor T_jl,ik (symmetric in (j, l) and in (i, k)): generic, or with det(phi) of degree 1 or flat."""
    T = rng.standard_normal((2, 2, 2, 2))
    T = T + T.transpose(1, 0, 2, 3)
    T = T + T.transpose(0, 1, 3, 2)
    if kind == "isotropic":  # Lambda_2(u) = a 1 + b u u^T: det constant in phi
        a, b = rng.uniform(0.5, 2, 2)
        T = np.einsum("jl,ik->jlik", np.eye(2), a * np.eye(2)) + b / 2 * (np.einsum("ji,lk->jlik", np.eye(2), np.eye(2))
                                                                          + np.einsum("jk,li->jlik", np.eye(2), np.eye(2)))
    return T


@pytest.mark.parametrize("seed", range(40))
@pytest.mark.parametrize("kind", ["generic", "isotropic"])
def test_circle_minima_is_the_global_minimum_of_det_over_directions(seed, kind):
    """circle_minima (roots of a quartic in e^{i phi}) against a brute-force scan of det Lambda_2(theta) on 20001
    angles: never above the scan, and within the scan's resolution of it."""
    from yieldphonon.numeric.longwave import circle_minima

    rng = np.random.default_rng(seed)
    T = _random_T(rng, kind)
    phi, L = circle_minima(T[None])
    th = np.linspace(0, np.pi, 20001)
    U = np.stack([np.cos(th), np.sin(th)], -1)
    dets = np.linalg.det(np.einsum("tj,tl,jlik->tik", U, U, T))
    scale = np.abs(T).max() ** 2
    got = np.linalg.det(L[0])
    u = np.array([np.cos(phi[0] / 2), np.sin(phi[0] / 2)])
    assert np.allclose(L[0], np.einsum("j,l,jlik->ik", u, u, T), atol=1e-13 * np.abs(T).max())
    assert got <= dets.min() + 1e-12 * scale
    assert got >= dets.min() - 1e-6 * scale


@pytest.mark.parametrize("call", ["evaluate", "leading", "collapse_powers"])
def test_series_tables_of_a_potential_without_one_are_refused_by_name(call):
    """numeric.series for a potential without committed series data: ParameterError, not TypeError on None."""
    from yieldphonon.errors import ParameterError
    from yieldphonon.numeric import series

    args = {"evaluate": ("gamma_c", 0.05, "wca"), "leading": ("gamma_c", "wca"), "collapse_powers": ("wca",)}[call]
    with pytest.raises(ParameterError, match="no committed h-series for 'wca'"):
        getattr(series, call)(*args)
    assert series.table("wca") is None and series.evaluate("gamma_c", 0.05) > 0
