"""Drawing helpers shared by the scenes: one colour and line style per strain, guides, labels, notes."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["RED", "GREY", "strain_style", "strain_label", "stamp", "panel_label", "slope_guide", "mark_vertical",
           "coinciding", "note", "finite_limits", "exp_label"]

RED = "#D55E00"
GREY = "0.45"
# Okabe-Ito colours, one per decade of Delta_gamma (the same in every scene)
_BY_EXPONENT = {2: "#0072B2", 3: "#56B4E9", 4: "#009E73", 5: "#999933", 6: "#E69F00", 7: "#882255", 8: "#D55E00",
                9: "#CC79A7", 10: "#0072B2", 11: "#009E73", 12: "#000000"}
_DASHED = {6, 9, 11}  # strains drawn dashed (and on top) so that they stay visible over a neighbour


def strain_style(dgamma=None, base_lw=1.2):
    """Colour, line style, width and z-order of a strain (``dgamma`` None or <= 0: gamma = 0)."""
    if dgamma is None or not np.isfinite(dgamma) or dgamma <= 0:
        return {"color": "0.25", "ls": "-", "lw": base_lw * 1.15, "zorder": 2}
    e = int(round(-math.log10(dgamma)))
    dashed = e in _DASHED
    return {"color": _BY_EXPONENT.get(e, "k"), "ls": (0, (3.2, 1.6)) if dashed else "-",
            "lw": base_lw * (1.05 if dashed else 0.95), "zorder": 4 if dashed else 3}


def exp_label(x) -> str:
    """``10^{-8}`` for an exact power of ten, else ``3.0\\times10^{-5}`` (mathtext, no $)."""
    e = math.log10(x)
    if abs(e - round(e)) < 1e-6:
        return f"10^{{{int(round(e))}}}"
    m, ex = f"{x:.1e}".split("e")
    return rf"{m}\times10^{{{int(ex)}}}"


def strain_label(dgamma=None, gamma=0.0) -> str:
    """Legend text of a strain: ``$\\gamma=0$`` or ``$\\Delta\\gamma=10^{-8}$``."""
    if dgamma is None or not np.isfinite(dgamma):
        return rf"$\gamma={gamma:g}$"
    return rf"$\Delta\gamma={exp_label(dgamma)}$"


def stamp(fig, quick, note_text=None):
    """Reserve a strip at the bottom of the (constrained) layout for the size stamp and a note.

    A quick-size figure says so in red (bottom left, its own line); ``note_text`` goes bottom right, above it.
    """
    if not (quick or note_text):
        return
    h_in = fig.get_size_inches()[1]
    n_note = (1 + note_text.count("\n")) if note_text else 0
    lines = n_note + (1 if quick else 0)
    line = 0.15 / h_in  # one 8 pt line (with spacing) in figure units
    strip = min(0.35, line * lines + 0.04 / h_in)
    fig.get_layout_engine().set(rect=(0, strip, 1, 1 - strip))
    if quick:
        fig.text(0.005, 0.008, "QUICK (reduced size)", ha="left", va="bottom", fontsize=8, color=RED,
                 fontweight="bold", gid="stamp-quick")
    if note_text:
        fig.text(0.995, 0.008 + (line if quick else 0.0), note_text, ha="right", va="bottom", fontsize=8, color="0.3",
                 gid="stamp-note", linespacing=1.1)


def panel_label(ax, text, color="k", x=0.03, y=0.97, outside=False):
    """The paper's panel letter ``(a)``: top-left inside the axes, or (``outside``) above its top-left corner."""
    if outside:
        return ax.text(0.0, 1.02, text, transform=ax.transAxes, ha="right", va="bottom", fontsize=10, color=color,
                       gid="panel-label")
    return ax.text(x, y, text, transform=ax.transAxes, ha="left", va="top", fontsize=10, color=color,
                   gid="panel-label")


def slope_guide(ax, slope, x0, y0, decades=1.0, label=None, color="k", where="below", fontsize=8):
    """A straight log-log line of ``slope`` from (x0, y0) over ``decades`` in x, labelled; gid ``slope-<slope>``."""
    x1 = x0 * 10**decades
    y1 = y0 * 10 ** (slope * decades)
    (line,) = ax.plot([x0, x1], [y0, y1], color=color, lw=0.9, ls="-", gid=f"slope-{slope:g}", zorder=6)
    xm, ym = math.sqrt(x0 * x1), math.sqrt(y0 * y1)
    text = label if label is not None else (r"$\propto\omega^{%s}$" % f"{slope:g}")
    off = 2.0 if where == "above" else 1 / 2.2
    ax.text(xm, ym * off, text, fontsize=fontsize, ha="center", va="center", color=color, gid=f"slope-{slope:g}-label")
    return line


def mark_vertical(ax, x, label=None, color=RED, ls=":", lw=1.2, text_y=0.5, ha="left", gid=None):
    """A dotted vertical line (gamma_c, theta_c, a crossover) with an optional label beside it."""
    ax.axvline(x, color=color, ls=ls, lw=lw, gid=gid, zorder=1.5)
    if label:
        pad = " " if ha == "left" else ""
        ax.text(x, text_y, pad + label + ("" if ha == "left" else " "), transform=ax.get_xaxis_transform(),
                color=color, fontsize=8, ha=ha, va="center")


def coinciding(curves, labels, rtol=0.02):
    """Pairs of labels whose curves agree to ``rtol`` (max relative difference) everywhere they are finite."""
    out = []
    for i in range(len(curves)):
        for j in range(i + 1, len(curves)):
            a, b = np.asarray(curves[i], float), np.asarray(curves[j], float)
            m = np.isfinite(a) & np.isfinite(b) & (np.abs(b) > 0)
            if np.any(m) and float(np.max(np.abs(a[m] / b[m] - 1))) < rtol:
                out.append((labels[i], labels[j]))
    return out


def note(ax, text, x=0.97, y=0.03, ha="right", va="bottom", color="0.25", gid="note"):
    """A small explanatory note inside the axes (8 pt)."""
    return ax.text(x, y, text, transform=ax.transAxes, ha=ha, va=va, fontsize=8, color=color, gid=gid,
                   linespacing=1.1)


def finite_limits(*arrays, positive=False):
    """(min, max) over the finite (and, with ``positive``, > 0) entries of the arrays."""
    vals = np.concatenate([np.ravel(np.asarray(a, float)) for a in arrays])
    m = np.isfinite(vals) & ((vals > 0) if positive else True)
    return float(vals[m].min()), float(vals[m].max())
