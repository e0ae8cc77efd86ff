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

from functools import cached_property

import numpy as np

from yieldphonon.errors import ParameterError, check_finite
from yieldphonon.model.bonds import BondSet, enumerate_bonds
from yieldphonon.model.lattices import Lattice, get_lattice
from yieldphonon.model.loading import Loading, parse_loading
from yieldphonon.model.orientation import Orientation, parse_orientation
from yieldphonon.model.potentials import Potential, get_potential

__all__ = ["Model", "GAMMA_MAX", "H_MIN"]

GAMMA_MAX = 0.6
"""Default |gamma| range of a model (bonds are enumerated over it; strains beyond are refused)."""
H_MIN = 1e-12
"""Smallest overlap h accepted for contacts."""


class Model:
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
        Overlap: spacing (1 - h) d. Required for contacts unless ``spacing``. A
        decimal string (``"1e-4"``) is exact on the 50-digit mpmath path.
    spacing : float, optional
        Nearest-neighbour distance (units d), instead of ``h``.
    orientation : optional
        2D: degrees; 3D: ``"x=[1-10],y=[111]"``; default crystal axes = lab axes.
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
        if h is not None and spacing is not None:
            raise ParameterError("h", "give h or spacing, not both")
        if h is not None:
            h_exact = h  # a decimal string keeps all its digits on the mpmath path
            if isinstance(h, str):
                from yieldphonon.expressions import parse_number

                h = float(parse_number(h, "h"))
            h = float(check_finite("h", h))
            if pot.is_contact:
                if not H_MIN <= h < 1:
                    raise ParameterError("h", f"must be in [{H_MIN:g}, 1) for the contact potential {pot.name}, got {h!r}")
            elif not h < 1:
                raise ParameterError("h", f"must be < 1 (spacing (1 - h) d > 0), got {h!r}")
            a = 1.0 - h
            deficit = h if abs(rc - 1.0) == 0 else rc - a
            self.spacing_source = ("h", h_exact if isinstance(h_exact, str) else h)
        elif spacing is not None:
            a = float(check_finite("spacing", spacing))
            if not a > 0:
                raise ParameterError("spacing", f"must be > 0, got {spacing!r}")
            h = 1.0 - a
            deficit = rc - a
            self.spacing_source = ("spacing", a)
        else:
            if "h" in pot.spacing.names:
                raise ParameterError("h", f"is required for the contact potential {pot.name} (0 < h < 1)")
            a = pot.spacing_value()
            h = 1.0 - a
            deficit = rc - a
            self.spacing_source = ("default", pot.spacing)
        self.h = float(h)
        self.spacing = float(a)
        self.deficit = float(deficit)
        self.bonds: BondSet = enumerate_bonds(self.lattice, self.orientation.Q, self.loading.G, a, rc, gmax)
        if not np.any(self.bonds.norm_minus_one == 0) and pot.is_contact:
            raise ParameterError("lattice", "no nearest-neighbour bond found")

    # ----------------------------------------------------------------- derived
    @property
    def dim(self) -> int:
        return self.lattice.dim

    @property
    def sense(self) -> int:
        return self.loading.sense

    @cached_property
    def kernel(self):
        """The pair kernels of the potential (a generated module; user potentials must be compiled)."""
        from yieldphonon.model.kernels import pair_kernel

        return pair_kernel(self.potential)

    @cached_property
    def cell_volume(self) -> float:
        """Volume (area in 2D) per particle, units d^dim (independent of gamma for det F = 1)."""
        return float(abs(np.linalg.det(self.lattice.primitive)) * self.spacing**self.dim)

    def primitive_vectors(self, gamma=0.0) -> np.ndarray:
        """Lab-frame primitive vectors s_i = a F(gamma) Q a_i (rows), shape (dim, dim), units d."""
        F = self.loading.F(self.check_gamma(gamma))
        return self.spacing * (self.lattice.primitive @ self.orientation.Q.T) @ F.T

    def reciprocal_vectors(self, gamma=0.0) -> np.ndarray:
        """b_i (rows) with b_i . s_j = 2 pi delta_ij, shape (dim, dim), units 1/d."""
        return 2 * np.pi * np.linalg.inv(self.primitive_vectors(gamma)).T

    def check_gamma(self, gamma, name="gamma"):
        """``gamma`` (scalar or array) if finite and within the model's strain range, else ParameterError."""
        check_finite(name, gamma)
        g = np.asarray(gamma, dtype=float)
        if np.any(np.abs(g) > self.gamma_max * (1 + 1e-12)):
            raise ParameterError(name, f"must satisfy |gamma| <= {self.gamma_max:g} (the model's strain range; "
                                       f"raise gamma_max), got {gamma!r}")
        return gamma

    def with_(self, **changes) -> "Model":
        """A copy with some specs changed (``h=``, ``sense=``, ``orientation=`` ...)."""
        spec = self.spec()
        if "spacing" in changes:
            spec.pop("h", None)
        if "h" in changes:
            spec.pop("spacing", None)
        spec.update(changes)
        return Model(**spec)

    def spec(self) -> dict:
        """The keyword arguments that rebuild this model."""
        out = {"lattice": self.lattice, "potential": self.potential, "orientation": self.orientation,
               "loading": self.loading, "sense": self.loading.sense_name, "gamma_max": self.gamma_max}
        if self.potential.is_contact:
            out["h"] = self.h
        else:
            out["spacing"] = self.spacing
        return out

    @cached_property
    def key(self) -> tuple:
        """A hashable identity (caches)."""
        lat = (self.lattice.name, tuple(tuple(x.text for x in r) for r in self.lattice.vectors))
        # how the spacing was given matters on the mpmath path: h = 0.05 (a binary float) and h = "0.05" (the
        # decimal, exactly) are different crystals at 20 digits
        kind, val = self.spacing_source
        source = (kind, type(val).__name__, repr(val) if isinstance(val, (str, float)) else str(val))
        return (lat, self.potential.definition(), self.h, self.spacing, source, self.orientation.label,
                tuple(tuple(x.text for x in r) for r in self.loading.G_exact), self.loading.sense, self.gamma_max)

    def __eq__(self, other):
        return isinstance(other, Model) and self.key == other.key

    def __hash__(self):
        return hash(self.key)

    def describe(self) -> dict:
        """JSON-ready description of the model (provenance of every output)."""
        return {
            "lattice": self.lattice.name, "dimension": self.dim,
            "primitive_vectors": [[x.text for x in r] for r in self.lattice.vectors],
            "potential": self.potential.describe(),
            "h": self.h if self.potential.is_contact else None, "spacing": self.spacing,
            "orientation": self.orientation.label,
            "loading": {"name": self.loading.name, "G": [[x.text for x in r] for r in self.loading.G_exact],
                        "sense": self.loading.sense_name},
            "bond_pairs": len(self.bonds), "gamma_max": self.gamma_max,
            "units": "d = m = kappa = 1; k includes 2 pi",
        }

    @property
    def label(self) -> str:
        """Short human-readable description."""
        hs = f"h = {self.h:g}" if self.potential.is_contact else f"spacing {self.spacing:.6g}"
        ori = "" if self.orientation.label == "default" else f", {self.orientation.label}"
        sense = "" if self.loading.sense > 0 else ", negative sense"
        load = "" if self.loading.name == "simple-shear" else f", {self.loading.name}"
        return f"{self.lattice.name} {self.potential.name} ({hs}{ori}{load}{sense})"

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
