"""VDOS at paper scale: the eigvalsh baseline vs the NumPy path vs the compiled path, memory, command-line calls.

Usage::

    python benchmarks/bench_vdos.py [--N 4000] [--M 256] [--repeat 5] [--quick]

Every figure is a median of ``--repeat`` runs, wall time and CPU time (the
latter is robust to other processes on a shared machine), printed with its
ratio to a baseline measured in the same run: NumPy's
``linalg.eigvalsh`` on the stacked d x d matrices Lambda(k) of the same grid
(built from the exact phase factors of ``PhaseTable.factors``, every k of the
full zone) followed by ``np.histogram`` on the same edges. The baseline is
measured on a block of k-points and scaled linearly to the whole grid (said so
in the output). Peak memory is tracemalloc's (NumPy allocations included).
The command-line-equivalent call (import + model + vdos, default sizes) is
timed in fresh subprocesses for each backend.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
import timeit
import tracemalloc

import numpy as np

from yieldphonon.model import Model
from yieldphonon.numeric.vdos import LogBins, KGrid, vdos
from yieldphonon.numeric.vdos.bins import default_range
from yieldphonon.numeric.vdos.grid import _INDEX, bond_matrix
from yieldphonon.numeric.vdos.histogram import histogram_counts


def median_time(fn, repeat):
    """(median wall seconds, median CPU seconds of this process, all threads) over ``repeat`` calls."""
    wall, cpu = [], []
    for _ in range(repeat):
        c0, w0 = time.process_time(), timeit.default_timer()
        fn()
        wall.append(timeit.default_timer() - w0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def peak_mib(fn):
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1] / 2**20
    finally:
        tracemalloc.stop()


def baseline_block(grid, Kf, bins, start, stop):
    """eigvalsh on the stacked matrices of k-points start..stop-1 (full zone), then np.histogram."""
    d = grid.dim
    m = grid.table.indices(start, stop)
    ent = grid.table.factors(m) @ Kf
    Lam = np.empty((m.shape[0], d, d))
    for e, (i, j) in enumerate(_INDEX[d]):
        Lam[:, i, j] = Lam[:, j, i] = ent[:, e]
    w = np.linalg.eigvalsh(Lam).ravel()
    return np.histogram(np.sqrt(w[w > 0]), bins=bins.edges)[0]


def case(label, model, gamma, cells, repeat, block, rows):
    grid = KGrid(model, cells)
    Kf = bond_matrix(model, gamma)
    lo, hi, _ = default_range(grid, Kf)
    bins = LogBins(np.log(lo), np.log(hi), 200)
    modes = model.dim * grid.n_k
    n = min(block, grid.total)
    s0 = min(grid.total // 3, grid.total - n)  # a block away from k = 0
    tb_block, cb_block = median_time(lambda: baseline_block(grid, Kf, bins, s0, s0 + n), max(1, repeat // 2))
    tb, cb = tb_block * grid.total / n, cb_block * grid.total / n
    mb = peak_mib(lambda: baseline_block(grid, Kf, bins, s0, s0 + n)) * grid.total / n
    print(f"\n## {label}: cells {cells} ({grid.total:.3g} k-points, {modes / 1e6:.1f} M modes), gamma = {gamma:.10g}")
    print(f"   baseline (eigvalsh + histogram) measured on {n} k-points, scaled x{grid.total / n:.1f} to the whole "
          f"grid: "
          f"{tb:.2f} s wall, {cb:.2f} s CPU, ~{mb:.0f} MiB if unblocked")
    out = {"label": label, "baseline": (tb, cb)}

    def row(what, fn, mem=True):
        w, c = median_time(fn, repeat)
        rows.append((label, what, w, tb / w, c, cb / c, peak_mib(fn) if mem else float("nan")))
        return w, c

    out["numpy"] = row("NumPy path (histogram_counts)", lambda: histogram_counts(grid, Kf, bins))
    out["vdos_numpy"] = row("vdos(backend='numpy') (range, fit incl.)",
                            lambda: vdos(model, gamma, cells=cells, backend="numpy"))
    try:
        from yieldphonon.numeric.vdos import numba_backend

        numba_backend.histogram_counts(KGrid(model, 4), Kf, bins)  # load (or compile) the kernels
        out["numba"] = row("compiled path (numba_backend)", lambda: numba_backend.histogram_counts(grid, Kf, bins))
        out["vdos_numba"] = row("vdos(backend='numba')", lambda: vdos(model, gamma, cells=cells, backend="numba"),
                                False)
        a, b = histogram_counts(grid, Kf, bins), numba_backend.histogram_counts(grid, Kf, bins)
        assert np.array_equal(a.slots, b.slots) and a.negative == b.negative, "backends disagree"
        print(f"   NumPy and compiled counts identical ({a.recomputed} / {b.recomputed} k-points decided by the "
              "accurate kernel)")
    except ImportError:
        print("   numba not installed: compiled path skipped")
    return out


CLI = ("import json, sys; from yieldphonon.model import Model; from yieldphonon.numeric.vdos import vdos; "
       "m = Model(*sys.argv[1:3], h=0.05); r = vdos(m, float(sys.argv[3]), backend=sys.argv[4]); "
       "print(json.dumps(r.summary()))")


def cli_times(repeat):
    print("\n## command-line-equivalent call (fresh interpreter: import + model + vdos at the default size)")
    print("   runs interleaved numpy / auto / numba, median of", repeat)
    print(f"{'model':<14} {'backend':<8} {'wall s (median)':>16} {'used':>6}")
    res = {}
    for lat, gamma in (("triangular", "0.0"), ("fcc", "0.0")):
        ts = {be: [] for be in ("numpy", "auto", "numba")}
        used = {}
        for _ in range(repeat):
            for be in ts:
                t = timeit.default_timer()
                p = subprocess.run([sys.executable, "-c", CLI, lat, "hertz", gamma, be], capture_output=True,
                                   text=True, check=True)
                ts[be].append(timeit.default_timer() - t)
                used[be] = json.loads(p.stdout)["backend"]
        for be, v in ts.items():
            res[(lat, be)] = statistics.median(v)
            print(f"{lat:<14} {be:<8} {res[(lat, be)]:16.3f} {used[be]:>6}")
    for lat in ("triangular", "fcc"):
        print(f"   {lat}: auto / numpy = {res[(lat, 'auto')] / res[(lat, 'numpy')]:.2f}, "
              f"numba / numpy = {res[(lat, 'numba')] / res[(lat, 'numpy')]:.2f}")
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=4000, help="2D cells per direction")
    ap.add_argument("--M", type=int, default=256, help="3D cells per direction")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--block", type=int, default=1 << 20, help="k-points of the measured baseline block")
    ap.add_argument("--quick", action="store_true", help="N = 1000, M = 64, 3 repeats")
    a = ap.parse_args(argv)
    if a.quick:
        a.N, a.M, a.repeat = 1000, 64, 3
    rows = []
    h = 0.05
    from yieldphonon.numeric.stability import first_instability

    paper = Model("triangular", "hertz", h=h)
    gc = first_instability(paper)
    case("2D paper, dgamma = 1e-8", paper, gc - 1e-8, a.N, a.repeat, a.block, rows)
    case("3D fcc cube axes", Model("fcc", "hertz", h=h), 0.0, a.M, a.repeat, a.block, rows)
    case("3D fcc x=[1-10],y=[111]", Model("fcc", "hertz", h=h, orientation="x=[1-10],y=[111]"), 0.0, a.M, a.repeat,
         a.block, rows)
    print(f"\n{'case':<26} {'what':<42} {'wall s':>7} {'x base':>7} {'CPU s':>7} {'x base':>7} {'peak MiB':>9}")
    for label, what, t, x, c, xc, m in rows:
        print(f"{label:<26} {what:<42} {t:7.3f} {x:7.1f} {c:7.3f} {xc:7.1f} {m:9.1f}")
    print("   (medians; 'x base': baseline time / time, wall and CPU; CPU = this process, all threads)")
    cli_times(max(3, a.repeat))


if __name__ == "__main__":
    main()
