"""The model: crystal, orientation, potential, spacing and loading, resolved once.

A :class:`Model` is the one input of every computation. It is built from
specs (names, numbers, Miller text) or objects, validates them, enumerates
its :class:`~yieldphonon.model.bonds.BondSet` once and carries the kernels
of its potential (:attr:`Model.kernel`). Everything downstream (symbolic
builders, numeric spectra and yield strains, DEM, scenes, CLI) reads the
physics from the model's bonds.

Units d = m = kappa = 1. The spacing is the nearest-neighbour distance at
gamma = 0: ``(1 - h) d`` for contacts (overlap h), the potential's default
otherwise (WCA and lj: 2^{1/6} d - d/10), or ``spacing=`` given.
"""

from __future__ import annotations

from functools import cached_property, lru_cache
from typing import Any, TypeVar

import numpy as np

from yieldphonon.errors import H_MIN, ParameterError, check_finite
from yieldphonon.model.bonds import BondSet, enumerate_bonds
from yieldphonon.model.lattices import Lattice, get_lattice
from yieldphonon.model.loading import Loading, parse_loading
from yieldphonon.model.orientation import Orientation, parse_orientation
from yieldphonon.model.potentials import Potential, get_potential
from yieldphonon.model.spacing import Spacing
from yieldphonon.model.validity import check_potential
from yieldphonon.model.values import key_hash

__all__ = ["CrystalPath", "Model", "GAMMA_MAX", "H_MIN", "PAPER_H", "FCC_ORIENTATIONS", "paper_model", "check_model"]

GAMMA_MAX = 0.6
"""Default |gamma| range of a model (bonds are enumerated over it; strains beyond are refused)."""
PAPER_H = 0.05
"""The paper's overlap."""
FCC_ORIENTATIONS = ("x=[1-10],y=[111]", "x=[11-2],y=[111]", "x=[1-10],y=[11-2]", "x=[100],y=[011]")
"""The README's fcc orientations: (111) sheared along [1-10] (A) and [11-2] (B), (11-2) along [1-10], the cube
axes."""


_P = TypeVar("_P", bound="CrystalPath")


@lru_cache(maxsize=64)
def _builtin_kernel(potential):
    """The pair kernels of a built-in potential (one per potential and parameters: shared by every model of a map)."""
    from yieldphonon.model.kernels import pair_kernel

    return pair_kernel(potential)


class CrystalPath:
    """What a crystal on a loading path has, with one particle per cell (:class:`Model`) or several
    (:class:`~yieldphonon.model.BasisModel`): its cell, the strain range, copies with changed specs, the label.

    Subclasses set ``lattice`` (with ``dim``, ``name`` and ``primitive``), ``potential``, ``orientation``,
    ``loading``, ``spacing_source``, ``h``, ``spacing`` and ``gamma_max``.
    """

    lattice: Any
    potential: Potential
    orientation: Orientation
    loading: Loading
    spacing_source: Spacing
    h: Any
    spacing: float
    gamma_max: float

    @property
    def dim(self) -> int:
        return self.lattice.dim

    @property
    def sense(self) -> int:
        return self.loading.sense

    @cached_property
    def kernel(self):
        """The pair kernels of the potential (a generated module; user potentials must be compiled, and are checked)."""
        pot = self.potential
        if pot.kernel != "user":
            return _builtin_kernel(pot)
        from yieldphonon.model.kernels import pair_kernel
        from yieldphonon.model.validity import check_kernel

        kernel = pair_kernel(pot)
        check_kernel(pot, kernel)  # finite where the energy was proved finite
        return kernel

    @cached_property
    def cell_volume(self) -> float:
        """Volume (area in 2D) of the primitive cell at gamma = 0 (per particle for a Bravais lattice), units d^dim;
        under load use :meth:`volume`."""
        return float(abs(np.linalg.det(self.lattice.primitive)) * self.spacing**self.dim)

    def volume(self, gamma=0.0):
        """Volume (area in 2D) of the deformed primitive cell, V(gamma) = V(0) |det F(gamma)|, units d^dim.

        The one place every volume-dependent quantity (stress, elastic constants,
        the VDOS prefactor) takes its volume from. With the affine loadings
        F = I + gamma G, det F = 1 for simple shear and 1 - gamma^2 for the
        package's (linear) pure shear. A float for a scalar ``gamma``, else an
        array of its shape.
        """
        g = np.asarray(self.check_gamma(gamma), dtype=float)
        v = self.cell_volume * np.abs(np.linalg.det(self.loading.F(g)))
        return float(v) if v.ndim == 0 else v

    def primitive_vectors(self, gamma=0.0) -> np.ndarray:
        """Lab-frame primitive vectors s_i = a F(gamma) Q a_i (rows), shape (dim, dim), units d."""
        F = self.loading.F(self.check_gamma(gamma))
        return self.spacing * (self.lattice.primitive @ self.orientation.Q.T) @ F.T

    def reciprocal_vectors(self, gamma=0.0) -> np.ndarray:
        """b_i (rows) with b_i . s_j = 2 pi delta_ij, shape (dim, dim), units 1/d."""
        return reciprocal_rows(self.primitive_vectors(gamma))

    def check_gamma(self, gamma, name="gamma"):
        """``gamma`` (scalar or array) if finite and within the model's strain range, else ParameterError."""
        check_finite(name, gamma)
        g = np.asarray(gamma, dtype=float)
        if np.any(np.abs(g) > self.gamma_max * (1 + 1e-12)):
            raise ParameterError(name, f"must satisfy |gamma| <= {self.gamma_max:g} (the model's strain range; "
                                       f"raise gamma_max), got {gamma!r}")
        return gamma

    def with_(self: _P, **changes) -> _P:
        """A copy with some specs changed (``h=``, ``sense=``, ``orientation=`` ...)."""
        spec = self.spec()
        if "spacing" in changes:
            spec.pop("h", None)
        if "h" in changes:
            spec.pop("spacing", None)
        spec.update(changes)
        return type(self)(**spec)

    def spec(self) -> dict:
        """The keyword arguments that rebuild this model."""
        out = {"lattice": self.lattice, "potential": self.potential, "orientation": self.orientation,
               "loading": self.loading, "sense": self.loading.sense_name, "gamma_max": self.gamma_max}
        out.update(self.spacing_source.spec())  # as given (a decimal string stays one)
        return out

    @property
    def label(self) -> str:
        """Short human-readable description."""
        hs = f"h = {self.h:g}" if self.potential.is_contact else f"spacing {self.spacing:.6g}"
        ori = "" if self.orientation.label == "default" else f", {self.orientation.label}"
        sense = "" if self.loading.sense > 0 else ", negative sense"
        load = "" if self.loading.name == "simple-shear" else f", {self.loading.name}"
        return f"{self.lattice.name} {self.potential.name} ({hs}{ori}{load}{sense})"

    def describe_path(self) -> dict:
        """The potential, spacing, orientation, loading and strain range as JSON-ready data (provenance)."""
        return {"potential": self.potential.describe(),
                "h": self.h if self.potential.is_contact else None, "spacing": self.spacing,
                "orientation": self.orientation.label,
                "loading": {"name": self.loading.name, "G": [[x.text for x in r] for r in self.loading.G_exact],
                            "sense": self.loading.sense_name},
                "gamma_max": self.gamma_max, "units": "d = m = kappa = 1; k includes 2 pi"}


class Model(CrystalPath):
    """A crystal of identical particles with a pair potential, under a loading path.

    Parameters
    ----------
    lattice : str or Lattice or array_like
        ``triangular`` (default), ``square``, ``sc``, ``bcc``, ``fcc``, or
        primitive vectors (rows).
    potential : str or Potential
        ``hertz`` (default), ``hooke``, ``wca``, ``powerlaw:ALPHA``, ``lj:RC``,
        a TOML file, or a :class:`~yieldphonon.model.potentials.Potential`.
    h : float or str, optional
        Overlap of a contact: spacing (1 - h) d, 1e-12 <= h < 1. Required for
        contacts unless ``spacing``; refused for other potentials (unless their
        default spacing is written in h). A decimal string (``"1e-4"``) is exact
        on the 50-digit mpmath path.
    spacing : float, optional
        Nearest-neighbour distance (units d), instead of ``h``; for a contact it
        is h = 1 - spacing, with the same bounds.
    orientation : optional
        2D: degrees; 3D: ``"x=[1-10],y=[111]"`` (``"x=[1,10,1],y=[1,1,-11]"``
        beyond one digit); either: a shear system ``{"normal": n, "direction": s}``
        (crystal frame, floats) or a rotation matrix; default crystal axes = lab
        axes (:func:`~yieldphonon.model.orientation.parse_orientation`).
    loading : optional
        ``simple-shear`` (default), ``pure-shear`` or a matrix G (F = I + gamma G).
    sense : {"positive", "negative"}
        Direction of loading; yield strains are signed.
    gamma_max : float
        |gamma| range of the path (bonds are enumerated over it).

    Examples
    --------
    >>> m = Model("triangular", "hertz", h=0.05)
    >>> len(m.bonds), m.dim
    (3, 2)
    >>> Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]").bonds.n.shape
    (6, 3)
    """

    def __init__(self, lattice="triangular", potential="hertz", h=None, *, spacing=None, orientation=None,
                 loading="simple-shear", sense="positive", gamma_max=GAMMA_MAX):
        self.lattice: Lattice = get_lattice(lattice)
        self.potential: Potential = get_potential(potential)
        dim = self.lattice.dim
        self.orientation: Orientation = parse_orientation(orientation, dim)
        self.loading: Loading = parse_loading(loading, dim, sense)
        gmax = float(check_finite("gamma_max", gamma_max))
        if not 0 < gmax <= 2:
            raise ParameterError("gamma_max", f"must be in (0, 2], got {gamma_max!r}")
        self.gamma_max = gmax
        pot = self.potential
        rc = pot.cutoff_value
        self.spacing_source: Spacing = Spacing.resolve(pot, h, spacing)
        self.h = self.spacing_source.h
        self.spacing = a = self.spacing_source.a
        self.deficit = self.spacing_source.deficit
        src = {"h": "h", "spacing": "spacing"}.get(self.spacing_source.given, "potential")
        try:
            self.bonds: BondSet = enumerate_bonds(self.lattice, self.orientation.Q, self.loading.G, a, rc, gmax)
        except ParameterError as exc:
            raise (exc.renamed(src) if exc.name in ("spacing", "potential") else exc) from None
        if not (self.bonds.norm_minus_one == 0).any() and pot.is_contact:
            raise ParameterError("lattice", "no nearest-neighbour bond found")
        check_potential(self)
        if pot.kernel == "user":  # its kernels, from this process, the cache or the code generator (once)
            from yieldphonon.model.kernels import pair_kernel

            pair_kernel(pot)
        object.__setattr__(self, "_frozen", True)

    def __setattr__(self, name, value):
        if self.__dict__.get("_frozen"):
            raise AttributeError(f"a Model is immutable (it is a value: equality, hash and the caches depend on "
                                 f"it); build another with model.with_({name}=...)")
        object.__setattr__(self, name, value)

    def __delattr__(self, name):
        if self.__dict__.get("_frozen"):
            raise AttributeError("a Model is immutable")
        object.__delattr__(self, name)

    # ----------------------------------------------------------------- derived
    @cached_property
    def key(self) -> tuple:
        """The identity (equality, hash, caches): exact data only, never a display label.

        The lattice's exact vectors, the potential's definition, the spacing as
        floats and how it was given (h = 0.05, a binary float, and h = "0.05", the
        decimal, are different crystals at 20 digits), the exact orientation
        matrix, the exact loading G and sense, and gamma_max.
        """
        pot = self.potential
        return (self.lattice.key, (pot.definition(), pot.kernel, pot.params), self.h, self.spacing,
                self.spacing_source.key, self.orientation.key, self.loading.key, self.gamma_max)

    def __eq__(self, other):
        return isinstance(other, Model) and self.key == other.key

    def __hash__(self):
        h = self.__dict__.get("_hash")
        if h is None:  # the key is exact data of an immutable model: hash it once (the caches ask every call)
            k = self.key  # its exact parts (Fractions hash slowly) by the hash their shared objects keep: equal keys,
            h = self.__dict__["_hash"] = hash((key_hash(self.lattice), k[1], k[2], k[3], k[4],  # equal hashes
                                               key_hash(self.orientation), key_hash(self.loading), k[7]))
        return h

    def describe(self) -> dict:
        """JSON-ready description of the model (provenance of every output)."""
        return {"lattice": self.lattice.name, "dimension": self.dim,
                "primitive_vectors": [[x.text for x in r] for r in self.lattice.vectors],
                **self.describe_path(), "bond_pairs": len(self.bonds)}

    def __repr__(self):
        return f"Model({self.label}; {len(self.bonds)} bond pairs)"

    @property
    def is_paper_family(self) -> bool:
        """Triangular, pure power-law contact, simple shear, a bond along the lab x axis (the h-series apply).

        The crystal may be turned by any multiple of 60 degrees (the same crystal)
        and loaded in either sense (the mirror image).
        """
        ang = self.orientation.angle
        return (self.lattice.name == "triangular" and self.potential.power_law and self.potential.is_contact
                and self.loading.name == "simple-shear" and ang is not None and ang % 60 == 0)


@lru_cache(maxsize=32)
def paper_model(h=PAPER_H) -> Model:
    """The paper's crystal: triangular, a bond along lab x, Hertz, simple shear, overlap ``h`` (cached)."""
    return Model("triangular", "hertz", h=h)


def check_model(model, name="model") -> Model:
    """``model`` if it is a :class:`Model`, else ParameterError (a string, a dict ... is refused by name)."""
    if not isinstance(model, Model):
        raise ParameterError(name, f"must be a yieldphonon.Model, got {type(model).__name__} {model!r:.60}")
    return model


def reciprocal_rows(P) -> np.ndarray:
    """The reciprocal vectors b_i (rows) of the cell vectors ``P`` (rows s_j): b_i . s_j = 2 pi delta_ij."""
    return 2 * np.pi * np.linalg.inv(P).T
