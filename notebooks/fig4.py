# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Fig. 4: collapse of the dispersion near yielding
#
# With the leading h-dependence of the coefficients, A = -d_gamma Omega_2 ~ sqrt(3/2) 243/4096 h^{-3/2}
# and B = Omega_4 ~ h^{5/2}, the dispersion along theta_c collapses onto
# F(x) = x sqrt(c + x^2) in the variables x = k Delta_gamma^{-1/2} h^2 and
# y = omega_- Delta_gamma^{-1} h^{11/4} (eqmain:scaled_omega). The crossover x ~ 1 defines the
# length l_c = h^2 Delta_gamma^{-1/2}, which diverges at yield.
#
# The toolkit measures how good the collapse is three ways: against the paper's leading
# coefficients, against two terms of their exact h-series, and against A and B evaluated exactly at
# each h. The first two leave the h-corrections (tens of percent at h = 0.1); the third leaves only
# the O(Delta_gamma) remainder. Delta_gamma is chosen per h so that k stays in the small-k regime.

# %% parameters
import os
from pathlib import Path

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
OUT = Path(os.environ.get("YIELDPHONON_OUT", "figures"))

# %%
from IPython.display import Image, display

from yieldphonon.scenes import fig4

r = fig4(OUT, quick=QUICK)
display(Image(filename=str(r.png)))
for how in ("leading", "next", "exact"):
    print(f"max deviation ({how}): {r.metrics['deviation_' + how]:.3e}")

# %%
print("h      dgamma    l_c      leading    next       exact")
for c in r.metrics["curves"]:
    print(f"{c['h']:<6g} {c['dgamma']:<9.2g} {c['l_c']:<8.4g} {c['leading']:.3e}  {c['next']:.3e}  {c['exact']:.3e}")
