"""The axes of a sweep: model parameters with lists of values, checked before any work, and the points they span.

Axes are model parameter names (``lattice``, ``potential``, ``h``, ``spacing``,
``orientation``, ``loading``, ``sense``, ``gamma_max``) or the 3D map form
``normal`` and ``shear_angle`` (:mod:`.systems`), two dims that replace
``orientation``. Values are checked here by type and syntax (numbers finite, text
parsed by the model's own parsers, never evaluated); whether a value makes a valid
model (h in range, a lattice stable at rest) is decided per point, and a failing
point is recorded, not refused.

The spacing follows the model's rules point by point: an ``h`` (or ``spacing``) axis
sets it; otherwise a ``potential`` axis keeps the base model's h for contacts and
gives every other potential its own default spacing (a base model with an explicit
``spacing`` keeps it for all).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from yieldphonon.errors import ParameterError

__all__ = ["Axis", "Grid", "AXES", "MAX_POINTS", "MAX_VALUES", "make_grid"]

AXES = ("lattice", "potential", "h", "spacing", "orientation", "loading", "sense", "gamma_max", "normal", "shear_angle")
NUMERIC = ("h", "spacing", "gamma_max", "shear_angle")
MAX_POINTS = 1_000_000
"""At most this many points in a sweep (the product of the axis lengths)."""
MAX_VALUES = 100_000
"""At most this many values on one axis."""


@dataclass
class Axis:
    """One dim of the sweep: its name, its values as given (the coordinate) and the model changes per value.

    ``coords`` holds extra coordinates {name: (dims, array, attrs)} (the map form's vectors).
    """

    name: str
    coord: np.ndarray
    changes: list
    definition: list
    coords: dict = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)

    def __len__(self):
        return len(self.changes)


def _values(name, values):
    if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__len__") or np.ndim(values) == 0:
        raise ParameterError(name, f"a sweep axis takes a list (or a NumPy range) of values, got {values!r:.80}")
    if isinstance(values, np.ndarray):
        if values.ndim != 1 and name != "normal":
            raise ParameterError(name, f"a sweep axis takes a 1-D list of values, got shape {values.shape}")
    n = len(values)
    if not 1 <= n <= MAX_VALUES:
        raise ParameterError(name, f"takes 1 to {MAX_VALUES} values, got {n}")
    return list(values)


def _number(name, v):
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ParameterError(name, f"values must be numbers, got {v!r:.80}")
    x = float(v)
    if not math.isfinite(x):
        raise ParameterError(name, f"values must be finite, got {v!r}")
    return x


def _unique(name, keys):
    seen = set()
    for k in keys:
        if k in seen:
            raise ParameterError(name, f"value {k!r:.80} is given twice (coordinates must be unique)")
        seen.add(k)


def _text(name, v):
    if not isinstance(v, str):
        raise ParameterError(name, f"values must be text, got {v!r:.80}")
    if len(v) > 2000:
        raise ParameterError(name, f"a value is at most 2000 characters, got {len(v)}")
    return v


def is_basis(model) -> bool:
    """``model`` is a crystal with a basis (:class:`~yieldphonon.model.BasisModel`)."""
    import sys

    mod = sys.modules.get("yieldphonon.model.basis_model")  # not imported: no model can be one
    return mod is not None and isinstance(model, mod.BasisModel)


def _orientation_parser(base):
    """parse(value, dim): the base model's own orientation parser (Miller-Bravais for a hexagonal basis)."""
    from yieldphonon.model.orientation import parse_orientation

    if is_basis(base) and base.lattice.hexagonal:
        from yieldphonon.model.miller_bravais import parse_hex_orientation

        cell = base.lattice.lattice
        return lambda v, dim: parse_hex_orientation(v, cell)
    return parse_orientation


def _lattice_name(name, t, base):
    """Check a value of the ``lattice`` axis: a Bravais lattice, or a built-in basis lattice for a basis."""
    if is_basis(base):
        from yieldphonon.model.basis import BASIS_LATTICES

        if t not in BASIS_LATTICES:
            raise ParameterError(name, f"a crystal with a basis sweeps the built-in basis lattices "
                                       f"{', '.join(BASIS_LATTICES)}, got {t!r:.80}")
        return BASIS_LATTICES[t]
    from yieldphonon.model.lattices import get_lattice

    return get_lattice(t)


def _plain_axis(name, values, base, lattice_swept):
    """An axis of model parameter ``name``: (coordinate, [changes], [definition values])."""
    from yieldphonon.model.loading import parse_loading
    from yieldphonon.model.potentials import Potential, get_potential

    parse_orientation = _orientation_parser(base)
    vals = _values(name, values)
    dim = base.dim
    if name in NUMERIC:
        xs = [_number(name, v) for v in vals]
        _unique(name, xs)
        if name == "h":
            return np.array(xs), [{"h": x, "spacing": None} for x in xs], xs
        if name == "spacing":
            return np.array(xs), [{"spacing": x, "h": None} for x in xs], xs
        return np.array(xs), [{name: x} for x in xs], xs
    if name == "potential":
        labels, ch, defs = [], [], []
        for v in vals:
            pot = v if isinstance(v, Potential) else get_potential(_text(name, v))
            labels.append(pot.name if isinstance(v, Potential) else v)
            ch.append({"potential": pot})
            defs.append(pot.describe() if isinstance(v, Potential) else v)
        _unique(name, labels)
        return np.array(labels, dtype=object), ch, defs
    if name == "orientation":
        nums = [isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool) for v in vals]
        if dim == 2 and all(nums):
            xs = [_number(name, v) for v in vals]
            for x in xs:
                parse_orientation(x, dim)
            _unique(name, xs)
            return np.array(xs), [{"orientation": x} for x in xs], xs
        if dim == 3 and not lattice_swept and not any(isinstance(v, str) for v in vals):
            # shear systems {normal, direction} or rotation matrices: held as the model's own label (it parses back)
            labels = [parse_orientation(v, dim).label for v in vals]
            _unique(name, labels)
            return np.array(labels, dtype=object), [{"orientation": v} for v in vals], labels
        texts = [_text(name, v) if not n else None for v, n in zip(vals, nums)]
        if any(t is None for t in texts):
            raise ParameterError(name, "give every orientation as a number (2D, degrees) or every one as text (3D: "
                                       "or every one as a {normal, direction} mapping or a rotation matrix)")
        if not lattice_swept:
            for t in texts:
                parse_orientation(t, dim)
        _unique(name, texts)
        return np.array(texts, dtype=object), [{"orientation": t} for t in texts], texts
    texts = [_text(name, v) for v in vals]
    _unique(name, texts)
    for t in texts:
        if name == "sense":
            from yieldphonon.model.loading import SENSES

            if t not in SENSES:
                raise ParameterError(name, f"must be positive or negative, got {t!r:.80}")
        elif name == "loading":
            parse_loading(t, dim) if not lattice_swept else parse_loading(t, 2)
        elif name == "lattice":
            _lattice_name(name, t, base)
    return np.array(texts, dtype=object), [{name: t} for t in texts], texts


def _map_axes(normals, angles, base):
    """The two dims of the map form: (normal Axis, shear_angle Axis, change function)."""
    from yieldphonon.sweep.systems import normal_label, parse_normal, reference_direction, stereographic

    if is_basis(base):
        raise ParameterError("normal", f"shear systems (normal, shear_angle) are for cubic Bravais lattices; "
                                       f"{base.lattice.name} has a basis (sweep its orientation)")
    if base.dim != 3:
        raise ParameterError("normal", f"shear systems (normal, shear_angle) are for 3D lattices; {base.lattice.name} "
                                       "is 2D (sweep its orientation in degrees)")
    if isinstance(normals, np.ndarray) and normals.ndim == 2:
        vals = list(normals)
    else:
        vals = _values("normal", normals)
    if not 1 <= len(vals) <= MAX_VALUES:
        raise ParameterError("normal", f"takes 1 to {MAX_VALUES} normals, got {len(vals)}")
    units = np.array([parse_normal(v) for v in vals])
    for n in units:
        reference_direction(n)
    labels = [v.strip() if isinstance(v, str) else normal_label(n) for v, n in zip(vals, units)]
    _unique("normal", [tuple(np.round(n, 12)) for n in units])
    psi = [_number("shear_angle", v) for v in _values("shear_angle", angles)]
    _unique("shear_angle", psi)
    idx = np.arange(len(units))
    st = stereographic(units)
    na = Axis("normal", idx, [{"_normal": n} for n in units], [[float(x) for x in n] for n in units],
              {"normal_vector": (("normal", "hkl"), units, {"long_name": "unit plane normal n (crystal frame)",
                                                             "units": "1"}),
               "normal_label": (("normal",), np.array(labels, dtype=object), {"long_name": "the normal as given"}),
               "stereo_x": (("normal",), st[:, 0], {"long_name": "stereographic x of n (pole [001])", "units": "1"}),
               "stereo_y": (("normal",), st[:, 1], {"long_name": "stereographic y of n (pole [001])", "units": "1"}),
               "hkl": (("hkl",), np.array(["h", "k", "l"], dtype=object),
                       {"long_name": "crystal axes [100] [010] [001]"})})
    sa = Axis("shear_angle", np.array(psi), [{"_psi": p} for p in psi], psi, {},
              {"long_name": "shear angle psi in the plane from r0, the projection of [1-10]", "units": "degree"})
    return na, sa


class Grid:
    """The points of a sweep: dims in the order given, the model changes of each point, its definition.

    Parameters
    ----------
    base : Model
    axes : dict
        {parameter name: values}, in dim order (see the module notes).
    """

    def __init__(self, base, axes: dict):
        if not axes:
            raise ParameterError("axes", "give at least one sweep axis, e.g. h=[0.02, 0.05]")
        bad = [a for a in axes if a not in AXES]
        if bad:
            raise ParameterError(bad[0], f"is not a sweep axis; axes: {', '.join(AXES)}")
        if ("normal" in axes) != ("shear_angle" in axes):
            raise ParameterError("normal" if "normal" in axes else "shear_angle",
                                 "the map form needs both normal and shear_angle")
        if "normal" in axes and "orientation" in axes:
            raise ParameterError("orientation", "give orientation or the map form (normal, shear_angle), not both")
        self.base = base
        lattice_swept = "lattice" in axes
        self.axes = []
        for name, values in axes.items():
            if name == "shear_angle":
                continue
            if name == "normal":
                na, sa = _map_axes(values, axes["shear_angle"], base)
                pair = [na, sa] if list(axes).index("normal") < list(axes).index("shear_angle") else [sa, na]
                self.axes += pair
                continue
            coord, ch, defs = _plain_axis(name, values, base, lattice_swept)
            self.axes.append(Axis(name, coord, ch, defs))
        self._fix_spacing(axes)
        self.dims = tuple(a.name for a in self.axes)
        self.shape = tuple(len(a) for a in self.axes)
        self.size = int(np.prod(self.shape, dtype=np.int64))
        if self.size > MAX_POINTS:
            raise ParameterError(self.dims[0], f"the sweep has {self.size:,} points; at most {MAX_POINTS:,}")

    def _fix_spacing(self, axes):
        """Potential axis without an h/spacing axis: contacts keep the base h, others their default spacing."""
        if "potential" not in axes or "h" in axes or "spacing" in axes:
            return
        kind = self.base.spacing_source.given
        for ch in next(a for a in self.axes if a.name == "potential").changes:
            pot = ch["potential"]
            if kind == "h" and not pot.is_contact:
                ch["h"] = None
            elif kind == "default":
                ch["spacing"] = None
                if pot.is_contact:
                    ch["h"] = None  # the model says that a contact needs h (recorded per point)

    def index(self, flat):
        return np.unravel_index(int(flat), self.shape)

    def changes(self, flat) -> dict:
        """The model keyword changes of point ``flat`` (C order over the dims)."""
        out = {}
        for a, i in zip(self.axes, self.index(flat)):
            out.update(a.changes[i])
        if "_normal" in out:
            from yieldphonon.sweep.systems import shear_direction, system_orientation

            n = out.pop("_normal")
            out["orientation"] = system_orientation(n, shear_direction(n, out.pop("_psi")))
        if any(a.name == "lattice" for a in self.axes):
            out.setdefault("orientation", None if self.base.orientation.label == "default"
                           else self.base.orientation.label)
            out.setdefault("loading", self.base.loading.name)
        return out

    def coords(self) -> dict:
        """{name: (dims, values, attrs)}: the dim coordinates and the map form's extra ones."""
        out = {}
        for a in self.axes:
            attrs = a.attrs or _COORD_ATTRS.get(a.name, {})
            out[a.name] = ((a.name,), a.coord, attrs)
            out.update(a.coords)
        return out

    def definition(self) -> dict:
        """What the sweep is, JSON-ready (a store made for another definition is refused)."""
        return {"axes": [{"name": a.name, "values": a.definition} for a in self.axes], "model": self.base.describe()}


_COORD_ATTRS = {"h": {"long_name": "overlap h (spacing (1 - h) d)", "units": "1"},
                "spacing": {"long_name": "nearest-neighbour spacing", "units": "d"},
                "gamma_max": {"long_name": "|gamma| range of the path", "units": "1"},
                "orientation": {"long_name": "orientation as given (2D: degrees; 3D: Miller directions)"},
                "potential": {"long_name": "pair potential as given"}, "sense": {"long_name": "loading sense"},
                "loading": {"long_name": "loading path F = I + gamma G"}, "lattice": {"long_name": "lattice"},
                "normal": {"long_name": "index of the shear-plane normal (normal_vector, normal_label)"}}


def make_grid(base, axes) -> Grid:
    """:class:`Grid` of ``axes`` over ``base``."""
    return Grid(base, dict(axes))


def canonical(obj) -> str:
    """Deterministic JSON text of a definition (sorted keys, floats exact)."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)
