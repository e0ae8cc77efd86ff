r"""The periodic DEM box of a crystal with a basis (hcp, binary crystals): particles, species, internal shifts.

A :class:`BasisCell` is the :class:`~yieldphonon.dem.cell.Cell` of a
:class:`~yieldphonon.model.basis_model.BasisModel`: the same supercell matrix S
(rows: box vectors in the basis of the primitive cell vectors a_i, built by
:func:`~yieldphonon.dem.boxes.build_cell`, which dispatches here), the same box
H(gamma) = S P(gamma) = H(0) F(gamma)^T, and n_sites particles in every one of
its |det S| primitive cells. Particle ``n_sites c + p`` is site p of cell c
(cell-major, site-minor), at

    x = (m_c + 1/4) P(gamma) + a F(gamma) Q (f_p,i a_i) + s_p(gamma)     (lab frame, units d, wrapped),

m_c the cell's integer coordinates and s(gamma) the internal shifts of the
relaxed crystal (:func:`yieldphonon.numeric.basis.relaxed_state`, s_0 = 0), or
s = 0 (the affinely sheared crystal, which an engine then relaxes).

Which box
---------
As for a Bravais model: 2D with a_1 along x, N_x x N_y primitive cells (the
paper's 6 x 6 by default); otherwise the orthogonal cell of the oriented
crystal (:func:`~yieldphonon.dem.cell.orthogonal_supercell`) repeated. For
hcp that is the orthohexagonal cell of 4 particles: edges a_1 (length a),
a_1 + 2 a_2 (length sqrt3 a, along [01-10]) and c = sqrt(8/3) a, i.e. two
primitive cells (S has det 2), whichever lab axes the orientation puts them
on (x = [2-1-10], y = [0001] gives rows a_1, a_3, -(a_1 + 2 a_2)).

Species
-------
Each particle's species (``kinds``) selects the pair law of
:mod:`yieldphonon.model.basis`: the potential shifted to the contact diameter
d_st = r_s + r_t (the gap d_st - r for a contact), only between the species
pairs that interact; radii (units d) and masses (units m) per particle are
attributes, for LAMMPS's per-type diameter and mass.
"""

from __future__ import annotations

import dataclasses
import functools
from typing import TYPE_CHECKING

import numpy as np

from yieldphonon.dem.cell import Cell, _sites
from yieldphonon.dem.periodic import wrap

if TYPE_CHECKING:
    from yieldphonon.model.basis_model import BasisModel

__all__ = ["BasisCell", "commensurate_k"]


@dataclasses.dataclass(frozen=True, eq=False)
class BasisCell(Cell):
    """A periodic box of a crystal with a basis (module docstring); the fields are :class:`Cell`'s."""

    model: BasisModel  # type: ignore[assignment]

    @property
    def n_sites(self) -> int:
        return int(self.model.n_sites)

    @property
    def n_cells(self) -> int:
        """|det S|, the number of primitive cells in the box."""
        return super().particles

    @property
    def particles(self) -> int:
        """n_sites |det S| (known without enumerating them)."""
        return self.n_sites * self.n_cells

    @functools.cached_property
    def cells(self) -> np.ndarray:
        """Integer coordinates m_c of the primitive cells, shape (n_cells, dim)."""
        return _sites(self.basis)

    @functools.cached_property
    def sites(self) -> np.ndarray:
        """The cell of each particle, shape (n, dim) (each cell repeated n_sites times)."""
        return np.repeat(self.cells, self.n_sites, axis=0)

    @functools.cached_property
    def site_index(self) -> np.ndarray:
        """The site (sublattice) p of each particle, shape (n,)."""
        return np.tile(np.arange(self.n_sites), self.n_cells)

    @functools.cached_property
    def kinds(self) -> np.ndarray:
        """The species of each particle, shape (n,)."""
        return np.asarray(self.model.lattice.species, dtype=np.int64)[self.site_index]

    def _species_values(self, values) -> np.ndarray:
        from yieldphonon.expressions import evaluate

        return np.array([evaluate(v) for v in values])[self.kinds]

    @functools.cached_property
    def radii(self) -> np.ndarray:
        """Radius of each particle, shape (n,), units d."""
        return self._species_values(self.model.lattice.radii)

    @functools.cached_property
    def masses(self) -> np.ndarray:
        """Mass of each particle, shape (n,), units m."""
        return self._species_values(self.model.lattice.masses)

    def pair_tables(self) -> tuple:
        """(offsets, active), shape (n_species, n_species): d_st - d (units d) and whether s and t interact."""
        lat = self.model.lattice
        ns = lat.n_species
        off = np.array([[lat.diameter(s, t) - 1.0 for t in range(ns)] for s in range(ns)])
        act = np.array([[bool(lat.interacts(s, t)) for t in range(ns)] for s in range(ns)])
        return off, act

    def pair_system(self, H):
        """The :class:`~yieldphonon.dem.pairs.PairSystem` of the box ``H`` with this crystal's species and pair laws."""
        from yieldphonon.dem.pairs import PairSystem

        off, act = self.pair_tables()
        return PairSystem(self.model, H, kinds=self.kinds, offsets=off, active=act)

    def lammps_types(self) -> list:
        """One LAMMPS atom type per site (type p + 1 for site p): ``(diameter, mass)`` each, units d and m.

        Raises ParameterError if some species pairs do not interact (LAMMPS's granular Hertz acts between all).
        """
        from yieldphonon.errors import ParameterError

        lat = self.model.lattice
        if lat.contacts is not None and not all(lat.interacts(s, t) for s in range(lat.n_species)
                                                for t in range(lat.n_species)):
            raise ParameterError("engine", f"{lat.name} restricts which species touch; the lammps engine's Hertz "
                                           "contacts act between all: use engine='aqs'")
        rad = self._species_values(lat.radii)[:self.n_sites]
        mas = self._species_values(lat.masses)[:self.n_sites]
        return [(2.0 * float(r), float(m)) for r, m in zip(rad, mas)]

    def shifts_at(self, gamma) -> np.ndarray:
        """Internal shifts s(gamma) of the relaxed crystal, shape (n_sites, dim), units d (s_0 = 0)."""
        from yieldphonon.numeric.basis import relaxed_state

        return np.array(relaxed_state(self.model, gamma).s)

    @property
    def frac_sites(self) -> np.ndarray:
        """Fractional (box) coordinates of the unrelaxed (affine) particles, shape (n, dim), in [0, 1)."""
        P0 = self.model.primitive_vectors(0.0)
        x = (self.sites + 0.25) @ P0 + self.model.site_positions(0.0)[self.site_index]
        f = x @ np.linalg.inv(self.basis @ P0)
        f -= np.floor(f)
        f[f >= 1.0] = 0.0
        return f

    def positions(self, gamma=0.0, noise=0.0, seed=0, relaxed=True) -> np.ndarray:
        """Particle positions at ``gamma``, shape (n, dim), units d, wrapped into :meth:`box`.

        Parameters
        ----------
        gamma : float
        noise : float
            Uniform random displacements in ``[-noise, noise]^dim`` (``numpy.random.default_rng(seed)``).
        seed : int
        relaxed : bool or ndarray of shape (n_sites, dim)
            True: the relaxed crystal's internal shifts s(gamma) (:meth:`shifts_at`); False: s = 0 (the
            affinely sheared crystal); an array: those shifts.
        """
        H = self.box(gamma)
        pos = self.frac_sites @ H
        if relaxed is True:
            s = self.shifts_at(gamma)
        elif relaxed is False:
            s = None
        else:
            s = np.asarray(relaxed, dtype=float).reshape(self.n_sites, self.dim)
        if s is not None:
            pos = pos + (s - s[0])[self.site_index]
        if noise:
            pos = pos + np.random.default_rng(seed).uniform(-noise, noise, size=pos.shape)
        return wrap(pos, H)

    def read_shifts(self, pos, gamma) -> tuple:
        """The internal shifts seen in particle positions: (s, spread).

        Parameters
        ----------
        pos : ndarray, shape (n, dim)
            Positions in the box at ``gamma`` (any periodic images).
        gamma : float

        Returns
        -------
        s : ndarray, shape (n_sites, dim)
            Mean displacement of each sublattice from the affine crystal (minimum image) minus site 0's, units d.
        spread : float
            Largest deviation of a particle's displacement from its sublattice's mean (0 for a periodic crystal:
            every primitive cell alike), units d.
        """
        H = self.box(gamma)
        u = np.asarray(pos, dtype=float) - self.positions(gamma, relaxed=False)
        frac = np.linalg.solve(H.T, u.T).T
        u = (frac - np.round(frac)) @ H
        mean = np.array([u[self.site_index == p].mean(axis=0) for p in range(self.n_sites)])
        spread = float(np.max(np.linalg.norm(u - mean[self.site_index], axis=1)))
        return mean - mean[0], spread

    def describe(self) -> dict:
        """:meth:`Cell.describe` plus the basis: sites per cell, primitive cells, species and site of each particle."""
        out = super().describe()
        out.update(sites_per_cell=self.n_sites, primitive_cells=self.n_cells,
                   particle_order="particle n_sites c + p is site p of cell c")
        return out


def commensurate_k(cell: BasisCell, gamma=0.0) -> np.ndarray:
    """The wave vectors of the box's phonons at ``gamma``, one per primitive cell, shape (n_cells, dim), units 1/d.

    k with k . (row i of H(gamma)) in 2 pi Z, modulo the reciprocal lattice of the primitive cell:
    k = 2 pi P(gamma)^{-1} f for the fractions f = S^{-1} n in [0, 1)^dim (k = 0 first). 2 pi included.
    """
    S = cell.basis
    n = _sites(S.T)
    f = n @ np.linalg.inv(S.T.astype(float))
    f = f[np.argsort(np.linalg.norm(f, axis=1), kind="stable")]
    return 2 * np.pi * f @ np.linalg.inv(cell.model.primitive_vectors(gamma)).T


def _lowest(model, cell, gamma) -> tuple:
    """(lowest non-trivial omega^2 over the box's k-set at gamma on the relaxed path, its k); the d acoustic zeros
    at k = 0 are excluded. An optical instability on the way raises :class:`OpticalInstability`."""
    from yieldphonon.numeric.basis import dynamical_matrix, relaxed_state

    st = relaxed_state(model, gamma)
    k = commensurate_k(cell, gamma)
    w = np.linalg.eigvalsh(dynamical_matrix(st, k))  # (n_cells, n_sites d), ascending
    w[0, :cell.dim] = np.inf  # k = 0 comes first: its d acoustic zeros are translations
    i, j = np.unravel_index(np.argmin(w), w.shape)
    return float(w[i, j]), k[i]


def supercell_yield(cell: BasisCell, *, step=0.005, tol=1e-10) -> dict:
    """The Hessian yield strain of the box's periodic crystal on the relaxed path (what the AQS drop meets).

    The first strain, in the loading sense from gamma = 0, where the lowest omega^2 of the relaxed crystal over
    the box's wave vectors (:func:`commensurate_k`; the translations at k = 0 excluded) reaches 0; a zone-centre
    optical instability (:class:`~yieldphonon.numeric.basis.OpticalInstability`) counts at its bracket.

    How it works: omega^2 of :func:`yieldphonon.numeric.basis.dynamical_matrix` at each k (its eigenvalues are
    gauge-free), scanned in steps of ``step``, then bisected to ``tol`` (relaxed by continuation at each strain).

    Returns
    -------
    dict
        ``gamma_c`` (signed; the stable end of the bracket), ``bracket`` [stable, unstable], ``k`` (the soft
        wave vector, lab frame, units 1/d, 2 pi included), ``omega2_before`` (at gamma_c) and ``criterion``.

    Raises
    ------
    NoYieldError
        Stable over the model's strain range.
    """
    from yieldphonon.errors import NoYieldError
    from yieldphonon.numeric.basis import OpticalInstability

    model = cell.model
    sense = float(model.sense)
    gmax = model.gamma_max

    def probe(g):
        try:
            return _lowest(model, cell, g)
        except OpticalInstability as exc:
            if abs(exc.gamma_unstable) <= abs(g):
                return -np.inf, np.zeros(cell.dim)
            raise

    lo, (lam_lo, k_lo) = 0.0, probe(0.0)
    if not lam_lo > 0:
        raise NoYieldError("model", f"the box's crystal ({model.label}) is not stable at rest (lowest omega^2 {lam_lo:g})")
    hi = None
    g = 0.0
    while abs(g) < gmax * (1 - 1e-12):
        g = sense * min(abs(g) + step, gmax)
        lam, kk = probe(g)
        if lam > 0:
            lo, lam_lo, k_lo = g, lam, kk
        else:
            hi = g
            break
    if hi is None:
        raise NoYieldError("model", f"the box's crystal ({model.label}) stays stable on the relaxed path to |gamma| = {gmax:g}")
    while abs(hi - lo) > tol:
        mid = 0.5 * (lo + hi)
        lam, kk = probe(mid)
        if lam > 0:
            lo, lam_lo, k_lo = mid, lam, kk
        else:
            hi = mid
    return {"gamma_c": float(lo), "bracket": [float(lo), float(hi)], "k": np.asarray(k_lo).tolist(),
            "omega2_before": float(lam_lo),
            "criterion": "lowest omega^2 of the relaxed crystal over the box's commensurate k reaches 0"}
