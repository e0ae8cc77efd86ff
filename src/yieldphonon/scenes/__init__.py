"""Scenes: one function per panel of the paper's figures (Figs. 2-5).

Each scene ``fn(out_dir, quick=False, **opts) -> SceneResult`` computes only
what it draws, writes ``out_dir/NAME.png`` and the data behind it
(``NAME.npz`` or ``NAME.csv``) atomically, and returns the metrics the report
quotes. ``quick=True`` uses smaller grids and says so on the figure. Scenes use
only :mod:`yieldphonon.numeric` and the cached series data (never SymPy);
matplotlib is imported when a figure is drawn.

``yieldphonon reproduce`` (:mod:`.cli`) runs them and writes ``report.md``
(:mod:`.report`).
"""

from __future__ import annotations

from yieldphonon.scenes._plot import SceneResult
from yieldphonon.scenes.fig2 import fig2a, fig2b
from yieldphonon.scenes.fig3 import fig3a, fig3b, fig3c, fig3d
from yieldphonon.scenes.fig4 import fig4
from yieldphonon.scenes.fig5 import fig5

SCENES = {"fig2a": fig2a, "fig2b": fig2b, "fig3a": fig3a, "fig3b": fig3b, "fig3c": fig3c, "fig3d": fig3d,
          "fig4": fig4, "fig5": fig5}

__all__ = ["SCENES", "SceneResult", "run", *SCENES]


def run(names=None, out_dir="reproduce", quick=False, engine="aqs", progress=None):
    """Run scenes ``names`` (default all, in figure order) and write ``out_dir/report.md``.

    Parameters
    ----------
    names : sequence of str, optional
    out_dir : path
    quick : bool
    engine : {"aqs", "lammps"}
        DEM engine of fig2b.
    progress : callable, optional
        Called with one line of text per step (the CLI prints it on stderr).

    Returns
    -------
    (list of SceneResult, pathlib.Path of the report)
    """
    import time
    from pathlib import Path

    from yieldphonon.errors import ParameterError
    from yieldphonon.scenes.report import write_report

    names = list(SCENES) if not names else list(names)
    bad = [n for n in names if n not in SCENES]
    if bad:
        raise ParameterError("SCENE", f"unknown scene {bad[0]!r}; valid: {', '.join(SCENES)}")
    say = progress or (lambda line: None)
    out_dir = Path(out_dir)
    t0 = time.perf_counter()
    results = []
    for i, n in enumerate(names, 1):
        say(f"[{i}/{len(names)}] {n} ...")
        kw = {"engine": engine} if n == "fig2b" else {}
        r = SCENES[n](out_dir, quick=quick, **kw)
        results.append(r)
        say(f"[{i}/{len(names)}] {n} done in {r.seconds:.2f} s -> {r.png}")
    report = write_report(out_dir, results, quick=quick, engine=engine, seconds=time.perf_counter() - t0)
    say(f"report: {report} ({time.perf_counter() - t0:.1f} s in all)")
    return results, report
