"""The run times the documentation quotes, in one place (issue 19, item 7).

The README, the user guide and ``--help`` quote these and nothing else (a test reads them all);
``python benchmarks/bench_commands.py`` measures them (medians of fresh processes on this 2-core
machine) and prints measured / quoted, so a quote that drifts shows up there, never as a timed assert.
"""

from __future__ import annotations

__all__ = ["QUOTED", "quoted"]

QUOTED: dict[str, float] = {
    "reproduce --quick": 30.0,       # every scene at reduced size, with report.md (31-32 s with the hcp scene; 23.3 s before)
    "reproduce": 60.0,               # the paper's sizes (the 4000 x 4000 VDOS; 67 s with the hcp scene, 46-55 s before)
    "report precision --quick": 60.0,  # 59.8 s with the N(< omega) rows (32.6 s before them)
    "report precision": 180.0,       # 120 s, the N(< omega) rows ~40 s, the 3D series rows 24 s
    "suite": 18 * 60.0,              # python -m pytest, the README test command, on both cores (pytest-xdist): 17:36 for 1851 tests on a clean clone (36:07 on one core)
    "numba load": 0.35,              # importing the compiled VDOS path (bench_vdos.py's fresh-interpreter rows)
}
"""Wall seconds of each command, rounded up to a figure worth quoting ("about 25 s")."""


def quoted(what: str) -> str:
    """The quote of :data:`QUOTED`'s ``what`` as the docs print it: ``"about 25 s"``, ``"about 2 min"``."""
    s = QUOTED[what]
    return f"about {s:g} s" if s < 60 else f"about {s / 60:g} min"
