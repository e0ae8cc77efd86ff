"""The one registry of the package's figures: name -> module, title, the paper's figure and equations.

``reproduce`` (:mod:`yieldphonon.scenes`), the report (:mod:`yieldphonon.reports.report`), the manifest and
every file's metadata read a figure's title from here, so a figure has one name everywhere. Base level: it
imports nothing of the package.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Figure", "FIGURES", "TITLES", "PAPER_FIGURES", "FIGURES_3D"]


@dataclass(frozen=True)
class Figure:
    """One figure.

    Attributes
    ----------
    name : str
        ``"fig3c"``, ``"fcc_vdos"``: the scene function and the files' stem.
    module : str
        Its module under ``yieldphonon.scenes``.
    title : str
        One line: what the figure shows (the report's heading, the manifest, the files' metadata).
    equations : tuple of str
        The paper's equation numbers it checks, as printed (``"(A23)"``).
    """

    name: str
    module: str
    title: str
    equations: tuple = ()


_ALL = (
    Figure("fig2a", "fig2", "Fig. 2(a): minimum eigenvalue of the 6 x 6 crystal against gamma", ("(8)",)),
    Figure("fig2b", "fig2", "Fig. 2(b): stress against gamma, Eq. (2), and the DEM stress drop", ("(2)", "(A1)", "(9)")),
    Figure("fig3a", "fig3", "Fig. 3(a): omega_-(kx, ky) and the soft cross, exact zone", ("(8)",)),
    Figure("fig3b", "fig3", "Fig. 3(b): omega_-/k against theta, theta_c", ("(A4)",)),
    Figure("fig3c", "fig3", "Fig. 3(c): omega_- along theta_c", ("(A4)",)),
    Figure("fig3d", "fig3", "Fig. 3(d): VDOS of the 4000 x 4000 crystal", ("(A27)",)),
    Figure("fig4", "fig4", "Fig. 4: the collapse of omega_- along theta_c", ("(A23)",)),
    Figure("fig5", "fig5", "Fig. 5: WCA collapse (generality)", ("(A23)",)),
    Figure("fcc_criteria", "fcc", "fcc: the three stability criteria against gamma"),
    Figure("fcc_angular", "fcc", "fcc: omega_-/k against the angle from u_c (3b)"),
    Figure("fcc_line", "fcc", "fcc: omega_- along u_c (3c)"),
    Figure("fcc_vdos", "fcc_vdos", "fcc: VDOS (3d), Debye omega^2 and omega^(3/2) near yield"),
    Figure("fcc_collapse", "fcc", "fcc: collapse with exact-at-h coefficients (4)"),
    Figure("fcc_surface", "fcc_surface", "fcc: the yield surface, weakest shear system per plane (pole figure)"),
    Figure("band_paths", "bands", "Every branch along the high-symmetry paths: fcc and the paper's crystal, at rest, "
                                  "near and past yield"),
    Figure("hcp", "hcp", "hcp: the criteria on the relaxed path, the internal shift, the stress and every branch "
                         "(prismatic shear)"),
)
FIGURES = {f.name: f for f in _ALL}
"""Figure name -> :class:`Figure`, in figure order."""
TITLES = {f.name: f.title for f in _ALL}
PAPER_FIGURES = tuple(n for n in FIGURES if n.startswith("fig"))
FIGURES_3D = tuple(n for n in FIGURES if n.startswith("fcc"))
