"""The one registry of pair potentials phi(r): built-ins, ``lj:RC`` and user potentials, as data.

A :class:`Potential` is an energy expression in the pair distance ``r`` (and
the units ``d``, ``kappa``), its cutoff, its default spacing and, for a
power-law contact, the exponent alpha of its force kappa (d - r)^alpha. All
are safe expressions (:mod:`yieldphonon.expressions`): the symbolic layer
differentiates them exactly, the code generator prints their kernels, and no
user text is ever executed.

Names
-----
``hertz``
    The paper's contact: phi = (2/5) kappa (d - r)^{5/2}, force kappa (d - r)^{3/2}.
``hooke``
    phi = kappa (d - r)^2 / 2 (alpha = 1: does not soften at contact).
``powerlaw:ALPHA``
    Force kappa (d - r)^ALPHA; ALPHA a number or fraction (``5/2``, ``2.5``) in
    [1, 6]; ``powerlaw:3/2`` is ``hertz``, ``powerlaw:1`` is ``hooke``.
``wca``
    Weeks-Chandler-Andersen, 4 kappa [(d/r)^12 - (d/r)^6] + kappa for
    r < 2^{1/6} d; default spacing 2^{1/6} d - d/10 (Fig. 5).
``lj:RC``
    Lennard-Jones 4 kappa [(d/r)^12 - (d/r)^6] truncated and shifted at RC d
    (1 < RC <= 5); default spacing that of Fig. 5.
a user potential
    :func:`custom` from Python, or a TOML file (``--potential path.toml``)
    with keys ``name``, ``energy``, ``cutoff`` and optionally ``spacing``
    and ``exponent`` (see :func:`from_toml`).
"""

from __future__ import annotations

import dataclasses
import os
import re
from dataclasses import dataclass, field
from functools import cached_property
from fractions import Fraction

from yieldphonon.errors import ParameterError
from yieldphonon.expressions import Expr, evaluate, evaluate_mp, parse, parse_number

__all__ = ["Potential", "custom", "from_toml", "get_potential", "BUILTIN", "ALPHA_RANGE", "LJ_RC_RANGE"]

ENERGY_NAMES = ("r", "d", "kappa")
SPACING_NAMES = ("h", "d")
ALPHA_RANGE = (Fraction(1), Fraction(6))
"""Power-law exponents accepted by ``powerlaw:ALPHA`` (alpha = 1 is Hooke: no softening)."""
LJ_RC_RANGE = (Fraction(1), Fraction(5))
"""Cutoffs accepted by ``lj:RC`` (in d; exclusive of the lower end)."""
CONTACT_SPACING = "(1 - h)*d"


@dataclass(frozen=True)
class Potential:
    """A central pair potential with a cutoff.

    Attributes
    ----------
    name : str
        Canonical name (``"hertz"``, ``"powerlaw:5/2"``, ``"lj:5/2"``, user names).
    energy : Expr
        phi(r) for r < cutoff, in ``r``, ``d``, ``kappa``.
    cutoff : Expr
        r_c in ``d``; phi = 0 for r >= r_c.
    spacing : Expr
        Default nearest-neighbour spacing in ``h``, ``d``.
    exponent : Fraction or None
        alpha of a power-law contact force kappa (d - r)^alpha (cutoff d); the
        h-series need it.
    kernel : str
        The generated kernel module: ``hertz``, ``hooke``, ``wca``,
        ``powerlaw`` (parameter alpha), ``lj`` (parameter rc) or ``user``.
    params : tuple of (str, Fraction)
        Runtime parameters of the kernel.
    power_law : bool
        phi is exactly kappa (d - r)^(alpha + 1) / (alpha + 1), nothing added
        (hertz, hooke, powerlaw; a user contact whose energy is that): the
        h-series are derived for this form only.
    """

    name: str
    energy: Expr
    cutoff: Expr
    spacing: Expr
    exponent: Fraction | None = None
    kernel: str = "user"
    params: tuple = ()
    source: str = field(default="", compare=False)
    power_law: bool = field(default=False, compare=False)

    def __hash__(self):
        # consistent with the field-wise equality (equal potentials share name and kernel), and cheap: every
        # new model keys its kernel cache by its potential, and hashing the expressions took 4 us a model
        return hash((self.name, self.kernel))

    @property
    def is_contact(self) -> bool:
        """A contact whose default spacing is (1 - h) d (overlap h, 0 < h < 1)."""
        return self.spacing.text.replace(" ", "") == CONTACT_SPACING.replace(" ", "")

    @property
    def softens(self) -> bool:
        """False for contacts whose stiffness jumps at contact (alpha <= 1)."""
        return self.exponent is None or self.exponent > 1

    @cached_property
    def cutoff_value(self) -> float:
        """r_c in units of d (evaluated once: a Potential is a value)."""
        return evaluate(self.cutoff, {"d": 1.0}, name="cutoff")

    def spacing_value(self, h=None) -> float:
        """The default spacing in units of d (needs ``h`` if it depends on it)."""
        if "h" in self.spacing.names and h is None:
            raise ParameterError("h", f"is required for the {self.name} potential (spacing {self.spacing.text})")
        return evaluate(self.spacing, {"d": 1.0, "h": 0.0 if h is None else float(h)}, name="spacing")

    @property
    def param_values(self) -> tuple:
        """Kernel parameters as floats, in order."""
        return tuple(float(v) for _, v in self.params)

    def definition(self) -> str:
        """A canonical text of the definition (keys caches and provenance)."""
        ex = "" if self.exponent is None else f"{self.exponent.numerator}/{self.exponent.denominator}"
        return f"{self.name}|{self.energy.text}|{self.cutoff.text}|{self.spacing.text}|{ex}"

    def digest(self) -> str:
        """sha256 of :meth:`definition`."""
        import hashlib  # on first use: 4 ms of start-up that most commands do not need

        return hashlib.sha256(self.definition().encode()).hexdigest()

    def describe(self) -> dict:
        """JSON-ready description."""
        return {"name": self.name, "energy": self.energy.text, "cutoff": self.cutoff.text,
                "spacing": self.spacing.text,
                "exponent": None if self.exponent is None else _frac_text(self.exponent)}


def _frac_text(x: Fraction) -> str:
    return str(x.numerator) if x.denominator == 1 else f"{x.numerator}/{x.denominator}"


def _make(name, energy, cutoff, spacing=CONTACT_SPACING, exponent=None, kernel="user", params=(), source="",
          power_law=False):
    return Potential(name=name, energy=parse(energy, ENERGY_NAMES, "energy"), cutoff=parse(cutoff, ("d",), "cutoff"),
                     spacing=parse(spacing, SPACING_NAMES, "spacing"), exponent=exponent, kernel=kernel,
                     params=params, source=source, power_law=power_law)


def _check_exponent(pot):
    """Verify a user contact's exponent against its energy; True if phi is the pure power law.

    At 60 digits: phi(d - xi) / xi^(alpha + 1) must tend to a positive constant
    (the force ~ xi^alpha) -- checked at xi = 1e-30 and 1e-40 -- and the
    energy is the pure form kappa xi^(alpha+1)/(alpha+1) if it equals it at
    three unrelated gaps to 1e-45 (two analytic expressions that agree there
    are the same function for any practical purpose; the symbolic layer proves
    it exactly before deriving a series).
    """
    import mpmath as mp

    a = mp.mpf(pot.exponent.numerator) / pot.exponent.denominator
    with mp.workdps(60):
        def phi(xi):
            try:
                v = evaluate_mp(pot.energy, {"r": 1 - mp.mpf(xi), "d": 1, "kappa": 1})
            except (ValueError, ZeroDivisionError, OverflowError) as exc:
                raise ParameterError("energy", f"cannot evaluate {pot.energy.text!r} near contact: {exc}") from None
            if not isinstance(v, mp.mpf) or not mp.isfinite(v):
                raise ParameterError("energy", f"{pot.energy.text!r} is not a finite real near contact")
            return v

        c1, c2 = (phi(mp.mpf(10) ** -e) / (mp.mpf(10) ** -e) ** (a + 1) for e in (30, 40))
        if not (c1 > 0 and abs(c1 / c2 - 1) < mp.mpf(10) ** -6):
            raise ParameterError("exponent", f"{_frac_text(pot.exponent)} does not match the energy "
                                             f"{pot.energy.text!r}: the force near contact is not ~ (d - r)^alpha")
        return all(abs(phi(x) * (a + 1) / mp.mpf(x) ** (a + 1) - 1) < mp.mpf(10) ** -45
                   for x in ("0.001", "0.137", "0.61"))


def power_law(alpha, name="potential") -> Potential:
    """Contact force kappa (d - r)^alpha for r < d; alpha in ALPHA_RANGE (exact)."""
    a = parse_number(alpha, name)
    if not ALPHA_RANGE[0] <= a <= ALPHA_RANGE[1]:
        raise ParameterError(name, f"powerlaw:ALPHA needs {ALPHA_RANGE[0]} <= ALPHA <= {ALPHA_RANGE[1]} "
                                   f"(alpha > 1 softens at contact), got {_frac_text(a)}")
    if a == Fraction(3, 2):
        return BUILTIN["hertz"]
    if a == 1:
        return BUILTIN["hooke"]
    a1 = _frac_text(a + 1)
    return _make(f"powerlaw:{_frac_text(a)}", f"kappa*(d - r)**({a1})/({a1})", "d", exponent=a,
                 kernel="powerlaw", params=(("alpha", a),), power_law=True)


def lennard_jones(rc, name="potential") -> Potential:
    """LJ 4 kappa [(d/r)^12 - (d/r)^6] truncated and shifted at ``rc`` d (1 < rc <= 5)."""
    c = parse_number(rc, name)
    if not LJ_RC_RANGE[0] < c <= LJ_RC_RANGE[1]:
        raise ParameterError(name, f"lj:RC needs {LJ_RC_RANGE[0]} < RC <= {LJ_RC_RANGE[1]} (cutoff in d), got {_frac_text(c)}")
    ct = f"({_frac_text(c)})"
    energy = f"4*kappa*((d/r)**12 - (d/r)**6) - 4*kappa*((1/{ct})**12 - (1/{ct})**6)"
    return _make(f"lj:{_frac_text(c)}", energy, f"{ct}*d", spacing="2**(1/6)*d - d/10", kernel="lj",
                 params=(("rc", c),))


_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,40}$")


def custom(name: str, energy, cutoff, spacing=None, exponent=None) -> Potential:
    """A user-defined central potential phi(r) for r < cutoff.

    Parameters
    ----------
    name : str
        Identifier (a letter, then letters, digits or underscores; up to 41).
    energy : str or Expr
        phi(r) in ``r``, ``d``, ``kappa`` (safe arithmetic only).
    cutoff : str or number
        r_c in ``d``.
    spacing : str or number, optional
        Default spacing in ``h``, ``d``; default ``(1 - h)*d`` (a contact).
    exponent : str or number, optional
        alpha, if the force near the cutoff is ~ (d - r)^alpha (the cutoff must
        then be ``d``); checked against the energy. The h-series further need
        the pure form phi = kappa (d - r)^(alpha+1)/(alpha+1)
        (:attr:`Potential.power_law`); any other contact gets the 30-digit root.

    Examples
    --------
    >>> lj = custom("lj25", "4*kappa*((d/r)**12-(d/r)**6)", "5*d/2", spacing="2**(1/6)*d - d/10")
    >>> round(lj.cutoff_value, 3), round(lj.spacing_value(), 4)
    (2.5, 1.0225)
    """
    if not isinstance(name, str) or not _NAME.match(name) or name in BUILTIN:
        raise ParameterError("name", f"must be an identifier (letter first) that is not a built-in name, got {name!r}")
    ex = None if exponent is None else parse_number(exponent, "exponent")
    if ex is not None and not ex > 0:
        raise ParameterError("exponent", f"must be > 0, got {exponent!r}")
    pot = _make(name, energy, cutoff, CONTACT_SPACING if spacing is None else spacing, exponent=ex, kernel="user",
                source="custom")
    rc = pot.cutoff_value
    if "h" not in pot.spacing.names:
        a = pot.spacing_value()
        if not 0 < a:
            raise ParameterError("spacing", f"must be > 0 d, got {pot.spacing.text!r} = {a:g}")
    if not 0 < rc < 100:
        raise ParameterError("cutoff", f"must be in (0, 100) d, got {pot.cutoff.text!r} = {rc:g}")
    if ex is not None and abs(rc - 1.0) > 0:
        raise ParameterError("exponent", "a contact exponent needs cutoff d (force kappa (d - r)^alpha)")
    if ex is not None:
        pot = dataclasses.replace(pot, power_law=_check_exponent(pot))
    return pot


def from_toml(path, name="--potential") -> Potential:
    """A user potential from a TOML file (data only; parsed with :mod:`tomllib`).

    Keys: ``name``, ``energy``, ``cutoff`` (required), ``spacing``, ``exponent``
    (optional), all strings or numbers. Example::

        name = "soft"
        energy = "kappa*(d - r)**(5/2)*2/5 + kappa*(d - r)**3/10"
        cutoff = "d"
        exponent = "3/2"
    """
    import tomllib

    try:
        if os.path.getsize(path) > 65536:
            raise ParameterError(name, f"{path}: potential files are limited to 64 KiB")
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise ParameterError(name, f"cannot read {path!r}: {exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(name, f"{path}: not valid TOML ({exc})") from None
    except UnicodeDecodeError as exc:  # tomllib decodes the bytes first: not UTF-8 is not TOML
        raise ParameterError(name, f"{path}: not UTF-8 text (byte {exc.start}), so not TOML") from None
    allowed = {"name", "energy", "cutoff", "spacing", "exponent", "description"}
    extra = set(data) - allowed
    if extra:
        raise ParameterError(name, f"{path}: unknown keys {sorted(extra)} (allowed: {sorted(allowed)})")
    for key in ("name", "energy", "cutoff"):
        if key not in data:
            raise ParameterError(name, f"{path}: missing key {key!r}")
    for key, val in data.items():
        if not isinstance(val, (str, int, float)) or isinstance(val, bool):
            raise ParameterError(name, f"{path}: {key} must be a string or a number")
    try:
        return custom(str(data["name"]), data["energy"], data["cutoff"], data.get("spacing"), data.get("exponent"))
    except ParameterError as exc:
        raise ParameterError(name, f"{path}: {exc}") from None


BUILTIN = {
    "hertz": _make("hertz", "2*kappa*(d - r)**(5/2)/5", "d", exponent=Fraction(3, 2), kernel="hertz", power_law=True),
    "hooke": _make("hooke", "kappa*(d - r)**2/2", "d", exponent=Fraction(1), kernel="hooke", power_law=True),
    "wca": _make("wca", "4*kappa*((d/r)**12 - (d/r)**6) + kappa", "2**(1/6)*d", spacing="2**(1/6)*d - d/10",
                 kernel="wca"),
}


def get_potential(spec, name="potential") -> Potential:
    """Resolve a potential: a :class:`Potential`, a built-in name, ``powerlaw:ALPHA``, ``lj:RC`` or a TOML path."""
    if isinstance(spec, Potential):
        return spec
    if not isinstance(spec, str):
        raise ParameterError(name, f"must be a potential name or a Potential, got {type(spec).__name__}")
    if len(spec) > 4096:
        raise ParameterError(name, "potential specification too long")
    if spec in BUILTIN:
        return BUILTIN[spec]
    if spec.startswith("powerlaw:"):
        return power_law(spec[len("powerlaw:"):], name)
    if spec.startswith("lj:"):
        return lennard_jones(spec[len("lj:"):], name)
    if spec.endswith(".toml"):
        return from_toml(spec, name)
    valid = ", ".join([*BUILTIN, "powerlaw:ALPHA", "lj:RC", "FILE.toml"])
    raise ParameterError(name, f"unknown potential {spec[:80]!r}; valid: {valid}")
