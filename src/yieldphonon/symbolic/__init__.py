"""SymPy derivation of the paper's Theory section and End Matter.

Everything here is derived from the model (a central pair potential on a
sheared triangular lattice); no coefficient is typed in from the paper. This
subpackage imports SymPy; :mod:`yieldphonon.numeric` never imports it.

Modules, one paper concept each:

- :mod:`~yieldphonon.symbolic.symbols`: the symbols and their assumptions.
- :mod:`~yieldphonon.symbolic.potential`: pair potentials (Hertz, power law,
  WCA, Hooke, user-defined).
- :mod:`~yieldphonon.symbolic.lattice`: eqmain:positions, s_i, b_i.
- :mod:`~yieldphonon.symbolic.contact`: the bond block K_pq (eqmain:Kpq).
- :mod:`~yieldphonon.symbolic.dynmat`: the bond set, omega_pm^2, eigenvectors.
- :mod:`~yieldphonon.symbolic.small_k`: Omega_2, Omega_4 from Lambda_2, Lambda_4.
- :mod:`~yieldphonon.symbolic.series`: truncated power series arithmetic.
- :mod:`~yieldphonon.symbolic.yielding`: the h-series of gamma_c, theta_c and
  the prefactors (eqmain:gammac_expansion ... eqmain:O4).
- :mod:`~yieldphonon.symbolic.asymptotics`: eqmain:scaled_omega, l_c, S(omega),
  eqmain:analytical_vdos.
- :mod:`~yieldphonon.symbolic.root`: the continuum yield point to 30 digits.
"""
