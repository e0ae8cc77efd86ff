"""The model: what a computation is about (crystal, orientation, potential, spacing, loading).

Pure data and NumPy: :class:`Model` resolves specs once, enumerates the bond
set and carries the potential's kernels. See :mod:`.model`. Crystals with several particles per cell
(hcp, binary crystals): :class:`BasisModel` (:mod:`.basis`, :mod:`.basis_model`).
"""

import sys

from yieldphonon._lazy import lazy
from yieldphonon.model.lattices import LATTICES, Lattice, get_lattice
from yieldphonon.model.loading import Loading, parse_loading
from yieldphonon.model.model import GAMMA_MAX, Model
from yieldphonon.model.orientation import Orientation, parse_orientation
from yieldphonon.model.potentials import BUILTIN, Potential, custom, from_toml, get_potential

# crystals with a basis on first use: a Bravais model (every command today) does not import them
__getattr__, __dir__ = lazy("yieldphonon.model", {"BASIS_LATTICES": "basis", "BasisLattice": "basis",
                                                  "get_basis_lattice": "basis", "BasisModel": "basis_model"}, globals())

__all__ = ["GAMMA_MAX", "LATTICES", "BASIS_LATTICES", "BUILTIN", "BasisLattice", "BasisModel", "Lattice", "Loading",
           "Model", "Orientation", "Potential", "custom", "from_toml", "get_basis_lattice", "get_lattice",
           "get_potential", "is_basis_model", "parse_loading", "parse_orientation"]


def is_basis_model(obj) -> bool:
    """Whether ``obj`` is a :class:`BasisModel`, without importing its module (no instance exists before it is)."""
    mod = sys.modules.get("yieldphonon.model.basis_model")
    return mod is not None and isinstance(obj, mod.BasisModel)
