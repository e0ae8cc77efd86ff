"""What a scene returns (:class:`SceneResult`) and :func:`save`; the style and Figure creation come from
:mod:`yieldphonon.plotting` (re-exported here for the scenes).
"""

from __future__ import annotations

import io
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from yieldphonon.errors import ParameterError
from yieldphonon.plotting import collapse_axes, new_figure, style  # re-exported: the scenes draw with them

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["SceneResult", "save", "style", "new_figure", "collapse_axes", "Timer", "FORMATS", "render_png", "metadata"]

FORMATS = ("png", "pdf", "svg")


class Timer:
    """``with Timer() as t: ...`` then ``t.seconds``."""

    def __enter__(self):
        self._t0 = time.perf_counter()
        self.seconds = 0.0
        return self

    def __exit__(self, *exc):
        self.seconds = time.perf_counter() - self._t0
        return False


@dataclass
class SceneResult:
    """A drawn scene: the Figure, the data behind it and the numbers the report quotes.

    Attributes
    ----------
    name : str
        ``"fig3c"``, ``"fcc_vdos"``, ...
    title : str
        One line: what the figure shows.
    figure : matplotlib.figure.Figure
        On an Agg canvas; display it in a notebook with ``display(result)`` or
        save it with :func:`save`.
    data : dict of str -> yieldphonon.outputs.Variable
        Every array drawn, with dimensions, units and meaning.
    metrics : dict
        JSON-able numbers the report quotes (documented in each scene).
    timings : dict of str -> float
        Seconds of the computation behind each metric (key: metric name or group).
    seconds : float
        Wall time of the whole scene (computation and drawing).
    quick : bool
        Reduced size (the figure says so).
    model : Model or None
        The main model (provenance).
    parameters : dict
        Every parameter of the scene (sizes, strains, ...), JSON-able.
    tables : dict of str -> (dict, dict)
        Extra tables written as CSV: suffix -> (columns, units).
    notes : list of str
        Caveats the report repeats (coinciding curves, caption remarks).
    """

    name: str
    title: str
    figure: Figure
    data: dict
    metrics: dict
    timings: dict
    seconds: float
    quick: bool
    model: object = None
    parameters: dict = field(default_factory=dict)
    tables: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def size(self) -> str:
        """``"quick"`` or ``"full"``."""
        return "quick" if self.quick else "full"

    def provenance(self) -> dict:
        """The provenance of every file written from this result (:func:`yieldphonon.outputs.provenance`)."""
        from yieldphonon.outputs import provenance

        return provenance(self.model, {"scene": self.name, "size": self.size, **self.parameters})

    def _repr_png_(self):
        """PNG bytes (IPython shows the figure inline with ``display(result)``)."""
        return render_png(self.figure, dpi=150)

    def __repr__(self):
        return f"SceneResult({self.name!r}, {self.size}, {self.seconds:.2f} s, metrics={sorted(self.metrics)})"


def render_png(fig, dpi=150) -> bytes:
    """The figure as PNG bytes, drawn with the scenes' style."""
    buf = io.BytesIO()
    with style():
        fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def metadata(result, fmt, prov) -> dict:
    """The file metadata of a saved figure: version, model and parameters (PNG text chunks, PDF info, SVG RDF)."""
    version = prov.get("version", "")
    summary = {"scene": result.name, "size": result.size, "version": version, "date": prov.get("date"),
               "command": prov.get("command"), "model": (prov.get("model") or {}), "parameters": prov.get("parameters", {})}
    from yieldphonon.outputs import dumps

    text = dumps(summary, separators=(",", ":"))
    label = result.model.label if result.model is not None else ""
    title = f"yieldphonon {result.name} ({result.size}): {result.title}"
    if fmt == "png":
        return {"Title": title, "Software": f"yieldphonon {version}", "Description": text,
                "Source": prov.get("command", ""), "Comment": label}
    if fmt == "pdf":
        keywords = f"yieldphonon {version}; {result.name}; {result.size}; {label}"
        return {"Title": title, "Subject": text, "Keywords": keywords,
                "Creator": f"yieldphonon {version}", "Author": "yieldphonon"}
    return {"Title": title, "Description": text, "Creator": f"yieldphonon {version}",
            "Keywords": ["yieldphonon", version, result.name, result.size]}


def _check_formats(formats):
    fm = [formats] if isinstance(formats, str) else list(formats)
    bad = [f for f in fm if f not in FORMATS]
    if bad or not fm:
        raise ParameterError("format", f"must be some of {', '.join(FORMATS)}, got {formats!r}")
    return list(dict.fromkeys(fm))


def _check_size(size):
    if size is None:
        return None
    try:
        w, h = (float(x) for x in size)
    except (TypeError, ValueError):
        raise ParameterError("size", f"must be (width, height) in inches, got {size!r}") from None
    if not (0.5 <= w <= 40 and 0.5 <= h <= 40):
        raise ParameterError("size", f"width and height must be in [0.5, 40] inches, got {size!r}")
    return w, h


def save(result: SceneResult, out_dir, formats=("png",), dpi=None, size=None) -> list:
    """Write the figure (each format, with metadata) and its data (with provenance) into ``out_dir``.

    Parameters
    ----------
    result : SceneResult
    out_dir : path
        Created if needed.
    formats : sequence of {"png", "pdf", "svg"}
    dpi : float, optional
        Raster resolution (default the style's 300).
    size : (float, float), optional
        Figure size in inches (default the scene's; fonts keep their point size).

    Returns
    -------
    list of pathlib.Path
        ``NAME.png`` ... , ``NAME.npz`` and its ``NAME.npz.json`` sidecar, and
        ``NAME.SUFFIX.csv`` (+ sidecar) for each extra table.
    """
    from yieldphonon._io import atomic_output, check_writable
    from yieldphonon.outputs import write_arrays, write_csv

    fm = _check_formats(formats)
    size = _check_size(size)
    if dpi is not None:
        from yieldphonon.errors import check_positive

        dpi = float(check_positive("dpi", dpi))
        if dpi > 2400:
            raise ParameterError("dpi", f"must be <= 2400, got {dpi!r}")
    out = Path(check_writable(out_dir, "out", directory=True))
    out.mkdir(parents=True, exist_ok=True)
    prov = result.provenance()
    fig = result.figure
    if size is not None:
        fig.set_size_inches(*size)
    written = []
    with style():
        for f in fm:
            target = out / f"{result.name}.{f}"
            with atomic_output(target, suffix="." + f) as tmp:
                fig.savefig(tmp, format=f, dpi=dpi, metadata=metadata(result, f, prov))
            written.append(target)
    if result.data:
        written += [Path(p) for p in write_arrays(out / f"{result.name}.npz", result.data, prov)]
    for suffix, (columns, units) in result.tables.items():
        written += [Path(p) for p in write_csv(out / f"{result.name}.{suffix}.csv", columns, prov, units)]
    return written
