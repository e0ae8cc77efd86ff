r"""The ASE bridge: the sheared crystal as an :class:`ase.Atoms`, and a model from an ASE cell.

:func:`to_ase` writes a model's Bravais crystal at a strain as ``ase.Atoms`` (every particle of a block of
primitive cells, periodic), for ASE's tools: viewers, ``ase.io.write`` to any format, neighbour lists,
symmetry through spglib. :func:`lattice_from_ase` and :func:`model_from_ase` read a one-atom periodic cell
(``ase.build.bulk("Cu", "fcc", a=3.6)``, a 2D slab from ``ase.build.fcc111("Cu", (1, 1, 1), vacuum=10)``)
into a :class:`~yieldphonon.model.Lattice` and a :class:`~yieldphonon.model.Model`, and a cell of several
atoms (``ase.build.bulk("Mg", "hcp", ...)``, a binary cell with ``radii``) into a
:class:`~yieldphonon.model.BasisLattice` and :class:`~yieldphonon.model.BasisModel`. ASE is an optional
dependency (``pip install 'yieldphonon[interop]'``), imported only when a bridge is used.

Conventions
-----------
Units
    :func:`to_ase` writes lengths in d, the particle diameter (ASE reads them as angstrom), masses m = 1;
    every atom is ``H`` (as the phonopy bridge), the species carries no physics here. :func:`lattice_from_ase`
    keeps only the shape of the cell: its vectors are rescaled so that the nearest-neighbour distance is 1,
    and the model's spacing comes from ``h`` or ``spacing`` as for any :class:`Model` (the ASE lengths, in
    whatever unit, are not used: a Cu cell in angstrom and the same cell in d give the same lattice).
Frames (the one choice to know)
    The lattice read from ASE is kept in ASE's Cartesian frame: :meth:`Lattice.custom` reduces the basis by
    integer operations and rescales it, and never rotates it. Its crystal frame *is* ASE's frame, so
    ``orientation=None`` (the default of :func:`model_from_ase`) makes the model's lab frame ASE's, and the
    simple shear x -> x + gamma y runs along ASE's x on the planes normal to ASE's y. Any other orientation
    turns the crystal from ASE's frame, lab = Q @ ase (:func:`~yieldphonon.model.orientation.parse_orientation`
    forms); Miller text such as ``"x=[1-10],y=[111]"`` names directions in ASE's Cartesian axes, which for
    ``ase.build.bulk``'s sc, bcc and fcc are the cube axes, so it means what it means for the built-in
    lattices. A left-handed ASE cell is read as the same lattice with its last vector reversed.
2D models
    A slab in the xy plane: :func:`to_ase` writes the in-plane cell (s_1, 0), (s_2, 0), a third vector
    (0, 0, c) with c = max(:data:`~yieldphonon.interop.phonopy_bridge.SLAB_HEIGHT`, 2 r_c) (no image along z
    within the potential's cutoff r_c), every atom at z = 0, ``pbc = (True, True, False)``.
    :func:`lattice_from_ase` accepts exactly that: ``pbc = (True, True, False)``, the two periodic vectors in
    the xy plane (z components below :data:`PLANE_TOL` of their length), the third zero or along z.

A cell of several atoms keeps ASE's frame too (its cell reduced by integer operations), one species per
chemical symbol, ASE's masses relative to the first species, and is rescaled so that its tightest pair
touches at unit spacing; :func:`to_ase` of a basis model writes every site at its relaxed shift. Not (yet): a
cell periodic along fewer than two axes.
"""

from __future__ import annotations

import math

import numpy as np

from yieldphonon.errors import ParameterError, check_int, check_real
from yieldphonon.interop.phonopy_bridge import SLAB_HEIGHT
from yieldphonon.model.basis import MAX_SITES as MAX_BASIS_SITES

__all__ = ["MAX_ASE_ATOMS", "PLANE_TOL", "lattice_from_ase", "model_from_ase", "to_ase"]

MAX_ASE_ATOMS = 10**6
"""Largest ``ase.Atoms`` :func:`to_ase` builds (atoms = product of ``cells``, checked before allocating)."""
PLANE_TOL = 1e-10
"""A 2D slab's periodic vectors lie in the xy plane (and its third along z) to this fraction of their length."""
ZERO_VOLUME = 1e-12
"""A cell whose |det| is below this fraction of the product of its vector lengths has zero volume (area)."""


# ----------------------------------------------------------------------------- to ASE
def _strain(model, gamma, dgamma):
    """(gamma, extra info) from at most one of ``gamma`` and ``dgamma``; neither: the crystal at rest."""
    if gamma is not None and dgamma is not None:
        raise ParameterError("gamma", "give at most one of gamma and dgamma")
    if dgamma is None:
        g = 0.0 if gamma is None else check_real("gamma", gamma)
        model.check_gamma(g)
        return g, {}
    from yieldphonon.numeric.strain import resolve_strain

    st = resolve_strain(model, None, check_real("dgamma", dgamma))
    return st.gamma, {"dgamma": st.dgamma, "gamma_c": st.gamma_c}


def _cells(cells, dim, per_cell=1) -> tuple:
    """The repeats (N_1, ..., N_dim), their product times ``per_cell`` atoms at most :data:`MAX_ASE_ATOMS` (nothing
    allocated yet)."""
    forms = (f"must be a positive int or {dim} positive ints (repeats of the primitive cell along each primitive "
             f"vector; for an orthogonal or LAMMPS box see yieldphonon.dem.boxes.build_cell)")
    if isinstance(cells, (str, bytes)):
        raise ParameterError("cells", f"{forms}, got {cells!r}")
    try:
        nd = np.ndim(cells)
    except (TypeError, ValueError):
        raise ParameterError("cells", forms) from None
    if nd == 0:
        reps = (check_int("cells", cells, minimum=1, maximum=MAX_ASE_ATOMS),) * dim
    elif nd == 1 and len(cells) == dim:
        reps = tuple(check_int("cells", c, minimum=1, maximum=MAX_ASE_ATOMS) for c in cells)
    else:
        raise ParameterError("cells", f"{forms}, got {cells!r:.80}")
    total = math.prod(reps) * per_cell
    if total > MAX_ASE_ATOMS:
        raise ParameterError("cells", f"{' x '.join(map(str, reps))} = {total} atoms exceeds the limit {MAX_ASE_ATOMS}")
    return reps


def _text_matrix(rows) -> list:
    return [[x.text for x in r] for r in rows]


def _plain_spec(model) -> dict:
    """The model's keyword arguments as plain JSON data (str, float, lists, dicts).

    ``yp.Model(**spec)`` rebuilds the model when its lattice and potential are built in (a lattice of another
    name comes back as its exact primitive vectors, named ``custom``; a user potential is its definition,
    :meth:`Potential.describe`, for :func:`yieldphonon.custom`).
    """
    from yieldphonon.model.lattices import LATTICES
    from yieldphonon.model.potentials import get_potential

    lat, pot, load = model.lattice, model.potential, model.loading
    builtin = LATTICES.get(lat.name)
    try:
        same_pot = get_potential(pot.name) == pot
    except ParameterError:
        same_pot = False
    spec = {"lattice": lat.name if builtin is not None and builtin.key == lat.key else _text_matrix(lat.vectors),
            "potential": pot.name if same_pot else pot.describe(),
            "orientation": model.orientation.label,
            "loading": load.name if load.name in ("simple-shear", "pure-shear") else _text_matrix(load.G_exact),
            "sense": load.sense_name, "gamma_max": float(model.gamma_max)}
    spec.update(model.spacing_source.spec())  # {"h": 0.05}, {"spacing": "0.95"} (as given) or nothing
    return spec


def to_ase(model, gamma=None, *, dgamma=None, cells=1):
    """The sheared periodic crystal of ``model`` as an :class:`ase.Atoms`.

    Parameters
    ----------
    model : Model or BasisModel
        Any Bravais model, 2D (a slab in the xy plane) or 3D; or a crystal with a basis, its sites at the
        relaxed internal shifts of the strain (:func:`~yieldphonon.numeric.basis.relaxed_state`; species j is
        element j + 1, masses the species' masses).
    gamma : float, optional
        The signed strain of F = I + gamma G (default 0, the crystal at rest).
    dgamma : float, optional
        Delta_gamma > 0 below the continuum yield strain instead, gamma = gamma_c - s Delta_gamma
        (:func:`~yieldphonon.numeric.strain.resolve_strain`). At most one of ``gamma`` and ``dgamma``
        (Bravais models only).
    cells : int or sequence of dim ints
        Repeats N_i of the primitive cell along each primitive vector s_i (2D: in-plane). At most
        :data:`MAX_ASE_ATOMS` atoms in all, refused before anything is allocated.

    Returns
    -------
    ase.Atoms
        ``cell``: rows N_i s_i(gamma), s_i = ``model.primitive_vectors(gamma)[i]`` (lab frame, units d);
        2D: (N_1 s_1, 0), (N_2 s_2, 0), (0, 0, c) (module notes). ``positions``, shape (prod N_i, 3): the
        lattice sites n_i s_i(gamma), 0 <= n_i < N_i (the last index fastest; scaled positions n_i / N_i),
        atoms ``H`` of mass 1. ``pbc``: True, 2D (True, True, False). ``info``: ``"model"`` (the label),
        ``"gamma"``, ``"dgamma"`` and ``"gamma_c"`` (when ``dgamma`` is given), ``"cells"``,
        ``"model_spec"`` (the model's keyword arguments as plain JSON data; ``yp.Model(**spec)`` rebuilds a
        built-in model), ``"units"`` and ``"generator"``; extxyz and ASE's trajectory files keep them.

    Raises
    ------
    ParameterError
        Not a model; a strain that is not a finite real number within the model's range; both ``gamma``
        and ``dgamma``; malformed or too many ``cells``.

    Examples
    --------
    ::

        atoms = to_ase(yp.Model("fcc", "hertz", h=0.05, orientation="x=[1-10],y=[111]"), 0.05, cells=4)
        ase.io.write("fcc.extxyz", atoms)
    """
    from yieldphonon import __version__
    from yieldphonon.model.basis_model import BasisModel
    from yieldphonon.model.model import check_model

    basis = isinstance(model, BasisModel)
    if not basis:
        model = check_model(model)
        g, extra = _strain(model, gamma, dgamma)
    else:
        if dgamma is not None:
            raise ParameterError("dgamma", "a crystal with a basis takes gamma (its yield strain is not resolved here)")
        g, extra = float(check_real("gamma", 0.0 if gamma is None else gamma)), {}
        model.check_gamma(g)
    reps = _cells(cells, model.dim, model.n_sites if basis else 1)
    shifts = None
    if basis:  # the relaxed internal shifts (OpticalInstability past the zone-centre optical instability)
        from yieldphonon.numeric.basis import relaxed_state

        shifts = relaxed_state(model, g).s
    import ase  # after every check: nothing is built for refused input

    dim = model.dim
    P = model.primitive_vectors(g)
    n = np.indices(reps).reshape(dim, -1).T  # (N, dim) integer coordinates, the last index fastest
    pos = n @ P
    numbers, masses = np.ones(len(pos), dtype=int), np.ones(len(pos))
    if basis:  # every site of every cell, sites fastest; species j is element j + 1 (H, He, ...)
        sites = model.site_positions(g, shifts)
        pos = (pos[:, None, :] + sites[None]).reshape(-1, dim)
        numbers = np.tile(np.asarray(model.lattice.species) + 1, len(n))
        masses = np.tile(np.asarray(model.masses, dtype=float), len(n))
    H = np.asarray(reps, dtype=float)[:, None] * P
    if dim == 2:
        c = max(SLAB_HEIGHT, 2.0 * model.potential.cutoff_value)
        H = np.block([[H, np.zeros((2, 1))], [np.zeros((1, 2)), np.array([[c]])]])
        pos = np.hstack([pos, np.zeros((len(pos), 1))])
        pbc = (True, True, False)
    else:
        pbc = (True, True, True)
    atoms = ase.Atoms(numbers=numbers, positions=pos, cell=H, pbc=pbc, masses=masses)
    atoms.info.update({"model": model.label, "gamma": float(g), **{k: float(v) for k, v in extra.items()},
                       "cells": [int(r) for r in reps],
                       "units": "lengths in d (the particle diameter), masses m = 1",
                       "generator": f"yieldphonon {__version__}"})
    if basis:
        atoms.info.update({"model_description": model.describe(), "relaxed": True,
                           "internal_shifts": np.asarray(shifts, dtype=float).tolist()})
    else:
        atoms.info["model_spec"] = _plain_spec(model)
    return atoms


# ----------------------------------------------------------------------------- from ASE
def _periodic_cell(atoms) -> np.ndarray:
    """The cell vectors (rows, shape (dim, dim), ASE's frame, right-handed) of a periodic ASE cell with atoms."""
    import ase

    if not isinstance(atoms, ase.Atoms):
        raise ParameterError("atoms", f"must be an ase.Atoms, got {type(atoms).__name__}")
    n = len(atoms)
    if n == 0:
        raise ParameterError("atoms", "has no atoms")
    if n > MAX_BASIS_SITES:
        raise ParameterError("atoms", f"has {n} atoms in its cell; a basis has at most {MAX_BASIS_SITES} (give the "
                                      "primitive cell)")
    pbc = tuple(bool(p) for p in atoms.pbc)
    cell = np.array(atoms.cell[:], dtype=float)
    if not np.all(np.isfinite(cell)):
        raise ParameterError("atoms", "the cell vectors must be finite")
    if pbc == (True, True, True):
        A = cell
    elif pbc == (True, True, False):
        A = _slab(cell)
    elif not any(pbc):
        raise ParameterError("atoms", "is not periodic (pbc = (False, False, False)): a crystal is pbc = True "
                                      "(3D) or a 2D slab in the xy plane with pbc = (True, True, False)")
    else:
        raise ParameterError("atoms", f"pbc = {pbc} is not a crystal here: give pbc = True (3D) or a 2D slab "
                                      "in the xy plane with pbc = (True, True, False)")
    scale = float(np.max(np.abs(A)))
    An = A / scale if scale > 0 else A  # scale-free: no underflow of det
    lengths = np.linalg.norm(An, axis=1)
    det = float(np.linalg.det(An))
    if not np.all(lengths > 0) or abs(det) <= ZERO_VOLUME * float(np.prod(lengths)):
        what = "volume" if len(A) == 3 else "area"
        raise ParameterError("atoms", f"the cell has zero {what} (its periodic vectors are linearly dependent): "
                                      f"{A.tolist()}")
    if det < 0:  # the same lattice, right-handed
        A[-1] = -A[-1]
    return A


def _slab(cell) -> np.ndarray:
    """The in-plane vectors (2, 2) of a slab cell (3, 3) whose periodic vectors lie in xy and third along z."""
    L = float(np.max(np.linalg.norm(cell[:2], axis=1)))
    c = cell[2]
    third_ok = not np.any(c) or float(np.linalg.norm(c[:2])) <= PLANE_TOL * max(float(np.linalg.norm(c)), L)
    if np.max(np.abs(cell[:2, 2])) > PLANE_TOL * L or not third_ok:
        raise ParameterError("atoms", "a 2D slab (pbc = (True, True, False)) must have its two periodic vectors "
                                      "in the xy plane and its third vector along z (rotate it first, e.g. with "
                                      f"Atoms.rotate), got the cell {cell.tolist()}")
    return cell[:2, :2].copy()


def _basis_from_ase(atoms, A, name, radii):
    """The :class:`~yieldphonon.model.BasisLattice` of a periodic ASE cell ``A`` (rows) with several atoms."""
    from yieldphonon.model.basis import BasisLattice
    from yieldphonon.model.lattices import _reduce

    d = len(A)
    pos = np.array(atoms.positions, dtype=float)
    if not np.all(np.isfinite(pos)):
        raise ParameterError("atoms", "the atom positions must be finite")
    if d == 2:
        z = pos[:, 2]
        if np.ptp(z) > PLANE_TOL * float(np.max(np.linalg.norm(A, axis=1))):
            raise ParameterError("atoms", "the atoms of a 2D slab must lie in one plane z = const, got z from "
                                          f"{z.min():.6g} to {z.max():.6g}")
        pos = pos[:, :2]
    U = np.array(_reduce((A @ A.T).tolist()), dtype=float)  # the reduced cell: nearest images within +-1 cell
    A = U @ A
    frac = np.linalg.solve(A.T, pos.T).T
    frac -= np.floor(frac)
    symbols = atoms.get_chemical_symbols()
    order = list(dict.fromkeys(symbols))  # species in order of first appearance
    species = [order.index(x) for x in symbols]
    if radii is None:
        rad = [0.5] * len(order)
    else:
        if not isinstance(radii, dict) or set(radii) != set(order):
            raise ParameterError("radii", f"must map every chemical symbol of the cell ({', '.join(order)}) to a "
                                          f"radius, got {radii!r:.80}")
        rad = [check_real("radii", radii[x]) for x in order]
        if not all(r > 0 and math.isfinite(r) for r in rad):
            raise ParameterError("radii", f"must be finite and > 0, got {radii!r:.80}")
    m = atoms.get_masses()
    mass = [float(m[symbols.index(x)]) for x in order]
    if not all(x > 0 and math.isfinite(x) for x in mass):
        raise ParameterError("atoms", f"the atom masses must be finite and > 0, got {mass}")
    # scale: the tightest pair touches at unit spacing (min over pairs and images of |r_ij| / (r_s + r_t) = 1)
    imgs = np.stack(np.meshgrid(*[np.arange(-2, 3)] * d, indexing="ij"), -1).reshape(-1, d) @ A
    sep = (pos[None, :, None, :] - pos[:, None, None, :] + imgs[None, None]).reshape(len(pos), len(pos), -1, d)
    dist = np.linalg.norm(sep, axis=-1)
    dist[dist <= 1e-9 * float(np.max(np.linalg.norm(A, axis=1)))] = np.inf  # an atom and itself
    rs = np.array(rad)[species]
    ratio = float(np.min(dist / (rs[:, None, None] + rs[None, :, None])))
    if not math.isfinite(ratio) or ratio <= 0:
        raise ParameterError("atoms", "two atoms of the cell coincide")
    try:
        return BasisLattice.build((A / ratio).tolist(), frac.tolist(), species=species,
                                  radii=[repr(float(r)) for r in rad], masses=[repr(x / mass[0]) for x in mass],
                                  name=name, hexagonal=False,
                                  description=f"from ASE: {atoms.get_chemical_formula()}, masses relative to "
                                              f"{order[0]}")
    except ParameterError as exc:
        raise exc.renamed("atoms") if exc.name in ("lattice", "positions") else exc from None


def lattice_from_ase(atoms, name=None, *, radii=None):
    """The lattice of a periodic ASE cell: a :class:`~yieldphonon.model.Lattice` (one atom) or a
    :class:`~yieldphonon.model.BasisLattice` (several: a crystal with a basis).

    Parameters
    ----------
    atoms : ase.Atoms
        One atom; ``pbc = True`` (3D) or a 2D slab with ``pbc = (True, True, False)``, its two periodic
        vectors in the xy plane and the third along z (module notes). The atom's position and species do not
        matter.
    name : str, optional
        The lattice's name (labels, provenance); default ``"ase:"`` and the chemical formula (``"ase:Cu"``).
    radii : dict, optional
        Several atoms: a radius per chemical symbol (default all equal: the monodisperse crystal).

    Returns
    -------
    Lattice or BasisLattice
        One atom: :meth:`Lattice.custom` of the cell vectors: the basis reduced, rescaled so that the
        nearest-neighbour distance is 1, in ASE's Cartesian frame (never rotated). Several atoms: the
        reduced cell with the atoms' fractional positions, one species per chemical symbol (in order of first
        appearance) with ASE's masses relative to the first, rescaled so that the tightest pair touches at unit
        spacing (min over pairs of distance / (r_s + r_t) = 1: the nearest-neighbour distance is 1 for equal
        radii), so that ``h`` is the overlap of the closest contacts; a cell that is a supercell of a Bravais
        lattice (``cubic=True``) is that crystal with its spectrum folded. :meth:`Lattice.custom` reads each float
        as the nearest fraction of denominator at most 10^15 (1.8075 is 723/400), so
        ``ase.build.bulk("Cu", "fcc", a=3.615)`` gives the exact fcc Gram matrix (1, 1/2) and vectors
        sqrt(2)/2; an irrational shape written in floats (a triangular slab's sqrt(3)/2) is exact to the
        rounding of its entries (Gram matrix within 1e-16 of (1, 1/2)).

    Raises
    ------
    ParameterError
        (named ``atoms``) not an ``ase.Atoms``; no atoms or more than the basis limit; not periodic, or
        periodic along one axis only; a 2D slab not in the xy plane (or its atoms not in one plane); zero
        volume; non-finite vectors or positions; coinciding atoms. (``radii``) not one positive radius per
        chemical symbol.

    Examples
    --------
    ::

        lat = lattice_from_ase(ase.build.bulk("Cu", "fcc", a=3.6))
        lat.name, lat.gram == yp.model.LATTICES["fcc"].gram      # ('ase:Cu', True)
    """
    from yieldphonon.model.lattices import Lattice

    A = _periodic_cell(atoms)
    if name is None:
        name = f"ase:{atoms.get_chemical_formula()}"
    elif not isinstance(name, str) or not name.strip() or len(name) > 200:
        raise ParameterError("name", f"must be a non-empty str of at most 200 characters, got {name!r:.80}")
    if len(atoms) > 1:
        return _basis_from_ase(atoms, A, name, radii)
    if radii is not None:
        raise ParameterError("radii", "is for a cell with several atoms (a basis); one atom has unit diameter")
    try:
        return Lattice.custom(A, name)
    except ParameterError as exc:
        raise exc.renamed("atoms") from None


def model_from_ase(atoms, potential, *, h=None, spacing=None, orientation=None, radii=None, **model_kwargs):
    """A :class:`~yieldphonon.model.Model` of the crystal of a periodic ASE cell (a
    :class:`~yieldphonon.model.BasisModel` for a cell with several atoms).

    Parameters
    ----------
    atoms : ase.Atoms
        As :func:`lattice_from_ase` (the lattice's name is ``"ase:"`` and the chemical formula).
    potential : str or Potential
        As :class:`Model`.
    h, spacing : float or str, optional
        The spacing, as :class:`Model` (the ASE lengths set only the shape of the cell).
    orientation : optional
        The rotation from ASE's frame to the lab frame, any form of
        :func:`~yieldphonon.model.orientation.parse_orientation` (Miller directions in ASE's Cartesian axes).
        None keeps ASE's frame as the lab frame (module notes: frames).
    **model_kwargs
        ``loading``, ``sense``, ``gamma_max``, as :class:`Model`.

    Returns
    -------
    Model
        Its ``primitive_vectors(gamma)`` span, at ``spacing`` = ASE's nearest-neighbour distance and
        ``orientation=None``, ASE's lattice sheared by F(gamma) in ASE's frame (tests: volumes and neighbour
        distances of :func:`to_ase` against ASE's own).

    Examples
    --------
    ::

        m = model_from_ase(ase.build.bulk("Cu", "fcc", a=3.6), "hertz", h=0.05, orientation="x=[1-10],y=[111]")
    """
    if "lattice" in model_kwargs:
        raise ParameterError("lattice", "comes from atoms in model_from_ase; for another lattice use yp.Model")
    from yieldphonon.model.model import Model

    lat = lattice_from_ase(atoms, radii=radii)
    if len(atoms) > 1:
        from yieldphonon.model.basis_model import BasisModel

        return BasisModel(lat, potential, h=h, spacing=spacing, orientation=orientation, **model_kwargs)
    return Model(lat, potential, h=h, spacing=spacing, orientation=orientation, **model_kwargs)
