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
# # Fig. 3: directional softening, $\omega_-\sim k^2$ and $D(\omega)\sim\omega^{1/2}$
#
# In the continuum limit $\omega_-(\mathbf k)$ is defined for every real $\mathbf k$. At $\gamma=0$ the soft region
# is the neighbourhood of $\mathbf k = 0$; close to yield a cross-shaped valley opens **(a)**: along one direction
# $\theta_c$ (slightly past $\pi/2$ at $h=0.05$) the $k^2$ coefficient $\Omega_2(\theta)$ of $\omega_-^2$ touches
# zero at $\gamma_c$, so $\omega_-/k$ dips there **(b)**.
#
# Along $\theta_c$, $\omega_-^2 \simeq A\,\Delta\gamma\,k^2 + B k^4$ (Eq. (A19), $A = -\partial_\gamma\Omega_2$,
# $B=\Omega_4$): linear below the crossover $k = 1/l_c = \sqrt{A\Delta\gamma/B}$, quadratic above it **(c)**.
# Counting all $2N^2$ modes gives the VDOS **(d)**: the line of soft modes replaces the Debye law
# $D\sim\omega$ by $D\sim\omega^{1/2}$ with the prefactor of Eq. (A27).

# %% tags=["parameters"]
import os

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
H = 0.05
N_VDOS = 500 if QUICK else 4000  # the explore cell below; the scene has its own sizes

# %%
import numpy as np
from IPython.display import display

import yieldphonon as yp
from yieldphonon.scenes import fig3a, fig3b, fig3c, fig3d

model = yp.Model("triangular", "hertz", h=H)
ny = yp.near_yield(model)
print(f"theta_c = {ny.theta_c / np.pi:.8f} pi, A = {ny.A:.6g}, B = {ny.B:.6g}, VDOS law C = {ny.vdos_C:.6g} omega^{ny.vdos_exponent:g}")

# %% [markdown]
# ## Exploring with the numeric layer
# $\omega_-/k$ at the soft direction against Eq. (A19) with $\Delta\theta=0$, $\sqrt{A\Delta\gamma + Bk^2}$:

# %%
a = yp.angular(model, k=(0.01, 0.1), dgamma=1e-8, angles=[ny.theta_c])
print("numeric:", a["omega_over_k"][0, :, 0], " Eq. (A19):", np.sqrt(ny.A * 1e-8 + ny.B * np.array([0.01, 0.1]) ** 2))
line = yp.along_soft_direction(model, k=np.logspace(-3, -1, 5), dgamma=1e-8)
print("omega_- along theta_c:", line["omega_minus"][0])
g = yp.resolve_strain(model, dgamma=1e-8).gamma
v = yp.vdos(model, g, cells=N_VDOS, law=(ny.vdos_C, ny.vdos_exponent))
print(f"VDOS of {N_VDOS} x {N_VDOS}: exponent {v.low_omega_exponent:.3f}, D / C omega^(1/2) = {v.prefactor_ratio:.3f}")

# %%
for scene in (fig3a, fig3b, fig3c, fig3d):
    r = scene(quick=QUICK, model=model)
    display(r)
    for note in r.notes:
        print(note)

# %%
d = r.metrics
print(f"VDOS on {d['cells']} x {d['cells']}: exponent {d['exponent_gamma0']:.3f} at gamma = 0, "
      f"{d['exponent_near']:.3f} near yield; D / Eq. (A27) = {d['ratio_paper_near']:.3f}")
