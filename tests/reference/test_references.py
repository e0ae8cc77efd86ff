"""The two slow references agree with each other and with basic physics.

The k-space reference (six neighbours, complex phases, eigvalsh) and the
real-space reference (full Hessian over all pairs and periodic images) are
independent implementations; agreement of the full 2N-eigenvalue spectrum is
the strongest check that the Bloch reduction, the allowed k and the sheared
box are mutually consistent.
"""

import math

import numpy as np
import pytest

from reference import kspace, realspace

H_OVERLAP = 0.05

POTS = {
    "hertz": kspace.pot_hertz(),
    "wca": kspace.pot_wca(),
    "powerlaw2": kspace.pot_powerlaw(2.0),
    "powerlaw0.75": kspace.pot_powerlaw(0.75, kappa=2.0),
}


def bloch_spectrum(Nx, Ny, gamma, h, pot):
    """Sorted {ω²_-, ω²_+} over all Nx*Ny allowed k (k = 0 included)."""
    k = kspace.lattice_k(Nx, Ny, gamma, h, pot.d)
    wm, wp = kspace.omega2(k[:, 0], k[:, 1], gamma, h, pot)
    return np.sort(np.concatenate([wm, wp]))


def paper_lambda_three_bonds(kx, ky, gamma, h, pot, m=1.0):
    """eqmain:eigenvalue_equation literally: (2/m) Σ_{q=1..3} [1 - cos(k·R_q)] K_q."""
    R = kspace.neighbour_vectors(gamma, h, pot.d)
    kx, ky = np.broadcast_arrays(np.asarray(kx, float), np.asarray(ky, float))
    lam = np.zeros(kx.shape + (2, 2))
    for q in range(3):
        K = kspace.bond_matrix(R[q], pot)
        lam += (2.0 / m) * (1.0 - np.cos(kx * R[q, 0] + ky * R[q, 1]))[..., None, None] * K
    return lam


def paper_kpq_hertz(Rvec, kappa=1.0, d=1.0):
    """eqmain:Kpq literally."""
    R = np.hypot(*Rvec)
    xi = d - R
    if xi <= 0:
        return np.zeros((2, 2))
    nu = np.asarray(Rvec) / R
    Ppar = np.outer(nu, nu)
    return kappa * (1.5 * xi**0.5 * Ppar - xi**1.5 / R * (np.eye(2) - Ppar))


# --------------------------------------------------------------------------- #
# (a) real-space Hessian spectrum == Bloch spectrum over the allowed k
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("Nx,Ny", [(6, 6), (6, 4)])
@pytest.mark.parametrize("gamma", [0.0, 0.05, 0.1])
def test_hessian_spectrum_equals_bloch_spectrum_hertz(Nx, Ny, gamma):
    pot = POTS["hertz"]
    ev_real = np.sort(np.linalg.eigvalsh(realspace.hessian(Nx, Ny, gamma, H_OVERLAP, pot)))
    ev_k = bloch_spectrum(Nx, Ny, gamma, H_OVERLAP, pot)
    assert ev_real.shape == (2 * Nx * Ny,)
    np.testing.assert_allclose(ev_real, ev_k, rtol=0, atol=1e-10)
    # k = 0 is in the list and carries exactly the two translation zeros
    assert np.sum(np.abs(ev_k) < 1e-12) == 2


@pytest.mark.parametrize(
    "name,gamma",
    [
        ("wca", 0.05),
        ("powerlaw2", 0.08),
        ("powerlaw0.75", -0.06),
        ("hertz", -0.07),
        ("hertz", 0.15),  # bond 2 has lost contact (R_2 > d): the Θ branch
    ],
)
def test_hessian_spectrum_equals_bloch_spectrum_other(name, gamma):
    pot = POTS[name]
    ev_real = np.sort(np.linalg.eigvalsh(realspace.hessian(6, 4, gamma, H_OVERLAP, pot)))
    ev_k = bloch_spectrum(6, 4, gamma, H_OVERLAP, pot)
    scale = max(1.0, float(np.max(np.abs(ev_k))))
    np.testing.assert_allclose(ev_real, ev_k, rtol=0, atol=1e-10 * scale)


def test_contact_loss_case_really_loses_a_contact():
    R = kspace.neighbour_vectors(0.15, H_OVERLAP)
    lengths = np.hypot(R[:, 0], R[:, 1])
    assert lengths[1] > 1.0 and lengths[4] > 1.0  # bonds 2 and 5 open
    assert np.all(kspace.bond_matrices(0.15, H_OVERLAP, POTS["hertz"])[[1, 4]] == 0.0)


def test_lattice_k_are_the_bloch_vectors_of_the_box():
    Nx, Ny, gamma = 6, 4, 0.1
    k = kspace.lattice_k(Nx, Ny, gamma, H_OVERLAP)
    box = realspace.box_vectors(Nx, Ny, gamma, H_OVERLAP)
    assert k.shape == (Nx * Ny, 2)
    np.testing.assert_array_equal(k[0], [0.0, 0.0])
    # exp(i k·L_j) = 1
    np.testing.assert_allclose(np.exp(1j * k @ box.T), 1.0, atol=1e-12)
    # all distinct modulo the reciprocal lattice
    S = kspace.primitive_vectors(gamma, H_OVERLAP)
    frac = (k @ S.T) / (2 * math.pi)  # = (m1/Nx, m2/Ny)
    keys = {tuple(np.round(np.mod(f, 1.0) * [Nx, Ny]).astype(int) % [Nx, Ny]) for f in frac}
    assert len(keys) == Nx * Ny
    B = kspace.reciprocal_vectors(gamma, H_OVERLAP)
    np.testing.assert_allclose(B @ S.T, 2 * math.pi * np.eye(2), atol=1e-12)


# --------------------------------------------------------------------------- #
# (b) six-neighbour complex sum == paper's three-bond cosine form
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("name", sorted(POTS))
@pytest.mark.parametrize("gamma", [0.0, 0.04, 0.11, -0.05])
def test_six_neighbour_lambda_equals_three_bond_cosine(rng, name, gamma):
    pot = POTS[name]
    kx, ky = rng.uniform(-8, 8, size=(2, 50))
    lam6 = kspace.dynamical_matrix(kx, ky, gamma, H_OVERLAP, pot)
    lam3 = paper_lambda_three_bonds(kx, ky, gamma, H_OVERLAP, pot)
    assert lam6.shape == (50, 2, 2)
    scale = max(1.0, float(np.max(np.abs(lam3))))
    np.testing.assert_allclose(lam6, lam3, rtol=0, atol=1e-13 * scale)
    np.testing.assert_allclose(lam6, np.swapaxes(lam6, -1, -2), atol=1e-14 * scale)


def test_bond_matrix_is_paper_kpq_for_hertz(rng):
    for gamma in (0.0, 0.07, 0.13):
        for Rq in kspace.neighbour_vectors(gamma, H_OVERLAP):
            np.testing.assert_allclose(
                kspace.bond_matrix(Rq, POTS["hertz"]), paper_kpq_hertz(Rq), atol=1e-15
            )


def test_lambda_broadcasts_and_is_even_and_periodic(rng):
    pot, gamma = POTS["hertz"], 0.08
    kx, ky = rng.uniform(-5, 5, size=(2, 3, 4))
    lam = kspace.dynamical_matrix(kx, ky, gamma, H_OVERLAP, pot)
    assert lam.shape == (3, 4, 2, 2)
    np.testing.assert_allclose(
        kspace.dynamical_matrix(-kx, -ky, gamma, H_OVERLAP, pot), lam, atol=1e-14
    )
    for b in kspace.reciprocal_vectors(gamma, H_OVERLAP):
        shifted = kspace.dynamical_matrix(kx + b[0], ky + b[1], gamma, H_OVERLAP, pot)
        np.testing.assert_allclose(shifted, lam, atol=1e-13)
    # scalar input -> (2, 2)
    assert kspace.dynamical_matrix(0.3, 0.2, gamma, H_OVERLAP, pot).shape == (2, 2)


def test_eigvecs_match_paper_eigenvector_formula(rng):
    pot, gamma = POTS["hertz"], 0.09
    kx, ky = rng.uniform(-6, 6, size=(2, 40))
    lam = kspace.dynamical_matrix(kx, ky, gamma, H_OVERLAP, pot)
    wm, wp = kspace.omega2(kx, ky, gamma, H_OVERLAP, pot)
    U = kspace.eigvecs(kx, ky, gamma, H_OVERLAP, pot)
    assert np.all(wm <= wp)
    # the paper's ω²_± (eqmain:eigenvalue)
    tr = lam[:, 0, 0] + lam[:, 1, 1]
    det = lam[:, 0, 0] * lam[:, 1, 1] - lam[:, 0, 1] * lam[:, 1, 0]
    np.testing.assert_allclose(wm, (tr - np.sqrt(tr**2 - 4 * det)) / 2, atol=1e-12)
    np.testing.assert_allclose(wp, (tr + np.sqrt(tr**2 - 4 * det)) / 2, atol=1e-12)
    for col, w in ((0, wm), (1, wp)):
        vx, vy = -lam[:, 0, 1], lam[:, 0, 0] - w  # eqmain:eigenvector
        norm = np.sqrt(vx**2 + vy**2)
        overlap = (vx * U[:, 0, col] + vy * U[:, 1, col]) / norm
        np.testing.assert_allclose(np.abs(overlap), 1.0, atol=1e-10)


# --------------------------------------------------------------------------- #
# (c) Hessian symmetry and translation invariance
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("displaced", [False, True])
def test_hessian_symmetric_and_rows_sum_to_zero(rng, displaced):
    Nx, Ny, gamma, pot = 6, 4, 0.1, POTS["hertz"]
    pos = realspace.positions(Nx, Ny, gamma, H_OVERLAP)
    if displaced:
        pos = pos + 0.005 * rng.standard_normal(pos.shape)
    H = realspace.hessian_at(pos, realspace.box_vectors(Nx, Ny, gamma, H_OVERLAP), pot)
    assert H.shape == (2 * Nx * Ny, 2 * Nx * Ny)
    np.testing.assert_allclose(H, H.T, rtol=0, atol=1e-14)
    # uniform translation along x (columns 0, 2, 4, ...) and y is a zero mode
    for b in range(2):
        np.testing.assert_allclose(H[:, b::2].sum(axis=1), 0.0, atol=1e-13)
    assert np.max(np.abs(H)) > 0.1  # not trivially zero


def test_forces_vanish_only_in_the_sheared_box():
    """The lattice is in equilibrium only if the box is tilted with it."""
    Nx, Ny, gamma, pot = 6, 4, 0.1, POTS["hertz"]
    pos = realspace.positions(Nx, Ny, gamma, H_OVERLAP)
    box = realspace.box_vectors(Nx, Ny, gamma, H_OVERLAP)
    np.testing.assert_allclose(realspace.forces(pos, box, pot), 0.0, atol=1e-14)
    untilted = realspace.box_vectors(Nx, Ny, 0.0, H_OVERLAP)
    assert np.max(np.abs(realspace.forces(pos, untilted, pot))) > 1e-3


def test_forces_match_finite_difference_of_energy(rng):
    Nx, Ny, gamma, pot = 4, 4, 0.06, POTS["hertz"]
    box = realspace.box_vectors(Nx, Ny, gamma, H_OVERLAP)
    pos = realspace.positions(Nx, Ny, gamma, H_OVERLAP)
    pos = pos + 0.005 * rng.standard_normal(pos.shape)
    F = realspace.forces(pos, box, pot)
    eps = 1e-6
    for p, a in [(0, 0), (5, 1), (10, 0)]:
        xp, xm = pos.copy(), pos.copy()
        xp[p, a] += eps
        xm[p, a] -= eps
        fd = -(realspace.energy(xp, box, pot) - realspace.energy(xm, box, pot)) / (2 * eps)
        assert abs(fd - F[p, a]) <= 1e-6 * np.max(np.abs(F))


# --------------------------------------------------------------------------- #
# (d) virial stress
# --------------------------------------------------------------------------- #
@pytest.mark.parametrize("name", ["hertz", "wca", "powerlaw2"])
@pytest.mark.parametrize("gamma", [0.0, 0.03, 0.1, -0.05])
def test_virial_stress_realspace_equals_kspace(name, gamma):
    pot = POTS[name]
    s_real = realspace.virial_stress(6, 4, gamma, H_OVERLAP, pot)
    s_k = kspace.sigma(gamma, H_OVERLAP, pot)
    assert s_k.shape == (2, 2)
    scale = max(1.0, float(np.max(np.abs(s_k))))
    np.testing.assert_allclose(s_real, s_k, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(s_k, s_k.T, atol=1e-15 * scale)


@pytest.mark.parametrize("name", ["hertz", "wca", "powerlaw2"])
def test_sigma_sign_convention(name):
    pot = POTS[name]
    s0 = kspace.sigma(0.0, H_OVERLAP, pot)
    assert abs(s0[0, 1]) < 1e-15 * max(1.0, abs(s0[0, 0]))
    assert s0[0, 0] < 0 and s0[1, 1] < 0  # compressed crystal: negative normal stress
    np.testing.assert_allclose(s0[0, 0], s0[1, 1], rtol=1e-12)  # isotropic at γ = 0
    for gamma in (1e-4, 0.01, 0.03):
        assert kspace.sigma(gamma, H_OVERLAP, pot)[0, 1] > 0
        assert kspace.sigma(-gamma, H_OVERLAP, pot)[0, 1] < 0


def test_sigma_is_strain_derivative_of_energy():
    """σ_ab = (1/(A d)) ∂E/∂ε_ab under an affine deformation r -> (I + ε) r."""
    Nx, Ny, gamma, pot = 6, 4, 0.07, POTS["hertz"]
    pos = realspace.positions(Nx, Ny, gamma, H_OVERLAP)
    box = realspace.box_vectors(Nx, Ny, gamma, H_OVERLAP)
    area = abs(np.linalg.det(box))
    s = kspace.sigma(gamma, H_OVERLAP, pot)
    eps = 1e-6
    for a, b in [(0, 1), (0, 0), (1, 1)]:
        E = []
        for sgn in (+1, -1):
            F = np.eye(2)
            F[a, b] += sgn * eps
            E.append(realspace.energy(pos @ F.T, box @ F.T, pot))
        dE = (E[0] - E[1]) / (2 * eps)
        assert abs(dE / (area * pot.d) - s[a, b]) <= 1e-7 * np.max(np.abs(s))


def test_paper_stress_literal_has_opposite_sign():
    """eqmain:stress as printed gives +P = -σ (see kspace.sigma)."""
    gamma, h = 0.05, H_OVERLAP
    R = kspace.neighbour_vectors(gamma, h)
    lit = np.zeros((2, 2))
    for q in range(3):
        Rq = np.hypot(*R[q])
        f = -1.0 * max(1.0 - Rq, 0.0) ** 1.5 * R[q] / Rq  # f_{0q'} as printed
        lit += np.outer(R[q], f)
    lit *= -2.0 / (math.sqrt(3.0) * (1.0 - h) ** 2)
    np.testing.assert_allclose(lit, -kspace.sigma(gamma, h, POTS["hertz"]), atol=1e-15)
    assert lit[0, 1] < 0


# --------------------------------------------------------------------------- #
# (e) hexagonal symmetry at γ = 0
# --------------------------------------------------------------------------- #
def _rot(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@pytest.mark.parametrize("name", ["hertz", "wca"])
def test_spectrum_invariant_under_60_degree_rotation_at_gamma0(rng, name):
    pot = POTS[name]
    k = rng.uniform(-7, 7, size=(60, 2))
    ref = kspace.omega2(k[:, 0], k[:, 1], 0.0, H_OVERLAP, pot)
    for n in range(1, 6):
        kr = k @ _rot(n * math.pi / 3).T
        got = kspace.omega2(kr[:, 0], kr[:, 1], 0.0, H_OVERLAP, pot)
        for w_ref, w_got in zip(ref, got):
            np.testing.assert_allclose(w_got, w_ref, rtol=0, atol=1e-11 * np.max(ref[1]))
    # negative control: shear breaks the symmetry
    sheared = kspace.omega2(k[:, 0], k[:, 1], 0.1, H_OVERLAP, pot)[0]
    kr = k @ _rot(math.pi / 3).T
    sheared_rot = kspace.omega2(kr[:, 0], kr[:, 1], 0.1, H_OVERLAP, pot)[0]
    assert np.max(np.abs(sheared_rot - sheared)) > 1e-3 * np.max(sheared)


# --------------------------------------------------------------------------- #
# (f) Hessian against finite differences of the energy
# --------------------------------------------------------------------------- #
def _fd_second_derivative(E, x, i, j, eps):
    """Central second difference ∂²E/∂x_i∂x_j with step eps (x flat)."""

    def at(di, dj):
        y = x.copy()
        y[i] += di
        y[j] += dj
        return E(y)

    if i == j:
        return (at(eps, 0.0) - 2.0 * E(x) + at(-eps, 0.0)) / eps**2
    return (at(eps, eps) - at(eps, -eps) - at(-eps, eps) + at(-eps, -eps)) / (4.0 * eps**2)


@pytest.mark.parametrize("name", ["hertz", "wca"])
def test_hessian_matches_finite_difference_of_energy(rng, name):
    Nx, Ny, gamma, pot = 4, 4, 0.08, POTS[name]
    box = realspace.box_vectors(Nx, Ny, gamma, H_OVERLAP)
    pos0 = realspace.positions(Nx, Ny, gamma, H_OVERLAP)
    pos0 = pos0 + 0.005 * rng.standard_normal(pos0.shape)
    H = realspace.hessian_at(pos0, box, pot)

    def E(flat):
        return realspace.energy(flat.reshape(-1, 2), box, pot)

    x = pos0.ravel()
    # p = 0 and its neighbours 1 (= +s1), Nx (= +s2); p = 10 is not a neighbour of 0
    entries = [(0, 0), (0, 1), (1, 1), (0, 2), (0, 3), (1, 2 * Nx + 1), (5, 2 * Nx), (0, 2 * 10)]
    scale = np.max(np.abs(H))
    for i, j in entries:
        h1 = _fd_second_derivative(E, x, i, j, 1e-3)
        h2 = _fd_second_derivative(E, x, i, j, 5e-4)
        fd = (4.0 * h2 - h1) / 3.0  # Richardson: removes the O(eps²) error
        assert abs(fd - H[i, j]) <= 1e-6 * max(abs(H[i, j]), 1e-3 * scale), (i, j, fd, H[i, j])
    assert H[0, 2 * 10] == 0.0 and abs(H[0, 2]) > 0.1 * scale
