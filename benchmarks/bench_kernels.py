"""Speed of the generated kernels against a hand-written NumPy closed form.

Prints medians of several runs (this machine is shared and noisy) and the
ratio generated / hand-written measured in the same run (goal: <= 1), and the
6 x 6 yield strain time (goal: < 50 ms).

    python benchmarks/bench_kernels.py [--n 16000000] [--repeat 5]
"""

import argparse
import statistics
import time

import numpy as np

from yieldphonon.numeric import gamma_c_lattice
from yieldphonon.numeric.kernels import load


def hand_written(kx, ky, gamma, h):
    """omega_-^2, omega_+^2 of Hertz written out by hand (same stable formula)."""
    a = 1.0 - h
    L = [np.zeros_like(kx) for _ in range(3)]
    for q in range(3):
        phi = q * np.pi / 3
        ex, ey = np.cos(phi) + gamma * np.sin(phi), np.sin(phi)
        s = np.hypot(ex, ey)
        xi = h * s - (s * s - 1) / (s + 1)
        nx, ny = ex / s, ey / s
        kpar, kperp = 1.5 * np.sqrt(max(xi, 0.0)), -max(xi, 0.0) ** 1.5 / (a * s)
        Kxx = kpar * nx * nx + kperp * (1 - nx * nx)
        Kxy = (kpar - kperp) * nx * ny
        Kyy = kpar * ny * ny + kperp * (1 - ny * ny)
        f = 4 * np.sin(0.5 * a * (kx * ex + ky * ey)) ** 2
        L[0] += f * Kxx
        L[1] += f * Kxy
        L[2] += f * Kyy
    tr = L[0] + L[2]
    det = L[0] * L[2] - L[1] ** 2
    root = np.sqrt((L[0] - L[2]) ** 2 + 4 * L[1] ** 2)
    big = tr + root
    return 2 * det / big, big / 2


def chunked(fn, kx, ky, chunk=1 << 20):
    out_m = np.empty_like(kx)
    out_p = np.empty_like(kx)
    for i in range(0, kx.size, chunk):
        m, p = fn(kx[i:i + chunk], ky[i:i + chunk], 0.05, 0.05)
        out_m[i:i + chunk] = m
        out_p[i:i + chunk] = p
    return out_m, out_p


def median_time(f, repeat):
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=16_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    kx = rng.uniform(-8, 8, args.n)
    ky = rng.uniform(-8, 8, args.n)
    gen = load("hertz").omega2
    m1, p1 = chunked(gen, kx[:100000], ky[:100000])
    m2, p2 = chunked(hand_written, kx[:100000], ky[:100000])
    assert np.allclose(p1, p2, rtol=1e-13) and np.allclose(m1, m2, rtol=0, atol=1e-13 * p1.max())
    t_hand = median_time(lambda: chunked(hand_written, kx, ky), args.repeat)
    t_gen = median_time(lambda: chunked(gen, kx, ky), args.repeat)
    print(f"omega_+- at {args.n:,} k-points (chunks of 2^20), median of {args.repeat}:")
    print(f"  hand-written NumPy : {t_hand:.3f} s")
    print(f"  generated kernel   : {t_gen:.3f} s   ratio generated/hand = {t_gen / t_hand:.2f} (goal <= 1)")
    gamma_c_lattice(0.05, 6)
    t_y = median_time(lambda: gamma_c_lattice(0.05, 6), 2 * args.repeat + 1)
    print(f"6 x 6 yield strain (h = 0.05): {1e3 * t_y:.1f} ms median (goal < 50 ms)")
    from yieldphonon.numeric import gamma_c_continuum

    gamma_c_continuum(0.05)
    t_c = median_time(lambda: gamma_c_continuum(0.05), 21)
    print(f"continuum gamma_c, theta_c (float64): {1e3 * t_c:.2f} ms median (goal < 1 ms)")


if __name__ == "__main__":
    main()
