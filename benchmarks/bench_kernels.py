"""Speed of the generic numeric core against hand-written and LAPACK baselines, measured in the same run.

* omega_+-^2 of the paper's crystal at many k: ``numeric.omega2`` (model bonds, generated pair and
  eigen kernels) against the hand-written closed form of the old triangular-only kernels (goal <= 1.5);
* the generated 3x3 eigen-solver against ``numpy.linalg.eigvalsh`` on the same matrices;
* the 6 x 6 yield strain (goal < 50 ms warm), the continuum yield point and the stability report.

Medians of --repeat runs (the machine is shared and noisy).

    python benchmarks/bench_kernels.py [--n 4000000] [--repeat 5]
"""

import argparse
import statistics
import time

import numpy as np

from yieldphonon.model import Model
from yieldphonon.numeric.eigen import eigvalsh
from yieldphonon.numeric.lattice import _lattice_yield
from yieldphonon.numeric.spectrum import omega2
from yieldphonon.numeric.stability import stability
from yieldphonon.numeric.yielding import _continuum_yield


def hand_written(k, gamma, h):
    """omega_-^2, omega_+^2 of triangular Hertz written out by hand (three bonds, stable formula)."""
    a = 1.0 - h
    L = [np.zeros(k.shape[0]) for _ in range(3)]
    for q in range(3):
        phi = q * np.pi / 3
        ex, ey = np.cos(phi) + gamma * np.sin(phi), np.sin(phi)
        s = np.hypot(ex, ey)
        xi = h * s - (s * s - 1) / (s + 1)
        nx, ny = ex / s, ey / s
        kpar, kperp = 1.5 * np.sqrt(max(xi, 0.0)), -max(xi, 0.0) ** 1.5 / (a * s)
        f = 4 * np.sin(0.5 * a * (k[:, 0] * ex + k[:, 1] * ey)) ** 2
        L[0] += f * (kpar * nx * nx + kperp * (1 - nx * nx))
        L[1] += f * ((kpar - kperp) * nx * ny)
        L[2] += f * (kpar * ny * ny + kperp * (1 - ny * ny))
    tr = L[0] + L[2]
    root = np.sqrt((L[0] - L[2]) ** 2 + 4 * L[1] ** 2)
    return 2 * (L[0] * L[2] - L[1] ** 2) / (tr + root), (tr + root) / 2


def median(f, repeat):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=4_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    rng = np.random.default_rng(1)
    m = Model("triangular", "hertz", h=0.05)
    k = rng.normal(size=(a.n, 2))
    chunk = 1 << 18

    def generic():
        for i in range(0, a.n, chunk):
            omega2(m, k[i:i + chunk], 0.05)

    def hand():
        for i in range(0, a.n, chunk):
            hand_written(k[i:i + chunk], 0.05, 0.05)

    tg, th = median(generic, a.repeat), median(hand, a.repeat)
    print(f"omega^2 at {a.n:.0e} k: generic {tg:.3f} s, hand-written {th:.3f} s, ratio {tg / th:.2f} (goal <= 1.5)")
    A = rng.normal(size=(1_000_000, 3, 3))
    A = A + A.transpose(0, 2, 1)
    te, tl = median(lambda: eigvalsh(A), a.repeat), median(lambda: np.linalg.eigvalsh(A), a.repeat)
    print(f"3x3 eigenvalues of 1e6 matrices: generated {te:.3f} s, LAPACK {tl:.3f} s, ratio {te / tl:.2f}")
    _lattice_yield(m, 6)
    print(f"6 x 6 yield strain (warm): {1e3 * median(lambda: _lattice_yield(m, 6), a.repeat):.1f} ms (goal < 50 ms)")
    print(f"continuum yield point, float64: {1e3 * median(lambda: _continuum_yield(m), a.repeat):.1f} ms")
    print(f"continuum yield point, mpmath 30 digits: "
          f"{1e3 * median(lambda: _continuum_yield(m, precise=True, digits=30), a.repeat):.0f} ms")
    f = Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]")
    print(f"stability report, triangular: {median(lambda: stability(m), 3):.2f} s; fcc: {median(lambda: stability(f), 3):.2f} s")


if __name__ == "__main__":
    main()
