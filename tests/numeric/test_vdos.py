"""VDOS of any model (yieldphonon.numeric.vdos): exact counts against a brute-force reference, invariants,
simplex methods, exponents, bounded memory, the compiled backend, hostile input."""

import ast
import itertools
import json
import math
import pathlib
import subprocess
import sys
import tracemalloc
from fractions import Fraction

import numpy as np
import pytest

from yieldphonon.errors import ParameterError
from yieldphonon.model import Model
from yieldphonon.numeric.geometry import bond_arrays, bond_blocks
from yieldphonon.numeric.vdos import KGrid, LogBins, vdos
from yieldphonon.numeric.vdos import grid as G
from yieldphonon.numeric.vdos import histogram as H
from yieldphonon.numeric.vdos.bins import default_range
from yieldphonon.numeric.vdos.grid import bond_matrix
from yieldphonon.numeric.vdos.histogram import histogram_counts

GAMMA_C_PAPER = 0.11140673261145541  # continuum yield strain of the paper's crystal (h = 0.05)
PKG = pathlib.Path(__file__).resolve().parents[2] / "src" / "yieldphonon" / "numeric" / "vdos"


def paper():
    return Model("triangular", "hertz", h=0.05)


def fcc(**kw):
    return Model("fcc", "hertz", h=0.05, **kw)


# --------------------------------------------------------------------------- #
# The slow, readable reference: every k of the supercell, the full Lambda(k), LAPACK
# --------------------------------------------------------------------------- #
def k_set(S):
    """All reduced k (x in [0, 1)^d with S x integral), k = 0 first, by brute force over integer m."""
    S = np.asarray(S)
    d = S.shape[0]
    inv = [[Fraction(0)] * d for _ in range(d)]
    # exact inverse by Cramer's rule on Fractions (independent of the package's helpers)
    M = [[Fraction(int(x)) for x in row] for row in S]

    def det(A):
        return A[0][0] if len(A) == 1 else sum((-1) ** j * A[0][j] * det([r[:j] + r[j + 1:] for r in A[1:]])
                                               for j in range(len(A)))

    D = det(M)
    for i in range(d):
        for j in range(d):
            minor = [r[:i] + r[i + 1:] for k, r in enumerate(M) if k != j]
            inv[i][j] = (-1) ** (i + j) * det(minor) / D
    n = int(np.abs(S).sum()) + 1
    xs = set()
    for m in itertools.product(range(n), repeat=d):
        xs.add(tuple(sum(inv[i][j] * m[j] for j in range(d)) % 1 for i in range(d)))
    assert len(xs) == abs(D)
    xs = sorted(xs)
    return np.array([[float(v) for v in x] for x in xs])


def brute_omega2(model, S, gamma):
    """omega^2 of every branch at every k != 0, from R_b = n_b . s (lab frame) and K_b."""
    d = model.dim
    S = np.diag([S] * d) if np.ndim(S) == 0 else (np.diag(S) if np.ndim(S) == 1 else np.asarray(S))
    x = k_set(S)
    x = x[np.any(x != 0, axis=1)]
    k = x @ model.reciprocal_vectors(gamma)
    R = model.bonds.n @ model.primitive_vectors(gamma)
    K = bond_blocks(bond_arrays(model), gamma)
    f = 4 * np.sin(0.5 * k @ R.T) ** 2
    return np.linalg.eigvalsh(np.einsum("kb,bij->kij", f, K)).ravel()


def reference_slots(w2, bins):
    """(slots, negative, zero) of eigenvalues w2 on LogBins, with np.histogram on the edges."""
    edges = bins.edges
    om = np.sqrt(w2[w2 > 0])
    gap = np.min(np.abs(om[:, None] / edges[None, :] - 1)) if om.size else 1.0
    assert gap > 1e-10, "an eigenvalue sits within 1e-10 of a bin edge: the comparison would be ill-posed"
    slots = np.concatenate([[np.count_nonzero(om < edges[0])], np.histogram(om, bins=edges)[0],
                            [np.count_nonzero(om >= edges[-1])]])
    return slots, int(np.count_nonzero(w2 < 0)), int(np.count_nonzero(w2 == 0))


CASES = [
    ("paper gamma=0", paper, 12, 0.0),
    ("paper near yield", paper, (16, 10), 0.1114),
    ("paper near yield, odd", paper, (9, 14), 0.1114),
    ("paper negative sense", lambda: Model("triangular", "hertz", h=0.05, sense="negative"), (11, 8), -0.09),
    ("paper non-diagonal", paper, [[4, 0], [2, 5]], 0.05),
    ("square hooke (nn + nnn contacts)", lambda: Model("square", "hooke", h=0.3), 11, 0.02),
    ("square wca (unstable at rest)", lambda: Model("square", "wca"), 10, 0.0),
    ("triangular lj:2.5 (13 pairs)", lambda: Model("triangular", "lj:2.5"), (10, 9), 0.01),
    ("fcc cube axes", fcc, 6, 0.0),
    ("fcc cube axes sheared", fcc, (5, 6, 7), 0.05),
    ("fcc [1-10],[111]", lambda: fcc(orientation="x=[1-10],y=[111]"), 6, 0.02),
    ("fcc negative sense", lambda: fcc(sense="negative"), 6, -0.04),
    ("fcc [1-10],[111] negative", lambda: fcc(orientation="x=[1-10],y=[111]", sense="negative"), 5, -0.06),
    ("fcc non-diagonal", fcc, [[4, 0, 0], [2, 4, 0], [0, 0, 4]], 0.03),
    ("bcc (3 nonzero coordinates)", lambda: Model("bcc", "hertz", h=0.05), 6, 0.01),
]


@pytest.mark.parametrize("name,make,S,gamma", CASES, ids=[c[0] for c in CASES])
def test_histogram_equals_brute_force(name, make, S, gamma):
    model = make()
    grid = KGrid(model, S)
    Kf = bond_matrix(model, gamma)
    lo, hi, _ = default_range(grid, Kf)
    bins = LogBins(math.log(lo), math.log(hi), 37)
    c = histogram_counts(grid, Kf, bins)
    slots, neg, zero = reference_slots(brute_omega2(model, S, gamma), bins)
    np.testing.assert_array_equal(c.slots, slots)
    assert (c.negative, c.zero) == (neg, zero)
    assert c.slots.sum() + c.negative + c.zero == model.dim * grid.n_k


@pytest.mark.parametrize("chunk", [1, 7, 64])
def test_small_blocks_and_gather_strategy_are_exact(chunk, monkeypatch):
    cases = ((paper(), (9, 14), 0.1114), (Model("triangular", "lj:2.5"), 7, 0.0), (fcc(), (4, 5, 6), 0.05))
    for model, S, gamma in cases:
        grid = KGrid(model, S)
        Kf = bond_matrix(model, gamma)
        bins = LogBins(math.log(0.01), math.log(4.0), 23)
        ref = histogram_counts(grid, Kf, bins)
        a = histogram_counts(grid, Kf, bins, chunk=chunk)
        monkeypatch.setattr(G, "VIEW_TABLE_BYTES", 0)  # every 2D bond through the gather strategy
        b = histogram_counts(grid, Kf, bins, chunk=chunk)
        monkeypatch.undo()
        for x in (a, b):
            np.testing.assert_array_equal(x.slots, ref.slots)
            assert (x.negative, x.zero) == (ref.negative, ref.zero)


# --------------------------------------------------------------------------- #
# Invariants
# --------------------------------------------------------------------------- #
SUPERCELLS = [(2, 12), (12, 2), (1, 6), 5, 6, (3, 4, 5), (4, 4, 1), (1, 1, 2), [[4, 0], [2, 5]], [[3, 1], [1, 3]],
              [[4, 0, 0], [2, 4, 0], [0, 0, 4]], [[2, 1, 0], [0, 3, 1], [1, 0, 2]]]


@pytest.mark.parametrize("S", SUPERCELLS, ids=str)
def test_half_zone_plan_is_one_of_each_pair(S):
    model = paper() if (np.ndim(S) == 0 or len(S) == 2) else fcc()
    grid = KGrid(model, S)
    P = grid.table.P
    L = grid.L
    # the reference map: points m <-> -m, cells m <-> -1 - m, compared by reduced coordinates P m / L mod 1
    m_all = grid.table.indices(0, grid.total)
    key = {tuple(v): i for i, v in enumerate((m_all @ P.T) % L)}
    for cells, off in ((False, 0), (True, -1)):
        conj = np.array([key[tuple(v)] for v in ((off - m_all) @ P.T) % L])
        weight = np.zeros(grid.total, dtype=int)
        for s, e, w in grid.plan(cells=cells):
            assert w in (1, 2)
            weight[s:e] += w
            for i in range(s, e):
                assert (w == 1) == (conj[i] == i), "weight 1 exactly for self-conjugate points"
        covered = np.zeros(grid.total, dtype=int)
        for s, e, w in grid.plan(cells=cells):
            for i in range(s, e):
                covered[i] += 1
                if w == 2:
                    covered[conj[i]] += 1
        want = np.ones(grid.total, dtype=int)
        if not cells:
            want[0] = 0  # k = 0 excluded
        np.testing.assert_array_equal(covered, want)
        assert weight.sum() == (grid.total if cells else grid.n_k)


@pytest.mark.parametrize("make,S,gamma", [(paper, (10, 10), 0.04), (paper, (11, 7), 0.1114), (paper, (1, 6), 0.0),
                                          (fcc, (5, 4, 6), 0.05), (fcc, [[4, 0, 0], [2, 4, 0], [0, 0, 4]], 0.0)])
def test_half_zone_equals_full_zone(make, S, gamma):
    model = make()
    a = vdos(model, gamma, cells=S, bins=31, backend="numpy")
    b = vdos(model, gamma, cells=S, bins=31, backend="numpy", half_zone=False)
    np.testing.assert_array_equal(a.counts, b.counts)
    assert (a.below, a.above, a.negative_modes, a.zero_modes) == (b.below, b.above, b.negative_modes, b.zero_modes)
    method = "triangle" if model.dim == 2 else "tetrahedron"
    a = vdos(model, gamma, cells=S, bins=31, method=method, omega_range=(a.omega_edges[0], a.omega_edges[-1]))
    b = vdos(model, gamma, cells=S, bins=31, method=method, omega_range=(a.omega_edges[0], a.omega_edges[-1]),
             half_zone=False)
    np.testing.assert_allclose(a.counts, b.counts, rtol=1e-9, atol=1e-9)


def test_normalisation_stable_and_in_range():
    for model, S in ((paper(), 200), (fcc(), 24), (fcc(orientation="x=[1-10],y=[111]"), 20)):
        r = vdos(model, 0.0, cells=S, bins=80, backend="numpy")
        assert r.modes == model.dim * (r.k_points - 1)
        assert r.negative_modes == r.zero_modes == 0 and r.below == r.above == 0
        assert r.integral == pytest.approx(1.0, abs=1e-12)


def test_normalisation_with_modes_out_of_range():
    r = vdos(paper(), 0.05, cells=60, bins=40, omega_range=(0.1, 1.0), backend="numpy")
    assert r.below > 0 and r.above > 0
    lost = r.negative_modes + r.zero_modes + r.below + r.above
    assert r.integral == pytest.approx(1 - lost / r.modes, abs=1e-12)
    assert r.counts.sum() + lost == r.modes


@pytest.mark.parametrize("make,N", [(paper, 18), (fcc, 8)])
def test_negative_modes_past_yield(make, N):
    model = make()
    g = (0.125 if model.dim == 2 else 0.115)  # above the continuum and the N-crystal's yield strain
    r = vdos(model, g, cells=N, bins=40, backend="numpy")
    w2 = brute_omega2(model, N, g)
    assert r.negative_modes == np.count_nonzero(w2 < 0) > 0
    lost = r.negative_modes + r.zero_modes + r.below + r.above
    assert r.integral == pytest.approx(1 - lost / r.modes, abs=1e-12)
    om = np.sqrt(w2[w2 > 0])
    assert r.below == np.count_nonzero(om < r.omega_edges[0]) and r.above == 0
    assert any("omega^2 < 0" in w for w in r.warnings)
    below = vdos(model, 0.0, cells=N, bins=40, backend="numpy")
    assert below.negative_modes == 0


def test_k_minus_k_symmetry_of_the_spectrum():
    """omega(k) = omega(-k) for the lab-frame Lambda (the basis of the half zone), at random strains."""
    for model in (paper(), fcc(orientation="x=[1-10],y=[111]"), Model("triangular", "lj:2.5")):
        grid = KGrid(model, 7)
        Kf = bond_matrix(model, 0.03)
        m = grid.table.indices(1, grid.total)
        a = G.lambda_entries_at(grid, Kf, m)
        b = G.lambda_entries_at(grid, Kf, -m)
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-13 * np.abs(a).max())


# --------------------------------------------------------------------------- #
# Linear simplices
# --------------------------------------------------------------------------- #
def test_simplex_cumulants_match_sampling(rng):
    from yieldphonon.numeric.vdos.simplex import F_tetrahedron, F_triangle

    for dim, F in ((2, F_triangle), (3, F_tetrahedron)):
        for _ in range(5):
            e = np.sort(rng.normal(size=dim + 1))
            if rng.random() < 0.4:
                e[1] = e[0]  # degenerate vertex values
            # uniform points in the simplex: Dirichlet(1, ..., 1) barycentric weights
            lam = rng.dirichlet(np.ones(dim + 1), size=200_000)
            vals = lam @ e
            E = np.linspace(e[0] - 0.1, e[-1] + 0.1, 41)
            emp = (vals[:, None] < E[None, :]).mean(axis=0)
            got = F(E, *[np.full_like(E, v) for v in e])
            assert np.max(np.abs(got - emp)) < 5e-3
        # continuity at the vertex values and the end values
        e = np.array([0.0, 0.3, 0.7, 1.0][:dim + 1])
        for v in e[1:-1]:
            lo = F(np.array([v - 1e-12]), *[np.array([x]) for x in e])
            hi = F(np.array([v + 1e-12]), *[np.array([x]) for x in e])
            assert abs(lo - hi) < 1e-9


def test_simplex_vertices_tile_the_cell_and_shortest_diagonal():
    from yieldphonon.numeric.vdos.simplex import simplex_vertices

    for d in (2, 3):
        for diag in itertools.product((1,), *[(1, -1)] * (d - 1)):
            vols = [abs(np.linalg.det(np.array(v[1:]) - np.array(v[0]))) / math.factorial(d)
                    for v in simplex_vertices(diag)]
            assert len(vols) == math.factorial(d) and np.allclose(vols, 1 / math.factorial(d))
            # invariance under k -> -k: corner o -> 1 - o maps the set of simplices onto itself
            tiles = {frozenset(v) for v in simplex_vertices(diag)}
            assert {frozenset(tuple(1 - x for x in c) for c in t) for t in tiles} == tiles
    assert KGrid(paper(), 8).shortest_diagonal(paper().reciprocal_vectors(0.0)) == (1, 1)
    assert KGrid(fcc(), 8).shortest_diagonal(fcc().reciprocal_vectors(0.0)) == (1, 1, 1)
    sq = Model("square", "hooke", h=0.3)
    assert KGrid(sq, 8).shortest_diagonal(sq.reciprocal_vectors(-0.3)) == (1, -1)  # sheared square: the other one


@pytest.mark.parametrize("diag", [(1, 1, 1), (1, -1, 1), (1, 1, -1)])
def test_tetrahedron_any_diagonal_half_zone_and_normalisation(diag):
    from yieldphonon.numeric.vdos.tetrahedron import tetrahedron_slots

    model = fcc(orientation="x=[1-10],y=[111]")
    grid = KGrid(model, (5, 4, 6))
    Kf = bond_matrix(model, 0.03)
    bins = LogBins(math.log(0.05), math.log(3.5), 30)
    a = tetrahedron_slots(grid, Kf, bins, diagonal=diag)
    b = tetrahedron_slots(grid, Kf, bins, diagonal=diag, half_zone=False)
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    assert a.sum() == pytest.approx(3 * grid.total, rel=1e-12)


def _cdf(r):
    c = np.concatenate([[r.below], r.counts])
    return np.cumsum(c) / r.modes


def test_triangle_converges_to_the_histogram():
    ref = vdos(paper(), 0.0, cells=1200, bins=60, omega_range=(0.05, 2.1), backend="numpy")
    dist = []
    for N in (12, 24, 48, 96):
        r = vdos(paper(), 0.0, cells=N, bins=60, omega_range=(0.05, 2.1), method="triangle")
        assert r.integral + (r.below + r.above) / r.modes == pytest.approx(1.0, abs=1e-10)
        dist.append(np.max(np.abs(_cdf(r) - _cdf(ref))))
    assert all(b < a for a, b in zip(dist, dist[1:])), dist
    assert dist[-1] < 0.01


def test_tetrahedron_converges_to_the_histogram():
    model = fcc(orientation="x=[1-10],y=[111]")
    ref = vdos(model, 0.02, cells=96, bins=50, omega_range=(0.1, 3.0), backend="numpy")
    dist = []
    for M in (4, 8, 16):
        r = vdos(model, 0.02, cells=M, bins=50, omega_range=(0.1, 3.0), method="tetrahedron")
        assert r.integral + (r.below + r.above) / r.modes == pytest.approx(1.0, abs=1e-10)
        dist.append(np.max(np.abs(_cdf(r) - _cdf(ref))))
    assert all(b < a for a, b in zip(dist, dist[1:])), dist
    assert dist[-1] < 0.02


def test_simplex_methods_count_grid_modes_like_the_histogram():
    for model, S, g, method in ((paper(), 18, 0.125, "triangle"), (fcc(), 6, 0.115, "tetrahedron")):
        h = vdos(model, g, cells=S, bins=20, backend="numpy")
        s = vdos(model, g, cells=S, bins=20, method=method, omega_range=(h.omega_edges[0], h.omega_edges[-1]))
        assert (s.negative_modes, s.zero_modes) == (h.negative_modes, h.zero_modes) and s.negative_modes > 0


# --------------------------------------------------------------------------- #
# Physics at low omega
# --------------------------------------------------------------------------- #
def _debye_prefactor(model, n_dir=2000):
    """C of D ~ C omega^(d-1) at gamma = 0: (v / ((2 pi)^d d)) sum_s <integral over directions of c_s^-d>."""
    from yieldphonon.numeric.dynmat import lam2, state

    st = state(bond_arrays(model), 0.0)
    d = model.dim
    if d == 2:
        th = (np.arange(n_dir) + 0.5) * 2 * np.pi / n_dir
        u = np.stack([np.cos(th), np.sin(th)], -1)
        w = 2 * np.pi / n_dir
    else:  # Fibonacci sphere
        i = np.arange(n_dir) + 0.5
        z = 1 - 2 * i / n_dir
        phi = np.pi * (1 + 5**0.5) * i
        u = np.stack([np.sqrt(1 - z**2) * np.cos(phi), np.sqrt(1 - z**2) * np.sin(phi), z], -1)
        w = 4 * np.pi / n_dir
    c2 = np.linalg.eigvalsh(lam2(st.T, u))
    integral = w * np.sum(c2 ** (-d / 2))  # sum over branches and directions of c_s^-d
    return model.cell_volume / ((2 * np.pi) ** d * d) * integral


def test_low_omega_exponent_2d_debye():
    model = paper()
    C = _debye_prefactor(model)
    r = vdos(model, 0.0, cells=1500, backend="numpy", law=(C, 1.0))
    assert r.low_omega_exponent == pytest.approx(1.0, abs=0.03)
    assert r.prefactor_ratio == pytest.approx(1.0, abs=0.03)
    assert r.ratio.shape == r.D.shape


def test_low_omega_exponent_3d_fcc_debye():
    model = fcc()
    C = _debye_prefactor(model)
    r = vdos(model, 0.0, cells=96, backend="numpy", law=(C, 2.0), fit_range=(0.12, 0.35))
    assert r.low_omega_exponent == pytest.approx(2.0, abs=0.15)
    assert r.prefactor_ratio == pytest.approx(1.0, abs=0.1)


def test_tetrahedron_debye_law_on_a_coarse_grid():
    """Above the first k-shell the coarse tetrahedra follow the Debye law (and the fine histogram)."""
    model = fcc()
    C = _debye_prefactor(model)
    r = vdos(model, 0.0, cells=32, method="tetrahedron", law=(C, 2.0), fit_range=(0.12, 0.3))
    h = vdos(model, 0.0, cells=128, backend="numpy", law=(C, 2.0), fit_range=(0.12, 0.3))
    assert r.low_omega_exponent == pytest.approx(2.0, abs=0.2)
    assert r.prefactor_ratio == pytest.approx(1.0, abs=0.05)
    assert r.prefactor_ratio == pytest.approx(h.prefactor_ratio, abs=0.03)


def test_no_law_no_ratio_and_too_few_bins_gives_none():
    r = vdos(paper(), 0.0, cells=4, bins=3, backend="numpy")
    assert r.prefactor_ratio is None and r.ratio is None
    assert r.low_omega_exponent is None and any("low_omega_exponent" in w for w in r.warnings)
    s = r.summary()
    json.dumps(s, allow_nan=False)
    assert s["low_omega_exponent"] is None and s["prefactor_ratio"] is None


def test_summary_is_json_safe():
    r = vdos(fcc(), 0.115, cells=6, bins=20, backend="numpy", law=(1.0, 2.0))
    s = r.summary()
    text = json.dumps(s, allow_nan=False)
    assert json.loads(text)["negative_modes"] == r.negative_modes
    assert s["supercell"] == [[6, 0, 0], [0, 6, 0], [0, 0, 6]] and s["k_points"] == 216


# --------------------------------------------------------------------------- #
# Bounded memory, progress, interruption
# --------------------------------------------------------------------------- #
def _peak(fn):
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_bounded_memory_2d():
    model = paper()
    small = _peak(lambda: vdos(model, 0.0, cells=300, chunk=2048, backend="numpy"))
    large = _peak(lambda: vdos(model, 0.0, cells=3000, chunk=2048, backend="numpy"))
    bound = 4 << 20
    assert small < bound and large < bound, (small, large)


def test_bounded_memory_3d_and_simplices():
    model = fcc()
    bound = 6 << 20
    for cells in (30, 120):
        assert _peak(lambda: vdos(model, 0.0, cells=cells, chunk=2048, backend="numpy")) < bound
    for cells in (20, 60):
        assert _peak(lambda: vdos(model, 0.0, cells=cells, chunk=1024, method="tetrahedron")) < bound
    for cells in (100, 1000):
        assert _peak(lambda: vdos(paper(), 0.0, cells=cells, chunk=2048, method="triangle")) < bound


def test_bounded_in_every_direction():
    """A long thin supercell (one row of 2e6 points) is walked in column pieces of ``chunk``.

    The grid (with PhaseTable's table of L = lcm(N_i) phase factors) is built first: the walk itself
    must not grow with any N_i.
    """
    model = paper()
    for cells in ((1, 2_000_000), (2_000_000, 1), (1000, 1000)):
        grid = KGrid(model, cells)
        Kf = bond_matrix(model, 0.0)
        bins = LogBins(math.log(1e-4), math.log(2.1), 50)
        peak = _peak(lambda: histogram_counts(grid, Kf, bins, chunk=4096))
        assert peak < 2 << 20, (cells, peak)


def test_progress_reports_fractions_and_stops_on_interrupt():
    seen = []
    vdos(paper(), 0.0, cells=200, chunk=2000, backend="numpy", progress=seen.append)
    assert len(seen) > 5 and all(b >= a for a, b in zip(seen, seen[1:])) and seen[-1] == pytest.approx(1.0)
    for method, model in (("triangle", paper()), ("tetrahedron", fcc())):
        seen = []
        vdos(model, 0.0, cells=20, chunk=500, method=method, progress=seen.append)
        assert all(b >= a for a, b in zip(seen, seen[1:])) and seen[-1] == pytest.approx(1.0)

    calls = []

    def stop(f):
        calls.append(f)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        vdos(paper(), 0.0, cells=2000, chunk=4096, backend="numpy", progress=stop)
    assert len(calls) == 1


@pytest.mark.parametrize("threads", [2, 3])
def test_threads_give_the_same_counts(threads):
    """Blocks counted on several threads (each its own buffers and counts) give exactly the serial counts, in
    2D and in 3D (where undecided points are recounted), near yield and past it."""
    cases = ((paper(), (41, 37), 0.1114), (paper(), 30, 0.125), (fcc(), (7, 8, 9), 0.05),
             (fcc(orientation="x=[1-10],y=[111]"), 8, 0.115))
    for model, S, gamma in cases:
        grid = KGrid(model, S)
        Kf = bond_matrix(model, gamma)
        bins = LogBins(math.log(0.01), math.log(4.0), 29)
        ref = histogram_counts(grid, Kf, bins, chunk=50, threads=1)
        got = histogram_counts(grid, Kf, bins, chunk=50, threads=threads)
        np.testing.assert_array_equal(got.slots, ref.slots)
        assert (got.negative, got.zero, got.recomputed) == (ref.negative, ref.zero, ref.recomputed)


def test_threads_progress_is_serialised_and_a_callback_interrupt_stops_every_thread():
    seen = []
    r1 = vdos(paper(), 0.0, cells=300, chunk=1000, backend="numpy", progress=seen.append, threads=2)
    assert len(seen) > 20 and all(b >= a for a, b in zip(seen, seen[1:])) and seen[-1] == pytest.approx(1.0)
    r2 = vdos(paper(), 0.0, cells=300, chunk=1000, backend="numpy", threads=1)
    np.testing.assert_array_equal(r1.counts, r2.counts)
    calls = []

    def stop(f):
        calls.append(f)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        vdos(paper(), 0.0, cells=2000, chunk=4096, backend="numpy", progress=stop, threads=2)
    assert len(calls) == 1


def test_an_error_in_a_counting_thread_is_raised_and_stops_the_others(monkeypatch):
    calls = []
    orig = H._Block2.count

    def failing(self, *a, **kw):
        calls.append(1)
        if len(calls) == 3:
            raise MemoryError("block 3")
        return orig(self, *a, **kw)

    monkeypatch.setattr(H._Block2, "count", failing)
    with pytest.raises(MemoryError, match="block 3"):
        vdos(paper(), 0.0, cells=2000, chunk=4096, backend="numpy", threads=2)
    # of ~490 blocks (~245 a thread): the failing thread stops the other at its next block (3-4 calls in all, with
    # a busy core or not); the bound leaves room for the blocks of a GIL switch interval (22 were seen under load
    # when only the thread polling the futures set the stop), never for the other thread's whole share
    assert len(calls) < 50


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True, 10**6])
def test_threads_refuses_bad_values(bad):
    with pytest.raises(ParameterError, match="threads"):
        vdos(paper(), 0.0, cells=20, threads=bad)


@pytest.mark.slow  # a fresh interpreter; with a cold numba cache it compiles the 3D kernel (~25 s)
@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_ctrl_c_stops_a_long_run(backend):
    """SIGINT to a run that would take minutes: KeyboardInterrupt is raised between blocks / kernel calls."""
    import signal
    import time

    if backend == "numba":
        pytest.importorskip("numba")
    model = "'triangular', 'hertz', h=0.05" if backend == "numpy" else "'fcc', 'hertz', h=0.05"
    cells = 30000 if backend == "numpy" else 900  # ~10 s of work either way
    code = ("import sys; from yieldphonon.model import Model; from yieldphonon.numeric.vdos import vdos\n"
            "def p(f, seen=[]):\n    if not seen: seen.append(1); print('started', flush=True)\n"
            f"vdos(Model({model}), 0.0, cells={cells}, bins=50, backend='{backend}', progress=p)\n"
            "print('finished', flush=True)\n")
    # the child's SIGINT handling set explicitly: a background job's children inherit SIGINT ignored
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        assert proc.stdout.readline().strip() == "started"
        time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert "finished" not in out and "KeyboardInterrupt" in err


# --------------------------------------------------------------------------- #
# The compiled backend
# --------------------------------------------------------------------------- #
NUMBA_CASES = [(paper, 64, 0.0), (paper, (37, 41), 0.1114), (paper, 30, 0.125),
               (lambda: Model("triangular", "lj:2.5"), 20, 0.01), (lambda: Model("square", "wca"), 16, 0.0),
               (fcc, (9, 10, 11), 0.0), (lambda: fcc(orientation="x=[1-10],y=[111]"), 12, 0.05), (fcc, 8, 0.115),
               (fcc, [[4, 0, 0], [2, 4, 0], [0, 0, 4]], 0.03), (lambda: Model("bcc", "hertz", h=0.05), 8, 0.01)]


@pytest.mark.parametrize("make,S,gamma", NUMBA_CASES)
def test_numba_backend_equals_numpy(make, S, gamma):
    pytest.importorskip("numba")
    model = make()
    a = vdos(model, gamma, cells=S, bins=57, backend="numpy")
    b = vdos(model, gamma, cells=S, bins=57, backend="numba")
    assert b.backend == "numba"
    np.testing.assert_array_equal(a.counts, b.counts)
    assert (a.below, a.above, a.negative_modes, a.zero_modes) == (b.below, b.above, b.negative_modes, b.zero_modes)


def test_numba_undecided_points_and_overflow_fallback(monkeypatch):
    """Edges placed on eigenvalues of the grid: both backends defer those points to the accurate kernel."""
    pytest.importorskip("numba")
    from yieldphonon.numeric.vdos import numba_backend

    for model in (fcc(), Model("fcc", "lj:1.6")):  # PSD bond blocks, and blocks with tension
        grid = KGrid(model, 8)
        Kf = bond_matrix(model, 0.0)
        M = G.lambda_entries_at(grid, Kf, [[2, 2, 0], [1, 3, 2]])[:, [0, 3, 5, 3, 1, 4, 5, 4, 2]].reshape(2, 3, 3)
        lam = np.linalg.eigvalsh(M)
        lo, hi, _ = default_range(grid, Kf)
        for rng in ((float(np.sqrt(lam[0, 0])), hi), (lo, float(np.sqrt(lam[1, 2])))):
            a = vdos(model, 0.0, cells=8, bins=40, omega_range=rng, backend="numpy")
            b = vdos(model, 0.0, cells=8, bins=40, omega_range=rng, backend="numba")
            assert b.extra["recomputed"] > 0
            np.testing.assert_array_equal(a.counts, b.counts)
            assert (a.below, a.above) == (b.below, b.above)
            monkeypatch.setattr(numba_backend, "FLAG_CAP", 1)
            c = vdos(model, 0.0, cells=8, bins=40, omega_range=rng, backend="numba")
            monkeypatch.undo()
            np.testing.assert_array_equal(a.counts, c.counts)


def test_cubic_root_polynomial():
    import mpmath as mp

    from yieldphonon.numeric.vdos.blockeig import CUBIC_ROOT

    mp.mp.dps = 30
    for u in np.linspace(0, math.sqrt(2), 301):
        x = math.sqrt(2) * u - 1
        v = 0.0
        for c in CUBIC_ROOT[::-1]:
            v = v * x + c
        r = min(max(mp.mpf(u) ** 2 - 1, -1), 1)
        assert abs(v - float(mp.cos(mp.acos(r) / 3))) < 4e-16


def test_numba_progress_per_call_and_interrupt():
    pytest.importorskip("numba")
    seen = []
    vdos(paper(), 0.0, cells=3000, bins=50, backend="numba", progress=seen.append)
    assert len(seen) > 1 and all(b >= a for a, b in zip(seen, seen[1:])) and seen[-1] == pytest.approx(1.0)
    calls = []

    def stop(f):
        calls.append(f)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        vdos(paper(), 0.0, cells=3000, bins=50, backend="numba", progress=stop)
    assert len(calls) == 1 and calls[0] < 1


def test_auto_backend_is_numpy_at_small_sizes():
    assert vdos(paper(), 0.0, cells=100, bins=20).backend == "numpy"


def test_numba_missing_is_a_parameter_error(monkeypatch):
    from yieldphonon.numeric.vdos import core

    monkeypatch.setattr(core, "_numba_available", lambda: False)
    with pytest.raises(ParameterError) as e:
        vdos(paper(), 0.0, cells=10, backend="numba")
    assert e.value.name == "backend"
    assert vdos(paper(), 0.0, cells=10, backend="auto").backend == "numpy"


# --------------------------------------------------------------------------- #
# The fast 3 x 3 eigenvalues and their error bound
# --------------------------------------------------------------------------- #
def test_eig3_error_bound(rng):
    from yieldphonon.numeric.vdos.blockeig import Eig3Work, eig3_inplace

    n = 4000
    Q, _ = np.linalg.qr(rng.standard_normal((n, 3, 3)))
    fams = [np.stack([np.ones(n), 1 + 10 ** rng.uniform(-17, -1, n), 10 ** rng.uniform(-8, 1, n)], -1),
            np.stack([np.ones(n), np.ones(n), 10 ** rng.uniform(-8, 1, n)], -1),
            np.stack([10 ** rng.uniform(-14, -2, n) * rng.choice([-1, 0, 1], n), 10 ** rng.uniform(-3, 0, n),
                      np.ones(n)], -1)]
    A = np.concatenate([Q @ (f[:, :, None] * Q.transpose(0, 2, 1)) for f in fams])
    B = rng.standard_normal((n, 3, 3))
    A = np.concatenate([A, np.eye(3) * 10 ** rng.uniform(0, 3, n)[:, None, None] + (B + B.transpose(0, 2, 1)) * 1e-9,
                        np.zeros((1, 3, 3))])
    A = 0.5 * (A + A.transpose(0, 2, 1))
    ent = [A[:, i, j].copy() for i, j in ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2))]
    N = A.shape[0]
    out = [np.empty(N) for _ in range(4)]
    eig3_inplace(*ent, Eig3Work(N), *out)
    ref = np.linalg.eigvalsh(A)
    dev = np.abs(np.stack(out[:3], -1) - ref).max(axis=1)
    assert np.all(dev <= out[3] + 8 * np.finfo(float).eps * np.abs(ref).max(axis=1))


# --------------------------------------------------------------------------- #
# Hostile input
# --------------------------------------------------------------------------- #
HOSTILE = [
    ("bins", dict(bins=0)), ("bins", dict(bins=1)), ("bins", dict(bins=10**9)), ("bins", dict(bins=2.5)),
    ("bins", dict(bins="200")), ("gamma", dict(gamma=float("nan"))), ("gamma", dict(gamma=1 + 1j)),
    ("gamma", dict(gamma=float("inf"))), ("gamma", dict(gamma=5.0)), ("gamma", dict(gamma="0.1")),
    ("gamma", dict(gamma=[0.0, 0.1])), ("method", dict(method="tetrahedron")), ("method", dict(method="simplex")),
    ("cells", dict(cells=10**10)), ("cells", dict(cells=0)), ("cells", dict(cells=(3, 4, 5))),
    ("cells", dict(cells=(6007, 6011))), ("cells", dict(cells=[[1, 2], [2, 4]])), ("backend", dict(backend="gpu")),
    ("backend", dict(method="triangle", backend="numba")), ("omega_range", dict(omega_range=(1.0, 0.5))),
    ("omega_range", dict(omega_range=(0.0, 1.0))), ("omega_range", dict(omega_range="01")),
    ("fit_range", dict(fit_range=(float("nan"), 1.0))), ("law", dict(law=(0.0, 1.0))), ("law", dict(law=(1.0,))),
    ("law", dict(law=(1.0, float("nan")))), ("chunk", dict(chunk=0)), ("chunk", dict(chunk=10**12)),
    ("progress", dict(progress=42)), ("half_zone", dict(half_zone="yes")),
]


@pytest.mark.parametrize("name,kw", HOSTILE, ids=[f"{n}-{i}" for i, (n, _) in enumerate(HOSTILE)])
def test_hostile_input_names_the_argument(name, kw):
    kw = dict(kw)
    gamma = kw.pop("gamma", 0.0)
    kw.setdefault("cells", 8)
    with pytest.raises(ParameterError) as e:
        vdos(paper(), gamma, **kw)
    assert e.value.name == name


def test_hostile_input_3d_and_model():
    with pytest.raises(ParameterError) as e:
        vdos(fcc(), 0.0, cells=4, method="triangle")
    assert e.value.name == "method"
    with pytest.raises(ParameterError) as e:
        vdos("fcc", 0.0)
    assert e.value.name == "model"


# --------------------------------------------------------------------------- #
# Module hygiene
# --------------------------------------------------------------------------- #
def test_no_heavy_imports_and_no_numba_on_the_numpy_path():
    code = ("import sys; from yieldphonon.model import Model; from yieldphonon.numeric.vdos import vdos;"
            "vdos(Model('fcc', 'hertz', h=0.05), 0.0, cells=6, method='tetrahedron');"
            "vdos(Model('triangular', 'hertz', h=0.05), 0.0, cells=30);"
            "print([m for m in ('sympy', 'matplotlib', 'numba', 'yieldphonon.symbolic', 'yieldphonon.codegen') "
            "if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "[]"


def test_modules_are_small_and_acyclic():
    graph = {}
    for path in PKG.glob("*.py"):
        text = path.read_text()
        assert len(text.splitlines()) <= 450, path.name
        deps = set()
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("yieldphonon.numeric.vdos"):
                mod = node.module.split(".")[-1] if node.module != "yieldphonon.numeric.vdos" else None
                deps |= {mod} if mod else {a.name for a in node.names}
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                assert not any(n.split(".")[0] in ("sympy", "matplotlib") or "symbolic" in n or "codegen" in n
                               for n in names), path.name
                if not path.stem.startswith("numba_"):  # the compiled backend and its interrupt guard
                    assert not any(n.split(".")[0] in ("numba", "llvmlite") for n in names), path.name
        graph[path.stem] = {d for d in deps if d != path.stem}
    graph.pop("__init__", None)
    state = {}

    def visit(n):
        state[n] = 1
        for m in graph.get(n, ()):
            assert state.get(m) != 1, f"import cycle through {n} -> {m}"
            if m in graph and m not in state:
                visit(m)
        state[n] = 2

    for n in graph:
        if n not in state:
            visit(n)
