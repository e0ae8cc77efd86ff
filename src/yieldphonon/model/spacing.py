"""The lattice spacing of a model as a value: the number, exact, and how it was given.

A model's spacing a (units d) is given one of three ways: by the overlap ``h`` (a contact's
(1 - h) d, or any potential's spacing expression in h), by ``spacing`` directly, or by the
potential's default expression. :class:`Spacing` holds that choice and the number as given (a
float, or a decimal string kept to all its digits), and evaluates it once for float64
(:attr:`Spacing.a`, :attr:`Spacing.deficit`) and at any mpmath precision (:meth:`Spacing.mp`)
from the same expression, so the float and the 30-digit paths cannot describe two crystals.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from yieldphonon.errors import H_MIN, ParameterError, check_finite
from yieldphonon.model.potentials import Potential

__all__ = ["Spacing", "GIVEN"]

GIVEN = ("h", "spacing", "default")
"""How a spacing can be given."""


@dataclass(frozen=True, eq=False)
class Spacing:
    """The spacing of a model.

    Attributes
    ----------
    given : {"h", "spacing", "default"}
        How it was given (see the module).
    value : float, str or None
        The number as given: a float, or a decimal string (exact on the mpmath path); None for the default.
    a : float
        The spacing, units d.
    h : float
        The overlap h of a contact (1 - a/d; the given h for a potential whose spacing depends on it).
    deficit : float
        r_c - a (h exactly for a contact with r_c = d).
    potential : Potential
        Whose spacing expression and cutoff these are.
    """

    given: str
    value: float | str | None
    a: float
    h: float
    deficit: float
    potential: Potential = field(repr=False)

    @classmethod
    def resolve(cls, pot, h=None, spacing=None) -> Spacing:
        """The spacing from ``h``, ``spacing`` or the potential's default; ParameterError if invalid.

        A contact's spacing is (1 - h) d with H_MIN <= h < 1, however it is given (``spacing=a`` is h = 1 - a).
        ``h`` of a potential whose default spacing depends on it is that dependence; of any other it is refused.
        """
        rc = pot.cutoff_value
        if h is not None and spacing is not None:
            raise ParameterError("h", "give h or spacing, not both")
        if h is not None:
            if isinstance(h, str):  # a decimal string keeps all its digits on the mpmath path
                from yieldphonon.expressions import parse_number

                hf = float(parse_number(h, "h"))
            else:
                hf = float(check_finite("h", h))
            if pot.is_contact:
                if not H_MIN <= hf < 1:
                    raise ParameterError("h", f"must be in [{H_MIN:g}, 1) for the contact potential {pot.name}, "
                                              f"got {h!r}")
                a = 1.0 - hf
                deficit = hf if rc == 1.0 else rc - a
            elif "h" in pot.spacing.names:
                a = pot.spacing_value(hf)
                if not a > 0:
                    raise ParameterError("h", f"the spacing {pot.spacing.text} of {pot.name} must be > 0, got {a:g} d "
                                              f"at h = {h!r}")
                deficit = rc - a
            else:
                raise ParameterError("h", f"is the overlap of a contact potential (spacing (1 - h) d); {pot.name} is "
                                          f"not a contact: give spacing instead (its default is {pot.spacing.text})")
            return cls("h", h if isinstance(h, str) else hf, a, hf, deficit, pot)
        if spacing is not None:
            a = float(check_finite("spacing", spacing))
            if not a > 0:
                raise ParameterError("spacing", f"must be > 0, got {spacing!r}")
            if pot.is_contact and rc == 1.0 and not H_MIN <= 1.0 - a < 1:  # (a cutoff beyond d: no overlap to bound)
                raise ParameterError("spacing", f"a contact's spacing is (1 - h) d with {H_MIN:g} <= h < 1, so it "
                                                f"must be in (0, 1 - {H_MIN:g}] d for {pot.name}, got {spacing!r}")
            return cls("spacing", a, a, 1.0 - a, rc - a, pot)
        if "h" in pot.spacing.names:
            raise ParameterError("h", f"is required for the contact potential {pot.name} (0 < h < 1)")
        a = pot.spacing_value()
        if not a > 0:
            raise ParameterError("potential", f"the default spacing {pot.spacing.text} of {pot.name} must be > 0, "
                                              f"got {a:g} d")
        return cls("default", None, a, 1.0 - a, rc - a, pot)

    def mp(self):
        """(a, r_c - a) in mpmath at the working precision, from the same expression as :attr:`a`.

        A given h or spacing is taken exactly (a float's binary value, a decimal string's every digit); a contact
        with r_c = d has the deficit h itself (no cancellation in r_c - a).
        """
        import mpmath as mp

        from yieldphonon.expressions import evaluate_mp

        pot = self.potential
        rc = evaluate_mp(pot.cutoff, {"d": 1})
        if self.given == "spacing":
            a = mp.mpf(self.value)
            return a, rc - a
        if self.given == "default":
            a = evaluate_mp(pot.spacing, {"d": 1})
            return a, rc - a
        hv = mp.mpf(self.value)
        a = evaluate_mp(pot.spacing, {"d": 1, "h": hv}) if not pot.is_contact else 1 - hv
        return a, (hv if pot.is_contact and pot.cutoff_value == 1.0 else rc - a)

    def spec(self) -> dict:
        """The keyword that rebuilds it (``{"h": 0.05}``, ``{"spacing": "0.95"}``, or none for the default)."""
        return {self.given: self.value} if self.given != "default" else {}

    @property
    def key(self) -> tuple:
        """Its identity: how it was given and the exact number (h = 0.05, a binary float, and h = "0.05", the
        decimal, are different crystals at 20 digits)."""
        v = self.value
        if isinstance(v, str):
            from yieldphonon.expressions import parse_number

            return (self.given, "decimal", parse_number(v, self.given))
        if isinstance(v, float):
            return (self.given, "float", v)
        return (self.given, "expression", self.potential.spacing.node)
