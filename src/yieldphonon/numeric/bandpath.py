r"""Phonon bands along the high-symmetry path of the Brillouin zone, at any strain (phonopy's band structure).

Every branch omega_j(k) = sign(w_j) sqrt(|w_j|), the w_j the eigenvalues of Lambda(k)
(eqmain:eigenvalue_equation), ascending; negative = an unstable mode (omega^2 < 0), as phonopy writes
imaginary frequencies. Units d = m = kappa = 1: k in 1/d with 2 pi included (lab frame), omega in
sqrt(kappa d^(alpha - 1) / m).

The path
--------
Labelled points are fixed in *reduced coordinates* q of the model's own primitive reciprocal vectors,
k = q . b(gamma) (rows b_i of :meth:`~yieldphonon.model.Model.reciprocal_vectors`). Under the strain the
crystal's rows s_i(gamma) = s_i(0) F^T give b(gamma) = b(0) F(gamma)^{-1}, i.e.

    k_sheared = F(gamma)^{-T} k_unsheared,

so the same q labels the same zone point of the sheared crystal: k.R = 2 pi q.n on every lattice vector
R = n.s(gamma), the phases e^{i k.R} of the mode (X: neighbouring planes in antiphase) are those of the
unsheared crystal. The path is the standard one of the *unsheared* crystal, mapped through F^{-T}; F^{-T} is
not a rotation, so the mapped points lie on the image of the unsheared zone's faces, not on the sheared
zone's own (whose Bragg planes move otherwise) -- shear breaks the symmetry that made them special.

3D
    seekpath (HPKOT recipe) on the primitive cell at gamma = 0 (lab frame), through
    ``get_path_orig_cell``: seekpath standardises the cell, finds the Bravais type and its path, and returns
    the points in reduced coordinates of the cell given, which are this q. Checked on every call: each
    point's |k| equals its |k| in seekpath's standardised cell (to 1e-9); for fcc X is at 2 pi/a, L at
    sqrt(3) pi/a, W at sqrt(5) pi/a, K and U at 3 pi/(sqrt(2) a) from Gamma (a = sqrt(2) spacing, the cube).
2D (fixed, from the reciprocal vectors)
    triangular Gamma-M-K-Gamma: M = b_1/2, K = (2 b_1 + b_2)/3 (b_1, b_2 at 120 degrees; (b_1 + b_2)/3 at
    60); square Gamma-X-M-Gamma: X = b_1/2, M = (b_1 + b_2)/2.
``S_c`` (every model that yields)
    The zone boundary along the soft direction u_c of the continuum yield point, at gamma_c (its q then
    follows the strain like the others): ``"GAMMA-S_c"`` is a segment through the soft direction, where the
    lowest branch turns negative past yield.

Points per segment include both ends (phonopy's layout; a junction appears twice); the distance runs on
across a break (``"X-U|K-GAMMA"``). Files: :func:`yieldphonon.numeric.modefile.write_band_yaml` (phonopy's
band.yaml), :meth:`BandPath.to_dataset` (xarray).
"""

from __future__ import annotations

import importlib
import itertools
import math
import re
import warnings as _warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.errors import ParameterError, YieldphononError, check_finite, check_int
from yieldphonon.model import is_basis_model
from yieldphonon.model.values import read_only as _read_only
from yieldphonon.numeric.spectrum import frequency, omega2
from yieldphonon.numeric.strain import strain_axis
from yieldphonon.outputs import Described, Variable

if TYPE_CHECKING:
    from yieldphonon.model.model import Model

__all__ = ["BandPath", "band_path", "standard_path", "soft_point", "parse_path", "tex_label", "MAX_POINTS",
           "MAX_SEGMENTS", "MAX_EVALUATIONS"]

MAX_POINTS, MAX_SEGMENTS, MAX_EVALUATIONS = 10_001, 100, 2_000_000
"""Most points per segment, segments of a path (and special points), (strain, point) pairs of one call."""
_LABEL = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,15}")
_PATH_TEXT = re.compile(r"[A-Za-z0-9_Γ\-|, ]{1,400}")
_GREEK = {"GAMMA": r"\Gamma", "SIGMA": r"\Sigma", "DELTA": r"\Delta", "LAMBDA": r"\Lambda"}
SOFT = "S_c"


@dataclass(frozen=True)
class PathSpec:
    """A standard path: labelled points (label -> q, shape (dim,)), segments (pairs of labels), where from."""

    points: Mapping
    segments: tuple
    source: str
    warnings: tuple = ()


def tex_label(label) -> str:
    """The label for a plot or phonopy's band.yaml: ``"GAMMA"`` -> ``"$\\Gamma$"``, ``"W_2"`` -> ``"$W_2$"``."""
    head, _, sub = str(label).partition("_")
    head = _GREEK.get(head, head)
    return f"${head}_{{{sub}}}$" if sub else f"${head}$"


def _spglib_cell(model) -> tuple:
    """(lattice rows, fractional positions, species numbers) of the unsheared crystal for spglib / seekpath."""
    if is_basis_model(model):
        lat = model.lattice
        return (model.primitive_vectors(0.0).tolist(), [[float(x) for x in p] for p in lat.positions],
                [int(x) + 1 for x in lat.species])
    return model.primitive_vectors(0.0).tolist(), [[0.0, 0.0, 0.0]], [1]


def _seekpath(model) -> PathSpec:
    try:  # optional (the interop extra); import_module: no stubs needed
        seekpath = importlib.import_module("seekpath")
    except ImportError:
        raise ParameterError("path", "3D standard paths need seekpath: pip install 'yieldphonon[interop]'") from None
    cell = _spglib_cell(model)
    with _warnings.catch_warnings(record=True) as caught:
        _warnings.simplefilter("always")
        try:
            orig = seekpath.get_path_orig_cell(cell, with_time_reversal=True)
        except Exception as exc:  # noqa: BLE001 - seekpath's own refusal (e.g. a cell that is not primitive)
            raise ParameterError("path", f"seekpath finds no standard path for the cell of {model.label} ({exc}); "
                                         "give path= and special= points") from None
        std = seekpath.get_path(cell, with_time_reversal=True)
    B0 = model.reciprocal_vectors(0.0)
    Bs = np.asarray(std["reciprocal_primitive_lattice"], dtype=float)
    points = {}
    for name, q in orig["point_coords"].items():
        q = np.asarray(q, dtype=float)
        got, want = float(np.linalg.norm(q @ B0)), float(np.linalg.norm(np.asarray(std["point_coords"][name]) @ Bs))
        if abs(got - want) > 1e-9 * max(1.0, want):  # the mapping to this cell's reciprocal vectors
            raise YieldphononError(f"seekpath's point {name} maps to |k| = {got!r}, not {want!r}")
        points[name] = _frozen(np.where(np.abs(q) < 1e-12, 0.0, q))
    src = f"seekpath {seekpath.__version__} (HPKOT), {orig['bravais_lattice_extended']}"
    ours = tuple(str(w.message) for w in caught if getattr(w.category, "__module__", "").startswith("seekpath"))
    return PathSpec(MappingProxyType(points), tuple(map(tuple, orig["path"])), src, ours)  # seekpath's edge cases


def _fixed_2d(model) -> PathSpec:
    B = model.reciprocal_vectors(0.0)
    g = (model.lattice.lattice if is_basis_model(model) else model.lattice).gram_float  # the cell's shape
    n1, n2 = math.sqrt(g[0, 0]), math.sqrt(g[1, 1])
    cosine = g[0, 1] / (n1 * n2)
    if abs(n1 - n2) <= 1e-9 * n1 and abs(abs(cosine) - 0.5) <= 1e-9:
        K = (2 / 3, 1 / 3) if float(B[0] @ B[1]) < 0 else (1 / 3, 1 / 3)
        pts = {"GAMMA": (0.0, 0.0), "M": (0.5, 0.0), "K": K}
        segs, kind = (("GAMMA", "M"), ("M", "K"), ("K", "GAMMA")), "hexagonal"
    elif abs(n1 - n2) <= 1e-9 * n1 and abs(cosine) <= 1e-9:
        pts = {"GAMMA": (0.0, 0.0), "X": (0.5, 0.0), "M": (0.5, 0.5)}
        segs, kind = (("GAMMA", "X"), ("X", "M"), ("M", "GAMMA")), "square"
    else:
        raise ParameterError("path", f"no standard path for the 2D lattice {model.lattice.name!r} (only "
                                     "triangular and square ones): give path= and special= points")
    return PathSpec(MappingProxyType({k: _frozen(v) for k, v in pts.items()}), segs, f"fixed 2D ({kind})")


def _frozen(a):
    return _read_only(np.array(a, dtype=float))


@lru_cache(maxsize=32)
def standard_path(model) -> PathSpec:
    """The standard path of the unsheared crystal (module notes): seekpath in 3D, fixed in 2D (cached)."""
    return _seekpath(model) if model.dim == 3 else _fixed_2d(model)


@lru_cache(maxsize=32)
def soft_point(model) -> np.ndarray:
    """q (dim,) of ``S_c``: the first zone's boundary along u_c at the continuum gamma_c (other strains: F^{-T}).

    t u_c with t = min |G|^2 / (2 u_c . G) over the reciprocal lattice vectors G of the crystal at gamma_c
    with u_c . G > 0 (the nearest Bragg plane), then q = t u_c b(gamma_c)^{-1}.
    """
    from yieldphonon.errors import NoYieldError
    from yieldphonon.numeric.yielding import continuum_yield

    try:
        cy = continuum_yield(model)
    except NoYieldError as exc:
        raise ParameterError("path", f"{SOFT} needs a yield point, and {exc.message}") from None
    B = model.reciprocal_vectors(cy.gamma_c)
    G = np.array([n for n in itertools.product(range(-3, 4), repeat=model.dim) if any(n)], dtype=float) @ B
    u = np.asarray(cy.u_c, dtype=float)
    ug, up = G @ u, G @ u > 1e-12 * np.linalg.norm(B)
    t = float(np.min(np.einsum("ij,ij->i", G[up], G[up]) / (2 * ug[up])))
    return _frozen(np.linalg.solve(B.T, t * u))


def _resolve_label(text, available):
    if not isinstance(text, str) or not (_LABEL.fullmatch(text) or text == "Γ"):
        raise ParameterError("path", f"a label is a letter then letters, digits or '_' (at most 16), got {text!r:.40}")
    name = "GAMMA" if text == "Γ" or text.upper() in ("G", "GAMMA") else text
    hits = [text] if text in available else [name] if name in available else [
        a for a in available if a.upper() == name.upper()]
    if len(hits) == 1:
        return hits[0]
    raise ParameterError("path", f"no point {text!r} on this crystal's path; valid: {', '.join(available)}")


def parse_path(path, available) -> tuple:
    """Segments (pairs of labels in ``available``) of ``"GAMMA-X-U|K-GAMMA"`` or of a sequence of pairs.

    A string: labels joined by ``-``, branches separated by ``|`` (or ``,``); ``G`` is ``GAMMA``. Any other
    character is refused (the text is matched, never evaluated).
    """
    if isinstance(path, str):
        if not _PATH_TEXT.fullmatch(path):
            raise ParameterError("path", "must be labels joined by '-' with '|' between branches (e.g. "
                                         f"'GAMMA-X-U|K-GAMMA'), letters, digits and '_' only; got {path!r:.60}")
        segs = []
        for branch in re.split(r"[|,]", path):
            labels = [t.strip() for t in branch.split("-")]
            if len(labels) < 2:
                raise ParameterError("path", f"each branch needs at least two labels, got {branch.strip()!r}")
            labels = [_resolve_label(t, available) for t in labels]
            segs += list(zip(labels[:-1], labels[1:]))
    else:
        try:
            pairs = [tuple(p) for p in path]
        except TypeError:
            raise ParameterError("path", f"must be a string or a sequence of label pairs, got {path!r:.60}") from None
        if any(len(p) != 2 for p in pairs):
            raise ParameterError("path", "a segment is a pair of labels (start, end)")
        segs = [(_resolve_label(a, available), _resolve_label(b, available)) for a, b in pairs]
    if not 1 <= len(segs) <= MAX_SEGMENTS:
        raise ParameterError("path", f"needs 1 to {MAX_SEGMENTS} segments, got {len(segs)}")
    return tuple(segs)


def _special(model, special) -> dict:
    if special is not None and (not isinstance(special, Mapping) or len(special) > MAX_SEGMENTS):
        raise ParameterError("special", f"must be a dict of at most {MAX_SEGMENTS} label -> q, got {special!r:.60}")
    out = {}
    for name, q in (special or {}).items():
        if not isinstance(name, str) or not _LABEL.fullmatch(name):
            raise ParameterError("special", f"a label is a letter then letters, digits or '_', got {name!r:.40}")
        check_finite("special", q)
        q = np.asarray(q, dtype=float)
        if q.shape != (model.dim,) or np.any(np.abs(q) > 100):
            raise ParameterError("special", f"{name}: reduced coordinates, {model.dim} numbers within +-100")
        out[name] = _frozen(q)
    return out


@dataclass(frozen=True, eq=False)
class BandPath(Described):
    """Every branch omega_j along a path of labelled zone points, at several strains (:func:`band_path`).

    Attributes
    ----------
    q : ndarray, shape (n_point, dim)
        Reduced coordinates (of the reciprocal vectors b_i(gamma); the same at every strain).
    k : ndarray, shape (n_strain, n_point, dim)
        Lab-frame wave vectors q . b(gamma) = F^{-T} k(0), 1/d with 2 pi.
    distance : ndarray, shape (n_point,)
        Distance along the unsheared path (1/d, 2 pi included): the common axis of every strain.
    distance_strained : ndarray, shape (n_strain, n_point)
        Distance along each sheared path.
    omega2 : ndarray, shape (n_strain, n_point, dim)
        Eigenvalues of Lambda(k) (eqmain:eigenvalue_equation), ascending; units kappa d^(alpha-1)/m.
    segments : tuple of (str, str)
    segment_nqpoint : tuple of int
    points : dict
        Label -> q (dim,) of the labels on the path.
    strains : list of Strain
    model : Model
    source : str
        seekpath and the Bravais type, or the fixed 2D path.
    warnings : tuple of str
    """

    q: np.ndarray
    k: np.ndarray
    distance: np.ndarray
    distance_strained: np.ndarray
    omega2: np.ndarray
    segments: tuple
    segment_nqpoint: tuple
    points: dict
    strains: list
    model: Model
    source: str
    warnings: tuple = field(default=())

    @property
    def omega(self) -> np.ndarray:
        """Signed omega_j, shape (n_strain, n_point, dim) (negative: unstable)."""
        return frequency(self.omega2)

    def ticks(self, strained=None):
        """(positions, labels): the labelled points along ``distance`` (or ``distance_strained[strained]``);
        a break between branches is one tick ``"U|K"``."""
        d = self.distance if strained is None else self.distance_strained[strained]
        ends = np.cumsum(self.segment_nqpoint)
        pos, lab = [float(d[0])], [self.segments[0][0]]
        for i, (a, b) in enumerate(self.segments):
            nxt = self.segments[i + 1][0] if i + 1 < len(self.segments) else b
            pos.append(float(d[ends[i] - 1]))
            lab.append(b if nxt == b else f"{b}|{nxt}")
        return np.array(pos), lab

    def variables(self, dgammas=None) -> dict:
        """omega, omega2 (strain x point x branch), k, q, the distances, the segment of each point, the ticks
        (``tick``) and the strain axis (``dgammas``: the Delta_gamma asked for)."""
        pos, lab = self.ticks()
        seg = np.repeat(np.arange(len(self.segments)), self.segment_nqpoint)
        return {"omega": Variable(self.omega, ("strain", "point", "branch"), "frequency",
                                  "signed omega_j (eqmain:eigenvalue_equation)"),
                "omega2": Variable(self.omega2, ("strain", "point", "branch"), "frequency^2", "omega_j^2"),
                "k": Variable(self.k, ("strain", "point", "dim"), "wavenumber", "lab-frame k = F^-T k(0)"),
                "q": Variable(self.q, ("point", "dim"), "1", "reduced coordinates of the b_i (every strain)"),
                "distance": Variable(self.distance, ("point",), "wavenumber", "distance along the unsheared path"),
                "distance_strained": Variable(self.distance_strained, ("strain", "point"), "wavenumber",
                                              "distance along the sheared path"),
                "segment": Variable(seg, ("point",), "count", "segment of the point"),
                "tick_distance": Variable(pos, ("tick",), "wavenumber", "labelled points along distance"),
                "tick_label": Variable(np.array(lab), ("tick",), "1", "labels (seekpath's names)"),
                **strain_axis(self.strains, dgammas)}

    def to_dataset(self, parameters=None, dgammas=None):
        """An :class:`xarray.Dataset` (dims strain, point, branch, tick), distance, segment, tick_distance and
        tick_label as coordinates."""
        from yieldphonon.outputs import _to_xarray, provenance

        ds = _to_xarray(self.variables(dgammas), provenance(self.model, parameters))
        return ds.set_coords(["distance", "distance_strained", "segment", "tick_distance", "tick_label", "q"])

    def _labelled(self):
        """(label, point index) of every labelled point in path order (both sides of a break)."""
        n, out = self.segment_nqpoint[0], []
        for i, (a, b) in enumerate(self.segments):
            if i == 0 or a != self.segments[i - 1][1]:
                out.append((a, i * n))
            out.append((b, (i + 1) * n - 1))
        return out

    def _min_away(self):
        """(min, argmin) over k != 0 of the lowest branch, per strain (omega = 0 at Gamma)."""
        w = np.where(np.any(self.q != 0, axis=1), self.omega[..., 0], np.inf)
        return w.min(axis=1), w.argmin(axis=1)

    def summary(self) -> dict:
        """JSON-ready: segments, the labels' q and tick distances, the strains, distance and omega."""
        pos, lab = self.ticks()
        w = self.omega
        return {"segments": [list(s) for s in self.segments], "segment_nqpoint": list(self.segment_nqpoint),
                "points": {k: v.tolist() for k, v in self.points.items()}, "tick_labels": lab,
                "tick_distance": pos.tolist(), "gamma": [s.gamma for s in self.strains],
                "dgamma": [s.dgamma for s in self.strains], "source": self.source,
                "min_omega": self._min_away()[0].tolist(), "negative_points": (w[..., 0] < 0).sum(axis=1).tolist(),
                "distance": self.distance.tolist(), "omega": w.tolist(), "warnings": list(self.warnings)}

    def text(self) -> str:
        """Per strain: omega_j at each labelled point and the lowest branch's minimum (where, how many < 0)."""
        lines = [f"bands along {'-'.join(self.ticks()[1])} ({self.source}), {len(self.segments)} segments x "
                 f"{self.segment_nqpoint[0]} points; {self.model.label}"]
        w, (wmin, jmin) = self.omega, self._min_away()
        for s, st in enumerate(self.strains):
            a, b = self.segments[int(jmin[s]) // self.segment_nqpoint[0]]
            lines.append(f"gamma = {st.gamma:.12g}: min omega_0 (k != 0) = {wmin[s]:.6g} on {a}-{b} (distance "
                         f"{self.distance[jmin[s]]:.6g}), {(w[s, :, 0] < 0).sum()} points with omega_0 < 0")
            lines += [f"  {name:>8}: " + " ".join(f"{x: .6g}" for x in w[s, i]) for name, i in self._labelled()]
        return "\n".join(lines + ["(use --out FILE.npz|.nc|.yaml or --json for the bands)"])


@logged
def band_path(model, *, gamma=None, dgamma=None, path=None, points=51, special=None, reference="continuum",
              cells=None) -> BandPath:
    """Every branch omega_j along the standard path of the unsheared crystal, carried to each strain by F^{-T}.

    Parameters
    ----------
    model : Model or BasisModel
        A crystal with a basis has every branch (n_sites d) of its relaxed crystal
        (:func:`yieldphonon.numeric.basis.omega2`), its path from its own cell and species (seekpath: hcp's
        GAMMA-M-K-GAMMA-A-L-H-A|L-M|H-K); ``dgamma`` below its relaxed long-wave strain where that fails first
        (:func:`~yieldphonon.numeric.strain.resolve_strain`).
    gamma, dgamma : float or sequence of float, optional
        The strains (at most 100; :func:`~yieldphonon.numeric.strain.resolve_strain`); neither: gamma = 0.
    path : str or sequence of (str, str), optional
        ``"GAMMA-X-U|K-GAMMA"`` or label pairs (:func:`parse_path`) from the standard points, ``S_c`` and
        ``special``; default the standard path (module notes).
    points : int
        Points per segment, both ends included (phonopy's BAND_POINTS), 2 ... MAX_POINTS.
    special : dict, optional
        Extra labels -> reduced coordinates q, shape (dim,) (they follow the strain like the others).
    reference, cells
        The gamma_c that ``dgamma`` is measured from.

    Returns
    -------
    BandPath
        q (n_point, dim), k (n_strain, n_point, dim) in 1/d with 2 pi, omega2 and omega (n_strain, n_point,
        dim), distances, segments, labels.
    """
    from yieldphonon.model.model import check_model
    from yieldphonon.numeric.dispersion import strains as _strains

    basis = is_basis_model(model)
    if not basis:
        model = check_model(model)
    points = check_int("points", points, minimum=2, maximum=MAX_POINTS)
    extra = _special(model, special)
    if gamma is None and dgamma is None:
        gamma = 0.0
    sts = _strains(model, gamma, dgamma, reference, cells)
    std = None if path is not None and _only_extra(path, extra) else standard_path(model)
    avail = {**(std.points if std else {}), **extra}
    segs = parse_path(path, [*avail, *([] if SOFT in avail else [SOFT])]) if path is not None else (
        std.segments if std else ())
    if any(SOFT in s for s in segs) and SOFT not in avail:
        avail[SOFT] = soft_point(model)
    if len(sts) * len(segs) * points > MAX_EVALUATIONS:
        raise ParameterError("points", f"strains x segments x points must be at most {MAX_EVALUATIONS:.0e}")
    t = np.linspace(0.0, 1.0, points)[:, None]
    q = np.concatenate([avail[a] + (avail[b] - avail[a]) * t for a, b in segs])

    def lengths(B):
        seg = np.array([np.linalg.norm((avail[b] - avail[a]) @ B) for a, b in segs])
        start = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
        return (start[:, None] + seg[:, None] * t[:, 0][None, :]).ravel()

    K = np.array([q @ model.reciprocal_vectors(st.gamma) for st in sts])
    if basis:  # every branch of the relaxed crystal (acoustic and optical)
        from yieldphonon.numeric.basis import omega2 as basis_omega2

        W = np.array([basis_omega2(model, K[i], st.gamma) for i, st in enumerate(sts)])
        # at k = 0 the d acoustic eigenvalues vanish by translation invariance; an eigensolver leaves them at
        # +-(rounding of the largest), which would read as unstable modes: zero them where they are that small
        at0 = np.all(K == 0, axis=-1)
        ac = W[..., :model.dim]
        tiny = np.abs(ac) <= 64 * np.finfo(float).eps * np.abs(W).max(axis=-1, keepdims=True)
        W[..., :model.dim] = np.where(at0[..., None] & tiny, 0.0, ac)
    else:
        W = np.array([omega2(model, K[i], st.gamma) for i, st in enumerate(sts)])
    return BandPath(q=q, k=K, distance=lengths(model.reciprocal_vectors(0.0)),
                    distance_strained=np.array([lengths(model.reciprocal_vectors(st.gamma)) for st in sts]),
                    omega2=W, segments=segs, segment_nqpoint=(points,) * len(segs),
                    points={k: avail[k] for k in dict.fromkeys(x for s in segs for x in s)}, strains=sts,
                    model=model, source=std.source if std else "given points",
                    warnings=tuple(std.warnings if std else ()) + tuple(w for st in sts for w in st.warnings))


def _only_extra(path, extra):
    """Whether every label of ``path`` is one of ``extra`` (then no standard path is needed)."""
    try:
        return bool(extra) and bool(parse_path(path, [*extra, SOFT]))
    except ParameterError:
        return False

