"""The stress-strain curve of a DEM run (Fig. 2b): :class:`DemResult`, drop detection, CSV in and out.

Units d = m = kappa = 1; ``sigma_xy = -P_xy`` (positive under positive shear,
LAMMPS's ``-pxy``; :mod:`yieldphonon.dem.pairs`). Strains are signed: under
negative loading (``model.sense = -1``) gamma and sigma_xy decrease, and a
stress drop is a fall of ``sense * sigma_xy``.
"""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np

from yieldphonon._io import atomic_output, deliver
from yieldphonon.outputs import Described

__all__ = ["DemResult", "DemInterrupted", "detect_drop", "read_curve", "write_curve", "CSV_COLUMNS", "DROP_REL", "DROP_ONSET"]

CSV_COLUMNS = ("gamma", "sigma_xy", "energy", "contacts", "step")
"""Columns of :meth:`DemResult.to_csv`; ``contacts`` and ``step`` are integers."""
CSV_KINDS = {"gamma": "1", "sigma_xy": "stress", "energy": "energy", "contacts": "count", "step": "count"}
"""The kind of quantity of each column (:data:`yieldphonon.variables.KINDS`: the units follow from the model)."""
_LONG = {"gamma": "shear strain (signed)", "sigma_xy": "sigma_xy = -P_xy", "energy": "total pair energy of the box",
         "contacts": "interacting pairs", "step": "MD steps or minimisations so far"}
DROP_REL = 0.05
"""A drop: one sample falls by more than this fraction of max |sigma_xy|."""
DROP_ONSET = 1e-3
"""Samples falling by more than this fraction of max |sigma_xy| belong to the event already."""


def detect_drop(sigma, sense=1, rel=DROP_REL, onset=DROP_ONSET):
    """Index of the last sample before the first stress drop, or None.

    A drop is the first sample ``i + 1`` with ``s[i+1] < s[i] - rel max|s|``,
    ``s = sense * sigma``: a plastic event relaxes a finite fraction of the
    stress between two samples, while the elastic branch changes by
    ``G dgamma`` only. If a sample landed in the middle of the event, ``i`` is
    moved back while the samples before it were already falling by more than
    ``onset max|s|``, so ``i`` is the last sample before the fall began.

    Parameters
    ----------
    sigma : array_like, shape (n,)
    sense : {1, -1}
    rel, onset : float

    Returns
    -------
    int or None
    """
    s = sense * np.asarray(sigma, dtype=float)
    if s.size < 2:
        return None
    scale = np.max(np.abs(s))
    idx = np.nonzero(np.diff(s) < -rel * scale)[0]
    if idx.size == 0:
        return None
    i = int(idx[0])
    while i > 0 and s[i] < s[i - 1] - onset * scale:
        i -= 1
    return i


def _f(x):
    """JSON-safe float: None instead of NaN or inf."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _json_safe(v):
    """Nested dicts/lists with NumPy scalars and non-finite floats made JSON-safe (None for NaN)."""
    if isinstance(v, dict):
        return {str(k): _json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_json_safe(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return _f(v)
    if isinstance(v, np.ndarray):
        return _json_safe(v.tolist())
    return v


@dataclasses.dataclass
class DemResult(Described):
    """A stress-strain curve from a DEM engine (Fig. 2b).

    Attributes
    ----------
    gamma : ndarray, shape (n,)
        Shear strain of each sample (signed; monotonic in the loading sense).
    sigma_xy : ndarray, shape (n,)
        sigma_xy = -P_xy (units kappa d^{alpha-2}; 2D per area times depth d).
    energy : ndarray, shape (n,)
        Total pair energy of the box, from the positions (granular LAMMPS
        styles report none).
    contacts : ndarray of int, shape (n,)
        Interacting pairs.
    step : ndarray of int, shape (n,)
        MD time step (LAMMPS) or energy minimisations so far (AQS) of each sample.
    engine : str
        ``"aqs"`` or ``"lammps"``.
    gamma_drop, sigma_before_drop : float
        Last sample before the first stress drop and its stress (NaN if none;
        AQS: the stable end of the bisected bracket).
    steps : int
        Work done: MD steps or minimisations.
    seconds : float
        Wall-clock time (summed over resumed segments).
    particles, ranks : int
    cell : dict
        :meth:`yieldphonon.dem.cell.Cell.describe` (box vectors, supercell S).
    gamma_c_hessian : dict or None
        ``lattice_yield(model, S).summary()`` of the same periodic crystal
        (``gamma_c`` and the k-set convention).
    model : dict
        ``model.describe()``.
    complete : bool
        False for a run stopped by an interruption (resume it).
    meta : dict
        Engine parameters and diagnostics.
    """

    gamma: np.ndarray
    sigma_xy: np.ndarray
    energy: np.ndarray
    contacts: np.ndarray
    step: np.ndarray
    engine: str
    gamma_drop: float = math.nan
    sigma_before_drop: float = math.nan
    steps: int = 0
    seconds: float = 0.0
    particles: int = 0
    ranks: int = 1
    cell: dict = dataclasses.field(default_factory=dict)
    gamma_c_hessian: dict | None = None
    model: dict = dataclasses.field(default_factory=dict)
    complete: bool = True
    sense: int = 1
    meta: dict = dataclasses.field(default_factory=dict)

    def __post_init__(self):
        self.gamma = np.asarray(self.gamma, dtype=float)
        self.sigma_xy = np.asarray(self.sigma_xy, dtype=float)
        self.energy = np.asarray(self.energy, dtype=float)
        self.contacts = np.asarray(self.contacts, dtype=np.int64)
        self.step = np.asarray(self.step, dtype=np.int64)
        if math.isnan(self.gamma_drop):
            self.drop()

    def drop(self, rel=DROP_REL, onset=DROP_ONSET):
        """Detect the first stress drop on the curve (:func:`detect_drop`); sets gamma_drop, sigma_before_drop.

        Returns
        -------
        int or None
            Index of the last sample before the drop.
        """
        i = detect_drop(self.sigma_xy, self.sense, rel, onset)
        if i is None:
            self.gamma_drop = self.sigma_before_drop = math.nan
        else:
            self.gamma_drop = float(self.gamma[i])
            self.sigma_before_drop = float(self.sigma_xy[i])
        return i

    @property
    def gamma_c(self) -> float:
        """The Hessian yield strain of the same crystal (NaN if unknown)."""
        g = (self.gamma_c_hessian or {}).get("gamma_c")
        return math.nan if g is None else float(g)

    def summary(self) -> dict:
        """JSON-safe summary (None instead of NaN).

        Keys: engine, complete, particles, ranks, gamma_drop, sigma_before_drop,
        gamma_c_hessian (number), drop_minus_gamma_c, samples, steps, seconds,
        cell, hessian (the k-set description), model, meta, warnings (a restart or an output that could not be
        written, from ``meta``).
        """
        gc = self.gamma_c
        return _json_safe({
            "engine": self.engine, "complete": bool(self.complete), "particles": int(self.particles),
            "ranks": int(self.ranks), "gamma_drop": _f(self.gamma_drop), "sigma_before_drop": _f(self.sigma_before_drop),
            "gamma_c_hessian": _f(gc), "drop_minus_gamma_c": _f(self.gamma_drop - gc),
            "samples": int(self.gamma.size), "steps": int(self.steps), "seconds": float(self.seconds),
            "cell": self.cell, "hessian": self.gamma_c_hessian, "model": self.model, "meta": self.meta,
            "warnings": [str(self.meta[k]) for k in ("restart_error", "out_error") if self.meta.get(k)],
        })

    def variables(self) -> dict:
        """The curve's columns along ``sample`` (strain, stress, energy, contacts, steps), kinds as in the CSV."""
        from yieldphonon.outputs import Variable

        return {k: Variable(np.asarray(getattr(self, k)), ("sample",), CSV_KINDS[k], _LONG[k]) for k in CSV_COLUMNS}

    def text(self, label="") -> str:
        """One line: where the stress drops against the Hessian gamma_c of the same crystal, and the work done."""
        s = self.summary()
        gd, gc = s["gamma_drop"], s["gamma_c_hessian"]
        work = "minimisations" if self.engine == "aqs" else "MD steps"
        return (f"{self.engine} ({label}), {s['particles']} particles on {s['ranks']} rank(s): stress drop after "
                f"gamma = {'none' if gd is None else f'{gd:.10g}'}; Hessian gamma_c of the same crystal "
                f"{'none' if gc is None else f'{gc:.10g}'}"
                + (f" (drop - gamma_c = {s['drop_minus_gamma_c']:.3g})" if s["drop_minus_gamma_c"] is not None else "")
                + f"; {s['steps']} {work} in {s['seconds']:.2f} s")

    def to_csv(self, path, name="out") -> list:
        """Write the columns :data:`CSV_COLUMNS` atomically (floats to 17 digits, integers as integers).

        Returns the path written. If the write fails, the curve goes to a fallback directory and
        :class:`~yieldphonon._io.OutputError` (named ``name``, with this result attached) says where.
        """
        curve = {k: getattr(self, k) for k in CSV_COLUMNS}
        return deliver(path, [("", lambda tmp: _write_rows(tmp, curve))], name, result=self)


def _write_rows(path, curve):
    with open(path, "w", newline="") as fh:
        fh.write(",".join(CSV_COLUMNS) + "\n")
        for g, s, e, c, n in zip(*(curve[k] for k in CSV_COLUMNS)):
            fh.write(f"{float(g):.17g},{float(s):.17g},{float(e):.17g},{int(c)},{int(n)}\n")


def write_curve(path, curve) -> None:
    """Write a dict of equal-length columns :data:`CSV_COLUMNS` to ``path`` as CSV, atomically (OSError if not)."""
    with atomic_output(path, suffix=".csv") as tmp:
        _write_rows(tmp, curve)


MAX_CURVE_BYTES = 1 << 31
"""Largest curve file :func:`read_curve` reads (the paper's protocol writes about 15 MB)."""


def read_curve(path) -> dict:
    """Read a curve written by :meth:`DemResult.to_csv`: a dict of arrays (``contacts``, ``step`` int).

    Raises
    ------
    ValueError
        If the file is not such a curve: another header, a row with another number of fields, a field that is not
        a number of its column's type (integers as ASCII digits), or a file that is not UTF-8 text.
    """
    import os
    import re

    if os.path.getsize(path) > MAX_CURVE_BYTES:
        raise ValueError(f"{path}: larger than {MAX_CURVE_BYTES} bytes, not a DEM curve")
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{path}: not a DEM curve ({type(exc).__name__})") from None
    if not rows or tuple(rows[0]) != CSV_COLUMNS:
        raise ValueError(f"{path}: not a DEM curve (header {rows[0][:8] if rows else None!r})")
    body = rows[1:]
    integer = re.compile(r"[+-]?[0-9]{1,18}")  # int64
    out: dict[str, list[int | float]] = {name: [] for name in CSV_COLUMNS}
    for line, r in enumerate(body, start=2):
        if len(r) != len(CSV_COLUMNS):
            raise ValueError(f"{path}, line {line}: {len(r)} fields, expected {len(CSV_COLUMNS)}")
        for k, name in enumerate(CSV_COLUMNS):
            t = r[k]
            try:
                if name in ("contacts", "step"):
                    if not integer.fullmatch(t):
                        raise ValueError
                    out[name].append(int(t))
                else:
                    if not t.isascii():
                        raise ValueError
                    out[name].append(float(t))
            except ValueError:
                raise ValueError(f"{path}, line {line}: {name} = {t[:40]!r} is not a number") from None
    return {name: np.array(v, dtype=np.int64 if name in ("contacts", "step") else float) for name, v in out.items()}


class DemInterrupted(KeyboardInterrupt):
    """A run stopped cleanly by SIGINT (KeyboardInterrupt) at a chunk boundary.

    A :class:`KeyboardInterrupt`, so scripts still stop; ``.result`` is the
    curve so far (``complete = False``) and ``.restart_dir`` the directory to
    resume from (LAMMPS; None for AQS).
    """

    def __init__(self, result, restart_dir=None):
        self.result = result
        self.restart_dir = restart_dir
        where = f"; resume with resume=True, restart_dir={str(restart_dir)!r}" if restart_dir else ""
        super().__init__(f"DEM run interrupted at gamma = {result.gamma[-1] if result.gamma.size else float('nan'):.10g}"
                         f" after {result.steps} steps{where}")
