"""The package's plotting base: the shipped style, Figure creation without pyplot (scenes and reports alike).

Figures are :class:`matplotlib.figure.Figure` objects with their own Agg canvas: no pyplot, no global
backend, nothing left in pyplot's figure list, so a notebook's backend and rcParams are untouched. The look
comes from the shipped style file ``yieldphonon.mplstyle`` (:func:`style`), applied while a figure is built,
drawn and saved. Base level: both :mod:`yieldphonon.scenes` and :mod:`yieldphonon.reports` import it, and it
imports neither.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

__all__ = ["style", "new_figure", "collapse_axes", "STYLE_FILE", "MIN_FONT_PT"]

STYLE_FILE = Path(__file__).with_name("yieldphonon.mplstyle")
MIN_FONT_PT = 8.0
"""No text of a scene is smaller than this at its default size (tests/scenes)."""


@contextlib.contextmanager
def style():
    """The scenes' matplotlib settings (``yieldphonon.mplstyle``) for the duration of a block.

    rcParams are restored afterwards, so a caller's own settings are left alone.
    """
    import matplotlib.style

    with matplotlib.style.context(str(STYLE_FILE)):
        yield


def new_figure(width, height):
    """A Figure of ``width`` x ``height`` inches on its own Agg canvas, constrained layout (call inside :func:`style`)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def collapse_axes(height, ratios):
    """(fig, ax, axr, lax) of a collapse figure, 3.4 in wide: the curves, their deviation (x shared) and a legend row."""
    fig = new_figure(3.4, height)
    gs = fig.add_gridspec(3, 1, height_ratios=ratios)
    ax = fig.add_subplot(gs[0])
    axr = fig.add_subplot(gs[1], sharex=ax)
    lax = fig.add_subplot(gs[2])
    lax.axis("off")
    return fig, ax, axr, lax
