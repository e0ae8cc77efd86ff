# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The 3D crystal: fcc Hertz, $h=0.05$, $x\parallel[1\bar10]$, $y\parallel[111]$
#
# The same analysis in 3D. Three stability criteria of the infinite crystal are followed along simple shear:
# the long-wave one (strong ellipticity, $\min_{\mathbf u}\lambda_{\min}\Lambda_2(\mathbf u) > 0$, whose failure is
# the continuum $\gamma_c$ with the soft direction $\mathbf u_c$), a zone-interior phonon going soft (finite $k$),
# and Born's criterion for the stressed crystal. Near yield $\omega_-^2 \simeq A\Delta\gamma k^2 + Bk^4$ along
# $\mathbf u_c$, with two transverse curvatures $\kappa_{1,2}$ of $\Omega_2$; the soft set is a line, so the VDOS
# at $\gamma_c$ goes as $D(\omega)\simeq C\,\omega^{3/2}$ instead of Debye's $\omega^2$.

# %% tags=["parameters"]
import os

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
H = 0.05
ORIENTATION = "x=[1-10],y=[111]"

# %%
import numpy as np
from IPython.display import display

import yieldphonon as yp
from yieldphonon.numeric.stability import criteria_curves
from yieldphonon.scenes import fcc_angular, fcc_collapse, fcc_criteria, fcc_line, fcc_vdos

model = yp.Model("fcc", "hertz", h=H, orientation=ORIENTATION)
rep = yp.stability(model)
print(model)
print({k: v.get("gamma") for k, v in rep.summary()["criteria"].items()}, "first:", rep.instability)
ny = yp.near_yield(model)
print(f"u_c = {np.round(ny.u_c, 6)}, A = {ny.A:.6g}, B = {ny.B:.6g}, curvatures {np.round(ny.curvatures, 6)}, "
      f"C = {ny.vdos_C:.6g} (D ~ C omega^{ny.vdos_exponent:g})")

# %% [markdown]
# The criteria as functions of $\gamma$, straight from the numeric layer:

# %%
cc = criteria_curves(model, np.linspace(0, 0.12, 5))
print({k: np.round(v, 6).tolist() for k, v in cc.items()})

# %%
for scene in (fcc_criteria, fcc_angular, fcc_line, fcc_vdos, fcc_collapse):
    r = scene(quick=QUICK, model=model)
    display(r)
    print(r.name, {k: v for k, v in r.metrics.items() if isinstance(v, (int, float)) and not isinstance(v, bool)})
