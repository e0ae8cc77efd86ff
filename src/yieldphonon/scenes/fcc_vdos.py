r"""The VDOS of the 3D fcc crystal (the analogue of Fig. 3d): Debye omega^2 at gamma = 0, omega^{3/2} near yield.

D(omega) of the periodic N^3 crystal (linear-tetrahedron method) at gamma = 0
and Delta_gamma = 1e-2, 1e-4, 1e-8, with the Debye slope 2 and the near-yield
law D ~ C omega^{3/2} of :func:`yieldphonon.numeric.asymptotics.near_yield`
(C exact at h, from the curvatures of Omega_2 on the unit sphere and Omega_4
at u_c); lower panel: D / C omega^{3/2} where the law applies (near yield).

In 3D the soft set at gamma_c is a line (u_c) with two stiff transverse
directions: the omega^{3/2} law holds only below omega ~ sqrt(B) k^2 at the k
where the quartic expansion along u_c still holds (k d ~ 0.3, omega ~ 2e-3),
while an N^3 grid resolves omega down to about sqrt(kappa_min) |b| / N
(~ 0.02 at N = 192). The fit window therefore sits above the asymptotic
regime: the fitted exponent lies between 3/2 and 2 and the ratio falls
towards 1 as omega decreases, which the lower panel shows.
"""

from __future__ import annotations

import numpy as np

from yieldphonon.figures import TITLES
from yieldphonon.scenes._base import SceneResult
from yieldphonon.scenes._common import vdos_scene
from yieldphonon.scenes.fcc import fcc_model

__all__ = ["fcc_vdos", "SIZES"]

SIZES = {"quick": {"cells": 64}, "full": {"cells": 192}}


def fcc_vdos(quick=False, *, model=None, cells=None, dgammas=(1e-2, 1e-4, 1e-8), method="tetrahedron",
             bins=60) -> SceneResult:
    """D(omega) of the N^3 fcc crystal at gamma = 0 and near yield, against C omega^{3/2}.

    Metrics
    -------
    As :func:`~yieldphonon.scenes.fig3d` (``exponent_gamma0``: Debye 2,
    ``exponent_near``, ``ratio_exact_near`` against near_yield's C omega^{3/2}),
    and ``ratio_at_window_start``: D / C omega^{3/2} at the lower edge of the
    nearest strain's fit window.
    """
    model = model or fcc_model()
    cells = cells or SIZES["quick" if quick else "full"]["cells"]
    r = vdos_scene("fcc_vdos", TITLES["fcc_vdos"], model, quick, cells=cells, dgammas=dgammas,
                   method=method, bins=bins, paper_law=None, panel="fcc", min_counts=1e-9)
    D, w = r.data["D"].data[-1], r.data["omega"].data[-1]
    lo = r.metrics["strains"][-1]["fit_range"][0]
    ratio = D / (r.metrics["law_C"] * w ** r.metrics["law_p"])
    m = (w > 0) & np.isfinite(ratio) & (D > 0)
    r.metrics["ratio_at_window_start"] = float(np.interp(np.log(lo), np.log(w[m]), ratio[m]))
    r.timings["ratio_at_window_start"] = r.timings["exponent_near"]
    return r
