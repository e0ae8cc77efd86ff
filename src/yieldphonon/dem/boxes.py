"""The periodic box of any model for a DEM run: :func:`build_cell` (a Bravais :class:`~yieldphonon.dem.cell.Cell` or
a :class:`~yieldphonon.dem.basis_cell.BasisCell` for a crystal with a basis)."""

from __future__ import annotations

from yieldphonon.dem.basis_cell import BasisCell
from yieldphonon.dem.cell import MAX_PARTICLES, Cell, box_spec

__all__ = ["build_cell"]


def build_cell(model, cells=None, name="cells", max_particles=MAX_PARTICLES, limit_note="") -> Cell:
    """The periodic box of ``model`` for a DEM run (:mod:`yieldphonon.dem.cell` explains which S).

    Parameters
    ----------
    model : Model or BasisModel
        A BasisModel gives a :class:`~yieldphonon.dem.basis_cell.BasisCell` (n_sites particles per primitive
        cell; hcp's orthogonal unit is the 4-particle orthohexagonal cell).
    cells : None, int, tuple of int, or integer matrix
        Repeats N_x, N_y (, N_z) of the paper's/orthogonal unit, N for all, or
        the supercell matrix S itself (shape (dim, dim), rows in the primitive
        basis). None: the paper's 6 x 6 box; an orthogonal box (2D or 3D)
        with the fewest repeats that make every edge at least
        :data:`DEFAULT_EDGE` long; 6 x 6 or 3 x 3 x 3 primitive cells for the
        triclinic fallback.
    name : str
        Public name of ``cells`` in error messages.
    max_particles : int
        Refuse a box of more particles (at most :data:`MAX_PARTICLES`); the
        count is |det S|, known before anything is built.
    limit_note : str
        Appended to the refusal (e.g. which engine's limit it is).

    Returns
    -------
    Cell
        Its sites are enumerated when first used.

    Raises
    ------
    ParameterError
        Malformed ``cells``, a singular S, or more than ``max_particles``.
    """
    cls = BasisCell if hasattr(model, "n_sites") else Cell
    return cls(**box_spec(model, cells, name, max_particles, limit_note))
