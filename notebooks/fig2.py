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
# # Fig. 2: the $6\times 6$ crystal at $h=0.05$ under shear
#
# **(a)** The smallest Hessian eigenvalue of the periodic crystal, $\min_{\mathbf k\neq 0}\omega_-^2(\mathbf k)$
# (Eq. (8)), falls with the shear strain $\gamma$ and vanishes at the yield strain $\gamma_c$. On a
# $6\times 6$ grid only the wave vectors $\mathbf k = (m_1\mathbf b_1 + m_2\mathbf b_2)/6$ are allowed, and the
# softest of them changes at $\gamma\approx 0.0875$, from $(\mathbf b_1+\mathbf b_2)/6$ to $\mathbf b_2/6$: the
# kink in the curve. Near yield $\omega_-^2 \propto \Delta\gamma = \gamma_c-\gamma$ (inset; Eq. (A19) with
# $\Delta\theta = 0$).
#
# **(b)** The shear stress of the perfect crystal, $\sigma_{xy}$ from Eq. (2) with $\sigma=-P$ (positive under
# positive shear), agrees with a DEM run up to the stress drop, which sits at the Hessian's $\gamma_c$. The soft
# mode at $\gamma_c$ is a plane wave (inset, Eq. (9)). The embedded quasistatic engine is the default;
# `ENGINE = "lammps"` runs the paper's LAMMPS protocol (Eq. (A1)), started just below yield.

# %% tags=["parameters"]
import os

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"  # the tests run the quick size
H = 0.05
N = 6
ENGINE = os.environ.get("YIELDPHONON_ENGINE", "aqs")

# %%
import numpy as np
from IPython.display import display

import yieldphonon as yp
from yieldphonon.numeric.lattice import min_eigenvalue
from yieldphonon.scenes import fig2a, fig2b

model = yp.Model("triangular", "hertz", h=H)
ly = yp.lattice_yield(model, N)
cy = yp.continuum_yield(model)
print(model)
print(f"gamma_c ({N} x {N}) = {ly.gamma_c:.12f} ({ly.seconds * 1e3:.1f} ms), continuum = {cy.gamma_c:.12f}")
print("soft wave vectors at gamma_c:", np.round(ly.k_soft, 6).tolist())

# %% [markdown]
# The numeric layer directly: $\min\omega_-^2$ at a few strains, and its linear decay near $\gamma_c$.

# %%
gammas = np.array([0.0, 0.05, 0.0875, 0.11])
print(dict(zip(gammas.tolist(), np.round(min_eigenvalue(model, N, gammas)[0], 6).tolist())))
dg = np.logspace(-8, -4, 5)
w = min_eigenvalue(model, N, ly.gamma_c - dg)[0]
print("d log(min omega_-^2) / d log(Delta gamma) =", np.round(np.diff(np.log(w)) / np.diff(np.log(dg)), 5))

# %%
a = fig2a(quick=QUICK, model=model, cells=N)
display(a)
for k in a.metrics["kinks"]:
    print(f"kink at gamma = {k['gamma']:.6f}: softest k {k['from_text']} -> {k['to_text']}")
print(f"inset exponent {a.metrics['inset_exponent']:.4f} (paper: 1)")

# %% [markdown]
# ## (b) stress and DEM
# $\sigma_{xy}(\gamma)$ from the virial formula of the affinely sheared crystal:

# %%
print("sigma_xy at gamma = 0.05, 0.1:", yp.stress(model, [0.05, 0.1])[..., 0, 1])
b = fig2b(quick=QUICK, model=model, cells=N, engine=ENGINE)
display(b)
m = b.metrics
print(f"DEM ({m['engine']}) drop at gamma = {m['gamma_drop']:.10f}; Hessian gamma_c = {m['gamma_c_lattice']:.10f}; "
      f"difference {m['drop_minus_gamma_c']:.2e}; stress below the drop within {m['sigma_rel_error']:.1e} of Eq. (2)")
