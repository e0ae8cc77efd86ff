r"""Plane-wave eigenmodes of a periodic crystal as displacement fields (Fig. 2b inset).

Bravais crystal: u_p = U cos(k . R_p) at the lattice sites R_p = n_p P(gamma) (U the unit polarisation of the
branch, so max |u| = 1: R = 0 is a site).

Crystal with a basis (:class:`~yieldphonon.model.BasisModel`): particle (cell n, site s) sits at the relaxed
position x_s(n) = n P(gamma) + x_s (``model.site_positions(gamma, s(gamma))``, the relaxed internal shifts of
:func:`~yieldphonon.numeric.basis.relaxed_state`; cell-major, site-minor, as the ASE bridge and the DEM box), and

    u_s(n) = c Re( e_s / sqrt(m_s) exp(i k . x_s(n)) ),

e (n_sites d, complex, |e| = 1) the eigenvector of the relaxed D(k) of
:func:`~yieldphonon.numeric.basis.dynamical_matrix` for ``branch`` (0 = lowest of all n_sites d). D is in the
"full position" gauge (phases exp(i k . R_b) of the actual bond vectors), so the phase of each particle is that
of its actual position x_s(n), not of its cell. The global phase of e is fixed so that the largest component of
e_s exp(i k . x_s) / sqrt(m_s) (over sites and axes) is real and positive, and c > 0 so that max |u| = 1 over
the particles. When k is commensurate with the supercell (k . (S P)_i in 2 pi Z) the field is an eigenvector of
the periodic supercell's mass-weighted Hessian: H_mw (sqrt(m) u) = omega^2 (sqrt(m) u). As for a Bravais crystal
any k is accepted (the field is the plane wave evaluated at the particles; periodic only if commensurate).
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

    For cells = diag(N) these are n_i = 0..N_i - 1 (C order, the last index fastest). A crystal with a basis:
    the lattice points of its cells (add ``model.site_positions`` for the particles).
    """
    S = parse_cells(cells, model.dim)
    pt = PhaseTable(np.zeros((1, model.dim), dtype=np.int64), S)  # the representatives do not depend on the bonds
    if pt.total * int(getattr(model, "n_sites", 1)) > 10**6:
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
    site_polarisation : ndarray, shape (n_sites, dim), complex, or None
        A crystal with a basis (module docstring): the eigenvector e of D(k), unit norm, its global phase fixed;
        None for a Bravais crystal. Its ``polarisation`` is then the displacement of particle 0 (site 0 of the
        cell at the origin), as U is a Bravais crystal's.
    amplitude : float or None
        c of u_s(n) = c Re(e_s / sqrt(m_s) exp(i k . x_s(n))) (max |u| = 1); None for a Bravais crystal.
    site, species : ndarray of int, shape (n,), or None
        The site (sublattice) and species of each particle (cell-major, site-minor); None for a Bravais crystal.
    masses : ndarray, shape (n_sites,), or None
        The site masses m_s (units m); None for a Bravais crystal.
    """

    positions: np.ndarray
    displacement: np.ndarray
    k: np.ndarray
    polarisation: np.ndarray
    omega2: float
    gamma: float
    branch: int
    site_polarisation: np.ndarray | None = None
    amplitude: float | None = None
    site: np.ndarray | None = None
    species: np.ndarray | None = None
    masses: np.ndarray | None = None

    @property
    def n_sites(self) -> int:
        """Sites per primitive cell (1: a Bravais crystal)."""
        return 1 if self.site_polarisation is None else len(self.site_polarisation)

    def variables(self) -> dict:
        """Positions and displacements along ``particle`` x ``dim``; k and U along ``dim``; omega^2 and gamma.

        A crystal with a basis adds ``site`` and ``species`` along ``particle``, the eigenvector's real and imaginary
        parts ``site_polarisation_re`` / ``_im`` along ``site`` x ``dim``, ``amplitude``
        and ``branch``."""
        basis = self.site_polarisation is not None
        out = {"positions": Variable(self.positions, ("particle", "dim"), "length",
                                     "relaxed positions (lab)" if basis else "reference positions (lab)"),
               "displacement": Variable(self.displacement, ("particle", "dim"), "1",
                                        "c Re(e_s / sqrt(m_s) exp(i k . x)), max 1" if basis else "U cos(k . R_p)"),
               "k": Variable(self.k, ("dim",), "wavenumber", "wave vector (2 pi included)"),
               "polarisation": Variable(self.polarisation, ("dim",), "1",
                                        "displacement of particle 0" if basis else "unit polarisation U"),
               "omega2": Variable(self.omega2, (), "frequency^2", "omega^2 of the mode"),
               "gamma": Variable(self.gamma, (), "1", "strain (signed)")}
        if basis:
            e = np.asarray(self.site_polarisation)
            out.update({
                "site": Variable(np.asarray(self.site), ("particle",), "count", "site (sublattice) of each particle"),
                "species": Variable(np.asarray(self.species), ("particle",), "count", "species of each particle"),
                "site_polarisation_re": Variable(e.real.copy(), ("site", "dim"), "1",
                                                 "eigenvector e of D(k), real part (unit norm over all sites)"),
                "site_polarisation_im": Variable(e.imag.copy(), ("site", "dim"), "1", "eigenvector e of D(k), imaginary part"),
                "amplitude": Variable(float(self.amplitude or 0.0), (), "1", "c of u = c Re(e_s / sqrt(m_s) exp(i k . x))"),
                "branch": Variable(int(self.branch), (), "count", "branch, 0 = lowest of n_sites dim")})
        return out

    def summary(self) -> dict:
        """JSON-ready: the mode's k, polarisation, omega^2, strain and branch (the fields stay in the arrays); a
        crystal with a basis adds ``sites``, ``amplitude`` and the eigenvector as ``site_polarisation`` [[re, im]]."""
        out = {"k": self.k.tolist(), "polarisation": self.polarisation.tolist(), "omega2": self.omega2,
               "gamma": self.gamma, "branch": self.branch, "particles": len(self.positions)}
        if self.site_polarisation is not None:
            e = np.asarray(self.site_polarisation)
            out.update({"sites": self.n_sites, "amplitude": self.amplitude,
                        "site_polarisation": np.stack([e.real, e.imag], -1).tolist()})
        return out

    def text(self) -> str:
        if self.site_polarisation is not None:
            e = np.asarray(self.site_polarisation)
            return (f"branch {self.branch} of {e.size} at k = {np.round(self.k, 9).tolist()}, gamma = "
                    f"{self.gamma:.12g}: omega^2 = {self.omega2:.6g}, |e_s| per site "
                    f"{np.round(np.linalg.norm(e, axis=1), 6).tolist()}, {len(self.positions)} particles "
                    f"({self.n_sites} sites per cell)")
        return (f"branch {self.branch} at k = {np.round(self.k, 9).tolist()}, gamma = {self.gamma:.12g}: omega^2 = "
                f"{self.omega2:.6g}, polarisation {np.round(self.polarisation, 6).tolist()}, {len(self.positions)} "
                "particles")


def eigenmode(model, cells, k, *, gamma, branch=0) -> Eigenmode:
    """The mode of ``branch`` (0 = lowest) at wave vector ``k`` as a field on the crystal of ``cells``.

    A crystal with a basis: the relaxed crystal's mode of all n_sites d branches (module docstring).

    Raises
    ------
    ParameterError
        A non-finite or mis-shaped ``k``, ``branch`` outside 0 .. n_sites dim - 1, ``cells`` of more than
        :data:`~yieldphonon.numeric.modefile.MAX_ATOMS` particles (refused before anything is allocated), a strain
        outside the model's range.
    """
    from yieldphonon.model import is_basis_model

    if is_basis_model(model):
        return _basis_eigenmode(model, cells, k, gamma, branch)
    k = wave_vectors(model, k)
    if k.shape != (model.dim,):
        raise ParameterError("k", f"must be one wave vector of length {model.dim}, got shape {k.shape}")
    branch = check_int("branch", branch, minimum=0, maximum=model.dim - 1)
    w, V = eigenvectors(model, k, gamma)
    U = V[:, branch]
    pos = crystal_positions(model, cells, gamma)
    return Eigenmode(positions=pos, displacement=np.outer(np.cos(pos @ k), U), k=k, polarisation=U,
                     omega2=float(w[branch]), gamma=float(gamma), branch=branch)


def _basis_eigenmode(model, cells, k, gamma, branch) -> Eigenmode:
    """:func:`eigenmode` of a :class:`~yieldphonon.model.BasisModel` (module docstring)."""
    from yieldphonon.errors import check_real
    from yieldphonon.model.basis_model import check_basis_model
    from yieldphonon.numeric.basis.dynmat import dynamical_matrix
    from yieldphonon.numeric.basis.relax import relaxed_state
    from yieldphonon.numeric.modefile import check_cells

    model = check_basis_model(model)
    d, ns = model.dim, model.n_sites
    k = wave_vectors(model, k)
    if k.shape != (d,):
        raise ParameterError("k", f"must be one wave vector of length {d}, got shape {k.shape}")
    branch = check_int("branch", branch, minimum=0, maximum=ns * d - 1)
    gamma = float(model.check_gamma(check_real("gamma", gamma)))
    S = check_cells(model, cells)  # n_sites |det S| particles at most: before anything is allocated
    st = relaxed_state(model, gamma)
    w, V = np.linalg.eigh(dynamical_matrix(st, k))
    e = V[:, branch].astype(complex).reshape(ns, d)
    masses = np.asarray(model.masses, dtype=float)
    sites = model.site_positions(gamma, st.s)  # (ns, d): x_s of the cell at the origin, relaxed
    a = e / np.sqrt(masses)[:, None] * np.exp(1j * (sites @ k))[:, None]  # the field's amplitude at cell 0
    j = int(np.argmax(np.abs(a)))
    ph = np.conj(a.flat[j]) / abs(a.flat[j])  # the largest component of a real and positive
    e, a = e * ph, a * ph
    lattice = crystal_positions(model, S, gamma)  # (N, d) lattice points of the cells
    cell_phase = np.exp(1j * (lattice @ k))  # (N,)
    field = (cell_phase[:, None, None] * a[None]).real  # (N, ns, d)
    c = 1.0 / float(np.max(np.linalg.norm(field, axis=-1)))
    disp = (c * field).reshape(-1, d)
    pos = (lattice[:, None, :] + sites[None]).reshape(-1, d)
    site = np.tile(np.arange(ns), len(lattice))
    species = np.asarray(model.lattice.species, dtype=np.int64)[site]
    return Eigenmode(positions=pos, displacement=disp, k=k, polarisation=disp[0].copy(), omega2=float(w[branch]),
                     gamma=gamma, branch=branch, site_polarisation=e, amplitude=c, site=site, species=species,
                     masses=masses)


def soft_mode_at_yield(model, cells=6) -> Eigenmode:
    """The lowest mode at the finite-size gamma_c (Fig. 2b inset)."""
    y = lattice_yield(model, cells)
    return eigenmode(model, cells, y.k_soft[0], gamma=y.gamma_c)
