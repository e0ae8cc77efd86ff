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
# # Fig. 3: directional softening, omega ~ k^2 and D(omega) ~ omega^{1/2}
#
# In the continuum limit omega_-(k) is defined for every real k. At gamma = 0 the soft region is
# the neighbourhood of k = 0 (and its periodic images). Close to yield a cross-shaped valley
# opens (panel a): along one direction theta_c (slightly past pi/2 at h = 0.05) the coefficient of
# k^2 in omega_-^2, Omega_2(theta), touches zero at gamma_c, so omega_-/k dips there (panel b).
#
# Along theta_c, omega_-^2 ~ A Delta_gamma k^2 + B k^4 (eqmain:lambda_expansion_yielding): linear
# dispersion below the crossover k ~ (A Delta_gamma / B)^{1/2} and quadratic above it (panel c);
# as Delta_gamma -> 0 the quadratic law extends to ever longer wavelengths.
#
# Counting all 2 N^2 modes of a large lattice gives the VDOS (panel d). The line of soft modes
# replaces the Debye law D ~ omega by D ~ omega^{1/2}, with the prefactor of eqmain:analytical_vdos.
# The paper uses N = 4000 (32 million modes; a fraction of a second here); the quick size is smaller.

# %% parameters
import os
from pathlib import Path

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"
OUT = Path(os.environ.get("YIELDPHONON_OUT", "figures"))

# %%
from IPython.display import Image, display

from yieldphonon.scenes import fig3a, fig3b, fig3c, fig3d

results = {}
for scene in (fig3a, fig3b, fig3c, fig3d):
    r = scene(OUT, quick=QUICK)
    results[r.name] = r
    display(Image(filename=str(r.png)))

# %%
print(f"theta_c = {results['fig3b'].metrics['theta_c_over_pi']:.8f} pi")
c = results["fig3c"].metrics
print(f"small-k slopes along theta_c: {c['slope_small_k_gamma0']:.3f} (gamma = 0), {c['slope_small_k_near']:.3f} (Delta_gamma = 1e-8)")
d = results["fig3d"].metrics
print(f"VDOS on {d['N']} x {d['N']}: exponent {d['exponent_gamma0']:.3f} at gamma = 0, {d['exponent_near']:.3f} near yield; "
      f"D / analytical = {d['prefactor_ratio_near']:.3f}")
