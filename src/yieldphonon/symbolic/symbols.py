"""The one place symbols are declared, with their assumptions.

Units: d (contact diameter, or WCA sigma), m (mass), kappa (contact stiffness,
or WCA epsilon). Wave vectors include 2 pi.
"""

import sympy as sp

h = sp.Symbol("h", positive=True)
"""Overlap parameter: nearest-neighbour spacing a = (1 - h) d."""
gamma = sp.Symbol("gamma", real=True)
"""Shear strain."""
dgamma = sp.Symbol("Delta_gamma", positive=True)
"""Distance to yield, gamma = gamma_c - Delta_gamma."""
theta = sp.Symbol("theta", real=True)
"""Polar angle of the wave vector, k = k (cos theta, sin theta)."""
chi = sp.Symbol("chi", real=True)
"""chi = tan(theta) (eqmain:lambda_expansion)."""
k = sp.Symbol("k", positive=True)
kx, ky = sp.symbols("kx ky", real=True)
a = sp.Symbol("a", positive=True)
"""Nearest-neighbour spacing of the unsheared lattice ((1 - h) d for contacts)."""
r = sp.Symbol("r", positive=True)
"""Pair distance."""
xi = sp.Symbol("xi", real=True)
"""Overlap xi = d - r of a contact."""
m = sp.Symbol("m", positive=True)
d = sp.Symbol("d", positive=True)
kappa = sp.Symbol("kappa", positive=True)
alpha = sp.Symbol("alpha", positive=True)
"""Exponent of the power-law contact force kappa (d - r)^alpha."""
omega = sp.Symbol("omega", positive=True)

UNITS = {m: 1, d: 1, kappa: 1}
"""Substitution that sets d = m = kappa = 1."""
