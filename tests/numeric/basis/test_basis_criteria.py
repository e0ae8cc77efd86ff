"""The criteria of crystals with a basis side by side (issue 21, item 4) and the near-yield analysis, against
independent slow references: a direct lattice sum with an explicit basis (tests/reference/basis_lattice_sum.py:
relaxed and affine tensors by finite differences of the energy minimised over the shifts, a dense direction set
with a local polish, Wallace's B written out, its own D(k)) and the real-space periodic supercell
(tests/reference/basis_supercell.py) for the periodic crystal's yield.

Each strain is checked as a sign change of the reference's own quantity between gamma (1 - 1e-6) and
gamma (1 + 1e-6); hcp Hertz h = 0.05 in the four orientations of the issue, both senses (two cases fast, the
rest marked slow).
"""

import json
import math
from functools import cache

import numpy as np
import pytest

pytest.importorskip("scipy")

from reference import basis_lattice_sum as ref
from reference import basis_supercell as sup

import yieldphonon as yp
from yieldphonon.errors import NoYieldError
from yieldphonon.model.basis_model import BasisModel
from yieldphonon.numeric.basis.criteria import CRITERIA, basis_stability
from yieldphonon.numeric.basis.dynmat import dynamical_matrix
from yieldphonon.numeric.basis.nearyield import basis_near_yield, omega4_relaxed
from yieldphonon.numeric.basis.track import PathTrack
from yieldphonon.numeric.basis.zone_criteria import lattice_root, reciprocal

ORIENTATIONS = {  # the four: basal along a close-packed row and across it, prismatic along a row, along c
    "x=[2-1-10],y=[0001]": ((2, -1, -1, 0), (0, 0, 0, 1)),
    "x=[01-10],y=[0001]": ((0, 1, -1, 0), (0, 0, 0, 1)),
    "x=[2-1-10],y=[01-10]": ((2, -1, -1, 0), (0, 1, -1, 0)),
    "x=[0001],y=[2-1-10]": ((0, 0, 0, 1), (2, -1, -1, 0)),
}
FAST = {("x=[01-10],y=[0001]", "positive"), ("x=[0001],y=[2-1-10]", "negative")}
CASES = [pytest.param(o, s, marks=() if (o, s) in FAST else pytest.mark.slow, id=f"{o}-{s}")
         for o in ORIENTATIONS for s in ("positive", "negative")]
DELTA = 1e-6
MTOT = 2.0


@cache
def run(ori, sense):
    return basis_stability(BasisModel("hcp", "hertz", h=0.05, orientation=ori, sense=sense))


def maker(ori):
    Q = ref.hex_frame(*ORIENTATIONS[ori])
    return lambda g: ref.Crystal(ref.HCP_CELL, ref.HCP_SITES, [0.5, 0.5], [1.0, 1.0], 0.95, Q, g)


@cache
def relaxed(ori, g):
    """(crystal, relaxed shifts) of the reference at strain g (continuation from 0)."""
    mk = maker(ori)
    return mk(g), ref.relaxed_shifts(mk, g, step=0.02)


def ref_long_wave(ori, g, relaxed_=True):
    if relaxed_:
        c, s = relaxed(ori, g)
        return ref.ellipticity(c.tensor(s), MTOT)
    return ref.ellipticity(maker(ori)(g).tensor(None, relaxed=False), MTOT)


def ref_born(ori, g):
    c, s = relaxed(ori, g)
    sig = c.stress(s)
    C = c.tensor(s) / c.volume - np.einsum("ik,jl->ijkl", np.eye(3), sig)
    return ref.born_min(C, sig)


def ref_optical(ori, g):
    c, s = relaxed(ori, g)
    return float(np.linalg.eigvalsh(c.shift_hessian(None, s)[3:, 3:])[0])


def flips(f, gamma):
    """f > 0 just before |gamma| and < 0 just after (the reference's own sign change)."""
    lo, hi = f(gamma * (1 - DELTA)), f(gamma * (1 + DELTA))
    return lo > 0 > hi, (lo, hi)


@pytest.mark.parametrize(("ori", "sense"), CASES)
def test_hcp_homogeneous_criteria_against_the_lattice_sum(ori, sense):
    r = run(ori, sense)
    s = 1 if sense == "positive" else -1
    assert r.stable_at_rest
    for c in r.criteria.values():
        assert c.gamma is None or np.sign(c.gamma) == s
    ok, v = flips(lambda g: ref_long_wave(ori, g), r.long_wave.gamma)
    assert ok, ("relaxed long-wave", v)
    ok, v = flips(lambda g: ref_long_wave(ori, g, relaxed_=False), r.long_wave_unrelaxed.gamma)
    assert ok, ("affine long-wave", v)
    ok, v = flips(lambda g: ref_born(ori, g), r.born.gamma)
    assert ok, ("born", v)
    # the soft direction: the reference's Lambda_2 at gamma_c is singular along u_c
    c, sh = relaxed(ori, r.long_wave.gamma)
    u = np.array(r.long_wave.soft_direction)
    L = np.einsum("j,l,ijkl->ik", u, u, c.tensor(sh)) / MTOT
    w = np.linalg.eigvalsh(L)
    assert abs(w[0]) <= 2e-8 * w[-1]
    assert abs(float(np.array(r.long_wave.polarisation) @ L @ np.array(r.long_wave.polarisation))) <= 2e-8 * w[-1]


@pytest.mark.parametrize(("ori", "sense"), CASES)
def test_hcp_optical_gamma_against_the_lattice_sum(ori, sense):
    r = run(ori, sense)
    op = r.optical
    if op.gamma is not None:
        ok, v = flips(lambda g: ref_optical(ori, g), op.gamma)
        assert ok, ("optical-gamma", v)
        assert op.bracket is not None and abs(op.bracket[1] - op.bracket[0]) <= 1e-9
    else:  # the zone-centre Hessian stays positive definite on the whole path
        s = 1 if sense == "positive" else -1
        assert r.reach == pytest.approx(0.6)
        for g in (0.2, 0.4, 0.5):  # the reference's own relaxed states (Newton from its own continuation)
            assert ref_optical(ori, s * g) > 0
        # and the package's relaxed states along its whole path: equilibria of the reference with a positive
        # definite H_ss there (past |gamma| ~ 0.586 a Hertz contact at zero overlap and symmetry-related branches
        # make the prismatic path's continuation ambiguous: the reference's plain Newton can land on a saddle)
        tr = PathTrack(r.model)
        mk = maker(ori)
        for g, st in list(zip(tr.gammas, tr.states))[::8]:
            c = mk(float(g))
            assert np.max(np.abs(c.gradient(None, st.s))) < 1e-13
            assert np.linalg.eigvalsh(c.shift_hessian(None, st.s)[3:, 3:])[0] > 0


@pytest.mark.parametrize(("ori", "sense"), CASES)
def test_hcp_first_criterion_and_its_mode(ori, sense):
    r = run(ori, sense)
    rel = {k: c.gamma for k, c in r.criteria.items() if k != "long-wave-unrelaxed" and c.gamma is not None}
    a = min(abs(g) for g in rel.values())
    assert abs(r.gamma_first) == a and r.first in rel and abs(rel[r.first]) == a
    assert r.gamma_c is not None and r.instability in ("long-wave", "optical-gamma", "finite-k")
    mode = r.first_mode()
    assert mode is not None
    if r.first == "long-wave":
        assert len(mode["soft_direction"]) == 3 and len(mode["polarisation"]) == 3


@pytest.mark.parametrize(("ori", "sense"), CASES)
def test_hcp_finite_k_against_a_brute_force_zone(ori, sense):
    """The reference's own D(k) on a 16^3 grid outside the keep-out radius stays positive up to just before the
    first criterion; where the finite-k criterion fails, the reference's minimum near k_soft changes sign there."""
    from scipy.optimize import minimize

    r = run(ori, sense)
    m = r.model
    g = r.gamma_first * (1 - 1e-3)
    c, s = relaxed(ori, g)
    b = reciprocal(m, g)
    ax = (np.arange(16) - 8) / 16
    X = np.stack(np.meshgrid(ax, ax, ax, indexing="ij"), -1).reshape(-1, 3)
    K = X @ b
    keep = np.linalg.norm(K, axis=1) > 0.15 * np.min(np.linalg.norm(reciprocal(m, 0.0), axis=1)) * 1.2
    w = [np.linalg.eigvalsh(c.dynamical_matrix(k, s))[0] for k in K[keep][::3]]
    assert min(w) > 0
    fk = r.finite_k
    if fk.gamma is None:
        return

    def soft(gg):
        cc, ss = relaxed(ori, gg)
        bb = reciprocal(m, gg)
        res = minimize(lambda x: np.linalg.eigvalsh(cc.dynamical_matrix(np.asarray(x) @ bb, ss))[0],
                       np.array(fk.k_reduced), method="Nelder-Mead", options={"xatol": 1e-9, "fatol": 1e-15})
        return float(res.fun)

    ok, v = flips(soft, fk.gamma)
    assert ok, ("finite-k", v)


@pytest.mark.parametrize(("ori", "sense"), CASES)
def test_hcp_periodic_crystal_against_the_reference(ori, sense):
    """N = 6: the reference's D at every commensurate k (the acoustic zeros at k = 0 left out); N = 2: the full
    real-space Hessian of the 2 x 2 x 2 supercell (16 particles) at the reference's relaxed positions."""
    r = run(ori, sense)
    m = r.model
    lat = r.lattice
    assert lat.cells == (6, 6, 6) and lat.gamma is not None

    def kset(gg, N):
        cc, ss = relaxed(ori, gg)
        bb = reciprocal(m, gg)
        best = math.inf
        for mm in np.ndindex(N, N, N):
            x = np.array(mm) / N
            w = np.linalg.eigvalsh(cc.dynamical_matrix(x @ bb, ss))
            best = min(best, w[3] if not any(mm) else w[0])
        return best

    ok, v = flips(lambda gg: kset(gg, 6), lat.gamma)
    assert ok, ("6 x 6 x 6", v)
    g2 = lattice_root(PathTrack(m), 2).gamma
    Q = ref.hex_frame(*ORIENTATIONS[ori])

    def supercell(gg):
        _, ss = relaxed(ori, gg)
        sc = sup.build(ref.HCP_CELL, ref.HCP_SITES, [0.5, 0.5], [1.0, 1.0], 0.95, Q, gg, (2, 2, 2))
        x = sc.x0 + ss[sc.site]
        assert np.max(np.abs(sup.gradient(sc, x))) < 1e-13  # an equilibrium of the supercell
        w = np.linalg.eigvalsh(sup.hessian(sc, x))
        return float(np.delete(w, np.argsort(np.abs(w))[:3]).min())  # the three translations left out

    ok, v = flips(supercell, g2)
    assert ok, ("2 x 2 x 2", v)


def test_summary_keys_and_which_crystal():
    r = run("x=[01-10],y=[0001]", "positive")
    j = r.to_json()
    assert tuple(j["criteria"]) == CRITERIA
    assert set(CRITERIA) == {"long-wave", "long-wave-unrelaxed", "optical-gamma", "finite-k", "born"}
    for k, c in j["criteria"].items():
        assert "gamma" in c and c["crystal"] == ("affine (unrelaxed)" if k == "long-wave-unrelaxed" else "relaxed")
    assert j["first"] == "long-wave" and j["first"] in j["criteria"]
    json.dumps(j)
    t = r.text()
    assert "relaxed" in t and "affine" in t and "first to fail" in t
    assert set(r.variables()) >= {"gamma_long_wave", "gamma_long_wave_unrelaxed", "gamma_optical", "gamma_finite_k",
                                  "gamma_born", "gamma_lattice"}


@pytest.mark.parametrize("ori", [None, "x=[1-10],y=[111]"])
def test_a_one_site_fcc_gives_the_bravais_strains(ori):
    m = yp.Model("fcc", "hertz", h=0.05, orientation=ori)
    mb = BasisModel("fcc", "hertz", h=0.05, orientation=ori)
    r, b = yp.stability(m), basis_stability(mb)
    for name, x, y in (("long-wave", r.long_wave.gamma, b.long_wave.gamma), ("finite-k", r.finite_k.gamma,
                       b.finite_k.gamma), ("born", r.born.gamma, b.born.gamma)):
        assert (x is None) == (y is None), name
        if x is not None:
            assert y == pytest.approx(x, rel=1e-12), name
    assert b.long_wave.gamma == b.long_wave_unrelaxed.gamma  # nothing to relax
    assert b.optical.gamma is None
    assert b.first == r.first
    assert b.lattice.gamma == pytest.approx(yp.lattice_yield(m, 6).gamma_c, rel=1e-12)


def test_omega4_against_the_small_k_limit_of_the_full_spectrum():
    """Omega_4 with the optical-coupling corrections against a fit of the lowest omega^2 of the full D(k) along u,
    at rest, on the path and at the relaxed long-wave yield point along u_c."""
    ori = "x=[0001],y=[2-1-10]"
    m = BasisModel("hcp", "hertz", h=0.05, orientation=ori)
    r = run(ori, "positive") if ("x=[0001],y=[2-1-10]", "positive") in FAST else basis_stability(m)
    tr = PathTrack(m)
    rng = np.random.default_rng(20261221)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    ks = np.array([0.01, 0.015, 0.02, 0.025, 0.03, 0.04])
    for g, uu in ((0.0, u), (0.05, u), (r.long_wave.gamma, np.array(r.long_wave.soft_direction))):
        st = tr.state(g)
        o2, o4, odd = omega4_relaxed(st, uu)
        w = np.array([np.linalg.eigvalsh(dynamical_matrix(st, k * uu))[0] for k in ks])
        c = np.polyfit(ks**2, w / ks**2, 2)  # omega^2 / k^2 = Omega_2 + Omega_4 k^2 + O(k^4)
        assert o2 == pytest.approx(c[2], rel=1e-9, abs=1e-11)
        assert o4 == pytest.approx(c[1], rel=1e-4)
        assert odd <= 1e-15
    # the affine (clamped) k^4 term alone differs: the optical coupling matters at this order
    st = tr.state(0.05)
    T4 = sum(-((st.R @ u) ** 4)[b] / 12 * st.K[b] for b in range(len(st.R))) / 2.0
    assert abs(omega4_relaxed(st, u)[1] - float(np.linalg.eigvalsh(T4)[0])) > 1e-4


def test_near_yield_against_the_lattice_sum():
    ori = "x=[01-10],y=[0001]"
    r = run(ori, "positive")
    ny = basis_near_yield(r.model, r)
    gc, u = ny.gamma_c, ny.u_c
    assert gc == r.long_wave.gamma and ny.B > 0 and np.all(ny.curvatures > 0) and ny.A > 0
    assert ny.vdos_exponent == 1.5 and ny.vdos_C > 0
    c, s = relaxed(ori, gc)
    A = c.tensor(s)

    def om2(v, AA=A):
        v = v / np.linalg.norm(v)
        return float(np.linalg.eigvalsh(np.einsum("j,l,ijkl->ik", v, v, AA))[0]) / MTOT

    e = 2e-3  # curvature of Omega_2 on the sphere along the principal directions
    for kap, t in zip(ny.curvatures, ny.curvature_directions.T):
        fd = (om2(u + e * t) - 2 * om2(u) + om2(u - e * t)) / e**2
        assert fd == pytest.approx(kap, rel=2e-3)
    dg = 1e-4 * gc
    c2, s2 = relaxed(ori, gc + dg)
    c1, s1 = relaxed(ori, gc - dg)
    fd = (om2(u, c2.tensor(s2)) - om2(u, c1.tensor(s1))) / (2 * dg)
    assert ny.dgamma_Omega2 == pytest.approx(fd, rel=1e-4)
    assert ny.A == pytest.approx(-ny.dgamma_Omega2)
    assert "relaxed" in ny.text() and ny.to_json()["crystal"] == "relaxed"


def test_near_yield_refuses_where_another_criterion_goes_first():
    mb = BasisModel("fcc", "hertz", h=0.05)
    b = basis_stability(mb)
    assert b.first == "born"
    with pytest.raises(NoYieldError, match="born fails first"):
        basis_near_yield(mb, b)
