"""Shared plotting and output helpers of the scenes (matplotlib, Agg canvas).

The scenes draw on :class:`matplotlib.figure.Figure` objects attached to an
Agg canvas directly (no pyplot, no global backend switch), so they run
headless and leave a notebook's own backend alone. Files are written
atomically: to a temporary name in the target directory, then renamed.
"""

from __future__ import annotations

import csv
import math
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# colours: one per strain, from far (gamma = 0) to near yield
STRAIN_COLOURS = ["0.35", "#1f77b4", "#2ca02c", "#ff7f0e", "#d62728", "#9467bd"]
RED = "#d62728"
_BY_EXPONENT = {2: "#1f77b4", 3: "#17becf", 4: "#2ca02c", 5: "#bcbd22", 6: "#ff7f0e", 7: "#8c564b", 8: "#d62728",
                9: "#e377c2", 10: "#9467bd", 11: "#17becf", 12: "#1f77b4"}


def strain_colour(dgamma):
    """One colour per strain, the same in every panel: grey for gamma = 0 (``dgamma`` nan/None)."""
    if dgamma is None or not np.isfinite(dgamma) or dgamma <= 0:
        return "0.35"
    return _BY_EXPONENT.get(int(round(-math.log10(dgamma))), "k")


@dataclass
class SceneResult:
    """What a scene produced.

    Attributes
    ----------
    name : str
        The scene (``"fig2a"``, ...).
    png : pathlib.Path
        The figure.
    data : pathlib.Path
        The data behind it (``.npz`` or ``.csv``) next to the figure.
    seconds : float
        Wall time of the scene (computation and drawing).
    metrics : dict
        Scalars the report quotes (names documented in each scene).
    """

    name: str
    png: Path
    data: Path
    seconds: float
    metrics: dict = field(default_factory=dict)


class Timer:
    """``with Timer() as t: ...``; ``t.seconds`` afterwards (or so far)."""

    def __enter__(self):
        self.t0 = time.perf_counter()
        self.seconds = 0.0
        return self

    def __exit__(self, *exc):
        self.seconds = time.perf_counter() - self.t0
        return False

    @property
    def elapsed(self):
        return time.perf_counter() - self.t0


RC = {"font.size": 8, "axes.labelsize": 8, "xtick.labelsize": 7, "ytick.labelsize": 7, "legend.fontsize": 6,
      "axes.linewidth": 0.7, "xtick.major.width": 0.6, "ytick.major.width": 0.6, "lines.linewidth": 1.2,
      "mathtext.fontset": "dejavusans"}


def style():
    """The scenes' matplotlib settings as a context manager (leaves global rcParams alone)."""
    import matplotlib

    return matplotlib.rc_context(RC)


def figure(width=3.4, height=2.8):
    """A Figure on an Agg canvas (inches; 3.4 in is one paper column)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=150)
    FigureCanvasAgg(fig)
    fig.set_layout_engine("constrained")
    return fig


def stamp(fig, quick, note=None):
    """Mark a quick-size figure (bottom left, red) and add an optional note (bottom right, grey).

    Reserves a strip at the bottom of the (constrained) layout for them.
    """
    if quick or note:
        h_in = fig.get_size_inches()[1]
        strip = min(0.12, 0.11 / h_in)
        fig.get_layout_engine().set(rect=(0, strip, 1, 1 - strip))
    if quick:
        fig.text(0.005, 0.005, "QUICK (reduced size)", ha="left", va="bottom", fontsize=5, color=RED,
                 fontweight="bold")
    if note:
        fig.text(0.995, 0.005, note, ha="right", va="bottom", fontsize=5, color="0.4")


def panel_label(ax, text):
    """The paper's panel letter, ``(a)``, in the top-left corner inside the axes."""
    ax.text(0.03, 0.97, text, transform=ax.transAxes, ha="left", va="top", fontsize=9)


def slope_guide(ax, slope, x0, y0, decades=1.0, label=None, color="k", where="above"):
    """A straight line of log-log ``slope`` from (x0, y0) over ``decades`` in x, labelled."""
    x1 = x0 * 10**decades
    y1 = y0 * 10 ** (slope * decades)
    ax.plot([x0, x1], [y0, y1], color=color, lw=0.9, ls="-")
    xm, ym = math.sqrt(x0 * x1), math.sqrt(y0 * y1)
    text = label if label is not None else _slope_text(slope)
    off = 1.6 if where == "above" else 1 / 1.9
    ax.text(xm, ym * off, text, fontsize=7, ha="center", va="center", color=color)


def _slope_text(slope):
    if slope == 0.5:
        return "1/2"
    if float(slope).is_integer():
        return f"{int(slope)}"
    return f"{slope:g}"


def mark_vertical(ax, x, label=None, color=RED, ls=":", lw=1.2, text_y=0.5, fontsize=7):
    """A dotted vertical line (gamma_c, theta_c) with an optional label beside it."""
    ax.axvline(x, color=color, ls=ls, lw=lw)
    if label:
        ax.text(x, text_y, " " + label, transform=ax.get_xaxis_transform(), color=color, fontsize=fontsize,
                ha="left", va="center")


def strain_label(gamma=None, dgamma=None):
    """Legend text for a strain: ``gamma = 0`` or ``Delta gamma = 1e-8``."""
    if dgamma is None or (isinstance(dgamma, float) and math.isnan(dgamma)) or gamma == 0:
        return rf"$\gamma={gamma:g}$"
    e = math.log10(dgamma)
    if abs(e - round(e)) < 1e-5:
        return rf"$\Delta\gamma=10^{{{int(round(e))}}}$"
    return rf"$\Delta\gamma={dgamma:.1e}$"


# --------------------------------------------------------------------------- #
# Atomic output
# --------------------------------------------------------------------------- #
def _atomic(path, write):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix + ".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return path


def save_png(fig, path):
    """Write ``fig`` to ``path`` (PNG) atomically."""
    return _atomic(path, lambda tmp: fig.savefig(tmp, format="png"))


def save_npz(path, **arrays):
    """Write arrays to ``path`` (.npz) atomically."""
    def write(tmp):
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
    return _atomic(path, write)


def save_csv(path, columns: dict):
    """Write equal-length columns (name -> 1-D array) to ``path`` (.csv) atomically."""
    names = list(columns)
    cols = [np.asarray(columns[n]).ravel() for n in names]
    n = len(cols[0])
    if any(len(c) != n for c in cols):
        raise ValueError("columns must have equal lengths")

    def write(tmp):
        with open(tmp, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            for i in range(n):
                w.writerow([repr(float(c[i])) if np.issubdtype(c.dtype, np.number) else c[i] for c in cols])
    return _atomic(path, write)


def out_paths(out_dir, name, ext):
    """(png path, data path) of scene ``name`` in ``out_dir``."""
    out_dir = Path(out_dir)
    return out_dir / f"{name}.png", out_dir / f"{name}.{ext}"
