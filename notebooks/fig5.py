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
# # Fig. 5: the WCA crystal
#
# The Weeks-Chandler-Andersen potential, nearest-neighbour spacing $2^{1/6}-0.1$ ($m=d=\epsilon=1$). There is no
# $h$-series here (the spacing is fixed), so $A = -\partial_\gamma\Omega_2$ and $B=\Omega_4$ are evaluated exactly
# at the WCA yield point, and $\omega_-\Delta\gamma^{-1}$ against $x = k\Delta\gamma^{-1/2}$ falls on
# $x\sqrt{A+Bx^2}$ (the form of Eq. (A23)). The two terms balance at $x_c=\sqrt{A/B}\approx 20$ in these units,
# not at $\sim 1$ as the caption reads; in $X = x\sqrt{B/A} = k\,l_c$ the crossover is at 1.

# %% tags=["parameters"]
import os

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
DGAMMAS = (1e-8, 1e-9, 1e-10)

# %%
import numpy as np
from IPython.display import display

import yieldphonon as yp
from yieldphonon.scenes import fig5

wca = yp.Model("triangular", "wca")
cy = yp.continuum_yield(wca)
ny = yp.near_yield(wca)
print(wca, f"spacing {wca.spacing:.12f}")
print(f"gamma_c = {cy.gamma_c:.12f}, theta_c = {cy.theta_c / np.pi:.6f} pi; A = {ny.A:.6g}, B = {ny.B:.6g}, "
      f"x_c = sqrt(A/B) = {np.sqrt(ny.A / ny.B):.4g}")

# %%
r = fig5(quick=QUICK, model=wca, dgammas=DGAMMAS)
display(r)
print(r.notes[0])
print("deviation per Delta_gamma:", [f"{d['dgamma']:.0e}: {d['deviation']:.2e}" for d in r.metrics["deviations"]])
