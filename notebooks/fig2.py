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
# # Fig. 2: yielding of the 6 x 6 Hertzian crystal
#
# A triangular crystal of Hertzian discs (h = 0.05: neighbours overlap by 5 % of a diameter) is
# sheared quasistatically. Its Hessian is block-diagonal in the wave vector k of the periodic
# 6 x 6 lattice; each block is a 2 x 2 matrix with eigenvalues omega_+^2 >= omega_-^2
# (eqmain:eigenvalue). The crystal yields at the strain gamma_c where the smallest omega_-^2 over
# the allowed k != 0 first vanishes. Near gamma_c that minimum falls linearly,
# omega_-^2 ~ Delta_gamma (panel a, inset), the generic saddle-node behaviour.
#
# Panel (b) checks the framework against a simulation: the shear stress of the perfect crystal
# (eqmain:stress, with sigma = -P so that it is positive under positive shear) agrees with a DEM run
# until the stress drops, and the drop is at the Hessian's gamma_c. The soft mode at yield is a
# plane wave along b_2 (inset). The embedded athermal quasistatic (AQS) engine is the default; the
# paper's LAMMPS protocol runs with `ENGINE = "lammps"` (started just below yield to stay short).

# %% parameters
import os
from pathlib import Path

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
OUT = Path(os.environ.get("YIELDPHONON_OUT", "figures"))
ENGINE = os.environ.get("YIELDPHONON_ENGINE", "aqs")

# %%
from IPython.display import Image, display

from yieldphonon.scenes import fig2a, fig2b

a = fig2a(OUT, quick=QUICK)
display(Image(filename=str(a.png)))
print(f"gamma_c (6 x 6) = {a.metrics['gamma_c_lattice']:.12f}, continuum = {a.metrics['gamma_c_continuum']:.12f}")
print(f"inset exponent = {a.metrics['inset_exponent']:.4f} (paper: 1)")

# %% [markdown]
# The finite lattice yields slightly later than the continuum: on a 6 x 6 grid the softest
# continuum direction theta_c = 0.531 pi is not an allowed wave vector, and the lattice's soft k lie
# along theta = pi/2 instead.

# %%
b = fig2b(OUT, quick=QUICK, engine=ENGINE)
display(Image(filename=str(b.png)))
m = b.metrics
print(f"DEM ({m['engine']}) drop at gamma = {m['gamma_drop']:.10f}; Hessian gamma_c = {m['gamma_c_lattice']:.10f}; "
      f"difference {m['drop_minus_gamma_c']:.2e}")
print(f"max relative stress difference below the drop: {m['sigma_rel_error']:.1e}")
