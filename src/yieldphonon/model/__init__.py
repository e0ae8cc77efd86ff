"""The model: what a computation is about (crystal, orientation, potential, spacing, loading).

Pure data and NumPy: :class:`Model` resolves specs once, enumerates the bond
set and carries the potential's kernels. See :mod:`.model`.
"""

from yieldphonon.model.lattices import LATTICES, Lattice, get_lattice
from yieldphonon.model.loading import Loading, parse_loading
from yieldphonon.model.model import GAMMA_MAX, Model
from yieldphonon.model.orientation import Orientation, parse_orientation
from yieldphonon.model.potentials import BUILTIN, Potential, custom, from_toml, get_potential

__all__ = ["GAMMA_MAX", "LATTICES", "BUILTIN", "Lattice", "Loading", "Model", "Orientation", "Potential", "custom",
           "from_toml", "get_lattice", "get_potential", "parse_loading", "parse_orientation"]
