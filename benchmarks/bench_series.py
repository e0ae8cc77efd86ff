"""Time to derive the appendix series from scratch, and from the cache.

Each derivation runs in a fresh subprocess with an empty cache directory.
Goals: the paper's order (order 1) < 30 s, the default (order 2) < 60 s, a
repeated call from the cache < 1 s. Medians of --repeat runs.

    python benchmarks/bench_series.py [--repeat 3]
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def run(code, cache):
    env = dict(os.environ, YIELDPHONON_CACHE=cache)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    base = run("import sympy, yieldphonon.symbolic.yielding", tempfile.mkdtemp())
    print(f"interpreter + sympy import baseline: {base:.2f} s")
    for order, goal in ((1, 30), (2, 60)):
        ts = []
        for _ in range(args.repeat):
            ts.append(run(f"from yieldphonon.symbolic.cache import cached_yield_series as c; c('hertz', {order})", tempfile.mkdtemp()))
        m = statistics.median(ts)
        print(f"order {order} from scratch: {m:.1f} s median (goal < {goal} s; ratio to goal {m / goal:.2f})")
    cache = tempfile.mkdtemp()
    run("from yieldphonon.symbolic.cache import cached_yield_series as c; c('hertz', 2)", cache)
    ts = [run("from yieldphonon.cli import main; main(['series', '--json'])", cache) for _ in range(args.repeat)]
    m = statistics.median(ts)
    print(f"`yieldphonon series --json` from the cache: {m:.2f} s median (goal < 1 s)")


if __name__ == "__main__":
    main()
