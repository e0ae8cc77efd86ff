r"""The model of a crystal with a basis: a :class:`BasisLattice`, potential, spacing, orientation and loading.

:class:`BasisModel` is to a crystal with several particles per cell what
:class:`~yieldphonon.model.Model` is to a Bravais lattice: specs resolved once
(the same potentials, :class:`~yieldphonon.model.spacing.Spacing`,
orientations and loadings F(gamma) = I + gamma G), the bond set enumerated
once (:func:`~yieldphonon.model.basis_bonds.enumerate_basis_bonds`, the single
source of the physics) and the potential's generated pair kernels. It is a
separate class, not a :class:`Model`: the Bravais code paths (which assume one
particle per cell) never receive one. Numeric functions are in
:mod:`yieldphonon.numeric.basis`.

Units d = m = kappa = 1. The spacing a scales the cell: for the built-ins it
is the nearest-neighbour distance, ``(1 - h) d`` for contacts.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from yieldphonon.errors import ParameterError, check_finite
from yieldphonon.model.basis import BasisLattice, get_basis_lattice
from yieldphonon.model.basis_bonds import BasisBondSet, enumerate_basis_bonds
from yieldphonon.model.loading import Loading, parse_loading
from yieldphonon.model.miller_bravais import parse_hex_orientation
from yieldphonon.model.model import GAMMA_MAX, CrystalPath
from yieldphonon.model.orientation import Orientation, parse_orientation
from yieldphonon.model.potentials import Potential, get_potential
from yieldphonon.model.spacing import Spacing

__all__ = ["BasisModel", "check_basis_model"]


class BasisModel(CrystalPath):
    """A crystal with a basis and a pair potential, under a loading path.

    Parameters
    ----------
    lattice : str or BasisLattice or Lattice
        ``hcp`` (default), ``square-ab``, a :class:`BasisLattice`, or a Bravais
        lattice (name or :class:`Lattice`: a 1-site basis).
    potential, h, spacing, loading, sense, gamma_max
        As for :class:`~yieldphonon.model.Model`.
    orientation : optional
        hcp: Miller-Bravais ``"x=[2-1-10],y=[0001]"``; other 3D cells: three-index
        Cartesian Miller text (cube axes for the cubic cells); 2D: degrees; any:
        a shear system or a rotation matrix.

    Examples
    --------
    >>> m = BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[0001]")
    >>> m.n_sites, m.dim
    (2, 3)
    """

    def __init__(self, lattice="hcp", potential="hertz", h=None, *, spacing=None, orientation=None,
                 loading="simple-shear", sense="positive", gamma_max=GAMMA_MAX):
        self.lattice: BasisLattice = get_basis_lattice(lattice)
        self.potential: Potential = get_potential(potential)
        dim = self.lattice.dim
        if self.lattice.hexagonal:
            self.orientation: Orientation = parse_hex_orientation(orientation, self.lattice.lattice)
        else:
            self.orientation = parse_orientation(orientation, dim)
        self.loading: Loading = parse_loading(loading, dim, sense)
        gmax = float(check_finite("gamma_max", gamma_max))
        if not 0 < gmax <= 2:
            raise ParameterError("gamma_max", f"must be in (0, 2], got {gamma_max!r}")
        self.gamma_max = gmax
        pot = self.potential
        self.spacing_source: Spacing = Spacing.resolve(pot, h, spacing)
        self.h = self.spacing_source.h
        self.spacing = a = self.spacing_source.a
        self.deficit = self.spacing_source.deficit
        src = {"h": "h", "spacing": "spacing"}.get(self.spacing_source.given, "potential")
        try:
            self.bonds: BasisBondSet = enumerate_basis_bonds(self.lattice, self.orientation.Q, self.loading.G, a,
                                                             pot.cutoff_value, gmax)
        except ParameterError as exc:
            raise (exc.renamed(src) if exc.name in ("spacing", "potential") else exc) from None
        if pot.kernel == "user":
            from yieldphonon.model.kernels import pair_kernel

            pair_kernel(pot)
        object.__setattr__(self, "_frozen", True)

    def __setattr__(self, name, value):
        if self.__dict__.get("_frozen"):
            raise AttributeError("a BasisModel is immutable; build another with model.with_(...)")
        object.__setattr__(self, name, value)

    # ----------------------------------------------------------------- derived
    @property
    def n_sites(self) -> int:
        return self.lattice.n_sites

    @cached_property
    def one_minus_a(self) -> float:
        """1 - a/d: h itself for a contact given by h (exact), else 1 - a."""
        return self.h if self.potential.is_contact else 1.0 - self.spacing

    @cached_property
    def masses(self) -> np.ndarray:
        """Site masses, shape (n_sites,), units m."""
        return self.lattice.site_masses

    def site_positions(self, gamma=0.0, s=None) -> np.ndarray:
        """Lab-frame positions of the sites of cell 0, a F Q (f_s,i a_i) + s_s, shape (n_sites, dim), units d."""
        F = self.loading.F(self.check_gamma(gamma))
        x = self.spacing * (self.lattice.cartesian @ self.orientation.Q.T) @ F.T
        return x if s is None else x + np.asarray(s, dtype=float)

    @cached_property
    def key(self) -> tuple:
        """The identity: exact data only (the basis lattice's key, potential, spacing, orientation, loading)."""
        pot = self.potential
        return ("basis", self.lattice.key, (pot.definition(), pot.kernel, pot.params), self.h, self.spacing,
                self.spacing_source.key, self.orientation.key, self.loading.key, self.gamma_max)

    def __eq__(self, other):
        return isinstance(other, BasisModel) and self.key == other.key

    def __hash__(self):
        h = self.__dict__.get("_hash")
        if h is None:
            h = self.__dict__["_hash"] = hash(self.key)
        return h

    def describe(self) -> dict:
        """JSON-ready description (provenance)."""
        lat = self.lattice
        return {"lattice": lat.name, "dimension": self.dim, "sites": lat.n_sites,
                "primitive_vectors": [[x.text for x in r] for r in lat.lattice.vectors],
                "positions": [[str(x) for x in p] for p in lat.positions], "species": list(lat.species),
                "radii": [r.text for r in lat.radii], "masses": [m.text for m in lat.masses],
                **self.describe_path(), "bonds": len(self.bonds)}

    def __repr__(self):
        return f"BasisModel({self.label}; {self.n_sites} sites, {len(self.bonds)} bonds)"


def check_basis_model(model, name="model") -> BasisModel:
    """``model`` if it is a :class:`BasisModel`, else ParameterError."""
    if not isinstance(model, BasisModel):
        raise ParameterError(name, f"must be a yieldphonon BasisModel, got {type(model).__name__} {model!r:.60}")
    return model
