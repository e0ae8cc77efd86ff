"""The run times the docs quote (yieldphonon.measured.QUOTED), measured: medians of fresh processes.

    python benchmarks/bench_commands.py [--repeat 3] [--full]

Prints each command's median wall time, the quote and measured / quoted (above 1: the quote is
optimistic and should be raised in yieldphonon/measured.py). ``--full`` adds the paper-size
``reproduce`` and ``report precision`` (minutes); the suite's time is the CI log's.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

from yieldphonon.measured import QUOTED, quoted

COMMANDS = {"reproduce --quick": ["reproduce", "--quick"], "report precision --quick": ["report", "precision", "--quick"],
            "reproduce": ["reproduce"], "report precision": ["report", "precision"]}


def wall(argv, out):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "yieldphonon", *argv, *(["--out", out] if argv[0] == "reproduce" else [])],
                   check=True, capture_output=True, env=env)
    return time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--full", action="store_true", help="also the paper-size commands (minutes each)")
    a = ap.parse_args(argv)
    names = [n for n in COMMANDS if a.full or n.endswith("--quick")]
    print(f"  {'command':<28} {'median s':>9} {'quoted':>12} {'measured/quoted':>16}")
    for name in names:
        with tempfile.TemporaryDirectory() as d:
            ts = [wall(COMMANDS[name], os.path.join(d, f"run{i}")) for i in range(a.repeat if "--quick" in name else 1)]
        t = statistics.median(ts)
        print(f"  {name:<28} {t:9.1f} {quoted(name):>12} {t / QUOTED[name]:16.2f}   (runs: {', '.join(f'{x:.1f}' for x in ts)})")


if __name__ == "__main__":
    main()
