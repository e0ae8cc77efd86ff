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
# # Fig. 5: the same anomaly in a WCA crystal
#
# Nothing in the argument is specific to Hertz contacts: near any yield point where one direction
# of Omega_2 softens, omega_-^2 = A Delta_gamma k^2 + B k^4, so omega_- Delta_gamma^{-1} is a
# function of k Delta_gamma^{-1/2} alone. Here the particles interact by the WCA potential
# (epsilon = sigma = m = 1), on a triangular lattice with nearest-neighbour spacing 2^{1/6} - 0.1.
# Its kernels and yield point come from the same generated machinery as Hertz; A and B are evaluated
# exactly at the WCA yield point (there is no small parameter h to expand in). In these units the
# crossover sits at x = sqrt(A / B) ~ 20.

# %% parameters
import os
from pathlib import Path

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
OUT = Path(os.environ.get("YIELDPHONON_OUT", "figures"))

# %%
from IPython.display import Image, display

from yieldphonon.scenes import fig5

r = fig5(OUT, quick=QUICK)
display(Image(filename=str(r.png)))
m = r.metrics
print(f"WCA: gamma_c = {m['gamma_c']:.12f}, theta_c = {m['theta_c_over_pi']:.6f} pi, A = {m['A']:.6g}, B = {m['B']:.6g}")
print(f"max deviation from x sqrt(A + B x^2): {m['deviation_exact']:.2e}")
