r"""Three stability criteria of the infinite crystal along the loading path, side by side.

``long-wave``
    Strong ellipticity: min over unit u of lambda_min(Lambda_2(u)) > 0
    (:mod:`~yieldphonon.numeric.yielding`); fails at the continuum gamma_c, by a
    softening or, where a bond's stiffness jumps as it crosses its cutoff, by a
    ``stiffness-jump``.
``finite-k``
    min over the Brillouin zone, away from k = 0, of lambda_min(Lambda(k)) > 0
    at isolated wave vectors (:mod:`~yieldphonon.numeric.finite_k`): a
    zone-interior or zone-boundary phonon may go soft first (as in the
    ideal-strength literature on fcc metals).
``born``
    Born's criterion for the stressed crystal: the symmetrised stress-strain
    coefficients positive definite (:mod:`~yieldphonon.numeric.elastic`). It
    concerns homogeneous strains and is not a dynamical instability; under
    stress it differs from the long-wave criterion.

The crystal yields at the first of long-wave and finite-k (``instability``:
``long-wave``, ``stiffness-jump`` or ``finite-k``); Born's strain is reported
beside them. Every strain is signed (the loading sense). A crystal unstable at
rest is reported with its mode and no strains along the path are searched.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from yieldphonon._timing import logged
from yieldphonon.model.model import Model, check_model
from yieldphonon.errors import NoYieldError
from yieldphonon.numeric.criteria import (BornCriterion, Criterion, FiniteKCriterion, LongWaveCriterion, nan_float,
                                          nan_vector, tensor)
from yieldphonon.numeric.elastic import born_min_eigenvalue
from yieldphonon.numeric.finite_k import KEEP_OUT, finite_k_curve, finite_k_yield
from yieldphonon.numeric.geometry import scan_strains
from yieldphonon.numeric.roots import bracketed_root
from yieldphonon.outputs import Described, Variable

__all__ = ["Criterion", "StabilityReport", "stability", "first_instability", "finite_k_yield", "born_yield",
           "criteria_curves", "KEEP_OUT", "INSTABILITIES", "PATHS"]

TIE_RTOL = 1e-11
"""Criteria whose failure strains agree to this relative tolerance fail together (``simultaneous``): the finite-k
and Born strains are float64 roots, good to about 1e-12 relative (the long-wave one is refined with mpmath)."""
INSTABILITIES = ("long-wave", "stiffness-jump", "finite-k")
"""The kinds of the first dynamical instability (``StabilityReport.instability``)."""


def born_yield(model) -> BornCriterion:
    """Born's criterion: the first strain where the stressed stiffness B loses positive definiteness.

    The scan's strains in one batch, then the root between the last positive and the first non-positive one.
    """
    s = model.sense
    grid = s * scan_strains(model)
    vals, _ = born_min_eigenvalue(model, grid)
    w0, e0 = born_min_eigenvalue(model, 0.0)
    if not w0 > 0:
        return BornCriterion(gamma=0.0, unstable_at_rest=True, min_eigenvalue=float(w0),
                             strain_mode=tensor(e0))
    neg = np.nonzero(vals <= 0)[0]
    if neg.size == 0:
        return BornCriterion(gamma=None)
    i = int(neg[0])
    g, _, e = bracketed_root(lambda x: born_min_eigenvalue(model, x), grid[i - 1], grid[i],
                             (vals[i - 1], None), (vals[i], None), method="Born criterion")
    if e is None:
        _, e = born_min_eigenvalue(model, g)
    return BornCriterion(gamma=float(g), strain_mode=tensor(e))


@dataclass(frozen=True, kw_only=True)
class StabilityReport(Described):
    """The stability of a model along its loading path.

    Attributes
    ----------
    model : Model
    stable_at_rest : bool
    at_rest : dict
        The most unstable long-wave mode at rest (``k_direction``,
        ``polarisation``, ``lambda_min``) and Born's smallest eigenvalue there.
    long_wave : LongWaveCriterion
    finite_k : FiniteKCriterion
    born : BornCriterion
    instability : str or None
        ``"long-wave"``, ``"stiffness-jump"`` or ``"finite-k"``: which dynamical
        instability comes first (None: unstable at rest, or none on the path).
    gamma_c : float or None
        The strain of that instability.
    first : str or None
        The first of all three criteria to fail (``"long-wave"``, ``"finite-k"``, ``"born"``).
    simultaneous : tuple of str
        Criteria failing at the same strain (to TIE_RTOL) as the first.
    """

    model: Model
    stable_at_rest: bool
    at_rest: dict
    long_wave: LongWaveCriterion
    finite_k: FiniteKCriterion
    born: BornCriterion
    instability: str | None
    gamma_c: float | None
    first: str | None
    seconds: float
    simultaneous: tuple[str, ...] = ()

    def yield_summary(self) -> dict:
        """JSON-ready, the yield point only (``yieldphonon yield --json``): gamma_c, the instability and its mode
        (theta_c, u_c, polarisation and error bound of a long wave, the bond of a stiffness jump, k of a finite-k
        mode); the whole report is :meth:`summary`."""
        lw = self.long_wave
        long = self.instability in ("long-wave", "stiffness-jump")
        fk = self.finite_k.k

        def vec(v) -> list[float] | None:
            return None if v is None or not long else list(v)

        out: dict[str, Any] = {"gamma_c": self.gamma_c, "stable_at_rest": self.stable_at_rest, "instability": self.instability,
               "theta_c": lw.theta_c if long else None, "soft_direction": vec(lw.soft_direction),
               "polarisation": vec(lw.polarisation), "relative_error": lw.relative_error if long else None,
               "bond": list(lw.bond) if self.instability == "stiffness-jump" and lw.bond is not None else None,
               "k_soft": [list(fk)] if self.instability == "finite-k" and fk is not None else []}
        if not self.stable_at_rest:
            out["unstable_mode"] = self.at_rest
        return out

    def variables(self) -> dict:
        """Each criterion's signed strain (NaN: it holds on the path), gamma_c, u_c and k_soft (NaN where none)."""
        d = self.model.dim
        num = nan_float

        def vec(v) -> np.ndarray:
            return nan_vector(v, d)

        lw = self.long_wave
        return {"gamma_c": Variable(num(self.gamma_c), (), "1", "yield strain: the first dynamical instability"),
                "gamma_long_wave": Variable(num(lw.gamma), (), "1", "strain where strong ellipticity fails"),
                "gamma_finite_k": Variable(num(self.finite_k.gamma), (), "1", "strain where a zone phonon goes soft"),
                "gamma_born": Variable(num(self.born.gamma), (), "1", "strain where Born's criterion fails"),
                "u_c": Variable(vec(lw.soft_direction), ("dim",), "1", "long-wave soft direction (lab frame)"),
                "k_soft": Variable(vec(self.finite_k.k), ("dim",), "wavenumber", "soft finite-k wave vector")}

    def text(self) -> str:
        """The report as the command line prints it (``yieldphonon crystal``): a row per criterion, then which fails
        first and what yields."""
        def g(c) -> str:
            return "never (on the path)" if c.gamma is None else ("at rest" if c.gamma == 0 else f"{c.gamma:.12g}")

        lw = self.long_wave
        detail = f"u_c = {np.round(lw.soft_direction, 6).tolist()}" if lw.soft_direction is not None else (lw.note or "")
        if lw.kind == "stiffness-jump":
            detail = (f"stiffness jump: the bond n = {list(lw.bond or ())} crosses its cutoff, lambda_min(Lambda_2) "
                      f"falls by {lw.jump:.4g}; " + detail)
        k = self.finite_k.k
        rows = [("criterion", "fails at gamma", "detail"), ("long-wave (Lambda_2)", g(lw), detail),
                ("finite-k (zone)", g(self.finite_k), f"k = {np.round(k, 6).tolist()}" if k is not None else ""),
                ("Born (stressed stiffness)", g(self.born), "")]
        w = [max(len(x[i]) for x in rows) for i in range(3)]
        lines = [f"{self.model.label}: {'stable' if self.stable_at_rest else 'UNSTABLE'} at rest"]
        if not self.stable_at_rest:
            lines.append(f"  most unstable long wave at rest: lambda_min = {self.at_rest['lambda_min']:.4g} along "
                         f"{np.round(self.at_rest['k_direction'], 6).tolist()}, polarisation "
                         f"{np.round(self.at_rest['polarisation'], 6).tolist()}")
        lines += ["  " + "  ".join(x[i].ljust(w[i]) for i in range(3)) for x in rows]
        if self.first:
            yields = (f"the crystal yields by a {self.instability} instability at gamma_c = {self.gamma_c:.12g}"
                      if self.instability is not None else
                      "no dynamical instability on the path (only Born's criterion fails)")
            others = ", ".join(x for x in self.simultaneous if x != self.first)
            lines.append(f"  first to fail: {self.first}" + (f" (together with {others}, to 1e-11)" if others else "")
                         + f"; {yields}")
        return "\n".join(lines)

    def yield_text(self) -> str:
        """The yield point in one line (``yieldphonon yield``); where there is none, why."""
        label = self.model.label
        if not self.stable_at_rest:
            mode = self.at_rest
            return (f"{label} is unstable at rest: lambda_min(Lambda_2) = {mode['lambda_min']:.4g} along "
                    f"u = {np.round(mode['k_direction'], 6).tolist()}; no yield strain")
        if self.gamma_c is None:
            return f"{label}: no instability for |gamma| <= {self.model.gamma_max:g}"
        if self.instability in ("long-wave", "stiffness-jump"):
            return self.long_wave.line(label)
        k = self.finite_k.k
        assert k is not None  # a finite-k instability has its k
        return (f"continuum ({label}): gamma_c = {self.gamma_c:.15g} (finite-k: k = "
                f"{np.round(k, 9).tolist()} goes soft before the long waves)")

    def summary(self) -> dict:
        """JSON-ready: the whole report (``yieldphonon crystal --json``)."""
        return {"stable_at_rest": self.stable_at_rest, "at_rest": self.at_rest, "instability": self.instability,
                "gamma_c": self.gamma_c, "first": self.first, "simultaneous": list(self.simultaneous),
                "criteria": {c.name: c.to_json() for c in (self.long_wave, self.finite_k, self.born)}}


def _long_wave(model):
    """The long-wave Criterion (a softening or a stiffness jump), or (Criterion, unstable at rest)."""
    from yieldphonon.numeric.yielding import UnstableAtRest, continuum_yield

    try:
        cy = continuum_yield(model)
    except UnstableAtRest:
        return LongWaveCriterion(gamma=0.0, unstable_at_rest=True), True
    except NoYieldError as exc:
        return LongWaveCriterion(gamma=None, note=str(exc)), False
    return LongWaveCriterion.from_yield(cy), False


PATHS = ("full", "first")
"""How far the finite-k criterion is followed: the whole path, or up to the first instability (a map)."""


@logged
def stability(model, M=None, path="full") -> StabilityReport:
    """Check the crystal at rest and follow all three criteria along the path.

    Parameters
    ----------
    model : Model
    M : int, optional
        Zone grid points per axis (finite-k).
    path : {"full", "first"}
        ``full``: every criterion over the whole path |gamma| <= gamma_max. ``first``: the finite-k
        criterion only up to the long-wave yield point (to 1e-9): enough for ``gamma_c``, ``instability``
        and ``first`` (what a map of the yield surface needs); a finite-k failure later is then not
        looked for (``finite_k.not_after`` says up to where it was). Born's criterion, cheap,
        is always followed over the whole path.

    Examples
    --------
    >>> from yieldphonon.model import Model
    >>> r = stability(Model("square", "hertz", h=0.05))
    >>> r.stable_at_rest, r.gamma_c
    (False, None)
    >>> r = stability(Model("triangular", "hooke", h=0.05))
    >>> r.instability, round(r.gamma_c, 9), r.long_wave.bond
    ('stiffness-jump', 0.113574947, (0, 1))
    """
    model = check_model(model)
    t0 = time.perf_counter()
    from yieldphonon.numeric.yielding import rest_direction

    sd = rest_direction(model)
    bw, _ = born_min_eigenvalue(model, 0.0)
    at_rest = {"k_direction": sd.u.tolist(), "polarisation": sd.polarisation.tolist(), "lambda_min": sd.value,
               "born_min_eigenvalue": bw}
    lw_stable = sd.value > 1e-12 * abs(float(sd.eigenvalues[-1]))
    if lw_stable:
        lw, unstable = _long_wave(model)
        lw_stable = not unstable
    else:
        lw = LongWaveCriterion(gamma=0.0, unstable_at_rest=True)
    from yieldphonon.errors import check_choice

    check_choice("path", path, PATHS)
    until = abs(lw.gamma) * (1 + 1e-9) if path == "first" and lw.gamma else None
    fk_res = finite_k_yield(model, M, at_rest_only=not lw_stable, long_wave=lw.gamma, until=until)
    fk = FiniteKCriterion.from_result(fk_res, KEEP_OUT, until or None)
    born = born_yield(model)
    stable = lw_stable and fk.gamma != 0.0
    if not stable:
        if fk.gamma == 0.0 and lw_stable:
            at_rest["finite_k_mode"] = fk.detail
        return StabilityReport(model=model, stable_at_rest=False, at_rest=at_rest, long_wave=lw, finite_k=fk, born=born,
                               instability=None, gamma_c=None, first=None, seconds=time.perf_counter() - t0)
    # strains that agree to TIE_RTOL fail together (e.g. fcc at small h, where the opening of one bond softens
    # the long waves and a zone-boundary phonon at once): then the precisely computed one is reported
    order = {"long-wave": 0, "finite-k": 1, "born": 2}
    allc = sorted(((abs(c.gamma), order[c.name], c.name) for c in (lw, fk, born) if c.gamma is not None))
    ties = tuple(n for a, _, n in allc if allc and a <= allc[0][0] * (1 + TIE_RTOL))
    dyn = [(a, o, n) for a, o, n in allc if n != "born"]
    inst, gc = (None, None)
    if dyn:
        dyn_ties = [x for x in dyn if x[0] <= dyn[0][0] * (1 + TIE_RTOL)]
        inst = min(dyn_ties, key=lambda x: x[1])[2]
        gc = (lw if inst == "long-wave" else fk).gamma
        if inst == "long-wave" and lw.kind == "stiffness-jump":
            inst = "stiffness-jump"
    first = min((x for x in allc if x[2] in ties), key=lambda x: x[1])[2] if allc else None
    return StabilityReport(model=model, stable_at_rest=True, at_rest=at_rest, long_wave=lw, finite_k=fk, born=born,
                           instability=inst, gamma_c=gc, first=first, seconds=time.perf_counter() - t0,
                           simultaneous=ties if len(ties) > 1 else ())


def first_instability(model) -> float:
    """The strain of the first dynamical instability (long-wave, stiffness jump or finite-k); NoYieldError if none."""
    r = stability(model)
    if not r.stable_at_rest:
        raise NoYieldError("lattice", f"{model.label} is unstable at rest")
    if r.gamma_c is None:
        raise NoYieldError("gamma", f"{model.label} has no instability for |gamma| <= {model.gamma_max:g}")
    return r.gamma_c


def criteria_curves(model, gammas, M=None) -> dict:
    """The three criteria as functions of the strain (for plotting them against gamma).

    Returns
    -------
    dict of ndarray, shape (n_gamma,)
        ``gamma``; ``long_wave``: min_u lambda_min(Lambda_2(u)) (polished);
        ``finite_k``: the lowest grid local minimum of lambda_min(Lambda(k))
        away from the long-wave region (inf where there is none); ``born``: the
        smallest eigenvalue of Born's matrix. Each is > 0 where its criterion holds.
    """
    from yieldphonon.numeric.yielding import ellipticity

    g = np.asarray(gammas, dtype=float)
    for x in g:
        model.check_gamma(x)
    return {"gamma": g, "long_wave": ellipticity(model, g, polish=True), "finite_k": finite_k_curve(model, g, M),
            "born": born_min_eigenvalue(model, g)[0] if g.size else np.zeros(0)}
