"""Per-point cost of the stability criteria and of whole commands: the goals of the maps issue (18).

Usage::

    python benchmarks/bench_criteria.py [--repeat 7] [--quick]

Each in-process figure is a median over fresh models (a new h or a new shear system per call, the
model built inside the timing, as a map does), wall and CPU time, printed against the reference
workload of ``../shared/tools/speedcheck.py`` measured in the same run (NumPy ``eigvalsh`` on 1e5
stacked 3 x 3 matrices, 63 ms on a quiet 2-core machine): every goal is scaled by reference / 63 ms.
The whole-command figures are fresh interpreters, medians; the VDOS command is given as a ratio to
the plain chunked closed form of the same 4000 x 4000 crystal measured in this run (the phase
factors, Lambda's entries, the stable 2 x 2 roots and ``np.histogram``, block by block).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

import numpy as np

from yieldphonon.model.model import FCC_ORIENTATIONS as ORIENTATIONS

REFERENCE_MS = 63.0


def timed(fn, args):
    """(median wall ms, median CPU ms) of fn(a) over args."""
    wall, cpu = [], []
    for a in args:
        t, c = time.perf_counter(), time.process_time()
        fn(a)
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return 1e3 * statistics.median(wall), 1e3 * statistics.median(cpu)


def reference(repeat=5):
    """(wall ms, CPU ms) of the reference workload, medians of ``repeat``."""
    M = np.random.default_rng(0).standard_normal((100000, 3, 3))
    M = M + M.transpose(0, 2, 1)
    return timed(lambda _: np.linalg.eigvalsh(M), range(repeat))


def timed_against_reference(fn, args, every=4):
    """(median wall ms, median CPU ms, reference wall ms, reference CPU ms): fn(a) over ``args``, with one run
    of the reference workload before every ``every`` points and one after, the reference the median of
    those: a machine whose speed drifts during the run moves the point and its baseline alike.

    A reference run (100 MB of LAPACK work) evicts the caches: the point right after it takes up to 1.7x the
    steady cost of points run back to back (the 2D point, medians over 60 blocks of 8 in one run: 2.3, 1.6,
    1.6, 1.5, 1.4, 1.5, 1.4, 1.4 ms by position after the reference), which a map, whose points follow one
    another, never sees. Millisecond points therefore run in blocks of ``every`` = :data:`BLOCK_FAST`.
    """
    args = list(args)
    wall, cpu, rw, rc = [], [], [], []
    for j in range(0, len(args), every):
        w, c = reference(1)
        rw.append(w)
        rc.append(c)
        for a in args[j:j + every]:
            t, c0 = time.perf_counter(), time.process_time()
            fn(a)
            wall.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c0)
    w, c = reference(1)
    rw.append(w)
    rc.append(c)
    return (1e3 * statistics.median(wall), 1e3 * statistics.median(cpu), statistics.median(rw),
            statistics.median(rc))


BLOCK_FAST = 24
"""Points between two reference runs for the millisecond (2D) rows (:func:`timed_against_reference`)."""


def whole(cmd, repeat):
    """Median wall seconds of a fresh ``python -m yieldphonon ...``."""
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "yieldphonon", *cmd], check=True, capture_output=True)
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def plain_closed_form(N=4000, bins=400):
    """The baseline of the VDOS command: every k of the N x N crystal, block by block, plainly."""
    import yieldphonon as yp
    from yieldphonon.numeric.dynmat import state
    from yieldphonon.numeric.geometry import bond_arrays
    from yieldphonon.numeric.lattice import PhaseTable

    m = yp.Model("triangular", "hertz", h=0.05)
    g = yp.continuum_yield(m).gamma_c - 1e-8
    st = state(bond_arrays(m), g)
    pt = PhaseTable(m.bonds.n, N)
    K = st.K.reshape(len(st.K), 4)
    edges = np.linspace(0.0, 2.5, bins + 1)
    counts = np.zeros(bins)
    t = time.perf_counter()
    for _, f in pt.blocks(1 << 18):
        L = f @ K
        a, b, c = L[:, 0], L[:, 1], L[:, 3]
        tr, disc = a + c, np.sqrt((a - c) ** 2 + 4 * b * b)
        wp = 0.5 * (tr + disc)
        wm = np.where(wp > 0, (a * c - b * b) / np.where(wp > 0, wp, 1.0), 0.0)
        for w2 in (wm, wp):
            counts += np.histogram(np.sqrt(np.abs(w2)), edges)[0]
    return time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--quick", action="store_true", help="3 repeats, no whole-command figures")
    a = ap.parse_args(argv)
    n = 3 if a.quick else a.repeat
    import yieldphonon as yp
    from yieldphonon.sweep.systems import shear_direction, system_orientation, triangle_normals

    ref, ref_cpu = reference()
    scale, scale_cpu = ref / REFERENCE_MS, ref_cpu / REFERENCE_MS
    rows = []

    def row(name, ms, goal_ms=None):
        wall, cpu = ms[:2]
        sw, sc = (ms[2] / REFERENCE_MS, ms[3] / REFERENCE_MS) if len(ms) == 4 else (scale, scale_cpu)
        g = "" if goal_ms is None else (f"{goal_ms * sw:9.1f}   {wall / (goal_ms * sw):5.2f}"
                                        f"   {cpu / (goal_ms * sc):5.2f}   {ms[2] if len(ms) == 4 else ref:5.0f}")
        rows.append(f"  {name:<52} {wall:9.2f} {cpu:9.2f}   {g}")

    cy = yp.continuum_yield
    cy(yp.Model("triangular", "hertz", h=0.05))
    row("2D continuum gamma_c (rtol 1e-8), h near 0.05",
        timed_against_reference(lambda h: cy(yp.Model("triangular", "hertz", h=h), rtol=1e-8),
                                [0.0501 + 1e-4 * i / max(n, 3) for i in range(BLOCK_FAST * max(n, 3))], BLOCK_FAST), 1.0)
    row("2D continuum gamma_c (rtol 1e-8), h 1e-6..0.3, both senses",
        timed_against_reference(lambda i: cy(yp.Model("triangular", "hertz", h=10 ** (-6 + 5.5 * (i % 12) / 11) * (1 + 1e-6 * i),
                                    sense=("positive", "negative")[i % 2]), rtol=1e-8), range(BLOCK_FAST * max(n, 3)),
                                BLOCK_FAST), 1.0)
    for o in ORIENTATIONS:
        cy(yp.Model("fcc", "hertz", h=0.04, orientation=o), rtol=1e-8)
    row("fcc long-wave gamma_c (rtol 1e-8), README orientations",
        timed_against_reference(lambda i: cy(yp.Model("fcc", "hertz", h=0.05 + 1e-5 * i, orientation=ORIENTATIONS[i % 4]), rtol=1e-8),
              range(max(4, n))), 20.0)
    row("fcc stability (3 criteria), README orientations",
        timed_against_reference(lambda i: yp.stability(yp.Model("fcc", "hertz", h=0.05 + 1e-5 * i, orientation=ORIENTATIONS[i % 3])),
              range(max(3, n))), 100.0)
    normals = triangle_normals(12)
    systems = [(nv, psi) for nv in normals for psi in (17.0, 151.0)][: 2 * n + 4]
    row("fcc stability, shear systems of the map (new each call)",
        timed_against_reference(lambda sp: yp.stability(yp.Model("fcc", "hertz", h=0.05, orientation=system_orientation(
            sp[0], shear_direction(sp[0], sp[1])))), systems), 100.0)
    user = yp.custom("hertz_user", "2*kappa*(d - r)**(5/2)/5", "d", exponent="3/2")
    m_u = yp.Model("fcc", user, h=0.05, orientation=ORIENTATIONS[0])
    yp.stability(m_u)
    tu = timed(lambda i: yp.stability(m_u.with_(h=0.05 + 1e-5 * (i + 1))), range(max(3, n)))
    tb = timed(lambda i: yp.stability(yp.Model("fcc", "hertz", h=0.05 + 1e-5 * (i + 1),
                                               orientation=ORIENTATIONS[0])), range(max(3, n)))
    row("fcc stability, a user Hertz potential", tu)
    row("fcc stability, the built-in hertz (same model)", tb)
    print(f"reference workload {ref:.0f} ms wall, {ref_cpu:.0f} ms CPU in this run (63 ms quiet): goals scaled "
          f"x{scale:.2f} (wall), x{scale_cpu:.2f} (CPU: the ratio a noisy machine distorts least)\n")
    print(f"  {'median per point':<52} {'wall ms':>9} {'CPU ms':>9}   {'goal ms':>9}  {'ratio':>5}  {'CPU ratio':>5}"
          f"  {'ref ms':>6}  (each row against the reference timed between its points)")
    print("\n".join(rows))
    print(f"  user / built-in potential (wall): {tu[0] / tb[0]:.2f} (goal <= 2)")
    if a.quick:
        return
    env_cmds = [("yield --h 0.05 --json", ["yield", "--h", "0.05", "--json"]),
                ("vdos --h 0.05 --dgamma 1e-8 --N 4000 --json",
                 ["vdos", "--h", "0.05", "--dgamma", "1e-8", "--N", "4000", "--json"])]
    print(f"\n  whole command (fresh interpreter, median of {n})      wall s")
    for label, cmd in env_cmds:
        whole(cmd, 1)  # byte-compile once
        if cmd[0] == "yield":
            print(f"  {label:<52} {whole(cmd, n):6.2f}   goal 0.5 s")
            continue
        ts, bs = [], []  # the command and the plain closed form in turn: drift moves both alike
        for _ in range(n):
            ts.append(whole(cmd, 1))
            bs.append(plain_closed_form())
        t, base = statistics.median(ts), statistics.median(bs)
        print(f"  {label:<52} {t:6.2f}   / plain closed form {base:.2f} s = {t / base:.2f} (goal <= 0.3; "
              f"the ratios of the pairs {min(a / b for a, b in zip(ts, bs)):.2f}-{max(a / b for a, b in zip(ts, bs)):.2f})")
    if os.environ.get("PYTHONDONTWRITEBYTECODE"):
        print("  (PYTHONDONTWRITEBYTECODE is set: every run compiles the modules it imports)")


if __name__ == "__main__":
    main()
