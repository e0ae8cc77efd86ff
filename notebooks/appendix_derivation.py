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
# # Appendix: the h-series at the yield point, derived in SymPy
#
# The End Matter expands the small-k blocks Lambda_2 (k^2) and Lambda_4 (k^4) of the dynamical matrix
# in the overlap h, and solves det Lambda_2 = 0 = d_theta det Lambda_2 order by order for gamma_c(h)
# and theta_c(h). From these follow d_gamma Omega_2, d_theta^2 Omega_2 and Omega_4 at the yield point,
# and the VDOS prefactor. `yield_series(order=1)` repeats the derivation from the model alone, to the
# paper's order (about ten seconds); below, each printed coefficient is compared exactly (the SymPy
# difference simplifies to zero). Only this notebook uses SymPy: the figures read the cached result.

# %% parameters
import os

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"  # the derivation is the same at any size
ORDER = 1

# %%
import time

import sympy as sp

from yieldphonon.symbolic.yielding import yield_series

t0 = time.perf_counter()
ys = yield_series(order=ORDER)
print(f"derived in {time.perf_counter() - t0:.1f} s")

# %%
s3, s6, s2 = sp.sqrt(3), sp.sqrt(6), sp.sqrt(2)
paper = {
    "gamma_c": [4 / s3, -2 / s3, -752 * s3 / 243, -(11128 * s3 + 65536 * s6) / 2187],
    "theta_c": [sp.pi / 2, 16 * s3 / (9 * s2), (128 * s3 - 242 * s6) / 81],
    "dgamma_Omega2": [-sp.sqrt(sp.Rational(3, 2)) * sp.Rational(243, 4096)],
    "dtheta2_Omega2": [sp.Rational(9, 4)],
    "Omega4": [sp.Integer(1)],
    "vdos_prefactor": [s3 * sp.gamma(sp.Rational(1, 4)) / (12 * s2 * sp.pi ** sp.Rational(3, 2) * sp.gamma(sp.Rational(3, 4)))],
}
all_equal = True
for name, printed in paper.items():
    for term, want in zip(ys.series[name], printed):
        got = term.coefficient.subs({s: 1 for s in term.coefficient.free_symbols})
        ok = sp.simplify(got - want) == 0
        all_equal &= ok
        print(f"{name:15s} h^{str(term.power):5s} {str(got):45s} {'equal' if ok else 'DIFFERS'}")
assert all_equal
