"""Run scenes into a directory: figures, data, ``manifest.json`` and ``report.md`` (``yieldphonon reproduce``)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from yieldphonon.errors import ParameterError

__all__ = ["run", "RunResult", "check_names", "ENGINES"]

ENGINES = ("aqs", "lammps")


@dataclass
class RunResult:
    """What :func:`run` did.

    Attributes
    ----------
    results : list of SceneResult
        In the order run (each with its Figure).
    report, manifest : pathlib.Path
        ``report.md`` and ``manifest.json`` of the directory.
    stale : dict
        Scene -> reason, for entries of another size than this run's left in the directory.
    seconds : float
    """

    results: list
    report: Path
    manifest: Path
    stale: dict = field(default_factory=dict)
    seconds: float = 0.0


def check_names(names):
    """The scene names to run, in figure order (all by default); ParameterError('SCENE') for an unknown one."""
    from yieldphonon.scenes.registry import SCENES

    if not names:
        return list(SCENES)
    bad = [n for n in names if n not in SCENES]
    if bad:
        raise ParameterError("SCENE", f"unknown scene {bad[0]!r}; valid: {', '.join(SCENES)}")
    return [n for n in SCENES if n in set(names)]


def _progress(progress, total):
    """(say(line), step(), close()) for progress = None, True (tqdm on stderr), "tty" (tqdm only where stderr is
    a terminal; the lines still printed) or a callable taking a line."""
    import sys

    tty = isinstance(progress, str) and progress == "tty"
    if progress is True or tty:
        try:
            from tqdm import tqdm
        except ImportError:  # pragma: no cover - tqdm is in the plot extra
            tqdm = None
        if tqdm is not None:
            bar = tqdm(total=total, unit="scene", desc="reproduce", leave=False, file=sys.stderr,
                       disable=None if tty else False)
            return (lambda line: bar.write(line, file=sys.stderr)), (lambda: bar.update(1)), bar.close
        return (lambda line: print(line, file=sys.stderr)), (lambda: None), (lambda: None)
    if callable(progress):
        return progress, (lambda: None), (lambda: None)
    return (lambda line: None), (lambda: None), (lambda: None)


def run(names=None, out_dir="reproduce", quick=False, formats=("png",), size=None, progress=None, engine="aqs",
        dpi=None) -> RunResult:
    """Run scenes, save each into ``out_dir`` and update the directory's ``manifest.json`` and ``report.md``.

    Parameters
    ----------
    names : sequence of str, optional
        Scenes (:data:`yieldphonon.scenes.SCENES`; default all), run in figure order.
    out_dir : path
        Created if needed. Existing results of other scenes stay; those of
        another size than this run are marked stale in the manifest and the
        report (:mod:`yieldphonon.reports.manifest`).
    quick : bool
        Reduced sizes (every figure and the report say so).
    formats : sequence of {"png", "pdf", "svg"}
    size : (float, float), optional
        Figure size in inches for every scene (default each scene's).
    progress : None, True, "tty" or callable
        True: a tqdm bar on stderr; a callable gets one line of text per step.
    engine : {"aqs", "lammps"}
        DEM engine of fig2b.
    dpi : float, optional

    Returns
    -------
    RunResult
    """
    from yieldphonon._io import check_writable
    from yieldphonon.reports.manifest import Manifest
    from yieldphonon.reports.report import write_report
    from yieldphonon.scenes.registry import get
    from yieldphonon.scenes._base import _check_formats, _check_size, save

    names = check_names(names)
    formats = _check_formats(formats)
    size = _check_size(size)
    if engine not in ENGINES:
        raise ParameterError("engine", f"must be one of {', '.join(ENGINES)}, got {engine!r}")
    out = Path(check_writable(out_dir, "out", directory=True))
    if out.exists() and not out.is_dir():
        raise ParameterError("out", f"is not a directory: {str(out)!r}")
    if engine == "lammps" and "fig2b" in names:
        from yieldphonon.dem.lammps import load_lammps

        load_lammps()  # the install hint (ParameterError) before any work
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    manifest = Manifest.load(out)
    record = manifest.begin_run("quick" if quick else "full", names, engine if "fig2b" in names else None, formats)
    say, step, close = _progress(progress, len(names))
    results = []
    try:
        for i, name in enumerate(names, 1):
            say(f"[{i}/{len(names)}] {name} ({'quick' if quick else 'full'}) ...")
            kw = {"engine": engine} if name == "fig2b" else {}
            r = get(name)(quick=quick, **kw)
            files = save(r, out, formats=formats, dpi=dpi, size=size)
            manifest.record(r, files, record, engine=engine if name == "fig2b" else None)
            manifest.save()
            results.append(r)
            step()
            say(f"[{i}/{len(names)}] {name} done in {r.seconds:.2f} s -> {out / (name + '.' + formats[0])}")
    finally:
        close()
        stale = manifest.mark_stale(record)
        manifest.save()
        report = write_report(manifest)
    for n, why in stale.items():
        say(f"stale: {n}: {why}")
    return RunResult(results, report, manifest.path, stale, time.perf_counter() - t0)
