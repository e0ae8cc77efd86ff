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
# # Fig. 4: the collapse $\omega_-\,\Delta\gamma^{-1}h^{11/4}$ against $k\,\Delta\gamma^{-1/2}h^2$
#
# With $-\partial_\gamma\Omega_2 \simeq c\,h^{-3/2}$ and $\Omega_4 \simeq h^{5/2}$ (Eqs. (A20), (A22),
# $c=\sqrt{3/2}\,243/4096$), the dispersion along $\theta_c$ collapses onto Eq. (A23),
# $$y = x\sqrt{c + x^2},\qquad x = k\,\Delta\gamma^{-1/2}h^{2},\quad y = \omega_-\,\Delta\gamma^{-1}h^{11/4}.$$
# The powers $2$ and $11/4$ follow from the leading powers of the series, which the package derives
# (`yieldphonon.numeric.series.collapse_powers`). The leading coefficients leave a deviation of order $h$
# (the paper's "minor deviations"); with $A$ and $B$ exact at each $h$ what remains is $O(\Delta\gamma)$.

# %% tags=["parameters"]
import os

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
HS = (0.02, 0.05, 0.1)

# %%
import numpy as np
from IPython.display import display

import yieldphonon as yp
from yieldphonon.numeric import series
from yieldphonon.scenes import fig4

print("collapse powers (x, y):", [str(p) for p in series.collapse_powers("hertz")])
model = yp.Model("triangular", "hertz", h=0.05)
for h in HS:
    ny = yp.near_yield(model.with_(h=h))
    print(f"h = {h}: A = {ny.A:.6g} (leading {-series.evaluate('dgamma_Omega2', h, terms=1):.6g}), "
          f"B = {ny.B:.6g} (leading {series.evaluate('Omega4', h, terms=1):.6g})")

# %% [markdown]
# One $h$ and a few $\Delta\gamma$ through the numeric layer: the deviation falls tenfold per decade of
# $\Delta\gamma$ with the exact coefficients.

# %%
c = yp.collapse(model, hs=(0.05,), dgammas=(1e-9, 1e-10), x=np.logspace(-2, 1, 15 if QUICK else 60))
print({k: np.round(v, 6).tolist() for k, v in c.deviation.items()}, "l_c =", np.round(c.l_c, 2))

# %%
r = fig4(quick=QUICK, model=model)
display(r)
print({k: round(v, 6) for k, v in r.metrics.items() if k.startswith("deviation")})
