"""Plane-wave eigenmodes of a periodic crystal as displacement fields (Fig. 2b inset).

Bravais crystals only: for a crystal with a basis the mode is a field of n_sites polarisations (complex, with
the sublattices' phases and masses) on the relaxed positions, which :class:`Eigenmode` and its extended-XYZ file
do not hold yet; :func:`eigenmode` refuses one (ParameterError) instead of writing a wrong field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from yieldphonon.errors import ParameterError, check_int
from yieldphonon.numeric.lattice import PhaseTable, lattice_yield, parse_cells
from yieldphonon.outputs import Described, Variable
from yieldphonon.numeric.spectrum import eigenvectors, wave_vectors

__all__ = ["Eigenmode", "eigenmode", "soft_mode_at_yield", "crystal_positions"]


def crystal_positions(model, cells, gamma=0.0) -> np.ndarray:
    """Reference positions R_p = sum_i n_i s_i(gamma) of one representative per site of the supercell, shape (n, dim).

    For cells = diag(N) these are n_i = 0..N_i - 1 (C order, the last index fastest).
    """
    S = parse_cells(cells, model.dim)
    pt = PhaseTable(model.bonds.n, S)
    if pt.total > 10**6:
        raise ParameterError("N", "positions of at most 1e6 particles")
    n = pt.indices(0, pt.total)
    return n @ model.primitive_vectors(gamma)


@dataclass(frozen=True)
class Eigenmode(Described):
    """A real plane-wave mode u_p = U cos(k . R_p) on the crystal.

    Attributes
    ----------
    positions : ndarray, shape (n, dim)
    displacement : ndarray, shape (n, dim)
        Unit-amplitude polarisation U times cos(k . R_p).
    k : ndarray, shape (dim,)
    polarisation : ndarray, shape (dim,)
    omega2 : float
    gamma : float
    branch : int
        0 = the lowest.
    """

    positions: np.ndarray
    displacement: np.ndarray
    k: np.ndarray
    polarisation: np.ndarray
    omega2: float
    gamma: float
    branch: int

    def variables(self) -> dict:
        """Positions and displacements along ``particle`` x ``dim``; k and U along ``dim``; omega^2 and gamma."""
        return {"positions": Variable(self.positions, ("particle", "dim"), "length", "reference positions (lab)"),
                "displacement": Variable(self.displacement, ("particle", "dim"), "1", "U cos(k . R_p)"),
                "k": Variable(self.k, ("dim",), "wavenumber", "wave vector (2 pi included)"),
                "polarisation": Variable(self.polarisation, ("dim",), "1", "unit polarisation U"),
                "omega2": Variable(self.omega2, (), "frequency^2", "omega^2 of the mode"),
                "gamma": Variable(self.gamma, (), "1", "strain (signed)")}

    def summary(self) -> dict:
        """JSON-ready: the mode's k, polarisation, omega^2, strain and branch (the fields stay in the arrays)."""
        return {"k": self.k.tolist(), "polarisation": self.polarisation.tolist(), "omega2": self.omega2,
                "gamma": self.gamma, "branch": self.branch, "particles": int(len(self.positions))}

    def text(self) -> str:
        return (f"branch {self.branch} at k = {np.round(self.k, 9).tolist()}, gamma = {self.gamma:.12g}: omega^2 = "
                f"{self.omega2:.6g}, polarisation {np.round(self.polarisation, 6).tolist()}, {len(self.positions)} "
                "particles")


def eigenmode(model, cells, k, *, gamma, branch=0) -> Eigenmode:
    """The mode of ``branch`` (0 = lowest) at wave vector ``k`` as a field on the crystal of ``cells``.

    Raises
    ------
    ParameterError
        ``model`` is a crystal with a basis (not supported; see the module).
    """
    from yieldphonon.numeric.strain import _is_basis

    if _is_basis(model):
        raise ParameterError("model", f"{model.label} has a basis: its eigenmodes as a field are not supported yet "
                                      "(Bravais crystals only)")
    k = wave_vectors(model, k)
    if k.shape != (model.dim,):
        raise ParameterError("k", f"must be one wave vector of length {model.dim}, got shape {k.shape}")
    branch = check_int("branch", branch, minimum=0, maximum=model.dim - 1)
    w, V = eigenvectors(model, k, gamma)
    U = V[:, branch]
    pos = crystal_positions(model, cells, gamma)
    return Eigenmode(positions=pos, displacement=np.outer(np.cos(pos @ k), U), k=k, polarisation=U,
                     omega2=float(w[branch]), gamma=float(gamma), branch=branch)


def soft_mode_at_yield(model, cells=6) -> Eigenmode:
    """The lowest mode at the finite-size gamma_c (Fig. 2b inset)."""
    y = lattice_yield(model, cells)
    return eigenmode(model, cells, y.k_soft[0], gamma=y.gamma_c)
