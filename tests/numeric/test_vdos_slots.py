"""The slot table of the VDOS counters (yieldphonon.numeric.vdos.bins.slot_table): every whole cell's slot is
the log formula's for every float64 in it, values outside the table sit in slot 0 or bins + 1, and the 2D
counter with the table counts exactly as without it, at and around every bin edge."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from yieldphonon.model import Model
from yieldphonon.numeric.vdos import LogBins
from yieldphonon.numeric.vdos import histogram as H
from yieldphonon.numeric.vdos.bins import CELL_BITS, slot_table

SHIFT = 52 - CELL_BITS


def formula(v, s, t, B):
    """The slot position's floor, clipped: floor(clip(s log v + t, 0, B + 1)) (the definition)."""
    with np.errstate(divide="ignore"):
        x = np.log(np.asarray(v, dtype=float)) * s + t
    return np.clip(x, 0.0, B + 1.0).astype(np.int64)


def cell_values(keys, rng, per_cell):
    """``per_cell`` float64 values in each cell of ``keys``: its two ends and random values between."""
    low = rng.integers(0, 1 << SHIFT, size=(keys.size, per_cell), dtype=np.int64)
    low[:, 0], low[:, 1] = 0, (1 << SHIFT) - 1
    return ((keys[:, None] << SHIFT) | low).view(np.float64)


def check_table(s, t, B, rng, per_cell=8, sample=4000):
    key_lo, table = slot_table(s, t, B)
    n = table.size
    idx = np.unique(np.concatenate([[0, n - 1], rng.integers(0, n, size=sample), np.flatnonzero(table < 0)[:sample]]))
    v = cell_values(key_lo + idx, rng, per_cell)
    whole = table[idx] >= 0
    np.testing.assert_array_equal(formula(v[whole], s, t, B), np.repeat(table[idx][whole], per_cell).reshape(-1,
                                                                                                        per_cell))
    # outside the table: slot 0 below, bins + 1 above (the smallest and largest float64 included)
    if key_lo > 0:
        below = np.concatenate([[5e-324], rng.integers(1, key_lo << SHIFT, size=200, dtype=np.int64).view(np.float64)])
        assert np.all(formula(below, s, t, B) == 0)
    top = (key_lo + n) << SHIFT
    if top < np.float64(np.inf).view(np.int64):
        above = np.concatenate([[np.finfo(float).max, np.inf],
                                rng.integers(top, np.float64(np.inf).view(np.int64), size=200,
                                             dtype=np.int64).view(np.float64)])
        assert np.all(formula(above, s, t, B) == B + 1)
    return key_lo, table


@pytest.mark.parametrize("B", [2, 7, 200, 5000, 10**6])
@pytest.mark.parametrize("rng_lo,rng_hi", [(1.3e-5, 2.5), (1e-3, 1.1e-3), (1e-150, 1e150), (1e-300, 1e300)])
def test_whole_cells_hold_the_formula_slot(B, rng_lo, rng_hi, rng):
    s, t = LogBins(math.log(rng_lo), math.log(rng_hi), B).w2_affine()
    _, table = check_table(s, t, B, rng)
    # an edge cuts at most the cells it falls in (plus the rounding pad): the table is not all -1
    cell_width = s * 2.0**-CELL_BITS  # in slot positions
    if cell_width < 0.1:
        assert np.count_nonzero(table < 0) <= 2 * (B + 2)
        assert np.count_nonzero(table >= 0) >= table.size - 2 * (B + 2)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.floats(-30, 30), st.floats(0.01, 60), st.integers(2, 3000), st.floats(-2, 2))
def test_slot_table_property(log_lo, width, B, offset):
    rng = np.random.default_rng(20261221)
    s, t = LogBins(log_lo, log_lo + width, B).w2_affine(offset)
    res = slot_table(s, t, B, max_cells=1 << 17)
    if res is None:  # a range too wide for the cap: the caller uses the formula
        return
    check_table(s, t, B, rng, per_cell=4, sample=1500)


def test_max_cells_and_dtype():
    s, t = LogBins(math.log(1e-200), math.log(1e100), 200).w2_affine()
    assert slot_table(s, t, 200, max_cells=1 << 16) is None
    s, t = LogBins(math.log(1e-4), math.log(2.0), 200).w2_affine()
    _, table = slot_table(s, t, 200, dtype=np.int16, max_cells=1 << 16)
    assert table.dtype == np.int16 and table.min() == -1 and table.max() == 201


def _edge_blocks(s, t, B, per_edge=25):
    """Values v around every position k = 1..B + 1 of s log v + t: the float64 neighbours of its exact edge."""
    k = np.arange(1, B + 2, dtype=float)
    v = np.exp((k - t) / s)
    steps = np.arange(-per_edge, per_edge + 1)
    out = v[:, None] * (1 + steps[None, :] * np.finfo(float).eps)
    return out.ravel()


@pytest.mark.parametrize("case", ["paper", "fine bins", "negative modes", "lj"])
def test_counter_with_table_equals_the_formula_at_every_edge(case, rng):
    bins = {"paper": LogBins(math.log(1.3e-5), math.log(2.5), 200),
            "fine bins": LogBins(math.log(1e-3), math.log(3.0), 3000),
            "negative modes": LogBins(math.log(1e-4), math.log(2.0), 37),
            "lj": LogBins(math.log(0.05), math.log(30.0), 120)}[case]
    s, t = bins.w2_affine()
    # U = 2 lambda_+ (position offset -s log 2) and W = lambda_- / 2 (+s log 2): edges of both counters' branches
    lam = np.concatenate([_edge_blocks(s, t - s * math.log(2), bins.bins) / 2,
                          _edge_blocks(s, t + s * math.log(2), bins.bins) * 2,
                          np.exp(rng.uniform(-40, 10, 20000))])
    if case == "negative modes":
        lam = np.concatenate([lam, -lam[:500], np.zeros(7)])
    rng.shuffle(lam)
    n = lam.size // 2
    a, b = lam[:n], lam[n:2 * n]
    with_table = H._Block2(n, bins)
    assert with_table.tables is not None
    plain = H._Block2(n, bins)
    plain.tables = None
    cuts = 0
    for blocks in ((a, np.zeros(n), np.zeros(n)), (a, np.zeros(n), b), (np.maximum(a, b), np.zeros(n),
                                                                         np.maximum(a, b))):
        c1, c2 = H.Counts.empty(bins), H.Counts.empty(bins)
        with_table.count(*(x.copy() for x in blocks), 3, c1)
        plain.count(*(x.copy() for x in blocks), 3, c2)
        np.testing.assert_array_equal(c1.slots, c2.slots)
        assert (c1.negative, c1.zero) == (c2.negative, c2.zero)
        U = with_table.U[:n]
        key_lo, table = with_table.tables[0]
        cuts += int(np.count_nonzero(table[np.clip((U.view(np.int64) >> SHIFT) - key_lo, 0, table.size - 1)] < 0))
    assert cuts > 100  # the formula's side of the counter was exercised


def test_wide_range_counts_without_a_table():
    from yieldphonon.numeric.vdos import vdos

    model = Model("triangular", "hertz", h=0.05)
    bins = LogBins(math.log(1e-200), math.log(1e100), 200)
    assert H._Block2(16, bins).tables is None
    r = vdos(model, 0.05, cells=60, bins=200, omega_range=(1e-200, 1e100), backend="numpy")
    narrow = vdos(model, 0.05, cells=60, bins=200, backend="numpy")
    assert r.counts.sum() == narrow.counts.sum() == r.modes
