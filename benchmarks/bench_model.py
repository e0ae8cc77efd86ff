"""Resolving a model and its kernels: a user potential (warm cache) against a built-in one.

Goal (issue 11): a warm load of a user model costs no more than twice a built-in
one. Measured in fresh interpreters (the per-process registry would hide the
cache load otherwise): resolve the model, load its kernels, and compute the
6 x 6 lattice gamma_c. Medians of repeated runs, printed as a ratio.

    python benchmarks/bench_model.py
"""

import os
import statistics
import subprocess
import sys
import tempfile

CODE = """
import time
t0 = time.perf_counter()
import yieldphonon as yp
from yieldphonon.numeric.lattice import lattice_yield
t1 = time.perf_counter()
pot = {pot}
m = yp.Model("triangular", pot, spacing=2 ** (1 / 6) - 0.1)
m.kernel
t2 = time.perf_counter()
lattice_yield(m, 6)
t3 = time.perf_counter()
print(t2 - t1, t3 - t2)
"""

USER = 'yp.custom("lj25", "4*kappa*((d/r)**12-(d/r)**6)", "5*d/2")'
BUILTIN = '"lj:2.5"'


def measure(pot, env, n=7):
    res = []
    for _ in range(n):
        out = subprocess.run([sys.executable, "-c", CODE.format(pot=pot)], capture_output=True, text=True, env=env,
                             check=True).stdout.split()
        res.append([float(x) for x in out])
    return [statistics.median(r[i] for r in res) for i in range(2)]


def main():
    with tempfile.TemporaryDirectory() as d:
        env = {**os.environ, "YIELDPHONON_CACHE": d}
        subprocess.run([sys.executable, "-c", CODE.format(pot=USER)], env=env, check=True, capture_output=True)  # compile
        u, b = measure(USER, env), measure(BUILTIN, env)
    print(f"resolve model + kernels: user {1e3 * u[0]:.2f} ms, built-in {1e3 * b[0]:.2f} ms, ratio {u[0] / b[0]:.2f} (goal <= 2)")
    print(f"6 x 6 gamma_c:           user {1e3 * u[1]:.2f} ms, built-in {1e3 * b[1]:.2f} ms, ratio {u[1] / b[1]:.2f}")
    tot_u, tot_b = sum(u), sum(b)
    print(f"together:                ratio {tot_u / tot_b:.2f} (goal <= 2)")


if __name__ == "__main__":
    main()
