"""The relaxed path and D(k) of crystals with a basis against a real-space periodic supercell (tests/reference).

The supercell is built from cell vectors, positions and radii written out here, its energy is summed over
brute-force neighbours, it is minimised over all particle positions with scipy at fixed box, and its Hessian is
assembled pair by pair: nothing of the package's geometry, bond set or kernels is used.
"""

import math

import numpy as np
import pytest

pytest.importorskip("scipy")

from reference import basis_supercell as ref

from yieldphonon.model.basis_model import BasisModel
from yieldphonon.numeric.basis import dynamical_matrix, relaxed_path, relaxed_state

from reference.basis_lattice_sum import HCP_CELL, HCP_SITES, S3, hex_frame  # the explicit hcp cell, written out there


CASES = [  # (orientation text, the same two directions as integer tuples)
    ("x=[2-1-10],y=[01-10]", (2, -1, -1, 0), (0, 1, -1, 0)),  # prismatic plane along a close-packed row
    ("x=[01-10],y=[0001]", (0, 1, -1, 0), (0, 0, 0, 1)),  # basal plane, perpendicular to the rows
]


@pytest.fixture(scope="module")
def hcp_runs():
    """(model, gamma, supercell, relaxed positions) for each case and strain (minimised once)."""
    rng = np.random.default_rng(20261221)
    out = []
    for text, x4, y4 in CASES:
        m = BasisModel("hcp", "hertz", h=0.05, orientation=text)
        Q = hex_frame(x4, y4)
        assert np.allclose(Q, m.orientation.Q, atol=1e-15)
        for gamma in (0.03, -0.05, 0.07):  # stable: the supercell Hessian is checked positive below
            sc = ref.build(HCP_CELL, HCP_SITES, [0.5, 0.5], [1.0, 1.0], 0.95, Q, gamma, (2, 2, 2))
            start = sc.x0 + rng.normal(scale=2e-3, size=sc.x0.shape)
            start[0] = sc.x0[0]
            x = ref.minimise(sc, start)
            sc.x_relaxed = x
            out.append((m, gamma, sc, x))
    return out


def test_relaxed_energy_and_stress_equal_the_minimised_supercell(hcp_runs):
    for m, gamma, sc, x in hcp_runs:
        assert np.max(np.abs(ref.gradient(sc, x))) < 1e-14
        w = np.linalg.eigvalsh(ref.hessian(sc, x))
        assert np.all(np.abs(w[:3]) < 1e-12) and w[3] > 0.05  # a true minimum (3 translations), not a saddle
        cells = sc.n // 2
        p = relaxed_path(m, [gamma])
        e_ref = ref.energy(sc, x) / cells
        assert p.energy[0] == pytest.approx(e_ref, rel=1e-12, abs=0)
        s_ref = ref.stress(sc, x)
        scale = np.max(np.abs(s_ref))
        assert np.max(np.abs(p.stress[0] - s_ref)) <= 1e-12 * scale
        assert abs(p.stress[0, 0, 1] - s_ref[0, 1]) <= 1e-12 * abs(s_ref[0, 1])
        # and the relaxation is real: the affine crystal is not the minimum
        assert abs(p.stress_affine[0, 0, 1] - s_ref[0, 1]) > 1e-4 * abs(s_ref[0, 1])
        # the supercell's sublattice 1 is shifted by s_1 relative to sublattice 0, uniformly
        s1 = (x - sc.x0)[sc.site == 1] - (x - sc.x0)[sc.site == 0]
        assert np.max(np.abs(s1 - p.s[0, 1])) < 1e-12


def test_dynamical_matrix_is_the_bloch_transform_of_the_real_space_hessian(hcp_runs):
    for m, gamma, sc, x in hcp_runs[:3]:
        H = ref.hessian(sc, x)
        # the pair-by-pair Hessian against finite differences of the reference gradient
        rng = np.random.default_rng(5)
        v = rng.normal(size=x.shape)
        eps = 1e-6
        fd = (ref.gradient(sc, x + eps * v) - ref.gradient(sc, x - eps * v)).ravel() / (2 * eps)
        assert np.max(np.abs(H @ v.ravel() - fd)) < 1e-6 * np.max(np.abs(fd))
        st = relaxed_state(m, gamma)
        B = 2 * np.pi * np.linalg.inv(sc.box).T  # supercell reciprocal vectors: commensurate k = n_i B_i
        cell0 = [int(np.nonzero((sc.site == p) & np.all(sc.cell == 0, axis=1))[0][0]) for p in range(2)]
        for n in [(0, 0, 0), (1, 0, 0), (0, 1, 1), (1, 1, 1), (-1, 0, 1)]:
            k = np.array(n) @ B
            D_ref = ref.bloch(sc, H, k, cell0)
            D = dynamical_matrix(st, k)
            assert np.max(np.abs(D - D_ref)) < 1e-12 * np.max(np.abs(D_ref))


def test_square_ab_bloch_hessian_with_unequal_masses():
    """The 2D binary crystal: radii and masses differ, the Hessian's Bloch transform is still D(k)."""
    m = BasisModel("square-ab", "hertz", h=0.05)
    rs = (math.sqrt(2) - 1) / 2
    for gamma in (0.0, 0.06):
        sc = ref.build(np.eye(2), [(0, 0), (0.5, 0.5)], [0.5, rs], [1.0, (2 * rs) ** 2], 0.95, np.eye(2), gamma, (3, 3))
        x = ref.minimise(sc, sc.x0.copy())
        sc.x_relaxed = x
        st = relaxed_state(m, gamma)
        p = relaxed_path(m, [gamma])
        assert p.energy[0] == pytest.approx(ref.energy(sc, x) / 9, rel=1e-12, abs=0)
        assert np.max(np.abs(p.stress[0] - ref.stress(sc, x))) <= 1e-12 * np.max(np.abs(p.stress[0]))
        H = ref.hessian(sc, x)
        B = 2 * np.pi * np.linalg.inv(sc.box).T
        cell0 = [int(np.nonzero((sc.site == q) & np.all(sc.cell == 0, axis=1))[0][0]) for q in range(2)]
        for n in [(0, 0), (1, 0), (1, 2), (2, 1)]:
            k = np.array(n) @ B
            assert np.max(np.abs(dynamical_matrix(st, k) - ref.bloch(sc, H, k, cell0))) < 1e-12 * np.max(np.abs(H))


def test_triangular_ab_relaxed_path_equals_the_minimised_supercell():
    """The 2D crystal whose small discs relax at first order: energy, stress and shift from scipy on 4 x 4 cells."""
    m = BasisModel("triangular-ab", "hertz", h=0.05)
    cell = np.array([[1.0, 0.0], [0.5, S3 / 2]])
    rs = 1 / S3 - 0.5
    rng = np.random.default_rng(11)
    for gamma in (0.02, -0.06, 0.09):
        sc = ref.build(cell, [(0, 0), (1 / 3, 1 / 3)], [0.5, rs], [1.0, (2 * rs) ** 2], 0.95, np.eye(2), gamma, (4, 4))
        start = sc.x0 + rng.normal(scale=1e-3, size=sc.x0.shape)
        start[0] = sc.x0[0]
        x = ref.minimise(sc, start)
        w = np.linalg.eigvalsh(ref.hessian(sc, x))
        assert np.all(np.abs(w[:2]) < 1e-12) and w[2] > 1e-3
        p = relaxed_path(m, [gamma])
        assert p.energy[0] == pytest.approx(ref.energy(sc, x) / 16, rel=1e-12, abs=0)
        s_ref = ref.stress(sc, x)
        assert abs(p.stress[0, 0, 1] - s_ref[0, 1]) <= 1e-12 * abs(s_ref[0, 1])
        assert np.max(np.abs(p.stress[0] - s_ref)) <= 1e-12 * np.max(np.abs(s_ref))
        assert abs(p.stress_affine[0, 0, 1] - s_ref[0, 1]) > 1e-2 * abs(s_ref[0, 1])  # a large relaxation
        s1 = (x - sc.x0)[sc.site == 1] - (x - sc.x0)[sc.site == 0]
        assert np.max(np.abs(s1 - p.s[0, 1])) < 1e-12
