"""The scenes by name (:data:`yieldphonon.figures.FIGURES`, the one registry of the figures) and :func:`get`."""

from __future__ import annotations

import importlib

from yieldphonon.figures import FIGURES, FIGURES_3D, PAPER_FIGURES

__all__ = ["SCENES", "PAPER_SCENES", "SCENES_3D", "get"]

SCENES = {name: (f.module, f.title) for name, f in FIGURES.items()}
"""Scene name -> (module under ``yieldphonon.scenes``, title), in figure order (from :data:`yieldphonon.figures.FIGURES`)."""

PAPER_SCENES = PAPER_FIGURES
SCENES_3D = FIGURES_3D


def get(name):
    """The scene function called ``name`` (ParameterError('SCENE') if unknown)."""
    from yieldphonon.errors import ParameterError

    if name not in SCENES:
        raise ParameterError("SCENE", f"unknown scene {name!r}; valid: {', '.join(SCENES)}")
    return getattr(importlib.import_module(f"yieldphonon.scenes.{SCENES[name][0]}"), name)
