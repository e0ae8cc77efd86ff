"""``manifest.json`` of a reproduce directory: which scene ran at which size, when, and what it wrote.

``yieldphonon reproduce`` writes into a directory that may already hold
results. The manifest keeps one entry per scene (size, run, files, metrics,
timings), so that

* a run replaces the files of the scenes it runs (and deletes those of its
  previous formats it no longer writes), and leaves the other entries in place;
* an entry whose size differs from the latest run's is marked ``stale`` with
  the reason (a full run over a quick directory marks the quick figures it did
  not redo, and vice versa), and ``report.md`` says so at the top and in the
  scene's section: a directory never mixes sizes or runs silently;
* ``report.md`` is rendered from the whole manifest, so ``reproduce fig5 --out
  DIR`` updates the Fig. 5 section of an existing full report and keeps the rest.

Standard library and :mod:`yieldphonon.outputs` only; writes are atomic.
"""

from __future__ import annotations

import datetime
import json
import logging
import os
from pathlib import Path

__all__ = ["Manifest", "MANIFEST_NAME", "FORMAT"]

MANIFEST_NAME = "manifest.json"
FORMAT = "yieldphonon-reproduce-1"
log = logging.getLogger("yieldphonon")


def _now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


class Manifest:
    """The manifest of one output directory: ``Manifest.load(dir)``, :meth:`begin_run`, :meth:`record`, :meth:`save`."""

    def __init__(self, out_dir, data=None):
        self.out_dir = Path(out_dir)
        self.data = data or {"format": FORMAT, "scenes": {}, "runs": []}

    # ----------------------------------------------------------------- io
    @property
    def path(self) -> Path:
        return self.out_dir / MANIFEST_NAME

    @classmethod
    def load(cls, out_dir) -> "Manifest":
        """The directory's manifest, or an empty one (a corrupt or foreign file is set aside with a warning)."""
        path = Path(out_dir) / MANIFEST_NAME
        if not path.exists():
            return cls(out_dir)
        try:
            data = json.loads(path.read_text())
            if data.get("format") != FORMAT or not isinstance(data.get("scenes"), dict):
                raise ValueError(f"not a {FORMAT} manifest")
        except (OSError, ValueError) as exc:
            log.warning("%s is unreadable (%s): starting a new manifest; its figures are not listed", path, exc)
            return cls(out_dir)
        return cls(out_dir, data)

    def save(self) -> Path:
        from yieldphonon._io import atomic_write
        from yieldphonon.outputs import dumps

        self.out_dir.mkdir(parents=True, exist_ok=True)
        atomic_write(self.path, dumps(self.data, indent=1) + "\n")
        return self.path

    # ----------------------------------------------------------------- state
    @property
    def scenes(self) -> dict:
        return self.data["scenes"]

    @property
    def runs(self) -> list:
        return self.data["runs"]

    @property
    def latest(self) -> dict | None:
        return self.runs[-1] if self.runs else None

    def sizes(self) -> dict:
        """size -> scene names."""
        out: dict[str, list[str]] = {}
        for name, e in self.scenes.items():
            out.setdefault(e["size"], []).append(name)
        return out

    @property
    def mixed(self) -> bool:
        return len(self.sizes()) > 1

    def stale(self) -> dict:
        """name -> reason, for the entries marked stale."""
        return {n: e["stale"] for n, e in self.scenes.items() if e.get("stale")}

    # ----------------------------------------------------------------- updates
    def begin_run(self, size, names, engine=None, formats=("png",)) -> dict:
        """Start a run (its id, size and scenes) and return its record."""
        from yieldphonon import __version__
        from yieldphonon.outputs import provenance

        run = {"id": len(self.runs) + 1, "date": _now(), "size": size, "scenes": list(names), "engine": engine,
               "formats": list(formats), "version": __version__, "command": provenance()["command"]}
        self.runs.append(run)
        return run

    def record(self, result, files, run, engine=None) -> dict:
        """Enter a finished scene; files of its previous entry that this run did not rewrite are deleted."""
        from yieldphonon.outputs import json_metrics

        old = self.scenes.get(result.name)
        rel = [os.path.relpath(p, self.out_dir) for p in files]
        if old:
            for f in set(old.get("files", [])) - set(rel):
                p = self.out_dir / f
                if p.is_file() and p.resolve().parent == self.out_dir.resolve():
                    p.unlink()
        entry = {"size": result.size, "run": run["id"], "date": _now(), "version": run["version"], "title": result.title,
                 "seconds": result.seconds, "files": rel, "model": result.model.label if result.model else None,
                 "parameters": json_metrics(result.parameters), "metrics": json_metrics(result.metrics),
                 "timings": json_metrics(result.timings), "notes": list(result.notes), "engine": engine, "stale": None}
        self.scenes[result.name] = entry
        return entry

    def mark_stale(self, run) -> dict:
        """Mark every entry whose size differs from ``run``'s (and clear the mark of those that match)."""
        for name, e in self.scenes.items():
            if e["size"] != run["size"]:
                e["stale"] = (f"{e['size']} size from run {e['run']} ({e['date']}); the latest run ({run['id']}, "
                              f"{run['date']}) was {run['size']}: rerun `yieldphonon reproduce {name}"
                              f"{' --quick' if run['size'] == 'quick' else ''}` to match")
            else:
                e["stale"] = None
        return self.stale()
