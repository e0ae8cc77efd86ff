"""Bridges to the field's tools: the model's crystal and exact force constants in their formats.

``phonopy_bridge``
    :func:`to_phonopy`: a :class:`phonopy.Phonopy` of the sheared crystal with the analytic force
    constants of the bond set (phonopy's D(k) = Lambda(k), eqmain:eigenvalue_equation).
``phonopy_files``
    :func:`write_phonopy` (``phonopy_params.yaml`` for ``phonopy-load``), :func:`read_phonopy` (safely).
``ase_bridge``
    :func:`to_ase` (an ``ase.Atoms`` of the sheared periodic crystal), :func:`lattice_from_ase` and
    :func:`model_from_ase` (a one-atom ASE cell in).

The tools are optional dependencies (``pip install 'yieldphonon[interop]'``), imported only when a bridge is
used; the rest of the package never imports them.
"""

from yieldphonon.interop.ase_bridge import MAX_ASE_ATOMS, lattice_from_ase, model_from_ase, to_ase
from yieldphonon.interop.phonopy_bridge import FACTOR, MAX_ATOMS, default_supercell, reduced_q, to_phonopy
from yieldphonon.interop.phonopy_files import read_phonopy, write_phonopy

__all__ = ["FACTOR", "MAX_ASE_ATOMS", "MAX_ATOMS", "default_supercell", "lattice_from_ase", "model_from_ase",
           "read_phonopy", "reduced_q", "to_ase", "to_phonopy", "write_phonopy"]
