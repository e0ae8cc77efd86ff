"""The scene registry: name -> (module, title), in figure order, and :func:`get`."""

from __future__ import annotations

import importlib

__all__ = ["SCENES", "PAPER_SCENES", "SCENES_3D", "get"]

SCENES = {
    "fig2a": ("fig2", "Fig. 2(a): min omega_-^2 against gamma, 6 x 6"),
    "fig2b": ("fig2", "Fig. 2(b): sigma_xy against gamma, Eq. (2) and DEM"),
    "fig3a": ("fig3", "Fig. 3(a): omega_-(kx, ky) maps"),
    "fig3b": ("fig3", "Fig. 3(b): omega_-/k against theta"),
    "fig3c": ("fig3", "Fig. 3(c): omega_- along theta_c"),
    "fig3d": ("fig3", "Fig. 3(d): VDOS of the 4000 x 4000 crystal"),
    "fig4": ("fig4", "Fig. 4: the collapse"),
    "fig5": ("fig5", "Fig. 5: WCA collapse"),
    "fcc_criteria": ("fcc", "fcc: the three stability criteria against gamma"),
    "fcc_angular": ("fcc", "fcc: omega_-/k against the angle from u_c (3b)"),
    "fcc_line": ("fcc", "fcc: omega_- along u_c (3c)"),
    "fcc_vdos": ("fcc_vdos", "fcc: VDOS, Debye omega^2 and omega^(3/2) near yield (3d)"),
    "fcc_collapse": ("fcc", "fcc: collapse with exact-at-h coefficients (4)"),
    "fcc_surface": ("fcc_surface", "fcc: the yield surface, weakest shear system per plane (pole figure)"),
}
"""Scene name -> (module under ``yieldphonon.scenes``, title), in figure order."""

PAPER_SCENES = tuple(n for n in SCENES if n.startswith("fig"))
SCENES_3D = tuple(n for n in SCENES if n.startswith("fcc"))


def get(name):
    """The scene function called ``name`` (ParameterError('SCENE') if unknown)."""
    from yieldphonon.errors import ParameterError

    if name not in SCENES:
        raise ParameterError("SCENE", f"unknown scene {name!r}; valid: {', '.join(SCENES)}")
    return getattr(importlib.import_module(f"yieldphonon.scenes.{SCENES[name][0]}"), name)
