"""Slow, readable NumPy references used to test the ``yieldphonon`` numerics.

Nothing here imports ``yieldphonon``: these modules are an independent second
implementation of the paper's model equations, written for clarity rather than
speed.

- :mod:`reference.kspace` -- the 2x2 dynamical matrix Λ(k) summed over all six
  neighbours with complex phases (no symmetry reduction), its eigenvalues and
  eigenvectors, the allowed k of an Nx x Ny periodic lattice, the virial stress
  of the perfect lattice, and simple pair-potential objects.
- :mod:`reference.realspace` -- the full (2N) x (2N) Hessian of a small sheared
  periodic crystal assembled pair by pair over all periodic images, the
  energy, forces and virial stress from explicit pair sums.

Import as ``from reference import kspace, realspace`` (``tests/conftest.py``
puts ``tests/`` on ``sys.path``).
"""
