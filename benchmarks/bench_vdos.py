"""VDOS at paper scale (issue 4): eigvalsh baseline vs the NumPy path vs numba; CLI; histogram vs triangle.

Usage::

    python benchmarks/bench_vdos.py [--N 4000] [--repeat 3] [--h 0.05]

Prints medians and ratios against the eigvalsh baseline measured in the same run,
peak memory (tracemalloc, NumPy allocations), the CLI wall time and a
work-precision table (error of the low-omega prefactor against run time).
"""

from __future__ import annotations

import argparse
import math
import statistics
import subprocess
import sys
import time
import tracemalloc

import numpy as np

from yieldphonon.numeric.kernels import load
from yieldphonon.numeric.vdos import LogBins, histogram_counts, triangle_weights, vdos


def baseline(K, N, lb, chunk_rows=250):
    """Stacked 2x2 matrices + numpy.linalg.eigvalsh, chunked, np.histogram on the edges."""
    K = np.asarray(K).reshape(3, 3)
    counts = np.zeros(lb.bins, dtype=np.int64)
    edges = lb.edges
    m2 = np.arange(N)
    for r0 in range(0, N, chunk_rows):
        m1 = np.arange(r0, min(N, r0 + chunk_rows))
        p1 = 2 * np.pi * m1[:, None] / N + 0 * m2
        p2 = 2 * np.pi * m2[None, :] / N + 0 * p1
        P = 2 * (1 - np.cos(np.stack([p1, p2, p2 - p1])))  # 2 (1 - cos) as in eqmain:eigenvalue_equation
        L = np.einsum("qe,qij->ije", K, P).reshape(-1, 3)
        M = np.empty((L.shape[0], 2, 2))
        M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1] = L[:, 0], L[:, 1], L[:, 1], L[:, 2]
        w = np.linalg.eigvalsh(M).ravel()
        if r0 == 0:
            w = w[2:]
        counts += np.histogram(np.sqrt(np.abs(w)), bins=edges)[0]
    return counts


def timed(f, repeat):
    ts, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), out


def peak(f):
    tracemalloc.start()
    f()
    p = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return p / 2**20


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=4000)
    ap.add_argument("--h", type=float, default=0.05)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-baseline", action="store_true")
    a = ap.parse_args(argv)
    N, h = a.N, a.h
    mod = load("hertz")
    from yieldphonon.numeric.yielding import gamma_c_continuum

    g = gamma_c_continuum(h).gamma_c - 1e-8
    K = mod.bond_blocks(g, h)
    lb = LogBins(math.log(1e-6), math.log(2.0), 200)
    print(f"# N = {N} ({2 * (N * N - 1)} modes), h = {h}, dgamma = 1e-8; medians of {a.repeat}")
    rows = []
    ref_counts = histogram_counts(K, N, N, lb)[0]
    if not a.skip_baseline:
        tb, cb = timed(lambda: baseline(K, N, lb), 1)
        mb = peak(lambda: baseline(K, N, lb, chunk_rows=250))
        rows.append(("eigvalsh baseline (chunked)", tb, mb))
        diff = int(np.abs(cb - ref_counts[1:-1]).sum())
        print(f"  baseline vs NumPy path: {diff} of {cb.sum()} modes in a different bin (1 - cos rounding at small k)")
    else:
        tb = float("nan")
    tn, _ = timed(lambda: histogram_counts(K, N, N, lb), a.repeat)
    rows.append(("NumPy path (histogram_counts)", tn, peak(lambda: histogram_counts(K, N, N, lb))))
    tv, _ = timed(lambda: vdos(h, dgamma=1e-8, Nx=N), a.repeat)
    rows.append(("vdos() incl. gamma_c, range, fit", tv, peak(lambda: vdos(h, dgamma=1e-8, Nx=N))))
    try:
        from yieldphonon.numeric import _vdos_numba

        _vdos_numba.histogram_counts(K, 8, 8, lb)  # compile / load cache
        tj, cj = timed(lambda: _vdos_numba.histogram_counts(K, N, N, lb), a.repeat)
        rows.append(("numba backend", tj, peak(lambda: _vdos_numba.histogram_counts(K, N, N, lb))))
        assert np.array_equal(cj[0], ref_counts)
    except ImportError:
        print("  numba not installed: skipped")
    cmd = [sys.executable, "-m", "yieldphonon", "vdos", "--h", str(h), "--dgamma", "1e-8", "--N", str(N), "--json"]
    try:
        tc, _ = timed(lambda: subprocess.run(cmd, check=True, capture_output=True), a.repeat)
        rows.append(("CLI `yieldphonon vdos --json` (wall)", tc, float("nan")))
    except subprocess.CalledProcessError:
        import os
        import tempfile

        shim = os.path.join(tempfile.mkdtemp(), "shim.py")
        with open(shim, "w") as fh:  # the CLI with add_parsers hooked in, as the lead will
            fh.write("import sys\nfrom yieldphonon import cli, _cli_numeric\nr = _cli_numeric.register\n"
                     "def reg(sub, f, i):\n    r(sub, f, i)\n    from yieldphonon.numeric.cli_spectra import add_parsers\n"
                     "    add_parsers(sub, f, i)\n_cli_numeric.register = reg\nsys.exit(cli.main(sys.argv[1:]))\n")
        cmd[1:3] = [shim]
        tc, _ = timed(lambda: subprocess.run(cmd, check=True, capture_output=True), a.repeat)
        rows.append(("CLI (not hooked yet: shim script, wall)", tc, float("nan")))
    print(f"{'what':<40} {'seconds':>9} {'x faster':>9} {'peak MiB':>9}")
    for name, t, m in rows:
        print(f"{name:<40} {t:9.3f} {tb / t:9.1f} {m:9.1f}")

    # work-precision at gamma = 0: the exact Debye D / omega at low omega from Lambda_2
    K0 = mod.bond_blocks(0.0, h)
    th = np.linspace(0, np.pi, 4001)[:-1]
    L2 = np.array(mod.lam2_lam4(th, 0.0, h)[:3])
    tr, det = L2[0] + L2[2], L2[0] * L2[2] - L2[1] ** 2
    s = np.sqrt(np.maximum(tr**2 - 4 * det, 0))
    inv = (2 / (tr - s) + 2 / (tr + s))  # 1/c_-^2 + 1/c_+^2
    bz = (2 * np.pi) ** 2 / ((1 - h) ** 2 * np.sqrt(3) / 2)
    slope_exact = np.mean(inv) * np.pi / (2 * bz) * 2  # D = omega / (2 |b1 x b2|) * int dtheta (1/c^2), theta over 2 pi
    lbw = LogBins(math.log(0.02), math.log(0.08), 6)
    print(f"\n# work-precision at gamma = 0, h = {h}: D/omega on omega in [0.02, 0.08] vs the exact Debye value {slope_exact:.5g}")
    print(f"{'method':<10} {'N':>6} {'seconds':>9} {'max rel err':>12}")
    for method, Ns in (("histogram", (250, 500, 1000, 2000, 4000)), ("triangle", (60, 120, 250, 500))):
        for n in Ns:
            if method == "histogram":
                t, c = timed(lambda: histogram_counts(K0, n, n, lbw)[0][1:-1] / (2 * (n * n - 1)), 1)
            else:
                t, c = timed(lambda: triangle_weights(K0, n, n, lbw)[1:-1], 1)
            Dv = c / np.diff(lbw.edges)
            err = np.max(np.abs(Dv / lbw.centres / slope_exact - 1))
            print(f"{method:<10} {n:>6} {t:9.3f} {err:12.3e}")


if __name__ == "__main__":
    main()
