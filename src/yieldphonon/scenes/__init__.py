"""Scenes: one function per figure panel of the paper, and the 3D fcc crystal's figures.

Each scene ``fig3c(quick=False, **opts) -> SceneResult`` computes only what it
draws, from the numeric layer and the committed series data (never SymPy),
and returns the matplotlib Figure (on its own Agg canvas: no pyplot state),
the data as :class:`yieldphonon.outputs.Variable` s and the metrics the report
quotes, each with its run time. Nothing is written until :func:`save`
(PNG/PDF/SVG with metadata, and the data with provenance). :func:`run` runs
several, saves them and keeps ``report.md`` and the run's ``manifest.json``
(:mod:`yieldphonon.reports`) up to date.

2D, the paper (triangular Hertz crystal, h = 0.05 unless stated)
    ``fig2a`` ``fig2b`` ``fig3a`` ``fig3b`` ``fig3c`` ``fig3d`` ``fig4`` ``fig5``
3D, fcc Hertz, h = 0.05, x || [1-10], y || [111]
    ``fcc_criteria`` (the three stability criteria against gamma), ``fcc_angular``
    (Fig. 3b's analogue), ``fcc_line`` (3c), ``fcc_vdos`` (3d), ``fcc_collapse`` (4), ``fcc_surface``
    (the yield surface), ``band_paths`` (bands of fcc and the paper's crystal)
Crystals with a basis
    ``hcp`` (hcp Hertz, h = 0.05, prismatic shear: the four criteria on the relaxed path, the internal
    shift and the relaxed and affine stress, every branch along the band path)

Usage::

    from yieldphonon.scenes import fig3c, save
    r = fig3c(quick=True)                 # r.figure, r.data, r.metrics, r.timings
    save(r, "out", formats=("png", "pdf"))

Your own figures in the same look: ``with style(): fig = new_figure(3.4, 2.8)``,
then ``IPython.display.Image(render_png(fig))`` in a notebook.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from yieldphonon.scenes._base import FORMATS, SceneResult, new_figure, render_png, save, style
from yieldphonon.scenes.registry import PAPER_SCENES, SCENES, SCENES_3D, get

if TYPE_CHECKING:
    from yieldphonon.scenes.runner import RunResult

__all__ = ["SCENES", "PAPER_SCENES", "SCENES_3D", "SceneResult", "FORMATS", "save", "style", "run", "get", "new_figure",
           "render_png", *SCENES]


def run(names=None, out_dir="reproduce", quick=False, formats=("png",), size=None, progress=None, engine="aqs",
        dpi=None) -> RunResult:
    """Run scenes, save them into ``out_dir``, and update its ``manifest.json`` and ``report.md``.

    See :func:`yieldphonon.scenes.runner.run` (this is the same function).
    """
    from yieldphonon.scenes.runner import run as _run

    return _run(names, out_dir, quick=quick, formats=formats, size=size, progress=progress, engine=engine, dpi=dpi)


def __getattr__(name):
    if name in SCENES:
        value = get(name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'yieldphonon.scenes' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)
