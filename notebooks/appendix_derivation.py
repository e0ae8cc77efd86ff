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
# # End Matter: the $h$-series at the yield point, derived in SymPy
#
# The small-$k$ blocks $\Lambda_2$ ($k^2$) and $\Lambda_4$ ($k^4$) of the dynamical matrix (Eq. (A3)) give
# $\Omega_2 = \det\Lambda_2/\operatorname{tr}\Lambda_2$ and $\Omega_4$ (Eqs. (A5), (A6)). Yield is
# $\det\Lambda_2 = 0 = \partial_\theta\det\Lambda_2$ (Eqs. (A7), (A8)), solved order by order in the overlap $h$
# for $\gamma_c(h)$ and $\theta_c(h)$ (Eqs. (A17), (A18)). At the yield point follow
# $\partial_\gamma\Omega_2$, $\partial_\theta^2\Omega_2$ and $\Omega_4$ (Eqs. (A20)-(A22)) and the VDOS prefactor
# (Eq. (A27)). `yield_series(order=1)` repeats the derivation from the model alone, to the paper's order;
# each printed coefficient (`yieldphonon.reports.paper.PRINTED`, parsed as data) is then compared exactly:
# the SymPy difference simplifies to zero. Only this notebook uses SymPy: the figures read the committed data.

# %% tags=["parameters"]
import os

QUICK = os.environ.get("YIELDPHONON_QUICK", "0") == "1"  # the derivation is the same at any size
ORDER = 1

# %%
import time
from fractions import Fraction

import sympy as sp

from yieldphonon.reports.paper import PRINTED, PRINTED_EQUATION, eq, printed
from yieldphonon.symbolic.expr import to_sympy
from yieldphonon.symbolic.yielding import yield_series

t0 = time.perf_counter()
ys = yield_series(order=ORDER)
print(f"derived in {time.perf_counter() - t0:.1f} s")

# %%
all_equal = True
for name, terms in PRINTED.items():
    derived = {str(Fraction(str(t.power))): t.coefficient for t in ys.series[name]}
    for power in terms:
        got = derived[power].subs({s: 1 for s in derived[power].free_symbols})  # m = d = kappa = 1
        want = to_sympy(printed(name, power), {})
        ok = sp.simplify(got - want) == 0
        all_equal &= ok
        print(f"Eq. ({eq(PRINTED_EQUATION[name])}) {name:15s} h^{power:5s} {str(got):45s} {'equal' if ok else 'DIFFERS'}")
assert all_equal

# %% [markdown]
# The leading terms in closed form, e.g. $\gamma_c = \frac{4}{\sqrt3}h + \dots$ and
# $\partial_\gamma\Omega_2 \simeq -\sqrt{3/2}\,\frac{243}{4096}\,h^{-3/2}$:

# %%
sp.Add(*[t.coefficient * sp.Symbol("h") ** t.power for t in ys.series["gamma_c"]])
