"""The relaxed path of crystals with a basis: symmetry at rest, Newton, continuation, internal strain, stress,
the zone-centre optical instability."""

import numpy as np
import pytest

import yieldphonon as yp
from yieldphonon.errors import ConvergenceError, ParameterError
from yieldphonon.model.basis import BasisLattice
from yieldphonon.model.basis_model import BasisModel
from yieldphonon.numeric.basis import (
    OpticalInstability,
    basis_state,
    internal_strain,
    relax,
    relaxed_path,
    relaxed_state,
)

HCP_ORIENTATIONS = ["x=[2-1-10],y=[0001]", "x=[01-10],y=[0001]", "x=[2-1-10],y=[01-10]", "x=[0001],y=[2-1-10]"]
PRISMATIC = "x=[2-1-10],y=[01-10]"


@pytest.mark.parametrize("ori", HCP_ORIENTATIONS)
def test_hcp_at_rest_is_in_equilibrium_by_symmetry(ori):
    m = BasisModel("hcp", "hertz", h=0.05, orientation=ori)
    st = basis_state(m, 0.0)
    scale = np.sum(np.abs(st.bond_forces))
    assert np.max(np.abs(st.gradient())) <= 1e-15 * scale
    p = relaxed_path(m, [0.0])
    assert np.array_equal(p.s[0], np.zeros((2, 3)))  # s(0) = 0: no Newton step is taken on a rounding-level gradient
    assert np.array_equal(p.stress[0], p.stress_affine[0])
    assert p.h_min[0] > 0


def test_internal_strain_tensor_against_the_path():
    m = BasisModel("hcp", "hertz", h=0.05, orientation=PRISMATIC)
    i0 = internal_strain(m)
    assert np.max(np.abs(i0.ds_dgamma[1])) > 1e-3  # the prismatic shear moves the sublattices at first order
    d = 1e-4
    p = relaxed_path(m, [-d, d])
    fd = (p.s[1] - p.s[0]) / (2 * d)
    assert np.max(np.abs(fd - i0.ds_dgamma)) < 1e-7 * np.max(np.abs(i0.ds_dgamma))
    G = m.loading.G
    assert np.allclose(np.einsum("jxkl,kl->jx", i0.ds_dH, G), i0.ds_dgamma, rtol=0, atol=1e-15)
    # at a strained state: ds/dgamma = ds/dH : G F^-1 + G s (the homogeneous deformation carries the shift)
    g = 0.05
    ig = internal_strain(m, g)
    s = relaxed_state(m, g).s
    GFinv = G @ np.linalg.inv(m.loading.F(g))
    assert np.allclose(np.einsum("jxkl,kl->jx", ig.ds_dH, GFinv) + s @ GFinv.T, ig.ds_dgamma, rtol=0, atol=1e-13)
    p = relaxed_path(m, [g - d, g + d])
    assert np.max(np.abs((p.s[1] - p.s[0]) / (2 * d) - ig.ds_dgamma)) < 1e-6 * np.max(np.abs(ig.ds_dgamma))


def test_triangular_ab_internal_strain_against_the_path():
    m = BasisModel("triangular-ab", "hertz", h=0.05)
    i0 = internal_strain(m)
    assert i0.gradient_norm < 1e-16 and abs(i0.ds_dgamma[1, 0]) > 0.1
    d = 1e-4
    p = relaxed_path(m, [-d, d])
    assert np.max(np.abs((p.s[1] - p.s[0]) / (2 * d) - i0.ds_dgamma)) < 1e-7 * np.max(np.abs(i0.ds_dgamma))


def test_basal_shear_has_no_first_order_internal_strain():
    m = BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[0001]")
    assert np.max(np.abs(internal_strain(m).ds_dgamma)) < 1e-15
    p = relaxed_path(m, [0.01, 0.02])
    ratio = np.max(np.abs(p.s[1])) / np.max(np.abs(p.s[0]))
    assert 3.9 < ratio < 4.1  # s ~ gamma^2


@pytest.mark.parametrize("ori", HCP_ORIENTATIONS)
def test_relaxed_stress_is_the_derivative_of_the_relaxed_energy(ori):
    m = BasisModel("hcp", "hertz", h=0.05, orientation=ori)
    g, d = 0.06, 1e-5
    p = relaxed_path(m, [g - d, g, g + d])
    V = m.volume(g)
    fd = (p.energy[2] - p.energy[0]) / (2 * d)
    assert fd == pytest.approx(V * p.stress[1, 0, 1], rel=1e-8)
    st = relaxed_state(m, g)
    assert st.denergy_dgamma() == pytest.approx(V * p.stress[1, 0, 1], rel=1e-12)
    assert np.all(p.energy <= p.energy_affine + 1e-18)
    assert np.allclose(p.stress[1], p.stress[1].T, rtol=0, atol=1e-15)  # equilibrium: a symmetric virial


def test_relaxation_softens_the_prismatic_shear():
    m = BasisModel("hcp", "hertz", h=0.05, orientation=PRISMATIC)
    p = relaxed_path(m, [0.02, 0.05, 0.1])
    assert np.all(p.stress[:, 0, 1] < p.stress_affine[:, 0, 1])
    assert np.all(p.energy < p.energy_affine)
    assert np.all(p.residual <= 1e-15)


def test_newton_from_a_perturbed_start_and_the_step_size_do_not_matter(rng):
    m = BasisModel("hcp", "hertz", h=0.05, orientation=PRISMATIC)
    target = relaxed_state(m, 0.08).s
    for _ in range(5):
        s0 = target + rng.normal(scale=1e-3, size=target.shape)
        st, it = relax(m, 0.08, s0)
        assert np.max(np.abs(st.s - target)) < 1e-13 and it < 12
    fine = relaxed_path(m, [0.08], max_step=0.001).s[0]
    assert np.max(np.abs(fine - target)) < 1e-13


def test_the_optical_instability_is_bracketed_and_refused():
    m = BasisModel("hcp", "hertz", h=0.05, orientation="x=[01-10],y=[0001]")
    p = relaxed_path(m, np.linspace(0, 0.5, 11))
    assert np.all(np.diff(p.h_min[7:]) < 0)  # softening towards it (from gamma = 0.35)
    with pytest.raises(OpticalInstability) as exc:
        relaxed_path(m, [0.3, 0.55])
    e = exc.value
    assert 0.5 < e.gamma_stable < e.gamma_unstable < 0.53 and e.gamma_unstable - e.gamma_stable < 1e-9
    h0 = relaxed_path(m, [0.0]).h_min[0]
    assert 0 < e.eigenvalue < 1e-6 * h0  # the lowest eigenvalue of H_ss goes to zero there
    assert np.array_equal(e.mode[0], np.zeros(3)) and np.linalg.norm(e.mode) == pytest.approx(1.0)
    assert "optical instability" in str(e)
    # just before it the relaxed state exists and its H_ss is positive definite, with the same soft mode
    st = relaxed_state(m, e.gamma_stable - 1e-4)
    w, V = np.linalg.eigh(st.reduced_hessian())
    assert 0 < w[0] < 1e-2 * h0
    assert abs(V[:, 0] @ e.mode[1:].ravel()) == pytest.approx(1.0, abs=1e-3)
    # the other sense is the mirror image
    with pytest.raises(OpticalInstability) as neg:
        relaxed_path(m.with_(sense="negative"), [-0.55])
    assert neg.value.gamma_stable == pytest.approx(-e.gamma_stable, abs=1e-8)


def test_unstable_at_rest_is_refused():
    # the square lattice with a doubled cell: the zone-boundary X mode, unstable under compression, folds to k = 0
    lat = BasisLattice.build([[2, 0], [0, 1]], [[0, 0], ["1/2", 0]], name="square-2x1")
    with pytest.raises(OpticalInstability, match="unstable at rest") as exc:
        relaxed_path(BasisModel(lat, "hertz", h=0.05), [0.01])
    assert exc.value.gamma_stable == 0 and exc.value.eigenvalue < 0


def test_a_bravais_lattice_in_a_doubled_cell_does_not_relax():
    """The triangular crystal in its rectangular 2-site cell: every site an inversion centre, s(gamma) = 0, and the
    stress is the Bravais one."""
    lat = BasisLattice.build([[1, 0], [0, "sqrt(3)"]], [[0, 0], ["1/2", "1/2"]], name="triangular-rect")
    mb = BasisModel(lat, "hertz", h=0.05)
    m = yp.Model("triangular", "hertz", h=0.05)
    gs = [0.0, 0.03, 0.08, -0.05]
    p = relaxed_path(mb, gs)
    assert np.max(np.abs(p.s)) < 1e-15
    ref = yp.stress(m, np.array(gs))
    assert np.allclose(p.stress, ref, rtol=1e-13, atol=1e-16)


def test_a_site_off_its_equilibrium_relaxes_at_rest():
    lat = BasisLattice.build("square", [[0, 0], ["9/20", "1/2"]], species=[0, 1], radii=["1/2", "sqrt(2)/2 - 1/2"])
    m = BasisModel(lat, "hertz", h=0.05)
    s = relaxed_path(m, [0.0]).s[0]
    assert np.allclose(s[1], [0.05 * m.spacing, 0.0], rtol=0, atol=1e-14)


def test_square_ab_sites_are_inversion_centres():
    m = BasisModel("square-ab", "hertz", h=0.05)
    p = relaxed_path(m, [0.05, 0.1, -0.1])
    assert np.max(np.abs(p.s)) < 1e-15 and np.allclose(p.stress, p.stress_affine, rtol=0, atol=1e-17)
    assert np.all(p.h_min > 0)


def test_result_renders():
    p = relaxed_path(BasisModel("hcp", "hertz", h=0.05, orientation=PRISMATIC), [0.0, 0.02])
    d = p.to_json()
    assert d["model"]["lattice"] == "hcp" and len(d["s"]) == 2 and d["s"][1][0] == [0.0, 0.0, 0.0]
    assert "sigma_xy" in p.text() and set(p.variables()) <= set(d)
    assert np.all(p.omega2_optical > 0) and np.all(p.h_min > 0)
    pytest.importorskip("xarray")
    ds = p.to_dataset()
    assert ds["stress"].shape == (2, 3, 3) and ds["s"].attrs["kind"] == "length"


@pytest.mark.parametrize("gammas,name", [([float("nan")], "gammas"), ([0.7], "gammas"), ([[0.1]], "gammas"),
                                         ([], "gammas")])
def test_bad_strains(gammas, name):
    with pytest.raises(ParameterError) as exc:
        relaxed_path(BasisModel("hcp", "hertz", h=0.05), gammas)
    assert exc.value.name == name


def test_bad_calls():
    m = BasisModel("hcp", "hertz", h=0.05)
    with pytest.raises(ParameterError, match="max_step"):
        relaxed_path(m, [0.1], max_step=0)
    with pytest.raises(ParameterError, match="BasisModel"):
        relaxed_path(yp.Model("fcc", "hertz", h=0.05), [0.1])
    with pytest.raises(ParameterError, match="gamma"):
        relaxed_state(m, float("inf"))
    with pytest.raises(ConvergenceError, match="skin"):
        relax(m, 0.0, np.full((2, 3), 0.4))  # a relative shift beyond the bond set's skin
