r"""Crystals with a basis: a Bravais cell and several particles in it (hcp, binary crystals).

A :class:`BasisLattice` is a :class:`~yieldphonon.model.lattices.Lattice` (the
cell's primitive vectors a_i, exact, in units of the spacing a) with n_s sites
at fractional positions f_s (exact fractions in [0, 1)), each of a species with
its radius (units d, an exact expression) and mass (units m). Site s in cell n
sits at

    x_s(n) = a (n_i + f_s,i) a_i     (crystal frame; the model rotates by Q and loads by F(gamma)).

Contacts between any pair of species: the pair (s, t) interacts with the
model's potential shifted to the pair's contact diameter d_st = r_s + r_t,

    phi_st(r) = phi(r - (d_st - d)),   cutoff r_c + d_st - d,

so that for a contact the gap is d_st - r (the generated kernels of phi are
used unchanged, at the gap); with every radius d/2 (the default) this is
the monodisperse crystal. ``contacts`` restricts which species pairs
interact (default: all). A built-in structure is scaled so that each touching
pair is at distance d_st in units of a: at spacing a = (1 - h) d every
contact overlaps by h d_st.

Built in (:data:`BASIS_LATTICES`):

``hcp``
    a_1 = (1, 0, 0), a_2 = (-1/2, sqrt3/2, 0), a_3 = (0, 0, c) with the ideal
    c = sqrt(8/3); sites at 0 and (1/3, 2/3, 1/2): 12 nearest neighbours at
    distance 1 (6 in the basal plane, 3 + 3 across), as fcc. Orientations in
    Miller-Bravais form (:mod:`yieldphonon.model.miller_bravais`).
``square-ab``
    the 2D binary crystal S1: a square lattice (a_1 = (1, 0), a_2 = (0, 1)) of
    large discs (radius 1/2, mass 1) with a small disc (radius (sqrt2 - 1)/2,
    mass (sqrt2 - 1)^2: the same areal density) at the centre (1/2, 1/2) of
    every square. See :data:`SQUARE_AB_WHY` for why it is stable with contacts only. Every site is
    an inversion centre, so on any affine path s(gamma) = 0 and there is no inner-elasticity correction.
``triangular-ab``
    the paper's triangular lattice of large discs (a_1 = (1, 0), a_2 = (1/2, sqrt3/2)) with a small
    disc (radius 1/sqrt3 - 1/2, mass (2/sqrt3 - 1)^2) touching the three large ones of every
    up-pointing triangle, at (1/3, 1/3). Rigid through its triangular net already; its small discs
    sit on sites without inversion (symmetry 3m), so they relax at first order in the shear: the 2D
    crystal with an internal strain.

Any Bravais lattice is a 1-site basis (:meth:`BasisLattice.from_bravais`).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from fractions import Fraction
from functools import cached_property

import numpy as np

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import Expr, evaluate, exact_surd, parse, surd_mul
from yieldphonon.model.lattices import LATTICES, Lattice, _exact_gram, get_lattice
from yieldphonon.model.values import read_only

__all__ = ["BASIS_LATTICES", "MAX_RADIUS", "MAX_SITES", "MIN_SEPARATION", "SQUARE_AB_WHY", "BasisLattice",
           "get_basis_lattice"]

MAX_SITES = 64
"""Most sites a basis may have."""
MAX_RADIUS = 1e3
"""Largest radius (units d) and mass (units m) accepted; the smallest is 1/MAX_RADIUS of it."""

SQUARE_AB_WHY = (
    "square-ab is rigid with central contact forces alone: each cell has 2 particles (4 degrees of freedom) and "
    "6 contacts (2 large-large along the square's edges, 4 large-small along its half-diagonals), a mean "
    "coordination z = 6 > 2d = 4 (hyperstatic; honeycomb has z = 3 and kagome z = 4 = 2d, floppy and marginal); "
    "the square net alone is floppy in shear, and the small disc at the centre of every square braces it "
    "(a square with its centre tied to all four corners is a rigid framework). Every contact overlaps by "
    "h d_st, and the forces on each disc cancel by its fourfold site symmetry, so the crystal is in equilibrium "
    "at rest with s = 0; tests/numeric/basis checks omega^2 > 0 over the zone at h = 0.05. Each site is an "
    "inversion centre, so the sublattices follow any affine strain (s = 0) and there is no internal relaxation.")


def _fraction(x, name, what):
    """An exact rational from an int, a Fraction, a finite float (its binary value) or a strict text ('1/3')."""
    if isinstance(x, (bool, np.bool_)):
        raise ParameterError(name, f"{what} must be a number, got {x!r}")
    if isinstance(x, (int, Fraction, np.integer)):
        return Fraction(x)
    if isinstance(x, (float, np.floating)):
        if not math.isfinite(x):
            raise ParameterError(name, f"{what} must be finite, got {x!r}")
        return Fraction(float(x))
    if isinstance(x, str):
        from yieldphonon.expressions import parse_number

        return parse_number(x, name)
    raise ParameterError(name, f"{what} must be a number or a fraction text ('1/3'), got {type(x).__name__}")


def _positive_expr(x, name, what) -> Expr:
    """A positive finite exact expression of moderate size (numbers or safe text such as ``"sqrt(2)/2 - 1/2"``)."""
    if isinstance(x, Expr):
        ex = x
    elif isinstance(x, (bool, np.bool_)) or not isinstance(x, (numbers.Real, str)):
        raise ParameterError(name, f"{what} must be a number or an expression text, got {x!r}"[:200])
    else:
        if isinstance(x, (float, np.floating)) and not math.isfinite(x):
            raise ParameterError(name, f"{what} must be finite, got {x!r}")
        ex = parse(repr(float(x)) if isinstance(x, (float, np.floating)) else str(x), (), name=name)
    v = evaluate(ex, name=name)
    if not (math.isfinite(v) and 1 / MAX_RADIUS <= v <= MAX_RADIUS):
        raise ParameterError(name, f"{what} must be in [{1 / MAX_RADIUS:g}, {MAX_RADIUS:g}], got {ex.text} = {v:g}")
    return ex


@dataclass(frozen=True)
class BasisLattice:
    """A Bravais cell with ``n_sites`` particles.

    Attributes
    ----------
    name : str
    lattice : Lattice
        The cell: primitive vectors a_i (rows, exact), units of the spacing a.
    positions : tuple of tuple of Fraction, shape (n_sites, dim)
        Fractional coordinates f_s of the sites in [0, 1).
    species : tuple of int, shape (n_sites,)
        The species of each site (indices into ``radii``, ``masses``).
    radii : tuple of Expr, shape (n_species,)
        Radii, units d (the contact diameter of a pair is r_s + r_t).
    masses : tuple of Expr, shape (n_species,)
        Masses, units m.
    contacts : frozenset of (int, int) or None
        The species pairs (s <= t) that interact; None: all.
    hexagonal : bool
        Orientations are Miller-Bravais [uvtw] (hcp).
    """

    name: str
    lattice: Lattice
    positions: tuple
    species: tuple
    radii: tuple
    masses: tuple
    contacts: frozenset | None = None
    hexagonal: bool = False
    description: str = field(default="", compare=False)

    # ------------------------------------------------------------------ build
    @classmethod
    def build(cls, lattice, positions, species=None, radii=None, masses=None, contacts=None, name="custom",
              hexagonal=False, description="") -> BasisLattice:
        """A basis lattice from a cell and site positions, validated.

        Parameters
        ----------
        lattice : Lattice, str or array_like
            A :class:`Lattice`, the name of a built-in Bravais lattice, or primitive
            vectors (rows; numbers or exact texts such as ``"sqrt(3)/2"``), units of a,
            used as given (not reduced or rescaled: the positions refer to them).
        positions : array_like, shape (n_sites, dim)
            Fractional coordinates (numbers or fraction texts ``"1/3"``; taken modulo 1).
        species : sequence of int, optional
            Species of each site (default: all 0).
        radii, masses : sequence, optional
            Per species, numbers or exact expression texts (default radius 1/2, mass 1).
        contacts : iterable of (int, int), optional
            Interacting species pairs (default all).

        Raises
        ------
        ParameterError
            Wrong shapes, non-finite or out-of-range values, two sites at the same
            position, unknown species, a non-interacting crystal.
        """
        lat = _cell(lattice)
        dim = lat.dim
        try:
            rows = [list(p) for p in positions]
        except TypeError:
            raise ParameterError("positions", f"must be a list of {dim}-vectors, got {positions!r}"[:200]) from None
        if not 1 <= len(rows) <= MAX_SITES:
            raise ParameterError("positions", f"a basis has 1 to {MAX_SITES} sites, got {len(rows)}")
        if any(len(r) != dim for r in rows):
            raise ParameterError("positions", f"each site is {dim} fractional coordinates (the cell is {dim}D), got "
                                              f"lengths {[len(r) for r in rows]}")
        fr = []
        for r in rows:
            f = tuple(_fraction(x, "positions", "a fractional coordinate") for x in r)
            if any(abs(x) > 1000 for x in f):
                raise ParameterError("positions", f"fractional coordinates must be of moderate size, got {r!r}")
            fr.append(tuple(x - math.floor(x) for x in f))
        if len(set(fr)) != len(fr):
            dup = [p for p in fr if fr.count(p) > 1][0]
            raise ParameterError("positions", f"two sites at the same position {tuple(str(x) for x in dup)} "
                                              f"(modulo the cell): overlapping particles")
        n = len(fr)
        _check_apart(lat, fr)
        sp = tuple(0 for _ in range(n)) if species is None else tuple(species)
        if len(sp) != n or not all(isinstance(x, (int, np.integer)) and not isinstance(x, bool) and x >= 0 for x in sp):
            raise ParameterError("species", f"must be {n} non-negative integers (one per site), got {species!r}")
        sp = tuple(int(x) for x in sp)
        ns = max(sp) + 1
        rad = ("1/2",) * ns if radii is None else tuple(radii)
        mas = ("1",) * ns if masses is None else tuple(masses)
        if len(rad) != ns or len(mas) != ns:
            raise ParameterError("radii", f"radii and masses are one per species ({ns}), got {len(rad)} and "
                                          f"{len(mas)}")
        rad = tuple(_positive_expr(r, "radii", "a radius") for r in rad)
        mas = tuple(_positive_expr(m, "masses", "a mass") for m in mas)
        if contacts is not None:
            try:
                pairs = {tuple(sorted((int(a), int(b)))) for a, b in contacts}
            except (TypeError, ValueError):
                raise ParameterError("contacts", f"must be pairs of species indices, got {contacts!r}"[:200]) from None
            if not pairs or any(not 0 <= a < ns or not 0 <= b < ns for a, b in pairs):
                raise ParameterError("contacts", f"must be a non-empty set of pairs of species in 0..{ns - 1}, got "
                                                 f"{sorted(pairs)}")
            contacts = frozenset(pairs)
        return cls(name=name, lattice=lat, positions=tuple(fr), species=sp, radii=rad, masses=mas, contacts=contacts,
                   hexagonal=hexagonal, description=description)

    @classmethod
    def from_bravais(cls, lattice) -> BasisLattice:
        """A Bravais lattice (a :class:`Lattice` or a built-in name) as a 1-site basis at the origin."""
        lat = get_lattice(lattice)
        return cls.build(lat, [[0] * lat.dim], name=lat.name)

    # ------------------------------------------------------------------ derived
    @property
    def dim(self) -> int:
        return self.lattice.dim

    @property
    def n_sites(self) -> int:
        return len(self.positions)

    @property
    def n_species(self) -> int:
        return len(self.radii)

    @cached_property
    def key(self) -> tuple:
        """The identity: the cell's key and the exact sites, species, radii, masses and contacts."""
        return (self.name, self.lattice.key, self.positions, self.species, tuple(r.node for r in self.radii),
                tuple(m.node for m in self.masses), None if self.contacts is None else tuple(sorted(self.contacts)),
                self.hexagonal)

    def __hash__(self):
        return hash(self.key)

    def __eq__(self, other):
        return isinstance(other, BasisLattice) and self.key == other.key

    @cached_property
    def primitive(self) -> np.ndarray:
        """a_i (rows), shape (dim, dim), crystal frame, units of a."""
        return self.lattice.primitive

    @cached_property
    def fractional(self) -> np.ndarray:
        """f_s, shape (n_sites, dim)."""
        return read_only(np.array([[float(x) for x in p] for p in self.positions]))

    @cached_property
    def cartesian(self) -> np.ndarray:
        """f_s,i a_i, shape (n_sites, dim), crystal frame, units of a."""
        return read_only(self.fractional @ self.primitive)

    @cached_property
    def site_masses(self) -> np.ndarray:
        """The mass of each site, shape (n_sites,), units m."""
        return read_only(np.array([evaluate(self.masses[s]) for s in self.species]))

    def interacts(self, s, t) -> bool:
        """Whether species ``s`` and ``t`` interact."""
        return self.contacts is None or tuple(sorted((s, t))) in self.contacts

    def diameter(self, s, t) -> float:
        """The contact diameter d_st = r_s + r_t of two species, units d."""
        return evaluate(self.radii[s]) + evaluate(self.radii[t])

    def diameter2_exact(self, s, t):
        """d_st^2 as a Fraction where it is rational (radii exact surds whose sum squares to a rational), else None."""
        a, b = exact_surd(self.radii[s]), exact_surd(self.radii[t])
        if a is None or b is None:
            return None
        tot = dict(a)
        for m, c in b.items():
            tot[m] = tot.get(m, Fraction(0)) + c
        sq = surd_mul({m: c for m, c in tot.items() if c != 0}, {m: c for m, c in tot.items() if c != 0})
        if sq is None or any(m != 1 for m in sq):
            return None
        return sq.get(1, Fraction(0))


MIN_SEPARATION = 1e-6
"""Closest two sites may be (units of the spacing, periodic images included)."""


def _check_apart(lat, fr):
    """ParameterError if two sites (or a site and another's periodic image) are closer than MIN_SEPARATION."""
    import itertools

    A = lat.primitive
    f = np.array([[float(x) for x in p] for p in fr])
    images = np.array(list(itertools.product((-1, 0, 1), repeat=lat.dim)), dtype=float)
    for i in range(len(fr)):
        for j in range(i + 1, len(fr)):
            dist = np.linalg.norm((f[j] - f[i] + images) @ A, axis=1).min()
            if dist < MIN_SEPARATION:
                raise ParameterError("positions", f"sites {i} and {j} overlap (distance {dist:.3g} in units of the "
                                                  f"spacing, modulo the cell; at least {MIN_SEPARATION:g})")


def _cell(lattice) -> Lattice:
    """The cell as a :class:`Lattice`: itself, a built-in name, or vectors taken as given (exact where they are)."""
    if isinstance(lattice, Lattice):
        return lattice
    if isinstance(lattice, str):
        if lattice in LATTICES:
            return LATTICES[lattice]
        raise ParameterError("lattice", f"unknown cell {lattice!r}; give a Bravais name ({', '.join(LATTICES)}) or "
                                        f"primitive vectors")
    try:
        rows = [list(r) for r in lattice]
    except TypeError:
        rows = None
    if rows is None or len(rows) not in (2, 3) or any(len(r) != len(rows) for r in rows):
        raise ParameterError("lattice", f"primitive vectors must be a 2 x 2 or 3 x 3 array, got {lattice!r}"[:200])
    ex = []
    for r in rows:
        row = []
        for x in r:
            if isinstance(x, (bool, np.bool_)) or not isinstance(x, (numbers.Real, str)):
                raise ParameterError("lattice", f"primitive vector entries are numbers or exact texts, got {x!r}")
            if isinstance(x, (float, np.floating)) and not math.isfinite(x):
                raise ParameterError("lattice", "primitive vectors must be finite")
            row.append(parse(repr(float(x)) if isinstance(x, (float, np.floating)) else str(x), (), name="lattice"))
        ex.append(tuple(row))
    A = np.array([[evaluate(x, name="lattice") for x in r] for r in ex])
    scale = float(np.max(np.abs(A)))
    if not (np.all(np.isfinite(A)) and 1e-6 < scale < 1e6):
        raise ParameterError("lattice", "primitive vectors must be finite and of moderate size (units of the spacing)")
    if abs(np.linalg.det(A / scale)) <= 1e-12:
        raise ParameterError("lattice", "primitive vectors must be linearly independent")
    if np.linalg.det(A) < 0:
        raise ParameterError("lattice", "primitive vectors must be right-handed (det > 0)")
    surds = [[exact_surd(x) for x in r] for r in ex]
    g = _exact_gram(surds) if all(v is not None for r in surds for v in r) else None
    return Lattice(name="cell", vectors=tuple(ex), gram=None if g is None else tuple(tuple(r) for r in g))


_HEX_CELL = Lattice(name="hexagonal-ideal",
                    vectors=tuple(tuple(parse(x) for x in r) for r in
                                  [["1", "0", "0"], ["-1/2", "sqrt(3)/2", "0"], ["0", "0", "2*sqrt(6)/3"]]),
                    gram=tuple(tuple(Fraction(x) for x in r) for r in [["1", "-1/2", "0"], ["-1/2", "1", "0"],
                                                                        ["0", "0", "8/3"]]))

BASIS_LATTICES = {
    "hcp": BasisLattice.build(_HEX_CELL, [[0, 0, 0], ["1/3", "2/3", "1/2"]], name="hcp", hexagonal=True,
                              description="hexagonal close-packed, ideal c/a = sqrt(8/3), 12 nearest neighbours"),
    "square-ab": BasisLattice.build("square", [[0, 0], ["1/2", "1/2"]], species=[0, 1],
                                    radii=["1/2", "sqrt(2)/2 - 1/2"], masses=["1", "(sqrt(2) - 1)**2"],
                                    name="square-ab",
                                    description="2D binary S1: large discs on a square lattice, a small one "
                                                "(size ratio sqrt2 - 1) at each square's centre; 6 contacts per cell"),
    "triangular-ab": BasisLattice.build("triangular", [[0, 0], ["1/3", "1/3"]], species=[0, 1],
                                        radii=["1/2", "1/sqrt(3) - 1/2"], masses=["1", "(2/sqrt(3) - 1)**2"],
                                        name="triangular-ab",
                                        description="2D binary: the triangular lattice of large discs with a small "
                                                    "one in every up-pointing triangle (no inversion at its site)"),
}


def get_basis_lattice(spec) -> BasisLattice:
    """A :class:`BasisLattice` from a built-in name (``hcp``, ``square-ab``, ``triangular-ab``), a Bravais name or :class:`Lattice`
    (a 1-site basis), or itself."""
    if isinstance(spec, BasisLattice):
        return spec
    if isinstance(spec, str) and spec in BASIS_LATTICES:
        return BASIS_LATTICES[spec]
    if isinstance(spec, Lattice) or (isinstance(spec, str) and spec in LATTICES):
        return BasisLattice.from_bravais(spec)
    if isinstance(spec, str):
        raise ParameterError("lattice", f"unknown lattice {spec!r}; valid: {', '.join([*BASIS_LATTICES, *LATTICES])}")
    raise ParameterError("lattice", "a basis lattice is a name or a BasisLattice (build one with BasisLattice.build)")
