r"""Four criteria of a crystal with a basis side by side on its relaxed path, the unrelaxed one for contrast, and
the periodic crystal's yield (issue 21, item 4).

``optical-gamma`` (relaxed)
    The Hessian H_ss of the energy in the internal shifts (translations removed) stops being positive definite:
    a zone-centre optical mode goes soft (a shuffle); the relaxed path ends there
    (:class:`~yieldphonon.numeric.basis.relax.OpticalInstability`, bracketed to about 1e-13).
``long-wave`` (relaxed)
    Strong ellipticity of the relaxed acoustic tensor Lambda_2(u) (the Schur complement of the optical block,
    eqmain:lambda_0 on the relaxed crystal) fails (:func:`~yieldphonon.numeric.basis.homogeneous.long_wave_root`).
``long-wave-unrelaxed`` (affine, for contrast)
    The same with the sublattices clamped at s = 0. The affine crystal is not in equilibrium, so this is not a
    criterion of a real state and never counts as ``first``.
``finite-k`` (relaxed)
    An isolated zone phonon of any branch of the relaxed D(k) goes soft
    (:func:`~yieldphonon.numeric.basis.zone_criteria.finite_k_root`).
``born`` (relaxed)
    Born's criterion for the stressed crystal with the relaxed elastic constants
    (:func:`~yieldphonon.numeric.basis.homogeneous.born_root`).

Plus ``lattice``: the periodic N x N x N (N x N) crystal's yield (every branch at the commensurate k, the
zone-centre optical modes included; :func:`~yieldphonon.numeric.basis.zone_criteria.lattice_root`).

``first`` is the first of the relaxed criteria to fail; criteria whose strains agree to
:data:`~yieldphonon.numeric.stability.TIE_RTOL` fail together (``simultaneous``), and the first of them in the
order optical-gamma, long-wave, finite-k, born is named, as for Bravais. ``instability`` is the first dynamical
one (optical-gamma, long-wave or finite-k; Born concerns homogeneous strains). Every strain is signed (the
loading sense); None: the criterion holds on the relaxed path as far as it reaches (``reach``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from yieldphonon.errors import ConvergenceError, ParameterError, check_int
from yieldphonon.model.basis_model import BasisModel, check_basis_model
from yieldphonon.numeric.basis.homogeneous import born_root, long_wave_root
from yieldphonon.numeric.basis.track import path_track
from yieldphonon.numeric.basis.zone_criteria import (
    KEEP_OUT,
    finite_k_root,
    lattice_root,
)
from yieldphonon.numeric.criteria import (
    BornCriterion,
    Criterion,
    FiniteKCriterion,
    LongWaveCriterion,
    nan_float,
    nan_vector,
    tensor,
)
from yieldphonon.numeric.stability import TIE_RTOL
from yieldphonon.outputs import Described, Variable

__all__ = ["CRITERIA", "MAX_LATTICE_MODES", "RELAXED", "BasisStability", "LatticeCriterion", "OpticalCriterion",
           "basis_stability"]

MAX_LATTICE_MODES = 10**7
"""Most modes (every branch at every commensurate k) of the periodic crystal basis_stability checks (~2 min)."""

CRITERIA = ("long-wave", "long-wave-unrelaxed", "optical-gamma", "finite-k", "born")
"""The keys of ``summary()["criteria"]``."""
RELAXED = {"long-wave": "relaxed", "long-wave-unrelaxed": "affine (unrelaxed)", "optical-gamma": "relaxed",
           "finite-k": "relaxed", "born": "relaxed"}
"""Which crystal each criterion is evaluated on."""
ORDER = {"optical-gamma": 0, "long-wave": 1, "finite-k": 2, "born": 3}


@dataclass(frozen=True, kw_only=True)
class OpticalCriterion(Criterion):
    """The zone-centre optical (shuffle) criterion: H_ss positive definite on the relaxed path.

    Attributes
    ----------
    mode : tuple of tuple of float, shape (n_sites, d), or None
        The soft shuffle (the lowest eigenvector of H_ss, site 0 fixed), lab frame.
    eigenvalue : float or None
        H_ss's lowest eigenvalue at the stable end of the bracket (units kappa d^(alpha-1)).
    bracket : tuple of float or None
        (last stable, first unstable) strain.
    note : str or None
        Why it was not followed further (the relaxed path ends for another reason).
    """

    name: str = "optical-gamma"
    mode: tuple[tuple[float, ...], ...] | None = None
    eigenvalue: float | None = None
    bracket: tuple[float, float] | None = None
    note: str | None = None

    def _json(self) -> dict[str, Any]:
        out = super()._json()
        if self.mode is not None:
            out.update(mode=[list(r) for r in self.mode], eigenvalue=self.eigenvalue,
                       bracket=None if self.bracket is None else list(self.bracket))
        if self.note is not None:
            out["note"] = self.note
        return out


@dataclass(frozen=True, kw_only=True)
class LatticeCriterion(Criterion):
    """The periodic crystal's yield: the first strain where a commensurate eigenvalue of D(k) goes negative.

    Attributes
    ----------
    cells : tuple of int
    k_soft : tuple of tuple of float
        The soft wave vectors (lab frame, 1/d; (0, ..., 0): the zone-centre optical mode).
    m_soft : tuple of tuple of int
        Their integer coordinates (k = sum_i (m_i / N_i) b_i).
    optical : bool
        It yields where the relaxed path ends at the zone-centre optical instability.
    """

    name: str = "lattice"
    cells: tuple[int, ...] = ()
    k_soft: tuple[tuple[float, ...], ...] = ()
    m_soft: tuple[tuple[int, ...], ...] = ()
    optical: bool = False

    def _json(self) -> dict[str, Any]:
        out = super()._json()
        out.update(cells=list(self.cells), k_soft=[list(k) for k in self.k_soft], m_soft=[list(m) for m in self.m_soft],
                   optical=self.optical)
        return out


@dataclass(frozen=True, kw_only=True)
class BasisStability(Described):
    """The criteria of a crystal with a basis along its loading path.

    Attributes
    ----------
    model : BasisModel
    stable_at_rest : bool
        All four relaxed criteria hold at gamma = 0.
    reach : float
        |gamma| up to which the relaxed path exists (gamma_max, or where it ends).
    long_wave, long_wave_unrelaxed : LongWaveCriterion
        Relaxed and affine strong ellipticity (names ``long-wave``, ``long-wave-unrelaxed``).
    optical : OpticalCriterion
    finite_k : FiniteKCriterion
    born : BornCriterion
    lattice : LatticeCriterion
    first : str or None
        The first relaxed criterion to fail (None: none on the path; see the module for ties).
    gamma_first : float or None
    simultaneous : tuple of str
    instability : str or None
        The first dynamical one (optical-gamma, long-wave or finite-k).
    gamma_c : float or None
    seconds : float
    """

    model: BasisModel
    stable_at_rest: bool
    reach: float
    long_wave: LongWaveCriterion
    long_wave_unrelaxed: LongWaveCriterion
    optical: OpticalCriterion
    finite_k: FiniteKCriterion
    born: BornCriterion
    lattice: LatticeCriterion
    first: str | None
    gamma_first: float | None
    simultaneous: tuple[str, ...]
    instability: str | None
    gamma_c: float | None
    seconds: float

    @property
    def criteria(self) -> dict[str, Criterion]:
        """``{name: Criterion}`` in the order of :data:`CRITERIA`."""
        return {"long-wave": self.long_wave, "long-wave-unrelaxed": self.long_wave_unrelaxed,
                "optical-gamma": self.optical, "finite-k": self.finite_k, "born": self.born}

    def first_mode(self) -> dict[str, Any] | None:
        """The mode of the first criterion: u_c and polarisation, the shuffle, k_soft or Born's strain."""
        c = self.criteria.get(self.first or "")
        if c is None:
            return None
        out = c.to_json()
        out.pop("gamma", None)
        return out

    def summary(self) -> dict:
        """JSON-ready: ``criteria`` (the keys of :data:`CRITERIA`, each with ``gamma`` and ``crystal``: relaxed or
        affine), ``first``, ``gamma_first``, ``simultaneous``, ``instability``, ``gamma_c``, ``lattice``, ``reach``."""
        crit = {k: {**c.to_json(), "crystal": RELAXED[k]} for k, c in self.criteria.items()}
        return {"model": self.model.describe(), "stable_at_rest": self.stable_at_rest, "reach": self.reach,
                "criteria": crit, "first": self.first, "gamma_first": self.gamma_first,
                "simultaneous": list(self.simultaneous), "first_mode": self.first_mode(),
                "instability": self.instability, "gamma_c": self.gamma_c,
                "lattice": {**self.lattice.to_json(), "crystal": "relaxed"}}

    def variables(self) -> dict:
        """Each criterion's signed strain (NaN: it holds on the path), u_c (relaxed and affine), k_soft."""
        d = self.model.dim
        num = nan_float

        def vec(v) -> np.ndarray:
            return nan_vector(v, d)

        return {
            "gamma_first": Variable(num(self.gamma_first), (), "1", "strain where the first relaxed criterion fails"),
            "gamma_long_wave": Variable(num(self.long_wave.gamma), (), "1",
                                        "strain where strong ellipticity of the relaxed crystal fails"),
            "gamma_long_wave_unrelaxed": Variable(num(self.long_wave_unrelaxed.gamma), (), "1",
                                                  "strain where strong ellipticity of the affine crystal fails"),
            "gamma_optical": Variable(num(self.optical.gamma), (), "1",
                                      "strain where the zone-centre Hessian of the internal shifts stops being "
                                      "positive definite"),
            "gamma_finite_k": Variable(num(self.finite_k.gamma), (), "1",
                                       "strain where a zone phonon of the relaxed crystal goes soft"),
            "gamma_born": Variable(num(self.born.gamma), (), "1", "strain where Born's criterion (relaxed) fails"),
            "gamma_lattice": Variable(num(self.lattice.gamma), (), "1", "yield strain of the periodic crystal"),
            "u_c": Variable(vec(self.long_wave.soft_direction), ("dim",), "1", "relaxed long-wave soft direction"),
            "u_c_unrelaxed": Variable(vec(self.long_wave_unrelaxed.soft_direction), ("dim",), "1",
                                      "affine long-wave soft direction"),
            "k_soft": Variable(vec(self.finite_k.k), ("dim",), "wavenumber", "soft finite-k wave vector (relaxed)")}

    def text(self) -> str:
        """A row per criterion (the crystal it is on: relaxed or affine), then the periodic crystal and the first."""
        def g(c) -> str:
            return "never (on the path)" if c.gamma is None else ("at rest" if c.gamma == 0 else f"{c.gamma:.12g}")

        def r(v) -> str:
            return str(np.round(np.asarray(v, dtype=float), 6).tolist())

        lw, lu, op, fk = self.long_wave, self.long_wave_unrelaxed, self.optical, self.finite_k
        rows = [("criterion", "crystal", "fails at gamma", "mode"),
                ("optical-gamma (H_ss)", "relaxed", g(op), "" if op.mode is None else f"shuffle {r(op.mode)}"),
                ("long-wave (Lambda_2)", "relaxed", g(lw),
                 "" if lw.soft_direction is None else f"u_c = {r(lw.soft_direction)}, pol {r(lw.polarisation)}"),
                ("long-wave (Lambda_2)", "affine", g(lu),
                 "" if lu.soft_direction is None else f"u_c = {r(lu.soft_direction)}"),
                ("finite-k (all branches)", "relaxed", g(fk), "" if fk.k is None else f"k = {r(fk.k)}"),
                ("Born (stressed stiffness)", "relaxed", g(self.born), "")]
        w = [max(len(x[i]) for x in rows) for i in range(4)]
        reach = ("" if self.reach >= self.model.gamma_max * (1 - 1e-12)
                 else f" (the relaxed path ends at |gamma| = {self.reach:.12g})")
        lines = [f"{self.model.label}: {'stable' if self.stable_at_rest else 'UNSTABLE'} at rest{reach}"]
        lines += ["  " + "  ".join(x[i].ljust(w[i]) for i in range(4)) for x in rows]
        lat = self.lattice
        cells = " x ".join(map(str, lat.cells))
        lines.append(f"  periodic {cells} crystal (relaxed, every branch): yields at " + g(lat)
                     + (" (the zone-centre optical mode)" if lat.optical else
                        f", k_soft m = {[list(m) for m in lat.m_soft]}" if lat.m_soft else ""))
        if self.first:
            others = ", ".join(x for x in self.simultaneous if x != self.first)
            lines.append(f"  first to fail (relaxed criteria): {self.first} at gamma = {self.gamma_first:.12g}"
                         + (f" (together with {others}, to 1e-11)" if others else ""))
        lines.append("  long-wave-unrelaxed (affine, sublattices clamped) is for contrast only: not a state in "
                     "equilibrium, never 'first'")
        return "\n".join(lines)


def _lw(root, name, note=None) -> LongWaveCriterion:
    if root.gamma is None:
        return LongWaveCriterion(name=name, gamma=None, note=note)
    sd = root.payload
    th = None
    if sd is not None and len(sd.u) == 2:
        th = float(np.mod(np.arctan2(sd.u[1], sd.u[0]), np.pi))
    return LongWaveCriterion(name=name, gamma=root.gamma, unstable_at_rest=root.gamma == 0.0, kind="long-wave",
                             soft_direction=tuple(float(x) for x in sd.u), theta_c=th,
                             polarisation=tuple(float(x) for x in sd.polarisation))


def basis_stability(model, M=None, N=6) -> BasisStability:
    """All criteria of a crystal with a basis along its loading path (cached per model, M and N).

    Parameters
    ----------
    model : BasisModel
    M : int, optional
        Zone grid points per reciprocal axis of the finite-k search (default 32 in 2D, 12 in 3D).
    N : int or tuple of int
        Cells along each primitive vector of the periodic crystal.

    Raises
    ------
    ConvergenceError
        The relaxed path is cut short by numerics (H_ss exactly singular in float64, Newton failing, a shift
        reaching the bond set's skin) before any criterion fails: the first instability is not determined
        (triangular-ab Hertz at h = 1e-8 and 1e-6, where the small particle's contacts vanish in float64). A path
        that reaches gamma_max, or ends at an optical instability, is an answer.

    Examples
    --------
    >>> m = BasisModel("hcp", "hertz", h=0.05, orientation="x=[2-1-10],y=[0001]")
    >>> r = basis_stability(m)
    >>> r.first, round(r.gamma_first, 9)
    ('long-wave', 0.104261837)
    """
    model = check_basis_model(model)
    try:
        key_n = tuple(int(check_int("N", n, minimum=1, maximum=10**6)) for n in
                      np.broadcast_to(np.asarray(N, dtype=object), (model.dim,)).tolist())
    except ValueError:
        raise ParameterError("N", f"must be an int or {model.dim} ints, got {N!r:.60}") from None
    modes = math.prod(key_n) * model.n_sites * model.dim
    if modes > MAX_LATTICE_MODES:
        raise ParameterError("N", f"the {' x '.join(map(str, key_n))} crystal has {modes:.3g} modes; at most "
                                  f"{MAX_LATTICE_MODES:.0e} for a crystal with a basis (every branch at every k)")
    return _cached(model, None if M is None else int(M), key_n)


@lru_cache(maxsize=64)
def _cached(model, M, N):
    return _basis_stability(model, M, N)


def _basis_stability(model, M, N) -> BasisStability:
    t0 = time.perf_counter()
    tr = path_track(model)
    ex = tr.optical
    if ex is not None:
        optical = OpticalCriterion(gamma=0.0 if ex.gamma_stable == 0 else float(ex.gamma),
                                   unstable_at_rest=ex.gamma_stable == 0, mode=tensor(ex.mode),
                                   eigenvalue=ex.eigenvalue, bracket=(ex.gamma_stable, ex.gamma_unstable))
    else:
        optical = OpticalCriterion(gamma=None, note=tr.end_note)
    if ex is not None and ex.gamma_stable == 0:  # no relaxed crystal to test
        nothing = "the relaxed crystal is unstable at rest (zone-centre optical)"
        lw = LongWaveCriterion(name="long-wave", gamma=None, note=nothing)
        lu = _lw(long_wave_root(tr, relaxed=False), "long-wave-unrelaxed")
        return BasisStability(model=model, stable_at_rest=False, reach=0.0, long_wave=lw, long_wave_unrelaxed=lu,
                              optical=optical, finite_k=FiniteKCriterion(gamma=None), born=BornCriterion(gamma=None),
                              lattice=LatticeCriterion(gamma=0.0, unstable_at_rest=True, optical=True),
                              first=None, gamma_first=None, simultaneous=(), instability=None,  # as Bravais:
                              gamma_c=None, seconds=time.perf_counter() - t0)  # no yield strain (optical says why)
    note = None if tr.reach >= model.gamma_max * (1 - 1e-12) else f"not on the relaxed path (up to |gamma| = {tr.reach:.12g})"
    lw = _lw(long_wave_root(tr, relaxed=True), "long-wave", note)
    lu = _lw(long_wave_root(tr, relaxed=False), "long-wave-unrelaxed")
    fr = finite_k_root(tr, M)
    fk = FiniteKCriterion(gamma=fr.gamma, unstable_at_rest=fr.gamma == 0.0,
                          k=None if fr.k is None else tuple(float(x) for x in fr.k),
                          k_reduced=None if fr.k_reduced is None else tuple(float(x) for x in fr.k_reduced),
                          k_over_bmin=fr.k_over_bmin, grid=fr.grid, keep_out=None if fr.gamma is not None else KEEP_OUT)
    br = born_root(tr)
    born = BornCriterion(gamma=br.gamma, unstable_at_rest=br.gamma == 0.0,
                         strain_mode=None if br.payload is None else tensor(br.payload),
                         min_eigenvalue=float(br.value_at_rest) if br.gamma == 0.0 else None)
    lr = lattice_root(tr, N)
    lat = LatticeCriterion(gamma=lr.gamma, unstable_at_rest=lr.gamma == 0.0, cells=lr.cells,
                           k_soft=tensor(lr.k_soft), m_soft=tuple(tuple(int(v) for v in m) for m in lr.m_soft),
                           optical=lr.optical)
    rel = {"optical-gamma": optical, "long-wave": lw, "finite-k": fk, "born": born}
    stable = all(c.gamma != 0.0 for c in rel.values())
    allc = sorted((abs(c.gamma), ORDER[n], n) for n, c in rel.items() if c.gamma is not None)
    first = gfirst = inst = gc = None
    ties: tuple[str, ...] = ()
    if allc and stable:  # as for Bravais: a crystal unstable at rest has no first criterion on the path
        ties = tuple(n for a, _, n in allc if a <= allc[0][0] * (1 + TIE_RTOL))
        first = min((x for x in allc if x[2] in ties), key=lambda x: x[1])[2]
        gfirst = rel[first].gamma
        dyn = [x for x in allc if x[2] != "born"]
        if dyn:
            dt = [x for x in dyn if x[0] <= dyn[0][0] * (1 + TIE_RTOL)]
            inst = min(dt, key=lambda x: x[1])[2]
            gc = rel[inst].gamma
    if stable and first is None and tr.end is not None:  # cut short by numerics, not by an instability: no answer
        raise ConvergenceError("gamma", f"no criterion fails on the relaxed path of {model.label} before it ends at "
                                        f"|gamma| = {tr.reach:.12g} ({tr.end_note}), so its first instability is not "
                                        "determined")
    return BasisStability(model=model, stable_at_rest=stable, reach=tr.reach, long_wave=lw, long_wave_unrelaxed=lu,
                          optical=optical, finite_k=fk, born=born, lattice=lat, first=first, gamma_first=gfirst,
                          simultaneous=ties if len(ties) > 1 else (), instability=inst, gamma_c=gc,
                          seconds=time.perf_counter() - t0)
